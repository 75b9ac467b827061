# The estimator core: heap-free, exception-free, I/O-free templates. The study's twelve
# instances (six techniques, float and double) are compiled once here, with -fno-exceptions
# -fno-rtti as an ECU builds them; techniques.hpp declares them extern. Each is a translation
# unit of its own (src/instance.cpp.in), as in a bare-metal image. Compiled together, the EKF
# and the UKF of one scalar and adaptation shared FilterCore's members (the gate, the post-step
# check), which GCC then kept out of line for their two callers; alone, each is called once and
# inlined, 23-410 instructions a step cheaper (docs/benchmarks.md). A bare-metal image
# compiles its one technique itself, at its own optimisation level
# (VSE_ESTIMATOR_IMPLICIT_INSTANCES), so there the core is headers only: compiling the twelve
# there would build what no image links.
if(VSE_BARE_METAL)
  add_library(vse_estimator INTERFACE)
  target_include_directories(vse_estimator INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(vse_estimator INTERFACE vse_model)
else()
  # The list is techniques.hpp's VSE_ESTIMATOR_FOR_EACH_INSTANCE, read from the header so that
  # the extern declarations and the definitions cannot drift apart.
  set(techniques_header ${CMAKE_CURRENT_SOURCE_DIR}/include/vse/estimator/techniques.hpp)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${techniques_header})
  file(READ ${techniques_header} techniques_text)
  string(REGEX MATCHALL "\n  X\\([A-Za-z]+, [a-z]+, [A-Za-z]+\\)" instances "${techniques_text}")
  set(instance_sources)
  foreach(instance IN LISTS instances)
    string(REGEX MATCH "X\\(([A-Za-z]+), ([a-z]+), ([A-Za-z]+)\\)" _ "${instance}")
    set(VSE_FILTER ${CMAKE_MATCH_1})
    set(VSE_SCALAR ${CMAKE_MATCH_2})
    set(VSE_ADAPT ${CMAKE_MATCH_3})
    set(source ${CMAKE_CURRENT_BINARY_DIR}/instances/${VSE_FILTER}_${VSE_ADAPT}_${VSE_SCALAR}.cpp)
    configure_file(src/instance.cpp.in ${source} @ONLY)
    list(APPEND instance_sources ${source})
  endforeach()
  if(NOT instance_sources)
    message(FATAL_ERROR "no X(Filter, scalar, Adaptation) lines found in ${techniques_header}")
  endif()
  add_library(vse_estimator STATIC ${instance_sources})
  target_include_directories(vse_estimator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(vse_estimator PUBLIC vse_model PRIVATE vse_warnings)
  target_compile_options(vse_estimator PRIVATE -fno-exceptions -fno-rtti)
endif()
add_library(vse::estimator ALIAS vse_estimator)

# The CAN protocol: the DBC is the single source of truth; the generator turns it into constexpr
# tables at build time (Python standard library only).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(VSE_DBC ${CMAKE_CURRENT_SOURCE_DIR}/protocol/vse.dbc)
set(VSE_DBC2CPP ${PROJECT_SOURCE_DIR}/tools/dbc/dbc2cpp.py)
set(VSE_GENERATED_DIR ${PROJECT_BINARY_DIR}/generated)
set(VSE_PROTOCOL_HEADER ${VSE_GENERATED_DIR}/vse/protocol/vse_protocol.hpp)
add_custom_command(
  OUTPUT ${VSE_PROTOCOL_HEADER}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${VSE_GENERATED_DIR}/vse/protocol
  COMMAND Python3::Interpreter ${VSE_DBC2CPP} ${VSE_DBC} --header ${VSE_PROTOCOL_HEADER}
          --namespace vse::protocol
  DEPENDS ${VSE_DBC} ${VSE_DBC2CPP}
  COMMENT "Generating the CAN protocol tables from vse.dbc")
add_custom_target(vse_protocol_header DEPENDS ${VSE_PROTOCOL_HEADER})
add_library(vse_protocol INTERFACE)
target_include_directories(vse_protocol INTERFACE ${VSE_GENERATED_DIR}
                                                  ${CMAKE_CURRENT_SOURCE_DIR}/include)
add_dependencies(vse_protocol vse_protocol_header)

# The firmware application: the cyclic loop over the HAL interfaces (header-only), and the
# Linux executable on SocketCAN or a replayed log.
add_library(vse_app INTERFACE)
target_link_libraries(vse_app INTERFACE vse_estimator vse_protocol vse_hal)

# Vehicle profiles: a car's own DBC and how its signals feed the estimator, read at start-up
# (host and Linux ECU; it allocates, the loop it configures does not).
if(NOT VSE_BARE_METAL)
  add_library(vse_profile STATIC app/profile/src/dbc_file.cpp app/profile/src/vehicle_profile.cpp)
  target_include_directories(vse_profile PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app/profile/include)
  target_link_libraries(vse_profile PUBLIC vse_app vse_model PRIVATE vse_warnings)
endif()

if(TARGET vse_hal_socketcan)
  add_executable(vse-firmware app/main.cpp)
  target_link_libraries(vse-firmware PRIVATE vse_app vse_profile vse_hal_socketcan vse_hal_replay
                                             vse_hal_posix vse_warnings)
  target_compile_options(vse-firmware PRIVATE -fno-rtti)
endif()


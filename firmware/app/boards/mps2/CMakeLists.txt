# The bare-metal demonstrations (docs/targets.md): a recorded double lane change through the
# firmware loop on QEMU's MPS2 boards, and the real RAV4 drive through the loop its compiled
# profile configures; and their host builds, whose output is the reference the boards' figures
# are compared with.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(recording_dir ${PROJECT_BINARY_DIR}/generated/mps2)
set(recording ${recording_dir}/recording.hpp)
set(log ${PROJECT_SOURCE_DIR}/tests/data/dlc_8s.candump)
set(truth ${PROJECT_SOURCE_DIR}/tests/data/dlc_8s.truth.csv)
add_custom_command(
  OUTPUT ${recording}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${recording_dir}
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/make_recording.py ${log} ${recording}
          --truth ${truth}
  DEPENDS ${log} ${truth} ${CMAKE_CURRENT_SOURCE_DIR}/make_recording.py
  COMMENT "Generating the demonstration's recording (flash data)")
# The RAV4 drive: the frames of rav4.profile's input messages, KINEMATICS (0x024),
# STEER_ANGLE_SENSOR (0x025) and SPEED (0x0B4); the demonstration fails if any other reaches it.
set(car_recording ${recording_dir}/car_recording.hpp)
set(car_log ${PROJECT_SOURCE_DIR}/tests/data/rav4/bus0.candump.log)
add_custom_command(
  OUTPUT ${car_recording}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${recording_dir}
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/make_recording.py ${car_log}
          ${car_recording} --ids 024,025,0B4
  DEPENDS ${car_log} ${CMAKE_CURRENT_SOURCE_DIR}/make_recording.py
  COMMENT "Generating the RAV4 demonstration's recording (flash data)")
add_custom_target(vse_mps2_recording DEPENDS ${recording} ${car_recording})
add_library(vse_demo INTERFACE)
target_include_directories(vse_demo INTERFACE ${recording_dir} ${CMAKE_CURRENT_SOURCE_DIR}
                                              ${PROJECT_SOURCE_DIR}/firmware/profiles)
target_link_libraries(vse_demo INTERFACE vse_app vse_hal_memory vse_hal_baremetal)
add_dependencies(vse_demo vse_mps2_recording)

set(reference ${CMAKE_CURRENT_SOURCE_DIR}/reference.txt)
set(car_reference ${CMAKE_CURRENT_SOURCE_DIR}/car_reference.txt)
set(techniques EKF CM-RAEKF MLP-RAEKF UKF CM-RAUKF MLP-RAUKF)

if(NOT VSE_BARE_METAL)
  # The host's run of all twelve technique/scalar pairs: byte-identical to reference.txt (a
  # cross-built Linux ECU's within compare_demo.py's tolerance, like the boards').
  set(compare "")
  if(CMAKE_CROSSCOMPILING)
    set(compare ${CMAKE_CURRENT_SOURCE_DIR}/compare_demo.py)
  endif()
  add_executable(vse-demo-host demo.cpp board_host.cpp)
  target_compile_definitions(vse-demo-host PRIVATE VSE_DEMO_ALL)
  target_link_libraries(vse-demo-host PRIVATE vse_demo vse_warnings)
  if(VSE_BUILD_TESTS)
    add_test(NAME mps2_demo_host_reference
      COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${VSE_EMULATOR}" -DPROGRAM=$<TARGET_FILE:vse-demo-host>
        -DREFERENCE=${reference} -DCOMPARE=${compare}
        -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/host_demo.txt -P ${CMAKE_CURRENT_SOURCE_DIR}/run_demo.cmake)
  endif()
  add_executable(vse-car-demo-host car_demo.cpp board_host.cpp)
  target_compile_definitions(vse-car-demo-host PRIVATE VSE_DEMO_ALL)
  target_link_libraries(vse-car-demo-host PRIVATE vse_demo vse_warnings)
  if(VSE_BUILD_TESTS)
    add_test(NAME mps2_car_demo_host_reference
      COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${VSE_EMULATOR}" -DPROGRAM=$<TARGET_FILE:vse-car-demo-host>
        -DREFERENCE=${car_reference} -DCOMPARE=${compare}
        -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/host_car_demo.txt -P ${CMAKE_CURRENT_SOURCE_DIR}/run_demo.cmake)
  endif()
  return()
endif()

# One image per technique, scalar and optimisation level. The M7 has a double-precision FPU:
# double and float; the M4F only single precision: float.
if(VSE_QEMU_MACHINE STREQUAL "mps2-an500")
  set(scalars double float)
else()
  set(scalars float)
endif()
set(images "")
foreach(scalar IN LISTS scalars)
  set(index 0)
  foreach(technique IN LISTS techniques)
    # -Os for every technique on the M4F (the size-critical part); on the M7 for the default.
    set(opts O2)
    if(VSE_QEMU_MACHINE STREQUAL "mps2-an386" OR technique STREQUAL "MLP-RAEKF")
      set(opts Os O2)
    endif()
    foreach(opt IN LISTS opts)
      set(image vse-demo-${technique}-${scalar}-${opt})
      add_executable(${image} demo.cpp board_mps2.cpp)
      set_target_properties(${image} PROPERTIES SUFFIX .elf)
      target_compile_definitions(${image} PRIVATE VSE_DEMO_TECHNIQUE=${index}
                                                  VSE_DEMO_SCALAR=${scalar}
                                                  VSE_ESTIMATOR_IMPLICIT_INSTANCES)
      target_compile_options(${image} PRIVATE -${opt} -g)
      target_link_libraries(${image} PRIVATE vse_demo vse_warnings)
      target_link_options(${image} PRIVATE -T${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld
                          -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${image}.map)
      set_target_properties(${image} PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld)
      add_test(NAME demo_${technique}_${scalar}_${opt}
        COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${VSE_EMULATOR}" -DPROGRAM=$<TARGET_FILE:${image}>
          -DREFERENCE=${reference} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/${image}.txt
          -DCOMPARE=${CMAKE_CURRENT_SOURCE_DIR}/compare_demo.py
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_demo.cmake)
      set_tests_properties(demo_${technique}_${scalar}_${opt} PROPERTIES TIMEOUT 300)
      list(APPEND images demo_${technique}_${scalar}_${opt})
    endforeach()
    math(EXPR index "${index} + 1")
  endforeach()
endforeach()

# The RAV4 drive on its compiled profile: the default technique at -O2, in each scalar the board's
# FPU runs.
foreach(scalar IN LISTS scalars)
  set(image vse-car-demo-MLP-RAEKF-${scalar}-O2)
  add_executable(${image} car_demo.cpp board_mps2.cpp)
  set_target_properties(${image} PROPERTIES SUFFIX .elf LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld)
  target_compile_definitions(${image} PRIVATE VSE_DEMO_SCALAR=${scalar} VSE_ESTIMATOR_IMPLICIT_INSTANCES)
  target_compile_options(${image} PRIVATE -O2 -g)
  target_link_libraries(${image} PRIVATE vse_demo vse_warnings)
  target_link_options(${image} PRIVATE -T${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld
                      -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${image}.map)
  add_test(NAME car_demo_MLP-RAEKF_${scalar}_O2
    COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${VSE_EMULATOR}" -DPROGRAM=$<TARGET_FILE:${image}>
      -DREFERENCE=${car_reference} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/${image}.txt
      -DCOMPARE=${CMAKE_CURRENT_SOURCE_DIR}/compare_demo.py
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_demo.cmake)
  set_tests_properties(car_demo_MLP-RAEKF_${scalar}_O2 PROPERTIES TIMEOUT 300)
  list(APPEND images car_demo_MLP-RAEKF_${scalar}_O2)
endforeach()

# Where the default image's instructions go (docs/targets.md, "Where the loop's instructions
# go"): the profile's estimator step must agree with the run's own timer within 3 % (the timer
# counts in ticks of 40 instructions, 1.2 % of a step: its figure is that uncertain).
add_test(NAME instruction_profile
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/profile_image.py
    $<TARGET_FILE:vse-demo-MLP-RAEKF-float-O2> --machine ${VSE_QEMU_MACHINE} --check-step 0.03)
set_tests_properties(instruction_profile PROPERTIES TIMEOUT 300)

# Flash, RAM and stack of every image against the budget (measured values plus the margin that
# firmware/app/boards/mps2/budget.txt states); the table of docs/targets.md comes from the same script.
add_test(NAME memory_budget
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/size_report.py ${CMAKE_CURRENT_BINARY_DIR}
    --machine ${VSE_QEMU_MACHINE} --budget ${CMAKE_CURRENT_SOURCE_DIR}/budget.txt)
set_tests_properties(memory_budget PROPERTIES DEPENDS "${images}")

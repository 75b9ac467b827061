# Hardware abstraction: the interfaces the firmware application is written against (include/)
# and the backends that implement them. Dependencies point one way: backends -> interfaces.
add_library(vse_hal INTERFACE)
target_include_directories(vse_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

# In-memory bus and manual clock (tests, benchmarks): header-only, no heap.
add_library(vse_hal_memory INTERFACE)
target_include_directories(vse_hal_memory INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/memory/include)
target_link_libraries(vse_hal_memory INTERFACE vse_hal)

# Bare metal: the CAN controller interface an integrator implements, and its CanBus adapter.
add_library(vse_hal_baremetal INTERFACE)
target_include_directories(vse_hal_baremetal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/baremetal/include)
target_link_libraries(vse_hal_baremetal INTERFACE vse_hal)

# candump logs: parse and format lines, and a bus that replays one on a virtual clock.
if(NOT VSE_BARE_METAL)
  add_library(vse_hal_replay STATIC replay/src/candump.cpp replay/src/replay_bus.cpp)
  target_include_directories(vse_hal_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/replay/include)
  target_link_libraries(vse_hal_replay PUBLIC vse_hal PRIVATE vse_warnings)
endif()

if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_library(vse_hal_posix INTERFACE)
  target_include_directories(vse_hal_posix INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/posix/include)
  target_link_libraries(vse_hal_posix INTERFACE vse_hal)

  add_library(vse_hal_socketcan STATIC socketcan/src/socketcan_bus.cpp)
  target_include_directories(vse_hal_socketcan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/socketcan/include)
  target_link_libraries(vse_hal_socketcan PUBLIC vse_hal PRIVATE vse_warnings)
endif()

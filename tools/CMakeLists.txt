# Host tools. They may allocate and do I/O; the estimator they drive may not.
add_library(vse_tools_common STATIC
  common/maneuver.cpp
  common/sensor_log.cpp
  common/sensor_frames.cpp
  common/simulator.cpp
  common/vehicle_loader.cpp)
target_include_directories(vse_tools_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(vse_tools_common PUBLIC vse_estimator vse_app vse_hal_replay PRIVATE vse_warnings)

add_executable(vse-estimate vse-estimate/main.cpp)
target_link_libraries(vse-estimate PRIVATE vse_tools_common vse_warnings)

add_executable(vse-sim vse-sim/main.cpp)
target_link_libraries(vse-sim PRIVATE vse_tools_common vse_warnings)

add_executable(vse-eval vse-eval/main.cpp)
target_link_libraries(vse-eval PRIVATE vse_tools_common vse_warnings)

add_executable(vse-profile2cpp vse-profile2cpp/main.cpp)
target_link_libraries(vse-profile2cpp PRIVATE vse_profile vse_warnings)

# Benchmarks (Google Benchmark from Debian's libbenchmark-dev; the host's, so not in cross builds).
option(VSE_BUILD_BENCH "Build vse-bench" ON)
if(VSE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(vse-bench vse-bench/main.cpp vse-bench/runners.cpp common/allocation_counter.cpp)
  target_link_libraries(vse-bench PRIVATE vse_tools_common vse_app vse_hal_memory
                                          benchmark::benchmark vse_warnings)
  # The counting operator new pairs new with malloc and delete with free by design.
  set_source_files_properties(common/allocation_counter.cpp PROPERTIES COMPILE_OPTIONS
                                                                       -Wno-mismatched-new-delete)
endif()

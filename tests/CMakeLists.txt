find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(make_example_log tools/make_example_log.cpp)
target_include_directories(make_example_log PRIVATE ${PROJECT_SOURCE_DIR}/tools/common)
target_link_libraries(make_example_log PRIVATE vse_model vse_warnings)

# One executable for the unit tests; the allocation test is its own program because it replaces
# the global allocator.
add_executable(vse_unit_tests
  model_jacobian_test.cpp
  linear_filter_test.cpp
  noise_adaptation_test.cpp
  consistency_test.cpp
  tire_test.cpp
  robustness_test.cpp)
target_include_directories(vse_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tools/common)
target_link_libraries(vse_unit_tests PRIVATE vse_estimator vse_tools_common GTest::gtest_main vse_warnings)
gtest_discover_tests(vse_unit_tests DISCOVERY_TIMEOUT 60)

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
  robustness_test.cpp
  determinism_test.cpp
  parsers_test.cpp
  presets_test.cpp
  simulation_test.cpp
  metrics_test.cpp)
target_include_directories(vse_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tools/common)
target_link_libraries(vse_unit_tests PRIVATE vse_estimator vse_tools_common GTest::gtest_main vse_warnings)
target_compile_definitions(vse_unit_tests PRIVATE VSE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(vse_unit_tests DISCOVERY_TIMEOUT 60)

add_executable(vse_no_alloc_tests no_alloc_test.cpp)
target_link_libraries(vse_no_alloc_tests PRIVATE vse_estimator GTest::gtest_main)
# The replaced operators pair new with malloc and delete with free by design.
target_compile_options(vse_no_alloc_tests PRIVATE -Wall -Wextra -Werror -Wno-mismatched-new-delete)
gtest_discover_tests(vse_no_alloc_tests DISCOVERY_TIMEOUT 60)

# Golden output: the default technique (MLP-RAEKF, double) and the float build on the example log.
foreach(variant IN ITEMS double float)
  add_test(NAME golden_output_${variant}
    COMMAND ${CMAKE_COMMAND}
      -DESTIMATE=$<TARGET_FILE:vse-estimate>
      -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv
      -DREFERENCE=${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.golden_${variant}.csv
      -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/example_sine.out_${variant}.csv
      -DARGS=--scalar\ ${variant}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/golden/check_golden.cmake)
endforeach()

# The command-line contract of vse-estimate.
set(estimate $<TARGET_FILE:vse-estimate>)
add_test(NAME cli_help COMMAND ${estimate} --help)
set_tests_properties(cli_help PROPERTIES PASS_REGULAR_EXPRESSION "usage: vse-estimate")
add_test(NAME cli_unknown_option COMMAND ${estimate} --frobnicate)
set_tests_properties(cli_unknown_option PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_bad_filter COMMAND ${estimate} --filter kalman ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv)
set_tests_properties(cli_bad_filter PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_missing_file COMMAND ${estimate} /nonexistent/log.csv)
set_tests_properties(cli_missing_file PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_malformed_line_names_the_line
  COMMAND ${CMAKE_COMMAND} -DESTIMATE=${estimate} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/data/malformed.csv
    -DEXPECT=malformed.csv:4: -P ${CMAKE_CURRENT_SOURCE_DIR}/golden/expect_failure.cmake)
add_test(NAME cli_bad_vehicle_names_the_line
  COMMAND ${CMAKE_COMMAND} -DESTIMATE=${estimate} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv
    -DARGS=--vehicle\ ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_vehicle.txt
    -DEXPECT=bad_vehicle.txt:3:\ unknown\ key\ 'wheelbase' -P ${CMAKE_CURRENT_SOURCE_DIR}/golden/expect_failure.cmake)
add_test(NAME cli_user_vehicle_file COMMAND ${estimate} --quiet --vehicle ${CMAKE_CURRENT_SOURCE_DIR}/data/sedan_vehicle.txt
  --input ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv --output ${CMAKE_CURRENT_BINARY_DIR}/sedan_out.csv)

# Evaluation regression: vse-eval's subset (matched truth, sine, seed 1, all techniques) must
# equal the committed reference; a change to the filters that moves these numbers updates it
# deliberately (tests/data/README.md).
add_test(NAME eval_regression_subset
  COMMAND ${CMAKE_COMMAND} -DEVAL=$<TARGET_FILE:vse-eval>
    -DREFERENCE=${CMAKE_CURRENT_SOURCE_DIR}/data/eval_subset.md
    -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/eval_subset.md
    -P ${CMAKE_CURRENT_SOURCE_DIR}/golden/check_eval_subset.cmake)

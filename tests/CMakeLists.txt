if(CMAKE_CROSSCOMPILING)
  # Debian ships GoogleTest's sources (/usr/src/googletest): built for the target here, since
  # the packaged libraries are the host's.
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
else()
  find_package(GTest REQUIRED)
endif()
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
  portable_math_test.cpp
  robustness_test.cpp
  determinism_test.cpp
  filter_restart_test.cpp
  parsers_test.cpp
  presets_test.cpp
  simulation_test.cpp
  input_noise_test.cpp
  stiffness_uncertainty_test.cpp
  metrics_test.cpp
  log_sampling_test.cpp
  structured_test.cpp)
target_include_directories(vse_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tools/common)
target_link_libraries(vse_unit_tests PRIVATE vse_estimator vse_tools_common GTest::gtest_main vse_warnings)
target_compile_definitions(vse_unit_tests PRIVATE VSE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(vse_unit_tests DISCOVERY_TIMEOUT 60)

add_executable(vse_no_alloc_tests no_alloc_test.cpp ${PROJECT_SOURCE_DIR}/tools/common/allocation_counter.cpp)
target_include_directories(vse_no_alloc_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tools/common)
target_link_libraries(vse_no_alloc_tests PRIVATE vse_estimator vse_app vse_hal_memory GTest::gtest_main)
# The replaced operators pair new with malloc and delete with free by design.
target_compile_options(vse_no_alloc_tests PRIVATE -Wall -Wextra -Werror -Wno-mismatched-new-delete)
gtest_discover_tests(vse_no_alloc_tests DISCOVERY_TIMEOUT 60)

# Golden output: the default technique (MLP-RAEKF, double) and the float build on the example log,
# byte for byte on every platform: the cross builds compute the host's bits (docs/targets.md,
# "Same results everywhere").
foreach(variant IN ITEMS double float)
  add_test(NAME golden_output_${variant}
    COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${VSE_EMULATOR}"
      -DPROGRAM=$<TARGET_FILE:vse-estimate> -DINPUT_OPTION=--input
      -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv
      -DREFERENCE=${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.golden_${variant}.csv
      -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/example_sine.out_${variant}.csv
      -DARGS=--scalar\ ${variant}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/golden/check_golden.cmake)
endforeach()

# The command-line contract of vse-estimate.
set(estimate vse-estimate)
add_test(NAME cli_help COMMAND ${estimate} --help)
set_tests_properties(cli_help PROPERTIES PASS_REGULAR_EXPRESSION "usage: vse-estimate")
# A log with a 5 s gap (tests/data/gap.csv): the filter steps once a row, so it says so.
add_test(NAME cli_irregular_log_is_named
  COMMAND ${estimate} ${CMAKE_CURRENT_SOURCE_DIR}/data/gap.csv --output /dev/null --quiet)
set_tests_properties(cli_irregular_log_is_named PROPERTIES
  PASS_REGULAR_EXPRESSION "1 gap in the log stepped through with 500 predict-only steps, the inputs held \\(the longest: rows 30 and 31, 5.01 s apart\\)")
add_test(NAME cli_unknown_option COMMAND ${estimate} --frobnicate)
set_tests_properties(cli_unknown_option PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_bad_filter COMMAND ${estimate} --filter kalman ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv)
set_tests_properties(cli_bad_filter PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_bad_adapt_noise COMMAND ${estimate} --adapt-noise all ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv)
set_tests_properties(cli_bad_adapt_noise PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_adapt_noise_reaches_the_filter
  COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${VSE_EMULATOR}" -DPROGRAM=$<TARGET_FILE:vse-estimate>
    -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv -DOUTPUT_DIR=${CMAKE_CURRENT_BINARY_DIR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/golden/expect_adapted_noise_matters.cmake)
# OPTION reaches PROGRAM's filter (golden/expect_option_matters.cmake): its DEFAULT changes
# nothing, OTHER changes the output, and each run's standard error says SUMMARY (@VALUE@: the
# value used).
function(option_matters name program args extension option default other summary)
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${VSE_EMULATOR}" -DPROGRAM=${program} "-DARGS=${args}"
      -DOUTPUT_DIR=${CMAKE_CURRENT_BINARY_DIR} -DOUTPUT_EXTENSION=${extension} -DOPTION=${option}
      -DDEFAULT=${default} -DOTHER=${other} "-DSUMMARY=${summary}"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/golden/expect_option_matters.cmake)
endfunction()
foreach(bad IN ITEMS 0.1 -1,0.1 0.1,x 0.1,0.1,0.1 nan,0.1)
  add_test(NAME cli_bad_input_noise_${bad} COMMAND ${estimate} --input-noise ${bad} ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv)
  set_tests_properties(cli_bad_input_noise_${bad} PROPERTIES WILL_FAIL TRUE)
endforeach()
option_matters(cli_input_noise_reaches_the_filter $<TARGET_FILE:vse-estimate> "--adapt mlp --input ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv" csv
  --input-noise 0.0001,0.1 0,0 "input noise @VALUE@, Q0")
# A fixed technique's summary says it adapts nothing (and names no Q form).
add_test(NAME cli_fixed_technique_adapts_nothing
  COMMAND ${estimate} --adapt none --output /dev/null ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv)
set_tests_properties(cli_fixed_technique_adapts_nothing PROPERTIES
  PASS_REGULAR_EXPRESSION "EKF \\(double, preset default, adapts nothing, input noise")
add_test(NAME cli_bad_q_form COMMAND ${estimate} --q-form upper ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv)
set_tests_properties(cli_bad_q_form PROPERTIES WILL_FAIL TRUE)
option_matters(cli_q_form_reaches_the_filter $<TARGET_FILE:vse-estimate> "--adapt cm --input ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv" csv
  --q-form full diagonal ", Q @VALUE@,")
foreach(bad IN ITEMS -0.1 1.5 x nan 0.05,0.1)
  add_test(NAME cli_bad_stiffness_uncertainty_${bad} COMMAND ${estimate} --stiffness-uncertainty ${bad} ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv)
  set_tests_properties(cli_bad_stiffness_uncertainty_${bad} PROPERTIES WILL_FAIL TRUE)
endforeach()
foreach(bad IN ITEMS 0.0025,1e-05 0,1e-05,0.01 -0.1,1e-05,0.01 0.0025,1e-05,0.01,1 x,1e-05,0.01 inf,1e-05,0.01)
  add_test(NAME cli_bad_r0_${bad} COMMAND ${estimate} --r0 ${bad} ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv)
  set_tests_properties(cli_bad_r0_${bad} PROPERTIES WILL_FAIL TRUE)
endforeach()
foreach(bad IN ITEMS 1,1,1,1 -1,1,1,1,1 1,1,1,1,nan 1,1,1,1,1,1)
  add_test(NAME cli_bad_q0_${bad} COMMAND ${estimate} --q0 ${bad} ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv)
  set_tests_properties(cli_bad_q0_${bad} PROPERTIES WILL_FAIL TRUE)
endforeach()
option_matters(cli_q0_reaches_the_filter $<TARGET_FILE:vse-estimate> "--adapt none --input ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv" csv
  --q0 0.0001,1e-05,1e-05,25000,25000 0.0004,4e-05,4e-05,100000,100000 "Q0 @VALUE@, R0")
option_matters(cli_r0_reaches_the_filter $<TARGET_FILE:vse-estimate> "--input ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv" csv
  --r0 0.0025,1e-05,0.01 0.01,4e-05,0.04 "R0 @VALUE@, stiffness")
option_matters(cli_stiffness_uncertainty_reaches_the_filter $<TARGET_FILE:vse-estimate> "--input ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv" csv
  --stiffness-uncertainty 0 0.05 "stiffness sd @VALUE@,")
option_matters(cli_lowest_friction_reaches_the_filter $<TARGET_FILE:vse-estimate> "--input ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv" csv
  --lowest-friction 0 0.4 "lowest friction @VALUE@)")
foreach(bad IN ITEMS -0.1 2.5 nan x 0.4,0.8)
  add_test(NAME cli_bad_lowest_friction_${bad} COMMAND ${estimate} --lowest-friction ${bad} ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv)
  set_tests_properties(cli_bad_lowest_friction_${bad} PROPERTIES WILL_FAIL TRUE)
endforeach()
add_test(NAME cli_missing_file COMMAND ${estimate} /nonexistent/log.csv)
set_tests_properties(cli_missing_file PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_malformed_line_names_the_line
  COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${VSE_EMULATOR}" -DPROGRAM=$<TARGET_FILE:vse-estimate>
    "-DARGS=--input ${CMAKE_CURRENT_SOURCE_DIR}/data/malformed.csv"
    -DEXPECT=malformed.csv:4: -P ${CMAKE_CURRENT_SOURCE_DIR}/golden/expect_failure.cmake)
add_test(NAME cli_bad_vehicle_names_the_line
  COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${VSE_EMULATOR}" -DPROGRAM=$<TARGET_FILE:vse-estimate>
    "-DARGS=--vehicle ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_vehicle.txt --input ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv"
    -DEXPECT=bad_vehicle.txt:3:\ unknown\ key\ 'wheelbase' -P ${CMAKE_CURRENT_SOURCE_DIR}/golden/expect_failure.cmake)
add_test(NAME cli_user_vehicle_file COMMAND ${estimate} --quiet --vehicle ${CMAKE_CURRENT_SOURCE_DIR}/data/sedan_vehicle.txt
  --input ${CMAKE_CURRENT_SOURCE_DIR}/data/example_sine.csv --output ${CMAKE_CURRENT_BINARY_DIR}/sedan_out.csv)

# Evaluation regression: vse-eval's subset (matched truth, sine, seed 1, all techniques) must
# equal the committed reference; a change to the filters that moves these numbers updates it
# deliberately (tests/data/README.md).
# Cross builds: within 1e-6 relative (measured in session 7: aarch64 identical).
set(eval_tolerance "")
if(CMAKE_CROSSCOMPILING)
  set(eval_tolerance "--rel 1e-6")
endif()
# vse-eval refuses a bad tunable with the same message as the other tools.
foreach(bad IN ITEMS "--q-form upper" "--adapt-noise all" "--input-noise 0.1"
                    "--stiffness-uncertainty -1" "--r0 1,1" "--q0 1,1")
  string(REGEX REPLACE "^--([a-z0-9-]+) .*" "\\1" option "${bad}")
  add_test(NAME eval_cli_bad_${option}
    COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${VSE_EMULATOR}" -DPROGRAM=$<TARGET_FILE:vse-eval>
      "-DARGS=${bad}" "-DEXPECT=--${option} must be" -P ${CMAKE_CURRENT_SOURCE_DIR}/golden/expect_failure.cmake)
endforeach()
add_test(NAME eval_regression_subset
  COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${VSE_EMULATOR}" "-DTOLERANCE=${eval_tolerance}"
    -DEVAL=$<TARGET_FILE:vse-eval>
    -DREFERENCE=${CMAKE_CURRENT_SOURCE_DIR}/data/eval_subset.md
    -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/eval_subset.md
    -P ${CMAKE_CURRENT_SOURCE_DIR}/golden/check_eval_subset.cmake)

# The bus firmware: codec, E2E, candump, and the loop on the in-memory bus and replay backend.
add_executable(vse_firmware_tests can_codec_test.cpp candump_test.cpp firmware_loop_test.cpp
                                  firmware_fuzz_test.cpp input_decoder_test.cpp
                                  sensor_offsets_test.cpp profile_test.cpp rav4_data_test.cpp
                                  compiled_profile_test.cpp text_input_fuzz_test.cpp
                                  replay_bus_test.cpp output_encoder_test.cpp controller_bus_test.cpp)
target_include_directories(vse_firmware_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tools/common
                                                      ${PROJECT_SOURCE_DIR}/firmware/profiles)
target_compile_definitions(vse_firmware_tests PRIVATE VSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(vse_firmware_tests PRIVATE vse_app vse_profile vse_hal_memory vse_hal_replay vse_hal_baremetal
                                                 vse_tools_common GTest::gtest_main vse_warnings)
gtest_discover_tests(vse_firmware_tests DISCOVERY_TIMEOUT 60)

# The RAV4's compiled profile (what a board without files runs, docs/vehicle-profile.md) is what
# vse-profile2cpp makes of rav4.profile today; --check notices a header that is not.
set(rav4_profile ${PROJECT_SOURCE_DIR}/firmware/profiles/toyota-rav4/rav4.profile)
set(rav4_header ${PROJECT_SOURCE_DIR}/firmware/profiles/toyota-rav4/rav4_profile.hpp)
add_test(NAME rav4_profile_header_is_current
  COMMAND vse-profile2cpp ${rav4_profile} --namespace vse::profiles::toyota_rav4 --check ${rav4_header})
add_test(NAME profile2cpp_check_notices_a_stale_header
  COMMAND vse-profile2cpp ${PROJECT_SOURCE_DIR}/firmware/profiles/vse.profile --namespace vse::profiles::toyota_rav4
    --check ${rav4_header})
set_tests_properties(profile2cpp_check_notices_a_stale_header PROPERTIES
  PASS_REGULAR_EXPRESSION "rav4_profile.hpp is out of date with .*vse.profile: regenerate it")
add_test(NAME profile2cpp_names_the_profiles_mistake
  COMMAND vse-profile2cpp ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_vehicle.txt --namespace x)
set_tests_properties(profile2cpp_names_the_profiles_mistake PROPERTIES
  PASS_REGULAR_EXPRESSION "vse-profile2cpp: .*bad_vehicle.txt")

# The firmware's golden output: the committed 8 s double lane change (vse-sim --maneuver dlc
# --seed 1 --duration 8 --candump) replayed in each step mode. The IMU-or-timeout mode's is the
# per-IMU-frame mode's, byte for byte: the log's IMU is never late, so no deadline passes, and
# the replay's clock stamps the frames alike.
foreach(mode IN ITEMS imu period imu-or-timeout)
  string(REPLACE "imu-or-timeout" "imu" reference ${mode})
  add_test(NAME golden_firmware_${mode}
    COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${VSE_EMULATOR}"
      -DPROGRAM=$<TARGET_FILE:vse-firmware> -DINPUT_OPTION=--replay
      -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/data/dlc_8s.candump
      -DREFERENCE=${CMAKE_CURRENT_SOURCE_DIR}/data/dlc_8s.firmware_${reference}.golden.candump
      -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/dlc_8s.firmware_${mode}.candump
      -DARGS=--step-on\ ${mode}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/golden/check_golden.cmake)
endforeach()

# The command-line contract of vse-firmware.
set(firmware vse-firmware)
add_test(NAME firmware_cli_help COMMAND ${firmware} --help)
set_tests_properties(firmware_cli_help PROPERTIES PASS_REGULAR_EXPRESSION "usage: vse-firmware")
add_test(NAME firmware_cli_unknown_option COMMAND ${firmware} --frobnicate)
set_tests_properties(firmware_cli_unknown_option PROPERTIES WILL_FAIL TRUE)
# A bad value fails with its own message, on a log that would otherwise replay.
function(firmware_rejects name args expect)
  add_test(NAME firmware_cli_${name}
    COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${VSE_EMULATOR}" -DPROGRAM=$<TARGET_FILE:vse-firmware>
      "-DARGS=${args} --replay ${CMAKE_CURRENT_SOURCE_DIR}/data/dlc_8s.candump" "-DEXPECT=${expect}"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/golden/expect_failure.cmake)
endfunction()
firmware_rejects(bad_technique "--technique KALMAN" "unknown technique 'KALMAN'")
firmware_rejects(bad_step_on "--step-on frame" "--step-on must be period, imu or imu-or-timeout")
firmware_rejects(bad_adapt_noise "--adapt-noise all" "--adapt-noise must be")
foreach(bad IN ITEMS 0.1 -1,0.1 nan,0.1)
  firmware_rejects(bad_input_noise_${bad} "--input-noise ${bad}" "--input-noise must be")
endforeach()
firmware_rejects(bad_q_form "--q-form upper" "--q-form must be")
firmware_rejects(bad_stiffness_uncertainty "--stiffness-uncertainty 2" "--stiffness-uncertainty must be")
firmware_rejects(bad_lowest_friction "--lowest-friction 3" "--lowest-friction must be")
firmware_rejects(bad_r0 "--r0 0.0025,0,0.01" "--r0 must be")
# A replayed log's damaged time: a lone frame far from both neighbours is skipped and reported
# (tests/data/damaged_time.candump, line 150 set to 9e9 s); two recordings two days apart in one
# log are refused with the line, where a periodic loop would run a cycle for every 10 ms between.
add_test(NAME firmware_replay_skips_a_damaged_time
  COMMAND ${firmware} --replay ${CMAKE_CURRENT_SOURCE_DIR}/data/damaged_time.candump --step-on imu
    --output /dev/null)
set_tests_properties(firmware_replay_skips_a_damaged_time PROPERTIES
  PASS_REGULAR_EXPRESSION "damaged_time.candump: 1 frames skipped \\(time out of sequence\\), first line 150")
add_test(NAME firmware_replay_refuses_two_recordings
  COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${VSE_EMULATOR}" -DPROGRAM=$<TARGET_FILE:vse-firmware>
    "-DARGS=--replay ${CMAKE_CURRENT_SOURCE_DIR}/data/two_recordings.candump"
    "-DEXPECT=two_recordings.candump:16: 48 h after the frame before it"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/golden/expect_failure.cmake)
firmware_rejects(bad_q0 "--q0 1,1,1,1,-1" "--q0 must be")
option_matters(firmware_stiffness_uncertainty_reaches_the_filter $<TARGET_FILE:vse-firmware> "--replay ${CMAKE_CURRENT_SOURCE_DIR}/data/dlc_8s.candump --step-on imu" candump
  --stiffness-uncertainty 0 0.05 "stiffness_uncertainty=@VALUE@")
option_matters(firmware_lowest_friction_reaches_the_filter $<TARGET_FILE:vse-firmware> "--replay ${CMAKE_CURRENT_SOURCE_DIR}/data/dlc_8s.candump --step-on imu" candump
  --lowest-friction 0 0.4 "lowest_friction=@VALUE@")
option_matters(firmware_q0_reaches_the_filter $<TARGET_FILE:vse-firmware> "--replay ${CMAKE_CURRENT_SOURCE_DIR}/data/dlc_8s.candump --step-on imu --technique EKF" candump
  --q0 0.0001,1e-05,1e-05,25000,25000 0.0004,4e-05,4e-05,100000,100000 "q0=@VALUE@ r0")
option_matters(firmware_r0_reaches_the_filter $<TARGET_FILE:vse-firmware> "--replay ${CMAKE_CURRENT_SOURCE_DIR}/data/dlc_8s.candump --step-on imu" candump
  --r0 0.0025,1e-05,0.01 0.01,4e-05,0.04 "r0=@VALUE@")
# An R0 below a signal's quantisation noise starts at it: the RAV4's yaw rate comes in 0.244 deg/s
# steps, (0.244 deg/s)^2 / 12 = 1.51e-6 (rad/s)^2.
add_test(NAME firmware_r0_never_below_the_quantisation_floor
  COMMAND ${firmware} --profile ${PROJECT_SOURCE_DIR}/firmware/profiles/toyota-rav4/rav4.profile
    --replay ${CMAKE_CURRENT_SOURCE_DIR}/data/rav4/bus0.candump.log --output /dev/null --r0 0.0025,1e-07,0.01)
set_tests_properties(firmware_r0_never_below_the_quantisation_floor PROPERTIES
  PASS_REGULAR_EXPRESSION "r0=0.0025,1.51131e-06,0.01")
option_matters(firmware_q_form_reaches_the_filter $<TARGET_FILE:vse-firmware> "--replay ${CMAKE_CURRENT_SOURCE_DIR}/data/dlc_8s.candump --step-on imu --technique CM-RAEKF" candump
  --q-form full diagonal "q_form=@VALUE@")
option_matters(firmware_input_noise_reaches_the_filter $<TARGET_FILE:vse-firmware> "--replay ${CMAKE_CURRENT_SOURCE_DIR}/data/dlc_8s.candump --step-on imu" candump
  --input-noise 0.0001,0.1 0,0 "input_noise=@VALUE@")
# A profile's [filter] section sets the same tunables as the options, which override it.
add_test(NAME firmware_profile_tunables_reach_the_filter
  COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${VSE_EMULATOR}" -DPROGRAM=$<TARGET_FILE:vse-firmware>
    "-DARGS=--replay ${CMAKE_CURRENT_SOURCE_DIR}/data/dlc_8s.candump --step-on imu"
    -DPROFILE=${PROJECT_SOURCE_DIR}/firmware/profiles/vse.profile
    -DOUTPUT_DIR=${CMAKE_CURRENT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/golden/expect_profile_tunables.cmake)
# A quantity's max_rate in a profile reaches the loop's rate check.
add_test(NAME firmware_profile_rate_limit_reaches_the_loop
  COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${VSE_EMULATOR}" -DPROGRAM=$<TARGET_FILE:vse-firmware>
    "-DARGS=--replay ${CMAKE_CURRENT_SOURCE_DIR}/data/dlc_8s.candump --step-on imu"
    -DPROFILE=${PROJECT_SOURCE_DIR}/firmware/profiles/vse.profile
    -DOUTPUT_DIR=${CMAKE_CURRENT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/golden/expect_profile_rate_limit.cmake)
add_test(NAME firmware_cli_missing_log COMMAND ${firmware} --replay /nonexistent.log)
set_tests_properties(firmware_cli_missing_log PROPERTIES WILL_FAIL TRUE)
# No CAN in this kernel (or no such interface): a clear message and a failing exit code.
add_test(NAME firmware_cli_no_interface COMMAND ${firmware} --interface vse_no_such_can0)
set_tests_properties(firmware_cli_no_interface PROPERTIES
  PASS_REGULAR_EXPRESSION "no such interface|no CAN support")

# The DBC tools (generator parser on a real car's DBC, Python codec), and the README's frame
# table against the DBC.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME dbc_tools COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_dbc_tools.py)
# The RAV4's real log through vse-firmware with the car's profile (issue 7 points 2-3). Debian's
# python (the checks use only the standard library, but the PATH python may lack it).
if(TARGET vse-firmware AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME rav4_replay
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_rav4_replay.py ${PROJECT_BINARY_DIR})
  add_test(NAME board_demos_match_firmware
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_board_demos_match_firmware.py
      ${PROJECT_BINARY_DIR})
endif()
# vse-eval's whole report, one seed (issue 3): sections present, the one-covariance table
# consistent with the study's tables. Host builds only (the cross builds run the subset above).
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME eval_report
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_eval_report.py ${PROJECT_BINARY_DIR})
  # The README's main job (tools/demo.sh) prints the summary the README quotes.
  add_test(NAME readme_demo_summary
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_readme_demo.py ${PROJECT_BINARY_DIR})
  # vse-estimate --noise-columns reports the Q and R each technique ran with.
  add_test(NAME cli_noise_columns
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_estimate_noise_columns.py ${PROJECT_BINARY_DIR})
  # The identifiability analysis behind issue 2 point 3 (docs/estimator.md): its systems are the
  # C++ tests' own and its documented figures hold (numpy from Debian).
  add_test(NAME noise_identifiability
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_noise_identifiability.py)
  # It uses no build: the sanitize preset leaves it to the release and clang presets.
  set_tests_properties(noise_identifiability PROPERTIES LABELS build-independent)
  # The two longest of the suite (eval_report 4 s; under ASan, its four reports two at a time,
  # 65 s on an idle machine and 196-224 s inside session 24's CI), started first: a fresh clone
  # has no timings for ctest to order by, and at the end of the list the sanitize preset's
  # eval_report ran alone on one core for its last 60 s.
  set_tests_properties(eval_report noise_identifiability PROPERTIES COST 100)
endif()
add_test(NAME readme_frame_table_matches_dbc
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/dbc/dbc2cpp.py
    ${PROJECT_SOURCE_DIR}/firmware/protocol/vse.dbc --check-markdown ${PROJECT_SOURCE_DIR}/README.md)

# Real vcan (issue 4 points 2-5): inside user-mode Linux on machines without CAN in the kernel.
# Needs user-mode-linux, kmod, can-utils, iproute2 and python3-can (tools/setup.sh installs
# them). Behaviour only: no timing assertions. The sanitize preset turns them off: ASan cannot
# map its shadow memory in user-mode Linux's smaller process address space.
option(VSE_VCAN_TESTS "Run the vcan tests (boots user-mode Linux where the kernel has no CAN)" ON)
if(VSE_VCAN_TESTS AND NOT CMAKE_CROSSCOMPILING)
  foreach(name IN ITEMS replay_equivalence python_client bad_input faults rav4_canplayer clock_step)
    add_test(NAME vcan_${name}
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vcan/run_vcan.sh
        ${CMAKE_CURRENT_SOURCE_DIR}/vcan/test_${name}.sh ${PROJECT_BINARY_DIR})
    # PROCESSORS 2: ctest runs each of these real-time tests with no other test beside it (on
    # 2 cores, a concurrent test once delayed user-mode Linux enough that vcan_faults saw the
    # IMU go stale in the 4th cycle instead of the 3rd).
    set_tests_properties(vcan_${name} PROPERTIES LABELS vcan TIMEOUT 300 PROCESSORS 2)
  endforeach()
  # The same faults with the firmware stepping on the IMU, and on its timeout while it is silent.
  add_test(NAME vcan_faults_imu_or_timeout
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vcan/run_vcan.sh
      ${CMAKE_CURRENT_SOURCE_DIR}/vcan/test_faults.sh ${PROJECT_BINARY_DIR} imu-or-timeout)
  set_tests_properties(vcan_faults_imu_or_timeout PROPERTIES LABELS vcan TIMEOUT 300 PROCESSORS 2)
  # It steps the clock, so it runs only inside user-mode Linux; elsewhere ctest reports it skipped.
  set_tests_properties(vcan_clock_step PROPERTIES SKIP_RETURN_CODE 77)
endif()

# vse-bench: its modes run, a timed loop that allocates reports an error (and the dynamic-size
# baseline reports its allocations per iteration instead), and the count mode runs.
if(TARGET vse-bench)
  set(bench vse-bench)
  add_test(NAME bench_step_runs_without_allocating
    COMMAND ${bench} --benchmark_filter=^step/MLP-RAEKF/double$ --benchmark_min_time=0.01)
  set_tests_properties(bench_step_runs_without_allocating PROPERTIES
    PASS_REGULAR_EXPRESSION "step/MLP-RAEKF/double" FAIL_REGULAR_EXPRESSION "ERROR|heap allocation")
  # Every loop benchmark, periodic and IMU-aligned, to the last one listed.
  add_test(NAME bench_loops_run_without_allocating
    COMMAND ${bench} --benchmark_filter=^loop --benchmark_min_time=0.01)
  set_tests_properties(bench_loops_run_without_allocating PROPERTIES
    PASS_REGULAR_EXPRESSION "loop-imu-or-timeout/MLP-RAUKF/float"
    FAIL_REGULAR_EXPRESSION "ERROR|heap allocation")
  # Under AddressSanitizer vse-bench can count only operator new, not malloc (ASan owns malloc),
  # so the two tests that need malloc counted run in the other builds.
  if(NOT VSE_SANITIZERS)
    add_test(NAME bench_allocation_check_fails_an_allocating_loop
      COMMAND ${bench} --benchmark_filter=^selftest/allocates$ --benchmark_min_time=0.01)
    set_tests_properties(bench_allocation_check_fails_an_allocating_loop PROPERTIES
      ENVIRONMENT VSE_BENCH_SELFTEST=1 PASS_REGULAR_EXPRESSION "heap allocation in the timed region")
    add_test(NAME bench_baseline_counts_its_allocations
      COMMAND ${bench} --benchmark_filter=^baseline/ --benchmark_min_time=0.01)
    set_tests_properties(bench_baseline_counts_its_allocations PROPERTIES
      PASS_REGULAR_EXPRESSION "allocs_per_iteration=[1-9]")
  endif()
  add_test(NAME bench_count_mode COMMAND ${bench} --count loop/EKF/float 1000)
endif()

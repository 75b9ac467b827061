# Replays through PROGRAM (vse-firmware, ARGS naming the log) with PROFILE as it is and with a
# copy whose [steering_wheel_angle] says `max_rate = 1` (deg/s, far below any real steering).
# Fails unless the copy's run refuses frames for their rate and the plain profile's refuses none:
# a profile's max_rate reaches the loop's rate check.
include(${CMAKE_CURRENT_LIST_DIR}/run_program.cmake)
separate_arguments(args UNIX_COMMAND "${ARGS}")
profile_text(${PROFILE} text)
string(FIND "${text}" "[steering_wheel_angle]\n" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${PROFILE} has no [steering_wheel_angle] section")
endif()
set(plain ${OUTPUT_DIR}/profile_rate_plain.profile)
set(slow ${OUTPUT_DIR}/profile_rate_slow.profile)
file(WRITE ${plain} "${text}")
string(REPLACE "[steering_wheel_angle]\n" "[steering_wheel_angle]\nmax_rate = 1\n" text "${text}")
file(WRITE ${slow} "${text}")
run_program(${OUTPUT_DIR}/profile_rate_plain.candump "balanced=yes" plain_out ${args}
  --profile ${plain})
run_program(${OUTPUT_DIR}/profile_rate_slow.candump "balanced=yes" slow_out ${args}
  --profile ${slow})
if(NOT "${plain_out_stderr}" MATCHES " rejected_rate=0 ")
  message(FATAL_ERROR "the plain profile refused frames for their rate:\n${plain_out_stderr}")
endif()
if(NOT "${slow_out_stderr}" MATCHES " rejected_rate=[1-9][0-9]* ")
  message(FATAL_ERROR "max_rate = 1 refused nothing:\n${slow_out_stderr}")
endif()
message(STATUS "a profile's max_rate reaches the rate check")

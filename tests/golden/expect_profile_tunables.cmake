# Replays LOG through PROGRAM (vse-firmware, ARGS added to each run) four ways, each writing
# OUTPUT_DIR/profile_tunables_<run>.candump:
#   profile      --profile PROFILE, whose [filter] sets stiffness_uncertainty 0.05 and input noise 0,0
#   options      no profile, the same two tunables as options
#   overridden   --profile PROFILE with the options giving the defaults back
#   default      no profile, no options
# Fails unless profile = options, overridden = default, profile != default, and each run's
# standard error names the tunables it used.
separate_arguments(emulator UNIX_COMMAND "${EMULATOR}")
separate_arguments(args UNIX_COMMAND "${ARGS}")
set(run_profile --profile ${PROFILE})
set(run_options --stiffness-uncertainty 0.05 --input-noise 0,0)
set(run_overridden --profile ${PROFILE} --stiffness-uncertainty 0 --input-noise 0.0001,0.1)
set(run_default "")
set(says_profile "input_noise=0,0 stiffness_uncertainty=0.05")
set(says_options "${says_profile}")
set(says_overridden "input_noise=0.0001,0.1 stiffness_uncertainty=0")
set(says_default "${says_overridden}")
foreach(run IN ITEMS profile options overridden default)
  set(output ${OUTPUT_DIR}/profile_tunables_${run}.candump)
  execute_process(COMMAND ${emulator} ${PROGRAM} ${args} ${run_${run}} --output ${output}
    RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the ${run} run failed (${rc}):\n${err}")
  endif()
  string(FIND "${err}" "${says_${run}}" pos)
  if(pos EQUAL -1)
    message(FATAL_ERROR "the ${run} run does not say '${says_${run}}':\n${err}")
  endif()
  file(READ ${output} out_${run})
endforeach()
if(NOT "${out_profile}" STREQUAL "${out_options}")
  message(FATAL_ERROR "the profile's [filter] gives another output than the same options")
endif()
if(NOT "${out_overridden}" STREQUAL "${out_default}")
  message(FATAL_ERROR "the options do not override the profile's [filter]")
endif()
if("${out_profile}" STREQUAL "${out_default}")
  message(FATAL_ERROR "the profile's [filter] changed nothing")
endif()
message(STATUS "the profile's [filter] reaches the filter, and the options override it")

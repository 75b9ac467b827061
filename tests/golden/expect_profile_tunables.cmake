# Replays through PROGRAM (vse-firmware, ARGS naming the log) four ways, each writing
# OUTPUT_DIR/profile_tunables_<run>.candump:
#   profile      --profile P: PROFILE (firmware/profiles/vse.profile, the built-in default) with a
#                [filter] section that sets stiffness_uncertainty 0.05 and input noise 0,0
#   options      no profile, the same two tunables as options
#   overridden   --profile P with the options giving the defaults back
#   default      no profile, no options
# Fails unless profile = options, overridden = default, profile != default, and each run's
# standard error names the tunables it used.
include(${CMAKE_CURRENT_LIST_DIR}/run_program.cmake)
separate_arguments(args UNIX_COMMAND "${ARGS}")
# P: a copy of PROFILE in OUTPUT_DIR, its DBC path made absolute, with the [filter] section.
profile_text(${PROFILE} text)
set(profile ${OUTPUT_DIR}/profile_tunables.profile)
file(WRITE ${profile} "${text}\n[filter]\ninput_noise = 0,0\nstiffness_uncertainty = 0.05\n")
set(given "input_noise=0,0 stiffness_uncertainty=0.05")
set(defaults "input_noise=0.0001,0.1 stiffness_uncertainty=0")
set(dir ${OUTPUT_DIR}/profile_tunables)
run_program(${dir}_profile.candump "${given}" out_profile ${args} --profile ${profile})
run_program(${dir}_options.candump "${given}" out_options ${args}
  --stiffness-uncertainty 0.05 --input-noise 0,0)
run_program(${dir}_overridden.candump "${defaults}" out_overridden ${args} --profile ${profile}
  --stiffness-uncertainty 0 --input-noise 0.0001,0.1)
run_program(${dir}_default.candump "${defaults}" out_default ${args})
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

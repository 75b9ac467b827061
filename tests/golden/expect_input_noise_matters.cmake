# Runs PROGRAM (vse-estimate or vse-firmware, with ARGS naming the input) with the default input
# noise, with it given explicitly (--input-noise 0.0001,0.1) and with the inputs taken as exact
# (0,0), writing OUTPUT_DIR/input_noise_<variant>.<OUTPUT_EXTENSION> through `--output`. Fails
# unless the first two outputs are identical, the third differs, and each run's standard error
# names the noise used: SUMMARY with @NOISE@ replaced by it. The option must reach the filter,
# and the default must be the documented one.
separate_arguments(emulator UNIX_COMMAND "${EMULATOR}")
separate_arguments(args UNIX_COMMAND "${ARGS}")
foreach(variant IN ITEMS default given exact)
  set(option "")
  set(expect "0.0001,0.1")
  if(variant STREQUAL "given")
    set(option --input-noise 0.0001,0.1)
  elseif(variant STREQUAL "exact")
    set(option --input-noise 0,0)
    set(expect "0,0")
  endif()
  set(output ${OUTPUT_DIR}/input_noise_${variant}.${OUTPUT_EXTENSION})
  execute_process(COMMAND ${emulator} ${PROGRAM} ${args} ${option} --output ${output}
    RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "input noise ${variant} failed (${rc}):\n${err}")
  endif()
  string(REPLACE "@NOISE@" "${expect}" summary "${SUMMARY}")
  string(FIND "${err}" "${summary}" pos)
  if(pos EQUAL -1)
    message(FATAL_ERROR "the ${variant} run does not say '${summary}':\n${err}")
  endif()
  file(READ ${output} out_${variant})
endforeach()
if(NOT "${out_default}" STREQUAL "${out_given}")
  message(FATAL_ERROR "--input-noise 0.0001,0.1 differs from the default")
endif()
if("${out_default}" STREQUAL "${out_exact}")
  message(FATAL_ERROR "--input-noise 0,0 gave the same output as the default")
endif()
message(STATUS "the default is 0.0001,0.1 and 0,0 changes the output")

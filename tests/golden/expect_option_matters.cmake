# Runs PROGRAM (vse-estimate or vse-firmware, with ARGS naming the input) three times: without
# OPTION, with OPTION DEFAULT and with OPTION OTHER, writing OUTPUT_DIR/<name>_<variant>.
# <OUTPUT_EXTENSION> through `--output` (name: OPTION without its dashes). Fails unless the first
# two outputs are identical, the third differs, and each run's standard error names the value
# used: SUMMARY with @VALUE@ replaced by it. The option must reach the filter, and the default
# must be the documented one.
separate_arguments(emulator UNIX_COMMAND "${EMULATOR}")
separate_arguments(args UNIX_COMMAND "${ARGS}")
string(REGEX REPLACE "^-+" "" name "${OPTION}")
foreach(variant IN ITEMS default given other)
  set(option "")
  set(expect "${DEFAULT}")
  if(variant STREQUAL "given")
    set(option ${OPTION} ${DEFAULT})
  elseif(variant STREQUAL "other")
    set(option ${OPTION} ${OTHER})
    set(expect "${OTHER}")
  endif()
  set(output ${OUTPUT_DIR}/${name}_${variant}.${OUTPUT_EXTENSION})
  execute_process(COMMAND ${emulator} ${PROGRAM} ${args} ${option} --output ${output}
    RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${OPTION} ${variant} failed (${rc}):\n${err}")
  endif()
  string(REPLACE "@VALUE@" "${expect}" summary "${SUMMARY}")
  string(FIND "${err}" "${summary}" pos)
  if(pos EQUAL -1)
    message(FATAL_ERROR "the ${variant} run does not say '${summary}':\n${err}")
  endif()
  file(READ ${output} out_${variant})
endforeach()
if(NOT "${out_default}" STREQUAL "${out_given}")
  message(FATAL_ERROR "${OPTION} ${DEFAULT} differs from the default")
endif()
if("${out_default}" STREQUAL "${out_other}")
  message(FATAL_ERROR "${OPTION} ${OTHER} gave the same output as the default")
endif()
message(STATUS "the default is ${DEFAULT} and ${OTHER} changes the output")

# Runs PROGRAM (vse-estimate or vse-firmware, with ARGS naming the input) three times: without
# OPTION, with OPTION DEFAULT and with OPTION OTHER, writing OUTPUT_DIR/<name>_<variant>.
# <OUTPUT_EXTENSION> (name: OPTION without its dashes). Fails unless the first two outputs are
# identical, the third differs, and each run's standard error names the value used: SUMMARY with
# @VALUE@ replaced by it. The option must reach the filter, and the default must be the
# documented one.
include(${CMAKE_CURRENT_LIST_DIR}/run_program.cmake)
separate_arguments(args UNIX_COMMAND "${ARGS}")
string(REGEX REPLACE "^-+" "" name "${OPTION}")
foreach(variant IN ITEMS default given other)
  set(option "")
  set(value "${DEFAULT}")
  if(variant STREQUAL "given")
    set(option ${OPTION} ${DEFAULT})
  elseif(variant STREQUAL "other")
    set(option ${OPTION} ${OTHER})
    set(value "${OTHER}")
  endif()
  string(REPLACE "@VALUE@" "${value}" summary "${SUMMARY}")
  run_program(${OUTPUT_DIR}/${name}_${variant}.${OUTPUT_EXTENSION} "${summary}" out_${variant}
    ${args} ${option})
endforeach()
if(NOT "${out_default}" STREQUAL "${out_given}")
  message(FATAL_ERROR "${OPTION} ${DEFAULT} differs from the default")
endif()
if("${out_default}" STREQUAL "${out_other}")
  message(FATAL_ERROR "${OPTION} ${OTHER} gave the same output as the default")
endif()
message(STATUS "the default is ${DEFAULT} and ${OTHER} changes the output")

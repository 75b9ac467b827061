# Runs vse-estimate (MLP-RAEKF) on INPUT with --adapt-noise both, q and r and fails unless the
# three estimate files differ pairwise and each summary names what it adapted: the option must
# reach the filter, not only the parser.
separate_arguments(emulator UNIX_COMMAND "${EMULATOR}")
foreach(which IN ITEMS both q r)
  execute_process(COMMAND ${emulator} ${ESTIMATE} --adapt mlp --adapt-noise ${which}
                          --input ${INPUT} --output ${OUTPUT_DIR}/adapt_noise_${which}.csv
    RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "--adapt-noise ${which} failed (${rc}):\n${err}")
  endif()
  string(FIND "${err}" "adapts ${which}" pos)
  if(pos EQUAL -1)
    message(FATAL_ERROR "summary of --adapt-noise ${which} does not say 'adapts ${which}':\n${err}")
  endif()
  file(READ ${OUTPUT_DIR}/adapt_noise_${which}.csv out_${which})
endforeach()
foreach(pair IN ITEMS "both;q" "both;r" "q;r")
  list(GET pair 0 a)
  list(GET pair 1 b)
  if("${out_${a}}" STREQUAL "${out_${b}}")
    message(FATAL_ERROR "--adapt-noise ${a} and ${b} gave identical estimates")
  endif()
endforeach()
message(STATUS "both, q and r give three different estimate sets")

# Runs vse-estimate (PROGRAM, MLP-RAEKF) on INPUT with --adapt-noise both, q and r and fails
# unless the three estimate files differ pairwise and each summary names what it adapted: the
# option must reach the filter, not only the parser.
include(${CMAKE_CURRENT_LIST_DIR}/run_program.cmake)
foreach(which IN ITEMS both q r)
  run_program(${OUTPUT_DIR}/adapt_noise_${which}.csv "adapts ${which}" out_${which}
    --adapt mlp --adapt-noise ${which} --input ${INPUT})
endforeach()
foreach(pair IN ITEMS "both;q" "both;r" "q;r")
  list(GET pair 0 a)
  list(GET pair 1 b)
  if("${out_${a}}" STREQUAL "${out_${b}}")
    message(FATAL_ERROR "--adapt-noise ${a} and ${b} gave identical estimates")
  endif()
endforeach()
message(STATUS "both, q and r give three different estimate sets")

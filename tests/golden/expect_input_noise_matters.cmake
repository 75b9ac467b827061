# Runs vse-estimate (MLP-RAEKF) on INPUT with the default input noise, with it given explicitly
# (--input-noise 0.0001,0.1) and with the inputs taken as exact (0,0). Fails unless the first two
# estimate files are identical, the third differs, and each summary names the noise used: the
# option must reach the filter, and the default must be the documented one.
separate_arguments(emulator UNIX_COMMAND "${EMULATOR}")
foreach(variant IN ITEMS default given exact)
  set(option "")
  set(expect "0.0001,0.1")
  if(variant STREQUAL "given")
    set(option --input-noise 0.0001,0.1)
  elseif(variant STREQUAL "exact")
    set(option --input-noise 0,0)
    set(expect "0,0")
  endif()
  execute_process(COMMAND ${emulator} ${ESTIMATE} --adapt mlp ${option}
                          --input ${INPUT} --output ${OUTPUT_DIR}/input_noise_${variant}.csv
    RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "input noise ${variant} failed (${rc}):\n${err}")
  endif()
  string(FIND "${err}" "input noise ${expect})" pos)
  if(pos EQUAL -1)
    message(FATAL_ERROR "summary of the ${variant} run does not say 'input noise ${expect}':\n${err}")
  endif()
  file(READ ${OUTPUT_DIR}/input_noise_${variant}.csv out_${variant})
endforeach()
if(NOT "${out_default}" STREQUAL "${out_given}")
  message(FATAL_ERROR "--input-noise 0.0001,0.1 differs from the default")
endif()
if("${out_default}" STREQUAL "${out_exact}")
  message(FATAL_ERROR "--input-noise 0,0 gave the same estimates as the default")
endif()
message(STATUS "the default is 0.0001,0.1 and 0,0 changes the estimates")

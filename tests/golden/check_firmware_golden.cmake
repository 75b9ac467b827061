# Golden-output regression test of the firmware loop: replays the committed candump log through
# vse-firmware and requires the output frames to be byte-identical to the committed reference.
#   cmake -DFIRMWARE=<vse-firmware> -DINPUT=<log> -DREFERENCE=<log> -DOUTPUT=<log> [-DARGS=...]
separate_arguments(extra UNIX_COMMAND "${ARGS}")
execute_process(
  COMMAND ${FIRMWARE} ${extra} --quiet --replay ${INPUT} --output ${OUTPUT}
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "vse-firmware failed with ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUTPUT} ${REFERENCE} RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  message(FATAL_ERROR "output ${OUTPUT} differs from the golden reference ${REFERENCE}")
endif()
message(STATUS "identical to ${REFERENCE}")

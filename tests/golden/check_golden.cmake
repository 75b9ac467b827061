# Golden-output regression test: runs vse-estimate on the committed example log and requires
# its output to be byte-identical to the committed reference. A deliberate numerical change
# regenerates the reference (see tests/data/README.md) in the same commit.
#   cmake -DESTIMATE=<vse-estimate> -DINPUT=<csv> -DREFERENCE=<csv> -DOUTPUT=<csv> [-DARGS=...]
separate_arguments(extra UNIX_COMMAND "${ARGS}")
execute_process(
  COMMAND ${ESTIMATE} ${extra} --quiet --input ${INPUT} --output ${OUTPUT}
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "vse-estimate failed with ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUTPUT} ${REFERENCE} RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  message(FATAL_ERROR "output ${OUTPUT} differs from the golden reference ${REFERENCE}")
endif()
message(STATUS "identical to ${REFERENCE}")

# Runs vse-estimate expecting a non-zero exit and an error message containing EXPECT.
separate_arguments(extra UNIX_COMMAND "${ARGS}")
execute_process(COMMAND ${ESTIMATE} ${extra} --input ${INPUT} --output /dev/null
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "expected failure, got exit 0")
endif()
string(FIND "${err}" "${EXPECT}" pos)
if(pos EQUAL -1)
  message(FATAL_ERROR "error message lacks '${EXPECT}':\n${err}")
endif()
message(STATUS "failed as expected: ${err}")

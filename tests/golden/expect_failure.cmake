# Runs PROGRAM with ARGS (and --output /dev/null) expecting a non-zero exit and an error message
# containing EXPECT.
separate_arguments(args UNIX_COMMAND "${ARGS}")
# EMULATOR: how a cross build runs the program (qemu-user), empty on the host.
separate_arguments(emulator UNIX_COMMAND "${EMULATOR}")
execute_process(COMMAND ${emulator} ${PROGRAM} ${args} --output /dev/null
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "expected failure, got exit 0")
endif()
string(FIND "${err}" "${EXPECT}" pos)
if(pos EQUAL -1)
  message(FATAL_ERROR "error message lacks '${EXPECT}':\n${err}")
endif()
message(STATUS "failed as expected: ${err}")

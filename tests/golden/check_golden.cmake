# Golden-output regression test: runs a program on a committed input and requires its output to
# be byte-identical to the committed reference. A deliberate numerical change regenerates the
# reference (see tests/data/README.md) in the same commit.
#   cmake -DPROGRAM=<exe> -DINPUT_OPTION=<--input|--replay> -DINPUT=<file> -DREFERENCE=<file>
#         -DOUTPUT=<file> [-DARGS=...] [-DEMULATOR=...] -P check_golden.cmake
separate_arguments(extra UNIX_COMMAND "${ARGS}")
# EMULATOR: how a cross build runs the program (qemu-user), empty on the host.
separate_arguments(emulator UNIX_COMMAND "${EMULATOR}")
execute_process(
  COMMAND ${emulator} ${PROGRAM} ${extra} --quiet ${INPUT_OPTION} ${INPUT} --output ${OUTPUT}
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${PROGRAM} failed with ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUTPUT} ${REFERENCE} RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  message(FATAL_ERROR "output ${OUTPUT} differs from the golden reference ${REFERENCE}")
endif()
message(STATUS "identical to ${REFERENCE}")

# Runs the demonstration (under EMULATOR, QEMU, for a board image), keeps its output in OUTPUT,
# and requires "demo: ok". Without COMPARE (the host) the output must equal REFERENCE byte for
# byte; with it (a board), compare_demo.py checks the board's figures against the host's, and
# its float frames against FLOAT_DIGESTS for run RUN.
separate_arguments(emulator UNIX_COMMAND "${EMULATOR}")
# QEMU's semihosting console is its standard error; the host build writes to standard output.
execute_process(COMMAND ${emulator} ${PROGRAM} OUTPUT_VARIABLE out ERROR_VARIABLE out
                RESULT_VARIABLE rc TIMEOUT 240)
file(WRITE ${OUTPUT} "${out}")
message("${out}")
if(NOT rc EQUAL 0 OR NOT out MATCHES "demo: ok")
  message(FATAL_ERROR "the demonstration failed (exit ${rc})")
endif()
if(COMPARE)
  execute_process(COMMAND /usr/bin/python3 ${COMPARE} ${OUTPUT} ${REFERENCE} ${FLOAT_DIGESTS} ${RUN}
                  RESULT_VARIABLE diff)
  if(NOT diff EQUAL 0)
    message(FATAL_ERROR "the board's figures differ from the host's beyond the tolerance")
  endif()
else()
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUTPUT} ${REFERENCE}
                  RESULT_VARIABLE diff)
  if(NOT diff EQUAL 0)
    message(FATAL_ERROR "${OUTPUT} differs from ${REFERENCE} (regenerate it deliberately: "
                        "docs/targets.md)")
  endif()
endif()

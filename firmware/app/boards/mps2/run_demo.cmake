# Runs the demonstration (under EMULATOR, QEMU, for a board image), keeps its output in OUTPUT,
# and requires "demo: ok". Without COMPARE (the host) the output must equal REFERENCE byte for
# byte; with it (a board), compare_demo.py requires the host's figures and frames of the board.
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
  execute_process(COMMAND /usr/bin/python3 ${COMPARE} ${OUTPUT} ${REFERENCE}
                  RESULT_VARIABLE diff)
  if(NOT diff EQUAL 0)
    message(FATAL_ERROR "the board's figures or frames differ from the host's")
  endif()
else()
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUTPUT} ${REFERENCE}
                  RESULT_VARIABLE diff)
  if(NOT diff EQUAL 0)
    message(FATAL_ERROR "${OUTPUT} differs from ${REFERENCE} (regenerate it deliberately: "
                        "docs/targets.md)")
  endif()
endif()

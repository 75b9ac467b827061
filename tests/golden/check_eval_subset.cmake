# Runs vse-eval --subset and compares its table with the committed reference, byte for byte.
# EMULATOR: how a cross build runs the program (qemu-user), empty on the host.
separate_arguments(emulator UNIX_COMMAND "${EMULATOR}")
execute_process(COMMAND ${emulator} ${EVAL} --subset OUTPUT_FILE ${OUTPUT} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "vse-eval --subset failed with ${rc}")
endif()
include(${CMAKE_CURRENT_LIST_DIR}/compare_tolerant.cmake)
if(TOLERANCE)
  return()  # compared within the tolerance above
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUTPUT} ${REFERENCE} RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  file(READ ${OUTPUT} got)
  message(FATAL_ERROR "vse-eval --subset differs from ${REFERENCE}:\n${got}")
endif()

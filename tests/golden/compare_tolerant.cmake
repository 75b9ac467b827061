# Included by the golden test scripts: with TOLERANCE (arguments of compare_numeric.py), a cross
# build's OUTPUT is compared with the host's REFERENCE number by number (the including script
# then returns).
if(TOLERANCE)
  # A cross build against the host's golden file: numbers within the stated tolerance.
  separate_arguments(tolerance UNIX_COMMAND "${TOLERANCE}")
  execute_process(COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/compare_numeric.py ${OUTPUT}
                          ${REFERENCE} ${tolerance} RESULT_VARIABLE diff)
  if(NOT diff EQUAL 0)
    message(FATAL_ERROR "output ${OUTPUT} differs from ${REFERENCE} beyond ${TOLERANCE}")
  endif()
endif()

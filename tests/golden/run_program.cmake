# run_program(OUTPUT SUMMARY VAR ARG...): runs PROGRAM (under EMULATOR, if any) with ARG... and
# --output OUTPUT, and fails unless it exits 0 and its standard error says SUMMARY; VAR gets the
# output file's content. Included by the expect_*_matters scripts and expect_profile_tunables.
separate_arguments(emulator UNIX_COMMAND "${EMULATOR}")
function(run_program output summary var)
  execute_process(COMMAND ${emulator} ${PROGRAM} ${ARGN} --output ${output}
    RESULT_VARIABLE rc ERROR_VARIABLE err)
  string(REPLACE ";" " " command "${ARGN}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "'${command}' failed (${rc}):\n${err}")
  endif()
  string(FIND "${err}" "${summary}" pos)
  if(pos EQUAL -1)
    message(FATAL_ERROR "'${command}' does not say '${summary}':\n${err}")
  endif()
  file(READ ${output} content)
  set(${var} "${content}" PARENT_SCOPE)
endfunction()

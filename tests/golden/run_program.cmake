# run_program(OUTPUT SUMMARY VAR ARG...): runs PROGRAM (under EMULATOR, if any) with ARG... and
# --output OUTPUT, and fails unless it exits 0 and its standard error says SUMMARY; VAR gets the
# output file's content, and VAR_stderr its standard error. Included by the expect_*_matters
# and expect_profile_* scripts.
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
  set(${var}_stderr "${err}" PARENT_SCOPE)
endfunction()

# profile_text(PROFILE VAR): PROFILE's text with its DBC path made absolute, for a copy written
# elsewhere.
function(profile_text profile var)
  file(READ ${profile} text)
  get_filename_component(profile_dir ${profile} DIRECTORY)
  string(REGEX MATCH "\ndbc = ([^\n]+)" dbc_line "${text}")
  if(NOT CMAKE_MATCH_1)
    message(FATAL_ERROR "${profile} has no 'dbc = FILE' line")
  endif()
  get_filename_component(dbc ${CMAKE_MATCH_1} ABSOLUTE BASE_DIR ${profile_dir})
  string(REPLACE "${dbc_line}" "\ndbc = ${dbc}" text "${text}")
  set(${var} "${text}" PARENT_SCOPE)
endfunction()

# Tests of `vdwgran run` through the executable (issue 6): exit statuses and messages, the
# malformed-scene corpus, and kill-and-resume with real signals.
set(VDWGRAN_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python with h5py and numpy")
set(CLI_SCRATCH ${CMAKE_CURRENT_BINARY_DIR}/scratch)
add_test(NAME cli.bad_scenes
         COMMAND ${VDWGRAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_bad_scenes.py $<TARGET_FILE:vdwgran>
                 ${CMAKE_SOURCE_DIR}/tests/scenes/bad ${CLI_SCRATCH}/bad)
add_test(NAME cli.run_exit_codes
         COMMAND ${VDWGRAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_run_cli.py $<TARGET_FILE:vdwgran>
                 ${CLI_SCRATCH}/exit)
add_test(NAME cli.kill_resume
         COMMAND ${VDWGRAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume.py $<TARGET_FILE:vdwgran>
                 ${CLI_SCRATCH}/kill 20)
set_tests_properties(cli.bad_scenes cli.run_exit_codes PROPERTIES LABELS "unit" TIMEOUT 300)
set_tests_properties(cli.kill_resume PROPERTIES LABELS "regression" TIMEOUT 300)
# The second round of bad input (issue 19): one test per class of failure.
foreach(class overwrite write_failure crash_hang wrong_answers exit_codes messages)
  add_test(NAME cli.second_round.${class}
           COMMAND ${VDWGRAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_second_round.py $<TARGET_FILE:vdwgran>
                   ${CLI_SCRATCH}/second/${class} ${class}
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli.second_round.${class} PROPERTIES LABELS "unit" TIMEOUT 300)
endforeach()

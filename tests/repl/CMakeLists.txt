# `marie repl` (tools/repl*.c): scripts on stdin whose stdout, stderr and
# exit status must be the expected ones (run.cmake), `read` against
# `marie sense` bit for bit (sense_equal.cmake), and a session on a
# pseudo-terminal: completion, history, a bad line (pty_test.py). Each test
# runs in a folder of its own under the build tree, emptied first.
set(repl_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(repl_work ${CMAKE_CURRENT_BINARY_DIR})
set(hall ${PROJECT_SOURCE_DIR}/worlds/hall.yaml)

function(repl_script name)
  cmake_parse_arguments(A "" "WORLD;RC;EXPECT_ERR;SPLIT" "ARGS;FILES" ${ARGN})
  set(world ${hall})
  if(A_WORLD)
    set(world ${A_WORLD})
  endif()
  set(defs -DMARIE=$<TARGET_FILE:marie> -DSRC=${PROJECT_SOURCE_DIR} -DWORLD=${world}
           -DSCRIPT=${repl_dir}/${name}.repl -DWORK=${repl_work}/${name})
  if(A_SPLIT)
    list(APPEND defs "-DSPLIT=${A_SPLIT}")
  else()
    list(APPEND defs -DEXPECT=${repl_dir}/${name}.out)
  endif()
  if(DEFINED A_RC)
    list(APPEND defs -DRC=${A_RC})
  endif()
  if(A_EXPECT_ERR)
    list(APPEND defs -DEXPECT_ERR=${repl_dir}/${A_EXPECT_ERR})
  endif()
  if(A_ARGS)
    string(REPLACE ";" "\\;" args "${A_ARGS}")
    list(APPEND defs "-DARGS=${args}")
  endif()
  if(A_FILES)
    string(REPLACE ";" "\\;" files "${A_FILES}")
    list(APPEND defs "-DFILES=${files}")
  endif()
  add_test(NAME repl_${name} COMMAND ${CMAKE_COMMAND} ${defs} -P ${repl_dir}/run.cmake)
endfunction()

repl_script(basics)
repl_script(help)
repl_script(cart)
repl_script(scenario WORLD ${PROJECT_SOURCE_DIR}/worlds/demo.yaml)
repl_script(pmc)
repl_script(errors ARGS --keep-going RC 2 EXPECT_ERR errors.err)
repl_script(stop RC 2 EXPECT_ERR stop.err)
repl_script(state SPLIT "t 1\\.500000 s, physics step 0\\.001 s" FILES a.state top.png)
# The state saved by repl_state, refused by a session of another world.
repl_script(other WORLD ${PROJECT_SOURCE_DIR}/worlds/corridor.yaml RC 2 EXPECT_ERR other.err)
set_tests_properties(repl_state PROPERTIES FIXTURES_SETUP repl_saved)
set_tests_properties(repl_other PROPERTIES FIXTURES_REQUIRED repl_saved)

add_test(NAME repl_sense_equal COMMAND ${CMAKE_COMMAND} -DMARIE=$<TARGET_FILE:marie>
         -DWORLD=${hall} -DWORK=${repl_work}/sense_equal -P ${repl_dir}/sense_equal.cmake)

# The pty module is in every python3's standard library.
find_program(MARIE_PYTHON3 NAMES python3 DOC "a python3, for the pseudo-terminal test of marie repl")
if(MARIE_PYTHON3)
  add_test(NAME repl_pty COMMAND ${MARIE_PYTHON3} ${repl_dir}/pty_test.py $<TARGET_FILE:marie>
           ${hall} ${repl_work}/pty_history)
  set_tests_properties(repl_pty PROPERTIES TIMEOUT 120)
else()
  message(STATUS "no python3: the test repl_pty is left out")
endif()

# `marie repl --connect` on a `marie serve --console` (connect_test.py):
# the same output as a local session, the lockstep of a module during a
# console's step, and the console's messages by hand where a python3 can
# import zmq (tests/python/CMakeLists.txt finds one).
if(MARIE_PYTHON_ZMQ)
  set(connect_python ${MARIE_PYTHON_ZMQ})
else()
  set(connect_python ${MARIE_PYTHON3})
endif()
if(connect_python)
  add_test(NAME repl_connect COMMAND ${connect_python} ${repl_dir}/connect_test.py
           $<TARGET_FILE:marie> $<TARGET_FILE:serve_drive_module> ${repl_work}/connect)
  set_tests_properties(repl_connect PROPERTIES TIMEOUT 300)
endif()

get_property(repl_tests DIRECTORY PROPERTY TESTS)
set_tests_properties(${repl_tests} PROPERTIES ENVIRONMENT_MODIFICATION "MARIE_PATH=unset:"
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp:print_suppressions=0")

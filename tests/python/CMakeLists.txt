# The Python client (python/) and its modules, end to end
# (tests/python/run_tests.py): a Python script driven by an interpreter that
# can import zmq (Debian's python3-zmq). Each python3 of the search path is
# tried in turn, not only the first: the first on PATH may be another
# installation without Debian's modules. Without one, the tests are left out
# with a message.
function(marie_python_has_zmq result candidate)
  execute_process(COMMAND ${candidate} -c "import zmq"
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  if(NOT rc EQUAL 0)
    set(${result} FALSE PARENT_SCOPE)
  endif()
endfunction()
find_program(MARIE_PYTHON_ZMQ NAMES python3 VALIDATOR marie_python_has_zmq
             DOC "a python3 that can import zmq, for the Python client's tests")
if(NOT MARIE_PYTHON_ZMQ)
  message(STATUS "no python3 that can import zmq (python3-zmq): the python_* tests are left out")
  return()
endif()
message(STATUS "Python client tests with ${MARIE_PYTHON_ZMQ}")

# python_unit: the package's own tests, with and without NumPy;
# python_types: mypy --strict over the package and the SBC module, when
#   mypy (python3-mypy) is there;
# python_protocol: the server's answers as the package hands them over;
# python_plugin: the SBC module and the SBC plugin it mirrors, the same log
#   byte for byte;
# python_repeat: two runs of the SBC module byte for byte the same;
# python_kill: SIGKILL of a module mid-run, with on_fault continue and end;
# python_sbc: the SBC module stops short of a dead end's wall;
# python_install: pip install --no-build-isolation, offline.
set(tests unit protocol plugin repeat kill sbc install)
execute_process(COMMAND ${MARIE_PYTHON_ZMQ} -c "import mypy"
                RESULT_VARIABLE no_mypy OUTPUT_QUIET ERROR_QUIET)
if(no_mypy EQUAL 0)
  list(APPEND tests types)
else()
  message(STATUS "no mypy for ${MARIE_PYTHON_ZMQ} (python3-mypy): python_types is left out")
endif()
# The SBC plugin of examples/sbc, for python_plugin, built as any plugin is
# (marie_plugin: the headers, no library).
add_library(python_sbc_plugin MODULE ${PROJECT_SOURCE_DIR}/examples/sbc/sbc.c)
target_compile_options(python_sbc_plugin PRIVATE ${MARIE_WARNINGS})
target_link_libraries(python_sbc_plugin PRIVATE marie_plugin ${MATH_LIBRARY})
set_target_properties(python_sbc_plugin PROPERTIES PREFIX "" OUTPUT_NAME libsbc
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

foreach(t IN LISTS tests)
  add_test(NAME python_${t}
           COMMAND ${MARIE_PYTHON_ZMQ} ${CMAKE_CURRENT_SOURCE_DIR}/run_tests.py ${t}
                   --marie $<TARGET_FILE:marie> --source ${PROJECT_SOURCE_DIR}
                   --plugin $<TARGET_FILE:python_sbc_plugin>)
  set_tests_properties(python_${t} PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp:print_suppressions=0"
    ENVIRONMENT_MODIFICATION "MARIE_PATH=unset:")
endforeach()

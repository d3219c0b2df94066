# check_layers_planted.cmake - the layering check can fail: run it over the
# planted violations of tests/fixtures/layers/ and require that it fails
# with exactly the report of tests/fixtures/layers/expected.txt, so that a
# rule that stopped firing, or fired on an allowed include, shows.
#
#   cmake -DROOT=TREE -P tests/check_layers_planted.cmake
cmake_minimum_required(VERSION 3.25)

if(NOT DEFINED ROOT)
  get_filename_component(ROOT "${CMAKE_CURRENT_LIST_DIR}/.." ABSOLUTE)
endif()
set(fixture "${ROOT}/tests/fixtures/layers")

execute_process(
  COMMAND "${CMAKE_COMMAND}" "-DROOT=${ROOT}" "-DOVERLAY=${fixture}"
          -P "${ROOT}/tests/check_layers.cmake"
  RESULT_VARIABLE rc
  OUTPUT_VARIABLE out
  ERROR_VARIABLE out)

# The report's lines, FILE:LINE: RULE: sentence, without CMake's own.
string(REGEX MATCHALL "[^\n]+:[0-9]+: [a-z]+: [^\n]*" got "${out}")
string(REPLACE ";" "\n" got "${got}")
file(READ "${fixture}/expected.txt" want)
string(STRIP "${want}" want)

if(rc EQUAL 0)
  message(FATAL_ERROR "the check passed the planted violations:\n${out}")
endif()
if(NOT got STREQUAL want)
  file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/layers_planted.txt" "${got}\n")
  message(FATAL_ERROR "the check's report differs from ${fixture}/expected.txt "
          "(this run's: ${CMAKE_CURRENT_BINARY_DIR}/layers_planted.txt)\nexpected:\n${want}\n"
          "got:\n${got}\nfull output:\n${out}")
endif()
message(STATUS "layers_planted: the check fails on every planted violation, as expected")

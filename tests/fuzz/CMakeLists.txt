# The fuzz targets (docs/fuzzing.md): one harness per input format,
# fuzz_TARGET.c, built two ways.
#
# - In the clang tree (MARIE_FUZZ=ON, the whole project compiled with
#   -fsanitize=fuzzer-no-link,address,undefined by the root CMakeLists.txt):
#   fuzz_TARGET, linked with libFuzzer's main; the target marie_fuzzers
#   builds the four.
# - In every other tree: replay_TARGET, the same harness with replay.c's
#   main, and the ctest fuzz_replay_TARGET, which runs it over the seed
#   corpus and the regression inputs (in the AddressSanitizer tree too); and,
#   in a plain tree where clang is found, the ctests fuzz_build (the clang
#   tree, inside this build tree) and fuzz_TARGET (a bounded libFuzzer run
#   each, tests/fuzz/run.sh).
set(MARIE_FUZZ_TARGETS world robot scenario png serve)
set(MARIE_FUZZ_LIBS_world marie_world_static)
set(MARIE_FUZZ_LIBS_robot marie_world_static)
set(MARIE_FUZZ_LIBS_scenario marie_sim_static)
set(MARIE_FUZZ_LIBS_png marie_render_static)
set(MARIE_FUZZ_LIBS_serve marie_serve_static)

function(marie_fuzz_harness exe target)
  add_executable(${exe} fuzz_${target}.c fuzz_common.c ${ARGN})
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${exe} PRIVATE ${MARIE_WARNINGS})
  # The worlds and robot types of the source tree (fuzz_setup()).
  target_compile_definitions(${exe} PRIVATE MARIE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${exe} PRIVATE ${MARIE_FUZZ_LIBS_${target}} marie_world_static)
endfunction()

if(MARIE_FUZZ)
  set(all "")
  foreach(t IN LISTS MARIE_FUZZ_TARGETS)
    marie_fuzz_harness(fuzz_${t} ${t})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    list(APPEND all fuzz_${t})
  endforeach()
  add_custom_target(marie_fuzzers DEPENDS ${all})
  return()
endif()

# The seed corpus and the regression inputs, in every build. An input may
# take 1 s at most, as in a libFuzzer run (-timeout=1); 5 s under the
# sanitizers, whose checks slow the loaders down several times.
set(replay_seconds 1)
if(MARIE_SANITIZE)
  set(replay_seconds 5)
endif()
foreach(t IN LISTS MARIE_FUZZ_TARGETS)
  marie_fuzz_harness(replay_${t} ${t} replay.c)
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
  endif()
  add_test(NAME fuzz_replay_${t} COMMAND replay_${t} --max-seconds ${replay_seconds} ${inputs})
  set_tests_properties(fuzz_replay_${t} PROPERTIES TIMEOUT 300
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp:print_suppressions=0")
endforeach()

# The libFuzzer runs: in the plain tree only. The AddressSanitizer tree
# (MARIE_SANITIZE) would build and run the same clang tree a second time,
# doubling the minutes of .ci/run for nothing: the fuzzers carry their own
# sanitizers.
if(MARIE_SANITIZE)
  return()
endif()
find_program(MARIE_CLANG NAMES clang clang-14)
if(NOT MARIE_CLANG)
  message(STATUS "clang not found: no libFuzzer runs (tools/deps.sh installs clang)")
  return()
endif()
set(fuzz_tree ${PROJECT_BINARY_DIR}/fuzz)
if(MARIE_WERROR)
  set(werror ON)
else()
  set(werror OFF)
endif()
add_test(NAME fuzz_build
         COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR} -DBINARY=${fuzz_tree}
                 -DCLANG=${MARIE_CLANG} -DGENERATOR=${CMAKE_GENERATOR} -DWERROR=${werror}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/build.cmake)
# Both cores: it is a parallel build.
set_tests_properties(fuzz_build PROPERTIES FIXTURES_SETUP marie_fuzz_tree TIMEOUT 1800
                     PROCESSORS 2)
foreach(t IN LISTS MARIE_FUZZ_TARGETS)
  add_test(NAME fuzz_${t}
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${fuzz_tree}/tests/fuzz/fuzz_${t} ${t}
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
  # run.sh's own bound is MARIE_FUZZ_SECONDS (default 60); this is the
  # backstop for a run that does not stop.
  set_tests_properties(fuzz_${t} PROPERTIES FIXTURES_REQUIRED marie_fuzz_tree TIMEOUT 900
                       SKIP_RETURN_CODE 125)
endforeach()

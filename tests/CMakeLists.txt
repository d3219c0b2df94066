# One cmocka executable per module: tests/test_<name>.c, linked with what it tests.
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

# The layers each suite uses, through their public headers.
set(MARIE_TEST_LIBS_world marie_world_static)
set(MARIE_TEST_LIBS_mesh marie_world_static)
set(MARIE_TEST_LIBS_plant marie_plant_static)
set(MARIE_TEST_LIBS_tyre marie_plant_static)
set(MARIE_TEST_LIBS_bumper marie_plant_static)
set(MARIE_TEST_LIBS_pmc marie_sim_static)
set(MARIE_TEST_LIBS_vcart marie_sim_static)
set(MARIE_TEST_LIBS_sensors marie_sensors_static)
set(MARIE_TEST_LIBS_sonar marie_sensors_static)
set(MARIE_TEST_LIBS_render marie_render_static)
# test_run loads controller plugins: every layer whole, its symbols exported
# (sim/CMakeLists.txt, marie_plugin_host).
set(MARIE_TEST_LIBS_run marie_plugin_host)
set(MARIE_TEST_LIBS_sim marie_sim_static)
set(MARIE_TEST_LIBS_fault marie_sim_static)
set(MARIE_TEST_LIBS_set marie_sim_static)

foreach(mod world mesh plant tyre bumper pmc vcart sensors sonar render run sim fault set)
  set(exe test_${mod})
  add_executable(${exe} ${exe}.c support.c)
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${exe} PRIVATE ${MARIE_WARNINGS})
  target_link_libraries(${exe} PRIVATE ${MARIE_TEST_LIBS_${mod}} marie_world_static
                        PkgConfig::CMOCKA PkgConfig::JANSSON ${MATH_LIBRARY})
  target_compile_definitions(${exe} PRIVATE
    MARIE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MARIE_BINARY_DIR="${PROJECT_BINARY_DIR}"
    MARIE_EXE="$<TARGET_FILE:marie>")
  add_dependencies(${exe} marie)
  add_test(NAME ${exe} COMMAND ${exe} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${exe} PROPERTIES TIMEOUT 900 ENVIRONMENT
    "CMOCKA_MESSAGE_OUTPUT=stdout;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")
  # Robot types are found as an installed marie finds them (the build tree
  # has the install's layout), whatever MARIE_PATH the caller has set.
  set_tests_properties(${exe} PROPERTIES ENVIRONMENT_MODIFICATION "MARIE_PATH=unset:")
endforeach()

set_target_properties(test_run PROPERTIES ENABLE_EXPORTS ON)
# The controller plugins test_run loads (tests/plugins/): modules linked with
# no marie library, built as any plugin is (marie::plugin).
foreach(p hold nosym oldabi)
  add_library(plug_${p} MODULE plugins/${p}.c)
  target_compile_options(plug_${p} PRIVATE ${MARIE_WARNINGS})
  target_link_libraries(plug_${p} PRIVATE marie_plugin)
  set_target_properties(plug_${p} PROPERTIES PREFIX "" OUTPUT_NAME ${p}
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/plugins)
  add_dependencies(test_run plug_${p})
endforeach()
target_compile_definitions(test_run PRIVATE MARIE_PLUGIN_DIR="$<TARGET_FILE_DIR:plug_hold>")

# The fuzz targets: their inputs replayed in every build, and short libFuzzer
# runs in a clang tree of their own (tests/fuzz/CMakeLists.txt).
add_subdirectory(fuzz)

# The Python client and its modules (tests/python/CMakeLists.txt).
add_subdirectory(python)

# `marie repl`: scripts, `read` against `marie sense`, a pseudo-terminal
# session (tests/repl/CMakeLists.txt).
add_subdirectory(repl)

# The layering rules of docs/architecture.md ("Layers and includes") over
# every #include of the tree, and over planted violations, which the check
# must report exactly (tests/fixtures/layers/expected.txt). Scripts, not
# programs: they need nothing built.
add_test(NAME layers COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
add_test(NAME layers_planted COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers_planted.cmake
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# The installed package used from outside the tree (tests/install/run.sh):
# cmake --install into a temporary prefix, a program built against it with
# find_package(marie) and with pkg-config (shared, and --static), the prefix
# moved and its marie run from elsewhere, and no source path in the
# installed binaries. A POSIX shell script: it drives cmake, cc and
# pkg-config. Under MARIE_SANITIZE the program is built with the sanitizers
# too (the installed libraries need their runtime) and the check of source
# paths is skipped (run.sh says why).
set(consumer_flags "")
if(MARIE_SANITIZE)
  set(consumer_flags "-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all")
endif()
add_test(NAME test_install COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install/run.sh
         ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${CMAKE_COMMAND} ${CMAKE_C_COMPILER}
         ${PKG_CONFIG_EXECUTABLE} ${CMAKE_GENERATOR} "${consumer_flags}")
set_tests_properties(test_install PROPERTIES TIMEOUT 300
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0"
  ENVIRONMENT_MODIFICATION "MARIE_PATH=unset:")

# The CI recipe of docs/ci.md, run as written there (tests/ci/run.sh).
add_test(NAME ci_recipe COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/ci/run.sh ${PROJECT_SOURCE_DIR}
         $<TARGET_FILE:marie>)
set_tests_properties(ci_recipe PROPERTIES TIMEOUT 300 ENVIRONMENT
  "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")

# The example controllers (examples/, tests/examples/run.sh): the build
# installed into a temporary prefix, examples/ built against it with
# find_package(marie), each example's scenario run with the installed marie
# (the SBC on three seeds, in worlds that hall_boxes writes, once more on
# seed 1 and once with the SBC off), and their figures checked by
# test_examples. Under MARIE_SANITIZE the plugins are built with the
# sanitizers too.
add_executable(hall_boxes examples/hall_boxes.c)
target_compile_options(hall_boxes PRIVATE ${MARIE_WARNINGS})
target_link_libraries(hall_boxes PRIVATE marie_world_static ${MATH_LIBRARY})
add_executable(test_examples test_examples.c)
target_compile_options(test_examples PRIVATE ${MARIE_WARNINGS})
target_link_libraries(test_examples PRIVATE marie_world_static PkgConfig::CMOCKA
                      ${MATH_LIBRARY})
add_dependencies(test_examples marie)
add_test(NAME test_examples COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/examples/run.sh
         ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${CMAKE_COMMAND} ${CMAKE_C_COMPILER}
         ${CMAKE_GENERATOR} $<TARGET_FILE:hall_boxes> $<TARGET_FILE:test_examples>
         "${consumer_flags}")
set_tests_properties(test_examples PROPERTIES TIMEOUT 600
  ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0"
  ENVIRONMENT_MODIFICATION "MARIE_PATH=unset:")

# `marie sweep` on every engine (tests/sweep/run.sh): the same four runs
# with --jobs 1 and 2, through --list and GNU parallel, and as two shards,
# giving the same results.csv; a failed run in its row; an interrupted sweep
# resumed; bad input refused before any run (docs/sweep.md).
add_test(NAME test_sweep COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sweep/run.sh
         $<TARGET_FILE:marie> ${PROJECT_SOURCE_DIR})
set_tests_properties(test_sweep PROPERTIES TIMEOUT 300
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")

# The module server (docs/protocol.md; tests/test_serve.c): `marie run` of
# scenarios whose modules are programs built here, against the C client
# (tests/serve/drive_module.c, the example examples/trajectory_module/) or
# over libzmq directly, to send what the client never would
# (tests/serve/raw_module.c).
add_executable(serve_drive_module serve/drive_module.c)
add_executable(serve_traj_module ${PROJECT_SOURCE_DIR}/examples/trajectory_module/trajectory_module.c)
foreach(t serve_drive_module serve_traj_module)
  target_compile_options(${t} PRIVATE ${MARIE_WARNINGS})
  target_link_libraries(${t} PRIVATE marie_client_static ${MATH_LIBRARY})
endforeach()
add_executable(serve_raw_module serve/raw_module.c)
target_compile_options(serve_raw_module PRIVATE ${MARIE_WARNINGS})
target_link_libraries(serve_raw_module PRIVATE PkgConfig::ZMQ)
add_executable(test_serve test_serve.c support.c)
target_include_directories(test_serve PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(test_serve PRIVATE ${MARIE_WARNINGS})
target_link_libraries(test_serve PRIVATE marie_sim_static PkgConfig::CMOCKA PkgConfig::JANSSON
                      ${MATH_LIBRARY})
target_compile_definitions(test_serve PRIVATE
  MARIE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MARIE_BINARY_DIR="${PROJECT_BINARY_DIR}"
  MARIE_EXE="$<TARGET_FILE:marie>" DRIVE_MODULE="$<TARGET_FILE:serve_drive_module>"
  RAW_MODULE="$<TARGET_FILE:serve_raw_module>" TRAJ_MODULE="$<TARGET_FILE:serve_traj_module>")
add_dependencies(test_serve marie serve_drive_module serve_raw_module serve_traj_module)
add_test(NAME test_serve COMMAND test_serve WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(test_serve PROPERTIES TIMEOUT 600 ENVIRONMENT
  "CMOCKA_MESSAGE_OUTPUT=stdout;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0"
  ENVIRONMENT_MODIFICATION "MARIE_PATH=unset:")
# `marie study` on docs/study.md's worked example against a run by hand.
add_test(NAME test_study COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sweep/study.sh
         $<TARGET_FILE:marie> ${PROJECT_SOURCE_DIR})
set_tests_properties(test_study PROPERTIES TIMEOUT 300
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")

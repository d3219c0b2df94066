# One cmocka executable per module: tests/test_<name>.c, linked with what it tests.
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

# The layers each suite uses, through their public headers.
set(MARIE_TEST_LIBS_world marie_world_static)
set(MARIE_TEST_LIBS_mesh marie_world_static)
set(MARIE_TEST_LIBS_plant marie_plant_static)
set(MARIE_TEST_LIBS_pmc marie_sim_static)
set(MARIE_TEST_LIBS_vcart marie_sim_static)
set(MARIE_TEST_LIBS_sensors marie_sensors_static)
set(MARIE_TEST_LIBS_sonar marie_sensors_static)
set(MARIE_TEST_LIBS_render marie_render_static)
set(MARIE_TEST_LIBS_run marie_sim_static)

foreach(mod world mesh plant pmc vcart sensors sonar render run)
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
endforeach()

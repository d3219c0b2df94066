# The marie command: one file per subcommand (cmd_<name>.c), dispatched by
# marie.c; bench_<layer>.c measures one layer for `marie bench`.
add_executable(marie
  marie.c cmd_common.c cmd_bench.c cmd_check.c cmd_diff.c cmd_render.c cmd_run.c cmd_sense.c
  diff_report.c diff_set.c
  bench_plant.c bench_render.c bench_scenario.c bench_sensors.c bench_sonar.c)
target_include_directories(marie PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(marie PRIVATE ${MARIE_WARNINGS})
target_compile_definitions(marie PRIVATE MARIE_VERSION="${PROJECT_VERSION}")
# Every layer whole, its symbols exported: controller plugins call into the
# program (sim/CMakeLists.txt, marie_plugin_host).
target_link_libraries(marie PRIVATE marie_plugin_host marie_yaml_static PkgConfig::JANSSON
                      ${MATH_LIBRARY})
set_target_properties(marie PROPERTIES ENABLE_EXPORTS ON)
install(TARGETS marie RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The marie command: one file per subcommand (cmd_<name>.c), dispatched by
# marie.c; bench_<layer>.c measures one layer for `marie bench`.
add_executable(marie
  marie.c cmd_common.c cmd_bench.c cmd_check.c cmd_diff.c cmd_render.c cmd_run.c cmd_sense.c cmd_serve.c
  bench_plant.c bench_render.c bench_scenario.c bench_sensors.c bench_sonar.c
  reading.c cmd_repl.c repl.c repl_robot.c repl_cart.c repl_state.c repl_connect.c
  cmd_sweep.c sweep_plan.c sweep_exec.c sweep_collect.c bench_sweep.c bench_serve_py.c bench_serve.c
  cmd_study.c study_report.c chart.c diff_report.c diff_set.c)
# `marie repl`'s line editing, history and completion.
pkg_check_modules(LIBEDIT REQUIRED IMPORTED_TARGET libedit)
target_include_directories(marie PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(marie PRIVATE ${MARIE_WARNINGS})
target_compile_definitions(marie PRIVATE MARIE_VERSION="${PROJECT_VERSION}")
# Every layer whole, its symbols exported: controller plugins call into the
# program (sim/CMakeLists.txt, marie_plugin_host).
target_link_libraries(marie PRIVATE marie_plugin_host marie_serve_static marie_yaml_static PkgConfig::LIBEDIT
                      PkgConfig::JANSSON PkgConfig::CAIRO ${MATH_LIBRARY})
set_target_properties(marie PROPERTIES ENABLE_EXPORTS ON)
install(TARGETS marie RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The module `marie bench` serves for serve_roundtrip_us (bench_serve.c):
# beside marie in the build tree, in libexec/marie when installed.
add_executable(marie-bench-module bench_module.c)
target_compile_options(marie-bench-module PRIVATE ${MARIE_WARNINGS})
target_link_libraries(marie-bench-module PRIVATE marie_client_static ${MATH_LIBRARY})
add_dependencies(marie marie-bench-module)
install(TARGETS marie-bench-module RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/marie)
# docs/plant.md's comparison of the plant on its manoeuvres (build tree only).
add_executable(plant-compare plant_compare.c)
target_compile_options(plant-compare PRIVATE ${MARIE_WARNINGS})
target_link_libraries(plant-compare PRIVATE marie_plant_static marie_world_static ${MATH_LIBRARY})

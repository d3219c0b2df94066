# The composition layer: the robot-type adapters that wire a world's robot
# to its plant, board and virtual cart; scenarios; the instance and its
# clock; the outputs of `marie run`.
marie_add_library(sim
  SOURCES robot_pmc.c robot_pmc_io.c robot_vcart.c scenario.c sim.c script.c control.c
          writer.c writers.c snapshot.c plugin.c run.c run_out.c run_plot.c scenario_modules.c
          run_provenance.c scenario_set.c scenario_faults.c fault.c fault_check.c fault_sensors.c
  HEADERS sim.h
  PUBLIC_LAYERS world plant pmc vcart sensors render
  PRIVATE_LAYERS yaml
  PRIVATE PkgConfig::FYAML PkgConfig::JANSSON PkgConfig::CAIRO PkgConfig::PNG
          PkgConfig::NETTLE ${MATH_LIBRARY}
          ${CMAKE_DL_LIBS})
target_compile_definitions(marie_sim_objects PRIVATE MARIE_VERSION="${PROJECT_VERSION}"
  MARIE_ODE_VERSION="${ODE_VERSION}")

# A program that loads controller plugins (sim/plugin.c) links this instead
# of marie_sim_static: the objects of every layer, whole, rather than the
# archive members it happens to call, so that every public function of every
# layer is in the program for the plugins to call. The program also sets
# ENABLE_EXPORTS, which puts those functions in its dynamic symbol table:
# plugins link no marie library and resolve in the program (sim.h,
# "controller plugins"), so there is one copy of each layer in the process.
add_library(marie_plugin_host INTERFACE)
get_property(marie_host_layers GLOBAL PROPERTY MARIE_LAYERS)
foreach(l IN LISTS marie_host_layers)
  target_sources(marie_plugin_host INTERFACE $<TARGET_OBJECTS:marie_${l}_objects>)
endforeach()
target_link_libraries(marie_plugin_host INTERFACE marie_sim_static)

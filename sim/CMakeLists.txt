# The composition layer: the robot-type adapters that wire a world's robot
# to its plant, board and virtual cart; scenarios; the instance and its
# clock; the outputs of `marie run`.
marie_add_library(sim
  SOURCES robot_pmc.c robot_pmc_io.c robot_vcart.c scenario.c sim.c script.c control.c
          writer.c writers.c run.c run_out.c run_plot.c
  HEADERS sim.h
  PUBLIC_LAYERS world plant pmc vcart sensors render
  PRIVATE_LAYERS yaml
  PRIVATE PkgConfig::FYAML PkgConfig::JANSSON PkgConfig::CAIRO PkgConfig::PNG ${MATH_LIBRARY})
target_compile_definitions(marie_sim_objects PRIVATE MARIE_VERSION="${PROJECT_VERSION}"
  MARIE_ODE_VERSION="${ODE_VERSION}")

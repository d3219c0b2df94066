# The world database: materials, floor, obstacles, robot types, their loader,
# polygon geometry and the one mesh builder.
marie_add_library(world
  SOURCES world.c world_load.c world_load_robot.c world_load_sensors.c geom.c mesh.c
  PUBLIC ${MATH_LIBRARY}
  PRIVATE_LAYERS yaml
  PRIVATE PkgConfig::GLU)
target_compile_definitions(marie_world_objects PRIVATE MARIE_SOURCE_WORLDS="${PROJECT_SOURCE_DIR}/worlds"
  MARIE_INSTALLED_WORLDS="${CMAKE_INSTALL_FULL_DATADIR}/marie/worlds")

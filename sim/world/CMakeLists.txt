# The world database: materials, floor, obstacles, robot types, their loader,
# the search for data files, polygon geometry and the one mesh builder.
marie_add_library(world
  SOURCES world.c world_load.c world_load_robot.c world_load_sensors.c world_path.c world_place.c geom.c mesh.c
  HEADERS world.h
  PUBLIC m
  PRIVATE_LAYERS yaml
  PRIVATE PkgConfig::GLU ${CMAKE_DL_LIBS})
target_compile_definitions(marie_world_objects PRIVATE MARIE_LIB_TO_DATA="${MARIE_LIB_TO_DATA}"
  MARIE_BIN_TO_DATA="${MARIE_BIN_TO_DATA}")

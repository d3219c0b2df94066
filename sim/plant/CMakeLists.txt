# The plant: the carts in ODE (motors, gears, encoders, the steering four-bar,
# tyres, bumpers).
marie_add_library(plant
  SOURCES plant.c plant_build.c plant_collide.c plant_linkage.c plant_motor.c
          plant_params.c plant_pose.c plant_shape.c plant_snapshot.c plant_state.c
          plant_watch.c plant_wheel.c plant_tyre.c
  HEADERS plant.h
  PUBLIC_LAYERS world
  PRIVATE PkgConfig::ODE)

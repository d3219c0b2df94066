# ASSIM: the Embree sensor scene and every sensor model.
marie_add_library(sensors
  SOURCES contact.c floor.c json.c range.c scene.c schedule.c
          sonar.c sonar_image.c sonar_physics.c sonar_trace.c
  PUBLIC_LAYERS world
  PRIVATE embree PkgConfig::JANSSON ${MATH_LIBRARY})

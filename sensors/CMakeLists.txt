# ASSIM: the Embree sensor scene and every sensor model.
marie_add_library(sensors
  SOURCES baseline.c contact.c floor.c json.c range.c scene.c schedule.c snapshot.c
          sonar.c sonar_image.c sonar_physics.c sonar_pool.c sonar_trace.c
  HEADERS sensors.h
  PUBLIC_LAYERS world
  PRIVATE embree PkgConfig::JANSSON ${MATH_LIBRARY})

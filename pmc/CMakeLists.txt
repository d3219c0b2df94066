# The PMC driver API (pmc.h) and the simulated board that implements it
# (pmc_sim.h): four LM628 chips in their own integer units. Nothing else of
# marie is used.
marie_add_library(pmc
  SOURCES pmc_cmd.c pmc_error.c pmc_filter.c pmc_profile.c pmc_sim.c pmc_snapshot.c
          pmc_units.c
  HEADERS pmc.h pmc_sim.h
  PRIVATE ${MATH_LIBRARY})

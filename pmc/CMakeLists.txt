# The PMC driver API (pmc.h) and the simulated board that implements it
# (pmc_sim.h): four LM628 chips in their own integer units. Nothing else of
# marie is used.
marie_add_library(pmc
  SOURCES pmc_cmd.c pmc_filter.c pmc_profile.c pmc_sim.c pmc_units.c
  PRIVATE ${MATH_LIBRARY})

# The virtual cart: SI path segments over the PMC driver API, and nothing else.
marie_add_library(vcart
  SOURCES vcart.c vcart_command.c vcart_drive.c vcart_io.c vcart_model.c
          vcart_plan.c vcart_safety.c vcart_snapshot.c
  HEADERS vcart.h
  PUBLIC_LAYERS pmc
  PRIVATE ${MATH_LIBRARY})

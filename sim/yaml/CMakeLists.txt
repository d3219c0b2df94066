# The located YAML reader every loader shares: a tree of nodes with line and
# column, and typed field readers.
marie_add_library(yaml
  SOURCES yaml_doc.c yaml_fields.c
  PUBLIC ${MATH_LIBRARY}
  PRIVATE PkgConfig::FYAML)

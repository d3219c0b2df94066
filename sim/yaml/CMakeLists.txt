# The located YAML reader every loader shares: a tree of nodes with line and
# column, and typed field readers.
marie_add_library(yaml
  SOURCES yaml_doc.c yaml_fields.c yaml_input.c yaml_names.c yaml_set.c
  HEADERS yaml_doc.h
  PUBLIC m
  PRIVATE PkgConfig::FYAML)

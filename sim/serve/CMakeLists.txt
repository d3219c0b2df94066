# The module server (docs/protocol.md): a scenario's instance with a time
# manager that modules, processes of their own, drive over ZeroMQ in
# lockstep; `marie serve`, and `marie run` of a scenario naming modules.
marie_add_library(serve
  SOURCES serve.c serve_msg.c serve_tick.c serve_proc.c serve_console.c
  HEADERS serve.h
  PUBLIC_LAYERS sim
  PRIVATE PkgConfig::ZMQ PkgConfig::JANSSON ${MATH_LIBRARY})

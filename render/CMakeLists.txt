# Headless frames (OSMesa or EGL) as PNG, and image diff.
# zlib directly too: the frame encoder (deflate.c) uses its adler32 and crc32.
find_package(ZLIB REQUIRED)
marie_add_library(render
  SOURCES camera.c deflate.c diff.c draw.c draw_sensors.c font.c gl.c gl_egl.c
          gl_osmesa.c overlay.c panels.c png.c render.c scene.c sequence.c
  HEADERS render.h
  PUBLIC_LAYERS world sensors
  PRIVATE PkgConfig::OSMESA PkgConfig::EGL PkgConfig::GL PkgConfig::GLU PkgConfig::PNG
          PkgConfig::CAIRO ZLIB::ZLIB Threads::Threads ${MATH_LIBRARY})

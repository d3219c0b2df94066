# Headless frames (OSMesa or EGL) as PNG, and image diff.
# Frames are compressed by libdeflate; zlib directly too, for the strategies
# of the libpng encoder. OSMesa is opened at run time (gl_osmesa.c): its
# header is used, its library not linked (it brings libLLVM, whose
# relocations cost every marie process tens of milliseconds at start).
find_package(ZLIB REQUIRED)
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)
marie_add_library(render
  SOURCES camera.c diff.c draw.c draw_sensors.c font.c gl.c gl_egl.c
          gl_osmesa.c overlay.c panels.c png.c render.c scene.c sequence.c sheet.c
  HEADERS render.h
  PUBLIC_LAYERS world sensors
  PRIVATE PkgConfig::EGL PkgConfig::GL PkgConfig::GLU PkgConfig::PNG
          PkgConfig::CAIRO ZLIB::ZLIB PkgConfig::DEFLATE Threads::Threads ${MATH_LIBRARY})

cmake_minimum_required(VERSION 3.25)
project(marie VERSION 0.1.0 DESCRIPTION "Headless simulator for autonomous mobile cart software" LANGUAGES C)

include(GNUInstallDirs)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(MARIE_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Off by default, so that a compiler newer than CI's, with warnings of its
# own, still builds; .ci/run and the commands of README.md turn it on.
option(MARIE_WERROR "Treat warnings as errors" OFF)
option(MARIE_TESTS "Build the cmocka test suites" ${PROJECT_IS_TOP_LEVEL})
# The tree of the libFuzzer targets alone (tests/fuzz, docs/fuzzing.md),
# with clang; the ctest fuzz_build of a plain tree configures one.
option(MARIE_FUZZ "Build the libFuzzer targets (clang only) instead of the test suites" OFF)

# Reproducible floating point: no fused multiply-add contraction, no fast-math.
add_compile_options(-ffp-contract=off)
add_compile_definitions(_POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
# No folder of the building machine in a binary: __FILE__ and the debug
# information name files relative to the source and build trees (the build
# tree's rule last, so it wins for a build tree inside the source tree).
# In gdb: `directory SOURCE_TREE`.
add_compile_options(-ffile-prefix-map=${PROJECT_SOURCE_DIR}/= -ffile-prefix-map=${PROJECT_BINARY_DIR}/=)
if(MARIE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MARIE_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MARIE_FUZZ needs clang (-DCMAKE_C_COMPILER=clang), not ${CMAKE_C_COMPILER_ID}")
  endif()
  # libFuzzer's coverage in every object; the sanitizers turn memory errors,
  # undefined behaviour and leaks into crashes.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(FYAML REQUIRED IMPORTED_TARGET libfyaml)
pkg_check_modules(GLU REQUIRED IMPORTED_TARGET glu)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(GL REQUIRED IMPORTED_TARGET gl)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-ft)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET libzmq)
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle)
find_package(embree 3 REQUIRED)
find_library(MATH_LIBRARY m REQUIRED)
find_package(Threads REQUIRED)

# The ODE build of Debian is double precision; refuse anything else.
include(CheckSymbolExists)
set(CMAKE_REQUIRED_INCLUDES ${ODE_INCLUDE_DIRS})
check_symbol_exists(dDOUBLE "ode/precision.h" MARIE_ODE_DOUBLE)
if(NOT MARIE_ODE_DOUBLE)
  message(FATAL_ERROR "ODE must be built in double precision (dDOUBLE)")
endif()

# marie_add_library(LAYER SOURCES ... HEADERS ... [PUBLIC_LAYERS ...]
#                   [PRIVATE_LAYERS ...] [PUBLIC ...] [PRIVATE ...])
#
# One layer of the library: its sources compiled once, position independent,
# into libmarie_LAYER.so (versioned, with a SONAME) and libmarie_LAYER.a.
# The folder of the calling CMakeLists.txt holds the layer's public header
# and is the only include folder it adds, PUBLIC; the layers it builds on
# are named in PUBLIC_LAYERS, those it uses inside only in PRIVATE_LAYERS
# (each linked as the same kind, shared or static); PUBLIC and PRIVATE take
# other libraries and imported targets. HEADERS are the public headers,
# installed into include/marie/ (tools/package/CMakeLists.txt).
# Targets: marie_LAYER (shared, exported as marie::LAYER) and
# marie_LAYER_static, which the program and the test suites link.
function(marie_add_library layer)
  cmake_parse_arguments(A "" "" "SOURCES;HEADERS;PUBLIC_LAYERS;PRIVATE_LAYERS;PUBLIC;PRIVATE" ${ARGN})
  if(NOT A_HEADERS)
    message(FATAL_ERROR "marie_add_library(${layer}): no HEADERS")
  endif()
  set_property(GLOBAL APPEND PROPERTY MARIE_LAYERS ${layer})
  list(TRANSFORM A_HEADERS PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
  set(obj marie_${layer}_objects)
  add_library(${obj} OBJECT ${A_SOURCES})
  set_target_properties(${obj} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${obj} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${obj} PRIVATE ${MARIE_WARNINGS})
  set(static_layers "")
  set(shared_layers "")
  set(static_private "")
  set(shared_private "")
  foreach(l IN LISTS A_PUBLIC_LAYERS)
    list(APPEND static_layers marie_${l}_static)
    list(APPEND shared_layers marie_${l})
  endforeach()
  foreach(l IN LISTS A_PRIVATE_LAYERS)
    list(APPEND static_private marie_${l}_static)
    list(APPEND shared_private marie_${l})
  endforeach()
  target_link_libraries(${obj} PUBLIC ${static_layers} ${A_PUBLIC}
                        PRIVATE ${static_private} ${A_PRIVATE})

  add_library(marie_${layer} SHARED $<TARGET_OBJECTS:${obj}>)
  add_library(marie_${layer}_static STATIC $<TARGET_OBJECTS:${obj}>)
  set_target_properties(marie_${layer} PROPERTIES
    OUTPUT_NAME marie_${layer} EXPORT_NAME ${layer}
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
    PUBLIC_HEADER "${A_HEADERS}")
  set_target_properties(marie_${layer}_static PROPERTIES OUTPUT_NAME marie_${layer})
  foreach(t marie_${layer} marie_${layer}_static)
    target_include_directories(${t} PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/marie>)
  endforeach()
  target_link_libraries(marie_${layer} PUBLIC ${shared_layers} ${A_PUBLIC}
                        PRIVATE ${shared_private} ${A_PRIVATE})
  target_link_libraries(marie_${layer}_static PUBLIC ${static_layers} ${A_PUBLIC}
                        PRIVATE ${static_private} ${A_PRIVATE})
endfunction()

# Warnings, per target (the options above are for every target alike).
set(MARIE_WARNINGS -Wall -Wextra)
if(MARIE_WERROR)
  list(APPEND MARIE_WARNINGS -Werror)
endif()

# Where the worlds are installed: the data folder (docs/worlds.md).
set(MARIE_INSTALL_WORLDSDIR ${CMAKE_INSTALL_DATADIR}/marie/worlds)
set(MARIE_INSTALL_FULL_WORLDSDIR ${CMAKE_INSTALL_FULL_DATADIR}/marie/worlds)
# ... relative to the library folder and to the program folder: how
# world_data_dir() finds it at run time (no absolute path compiled in).
file(RELATIVE_PATH MARIE_LIB_TO_DATA ${CMAKE_INSTALL_FULL_LIBDIR} ${MARIE_INSTALL_FULL_WORLDSDIR})
file(RELATIVE_PATH MARIE_BIN_TO_DATA ${CMAKE_INSTALL_FULL_BINDIR} ${MARIE_INSTALL_FULL_WORLDSDIR})

# Low to high: each folder uses only the layers added before it
# (docs/architecture.md; tests/check_layers.cmake checks every #include).
add_subdirectory(sim/yaml)
add_subdirectory(sim/world)
add_subdirectory(sim/plant)
add_subdirectory(pmc)
add_subdirectory(vcart)
add_subdirectory(vcart/client)
add_subdirectory(sensors)
add_subdirectory(render)
add_subdirectory(sim)
add_subdirectory(sim/serve)
add_subdirectory(tools)
add_subdirectory(tools/package)

if(MARIE_FUZZ)
  add_subdirectory(tests/fuzz)
elseif(MARIE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The installed package (docs/architecture.md, "Installed package"): every
# layer's shared library and static archive, the public headers in
# include/marie/, the CMake package (marie::LAYER, marie::marie), marie.pc,
# the worlds (the data folder), the man page and the docs. The program is
# installed by tools/CMakeLists.txt.
include(CMakePackageConfigHelpers)

get_property(layers GLOBAL PROPERTY MARIE_LAYERS)
set(cmakedir ${CMAKE_INSTALL_LIBDIR}/cmake/marie)

# marie::marie: every layer at once.
add_library(marie_all INTERFACE)
set_target_properties(marie_all PROPERTIES EXPORT_NAME marie)
foreach(l IN LISTS layers)
  target_link_libraries(marie_all INTERFACE marie_${l})
  # The layers find each other beside themselves, wherever the prefix is.
  set_target_properties(marie_${l} PROPERTIES INSTALL_RPATH "$ORIGIN")
  install(TARGETS marie_${l} EXPORT marieTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    PUBLIC_HEADER DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/marie)
  # The archives are for `pkg-config --static`; their private dependencies
  # are not exported to CMake.
  install(TARGETS marie_${l}_static ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
endforeach()
install(TARGETS marie_all EXPORT marieTargets)

# marie::plugin: what a controller plugin is built with, the public headers
# and no library: its calls into marie resolve in the program that loads it
# (sim.h, "controller plugins"), so that the process holds one copy of each
# layer. add_library(NAME MODULE ...) linked with marie::plugin.
add_library(marie_plugin INTERFACE)
set_target_properties(marie_plugin PROPERTIES EXPORT_NAME plugin)
foreach(l IN LISTS layers)
  get_target_property(layer_dir marie_${l} SOURCE_DIR)
  target_include_directories(marie_plugin INTERFACE $<BUILD_INTERFACE:${layer_dir}>)
endforeach()
target_include_directories(marie_plugin INTERFACE
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/marie>)
install(TARGETS marie_plugin EXPORT marieTargets)
install(EXPORT marieTargets NAMESPACE marie:: DESTINATION ${cmakedir})
configure_package_config_file(marieConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/marieConfig.cmake
  INSTALL_DESTINATION ${cmakedir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/marieConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/marieConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/marieConfigVersion.cmake DESTINATION ${cmakedir})

# marie.pc, relocatable: the prefix is found from the file's own folder.
set(pcdir ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
file(RELATIVE_PATH pc_to_prefix ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
string(REGEX REPLACE "/$" "" pc_to_prefix "${pc_to_prefix}")
foreach(d LIBDIR INCLUDEDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${d}}")
    set(pc_${d} "${CMAKE_INSTALL_${d}}")
  else()
    set(pc_${d} "\${prefix}/${CMAKE_INSTALL_${d}}")
  endif()
endforeach()
# The layers from the top down, so that a static link resolves in one pass.
set(pc_libs "")
set(top_down ${layers})
list(REVERSE top_down)
foreach(l IN LISTS top_down)
  string(APPEND pc_libs " -lmarie_${l}")
endforeach()
# What the archives need besides: the modules of the pkg_check_modules()
# calls (top level), zlib and libdeflate (render/), then Embree 3 (no .pc of its own),
# threads, dl and libm.
set(pc_requires_private "ode libfyaml glu egl gl libpng cairo cairo-ft jansson nettle zlib libdeflate")
# libzmq by name: the static dependencies Debian's libzmq.pc lists cannot be
# linked (norm.pc names a file), so a static consumer takes the shared libzmq.
set(pc_libs_private "-lembree3 -lzmq -pthread")
if(CMAKE_DL_LIBS)
  string(APPEND pc_libs_private " -l${CMAKE_DL_LIBS}")
endif()
string(APPEND pc_libs_private " -lm")
configure_file(marie.pc.in ${CMAKE_CURRENT_BINARY_DIR}/marie.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/marie.pc DESTINATION ${pcdir})

# The data folder: the worlds and their robot types.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/worlds/ DESTINATION ${MARIE_INSTALL_WORLDSDIR})
# The build tree has the install's layout, so build/tools/marie and the test
# suites find it the same way (world_data_dir()): a link to the source's
# worlds/ at BUILD/tools/MARIE_BIN_TO_DATA, made now; the path lives in the
# build tree only.
get_filename_component(build_data ${PROJECT_BINARY_DIR}/tools/${MARIE_BIN_TO_DATA} ABSOLUTE)
if(IS_SYMLINK ${build_data})
  file(REMOVE ${build_data})
elseif(IS_DIRECTORY ${build_data})
  file(REMOVE_RECURSE ${build_data})
endif()
get_filename_component(build_data_parent ${build_data} DIRECTORY)
file(MAKE_DIRECTORY ${build_data_parent})
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/worlds ${build_data} RESULT linked SYMBOLIC)
if(NOT linked EQUAL 0)
  message(STATUS "no symbolic link ${build_data} (${linked}): copying the worlds instead")
  file(COPY ${PROJECT_SOURCE_DIR}/worlds/ DESTINATION ${build_data})
endif()

# The man page and the docs.
install(FILES ${PROJECT_SOURCE_DIR}/docs/marie.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}
  FILES_MATCHING PATTERN "*.md" PATTERN "images/*")

# The C client of the module protocol (docs/protocol.md): libmarie_client,
# whose proxies implement the calls of vcart.h and pmc.h that a module
# makes. It is no layer of the simulator's link and not made by
# marie_add_library(): it stands in for libmarie_vcart and the board's
# driver, whose symbols it defines, so it links neither (nor is it in
# marie.pc or marie::marie, which link them); it includes their headers for
# their types only. pkg-config `marie-client`, CMake marie::client.
# pmc_error.c (the driver's messages) is the board's own file, compiled here too.
set(client_sources marie_client.c client_vcart.c client_pmc.c ${PROJECT_SOURCE_DIR}/pmc/pmc_error.c)
add_library(marie_client_objects OBJECT ${client_sources})
set_target_properties(marie_client_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(marie_client_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/vcart ${PROJECT_SOURCE_DIR}/pmc)
target_compile_options(marie_client_objects PRIVATE ${MARIE_WARNINGS})
target_link_libraries(marie_client_objects PRIVATE PkgConfig::ZMQ PkgConfig::JANSSON)

add_library(marie_client SHARED $<TARGET_OBJECTS:marie_client_objects>)
add_library(marie_client_static STATIC $<TARGET_OBJECTS:marie_client_objects>)
set_target_properties(marie_client PROPERTIES OUTPUT_NAME marie_client EXPORT_NAME client
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  PUBLIC_HEADER ${CMAKE_CURRENT_SOURCE_DIR}/marie_client.h)
set_target_properties(marie_client_static PROPERTIES OUTPUT_NAME marie_client)
foreach(t marie_client marie_client_static)
  target_include_directories(${t} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/vcart>
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/pmc>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/marie>)
  target_link_libraries(${t} PRIVATE PkgConfig::ZMQ PkgConfig::JANSSON ${MATH_LIBRARY})
endforeach()

install(TARGETS marie_client EXPORT marieTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  PUBLIC_HEADER DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/marie)
install(TARGETS marie_client_static ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

# marie-client.pc, relocatable as marie.pc is (tools/package); libzmq by
# name in Libs.private, as there.
file(RELATIVE_PATH client_pc_to_prefix ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig
  ${CMAKE_INSTALL_PREFIX})
string(REGEX REPLACE "/$" "" client_pc_to_prefix "${client_pc_to_prefix}")
foreach(d LIBDIR INCLUDEDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${d}}")
    set(client_pc_${d} "${CMAKE_INSTALL_${d}}")
  else()
    set(client_pc_${d} "\${prefix}/${CMAKE_INSTALL_${d}}")
  endif()
endforeach()
configure_file(marie-client.pc.in ${CMAKE_CURRENT_BINARY_DIR}/marie-client.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/marie-client.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# The example controllers, built out of tree against an installed marie:
#
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=PREFIX
#   cmake --build build-examples
#   PREFIX/bin/marie run build-examples/trajectory/trajectory.yaml --out out
#
# Each example is a controller plugin (a MODULE library, loaded by `marie
# run` from a scenario's `controllers:` entry) in a folder of its own,
# with its scenario and world. The build puts the scenario and world beside
# the plugin, in a folder of the build tree named like the example, so
# that the scenario's relative paths (`plugin: ./libtrajectory.so`) hold.
cmake_minimum_required(VERSION 3.25)
project(marie_examples LANGUAGES C)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

find_package(marie 0.1 CONFIG REQUIRED)
find_library(MATH_LIBRARY m REQUIRED)

# example(NAME FILE...): examples/NAME/NAME.c as the plugin libNAME.so in
# BUILD/NAME/, with the example's scenario and world files copied beside it.
function(example name)
  add_library(${name} MODULE ${name}/${name}.c)
  # As marie itself is built: reproducible floating point (no contraction
  # into fused multiply-adds), every warning.
  target_compile_options(${name} PRIVATE -Wall -Wextra -ffp-contract=off)
  # The headers and no marie library: the plugin's calls into marie resolve
  # in the program that loads it (sim.h, "controller plugins").
  target_link_libraries(${name} PRIVATE marie::plugin ${MATH_LIBRARY})
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${name})
  set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${out} PREFIX lib)
  foreach(f ${ARGN})
    configure_file(${name}/${f} ${out}/${f} COPYONLY)
  endforeach()
endfunction()

example(trajectory trajectory.yaml yard.yaml)
example(sbc sbc.yaml sbc_off.yaml sbc_dropout.yaml hall_boxes.yaml)
example(pmc_direct pmc_direct.yaml open_floor.yaml)

# The trajectory example as a module (examples/trajectory_module/): a program
# of its own over the C client (marie::client; pkg-config marie-client),
# beside its scenario, which marie starts (`modules:`).
add_executable(trajectory_module trajectory_module/trajectory_module.c)
target_compile_options(trajectory_module PRIVATE -Wall -Wextra -ffp-contract=off)
target_link_libraries(trajectory_module PRIVATE marie::client ${MATH_LIBRARY})
set_target_properties(trajectory_module PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/trajectory_module)
configure_file(trajectory_module/trajectory_module.yaml
  ${CMAKE_CURRENT_BINARY_DIR}/trajectory_module/trajectory_module.yaml COPYONLY)

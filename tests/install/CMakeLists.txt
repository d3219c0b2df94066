# A project outside marie's tree that uses the installed package
# (tests/install/run.sh builds it with CMAKE_PREFIX_PATH set to the prefix).
cmake_minimum_required(VERSION 3.25)
project(marie_consumer LANGUAGES C)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)

find_package(marie 0.1 CONFIG REQUIRED)

add_executable(consumer main.c)
target_compile_options(consumer PRIVATE -Wall -Wextra)
target_link_libraries(consumer PRIVATE marie::marie)

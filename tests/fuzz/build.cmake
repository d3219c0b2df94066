# tests/fuzz/build.cmake - the ctest fuzz_build (docs/fuzzing.md): configures
# and builds the fuzz targets in a tree of their own, compiled with clang and
# -fsanitize=fuzzer-no-link,address,undefined (MARIE_FUZZ=ON), because
# libFuzzer's coverage needs every object file built by clang.
#
#   cmake -DSOURCE=DIR -DBINARY=DIR -DCLANG=PATH -DGENERATOR=NAME -DWERROR=ON|OFF
#         -P tests/fuzz/build.cmake
foreach(v SOURCE BINARY CLANG GENERATOR WERROR)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "build.cmake: -D${v}=... is needed")
  endif()
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE} -B ${BINARY} -G ${GENERATOR}
                        -DCMAKE_C_COMPILER=${CLANG} -DCMAKE_BUILD_TYPE=RelWithDebInfo
                        -DMARIE_FUZZ=ON -DMARIE_WERROR=${WERROR}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the fuzz tree ${BINARY} failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BINARY} --target marie_fuzzers --parallel 2
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the fuzz targets in ${BINARY} failed")
endif()

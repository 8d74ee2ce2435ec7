# Staging-install test (issue 6): install the build tree into a fresh prefix, build the embedding
# examples against it with find_package(thrustlut), run them, and compare their commands.
# Run by ctest as: cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -P install_test.cmake
foreach(v BUILD_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "install_test.cmake: ${v} not set")
  endif()
endforeach()
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
set(build "${WORK_DIR}/build")

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
foreach(f include/thrustlut/allocator.hpp include/thrustlut/runtime.h include/thrustlut/table_io.hpp bin/thrustlut
          lib/cmake/thrustlut/thrustlutConfig.cmake lib/cmake/thrustlut/ThrustlutTables.cmake)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()

# The consumer uses the compilers of the build under test and, for a sanitized build, its
# sanitizer flags (C_COMPILER, CXX_COMPILER, CONSUMER_FLAGS; all optional).
set(consumer_args)
if(C_COMPILER)
  list(APPEND consumer_args "-DCMAKE_C_COMPILER=${C_COMPILER}")
endif()
if(CXX_COMPILER)
  list(APPEND consumer_args "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
endif()
if(CONSUMER_FLAGS)
  list(APPEND consumer_args "-DCMAKE_C_FLAGS=${CONSUMER_FLAGS}" "-DCMAKE_CXX_FLAGS=${CONSUMER_FLAGS}"
       "-DCMAKE_EXE_LINKER_FLAGS=${CONSUMER_FLAGS}")
endif()
run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/examples/embed" -B "${build}" -DCMAKE_BUILD_TYPE=Release
    "-DCMAKE_PREFIX_PATH=${prefix}" ${consumer_args})
run(${CMAKE_COMMAND} --build "${build}" -j 2)

run("${build}/controller")
set(cpp "${last_output}")
run("${build}/controller_c")
set(c "${last_output}")
run("${build}/controller_h5")
set(h5 "${last_output}")
foreach(out cpp c h5)
  string(REGEX MATCHALL "tau = [^\n]*  (ok|scaled)" lines "${${out}}")
  list(LENGTH lines count)
  if(NOT count EQUAL 4)
    message(FATAL_ERROR "${out} controller printed ${count} allocations, expected 4:\n${${out}}")
  endif()
endforeach()
# The three controllers use the same table and runtime: the numbers must agree.
string(REGEX REPLACE "  [a-z0-9 -]+ thrust" " thrust" cpp_numbers "${cpp}")
string(REGEX REPLACE "  thruster [0-9]+ +thrust" " thrust" c_numbers "${c}")
string(REGEX REPLACE "  [a-z0-9 -]+ thrust" " thrust" h5_numbers "${h5}")
if(NOT cpp_numbers STREQUAL c_numbers OR NOT cpp_numbers STREQUAL h5_numbers)
  message(FATAL_ERROR "controllers disagree:\nC++:\n${cpp}\nC:\n${c}\nHDF5:\n${h5}")
endif()
if(NOT cpp MATCHES "scaled")
  message(FATAL_ERROR "the demand outside the grid should be scaled:\n${cpp}")
endif()
message(STATUS "staging install: examples built and agree\n${cpp}")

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

# The consumer uses the compilers of the build under test and, for a sanitized build, its
# sanitizer flags (C_COMPILER, CXX_COMPILER, CONSUMER_FLAGS; all optional): appended to every
# configure of a consumer project below, the user guide's included.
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
set(consumer_shell_args "")
foreach(a IN LISTS consumer_args)
  string(APPEND consumer_shell_args " '${a}'")
endforeach()

# The user guide's own commands (docs/user-guide.md#embedding-the-runtime, between the
# install-commands markers), in their order, with the guide's folders replaced by this test's:
# build -> BUILD_DIR, /opt/thrustlut -> the staging prefix, build-embed -> WORK_DIR/build. So the
# guide cannot drift from what is tested.
file(READ "${SOURCE_DIR}/docs/user-guide.md" guide)
string(REGEX MATCH "<!-- install-commands -->\n```sh\n([^`]*)```\n<!-- /install-commands -->" block "${guide}")
if(NOT block)
  message(FATAL_ERROR "docs/user-guide.md: no ```sh block between <!-- install-commands --> and <!-- /install-commands -->")
endif()
string(REPLACE "\n" ";" lines "${CMAKE_MATCH_1}")
set(commands 0)
foreach(line IN LISTS lines)
  string(REGEX REPLACE "#.*$" "" line "${line}")
  string(STRIP "${line}" line)
  if(line STREQUAL "")
    continue()
  endif()
  string(REPLACE "build-embed" "${build}" line "${line}")
  string(REPLACE "/opt/thrustlut" "${prefix}" line "${line}")
  string(REGEX REPLACE "(^| )build( |/|$)" "\\1${BUILD_DIR}\\2" line "${line}")
  string(REPLACE "examples/embed" "${SOURCE_DIR}/examples/embed" line "${line}")
  if(line MATCHES "cmake -S .*examples/embed")
    string(APPEND line "${consumer_shell_args}")
  endif()
  message(STATUS "docs/user-guide.md: ${line}")
  run(sh -c "${line}")
  math(EXPR commands "${commands} + 1")
endforeach()
if(commands LESS 4)
  message(FATAL_ERROR "docs/user-guide.md install-commands: ${commands} commands, expected install, configure, build, run")
endif()
foreach(f include/thrustlut/allocator.hpp include/thrustlut/runtime.h include/thrustlut/table_io.hpp bin/thrustlut
          include/thrustlut/sim/vessel_dp.hpp lib/cmake/thrustlut/thrustlutSimTargets.cmake
          share/thrustlut/sim/vessels/mss-osv.yaml share/thrustlut/tables/layouts/mss-osv-360.yaml
          lib/cmake/thrustlut/thrustlutConfig.cmake lib/cmake/thrustlut/ThrustlutTables.cmake)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()

# The installed `capability` finds its plot script where the install put it (share/thrustlut/
# capability/, relative to bin/) and draws both figures from the installed layout and environment.
run("${prefix}/bin/thrustlut" capability "${prefix}/share/thrustlut/tables/layouts/mss-osv-360.yaml"
    --environment "${prefix}/share/thrustlut/capability/environments/osv-dnv-level1.yaml" --out "${WORK_DIR}/capability")
foreach(f capability.json capability.csv capability.png capability_utilisation.png)
  if(NOT EXISTS "${WORK_DIR}/capability/${f}")
    message(FATAL_ERROR "installed thrustlut capability wrote no ${f}:\n${last_output}")
  endif()
endforeach()

# The version, kept in one place (project() in the top-level CMakeLists.txt, EXPECTED_VERSION): the
# installed executable and the package version file say it.
if(EXPECTED_VERSION)
  run("${prefix}/bin/thrustlut" --version)
  if(NOT last_output STREQUAL "thrustlut ${EXPECTED_VERSION}\n")
    message(FATAL_ERROR "installed thrustlut --version: '${last_output}', expected 'thrustlut ${EXPECTED_VERSION}'")
  endif()
  set(PACKAGE_FIND_VERSION "${EXPECTED_VERSION}")
  include("${prefix}/lib/cmake/thrustlut/thrustlutConfigVersion.cmake")
  if(NOT PACKAGE_VERSION STREQUAL EXPECTED_VERSION OR NOT PACKAGE_VERSION_EXACT)
    message(FATAL_ERROR "thrustlutConfigVersion.cmake: version '${PACKAGE_VERSION}', expected '${EXPECTED_VERSION}'")
  endif()
  message(STATUS "installed version: ${EXPECTED_VERSION} (thrustlut --version, thrustlutConfigVersion.cmake)")
endif()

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

# The simulators from an installed tree (issue 21): examples/vessel with COMPONENTS sim runs the
# installed MSS OSV vessel and SIMosv scenario (20 s) on a table generated in memory.
set(vessel_build "${WORK_DIR}/vessel")
run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/examples/vessel" -B "${vessel_build}" "-DCMAKE_PREFIX_PATH=${prefix}" ${consumer_args})
run(${CMAKE_COMMAND} --build "${vessel_build}")
run("${vessel_build}/simosv" "${prefix}/share/thrustlut/sim/vessels/mss-osv.yaml"
    "${prefix}/share/thrustlut/sim/scenarios/simosv.yaml" 20)
if(NOT last_output MATCHES "vessel mss-osv, scenario simosv, 20 s: rms x [0-9.]+ m.*sector excess none")
  message(FATAL_ERROR "examples/vessel printed:\n${last_output}")
endif()
message(STATUS "examples/vessel: ${last_output}")

# A consumer declared LANGUAGES CXX (issue 11 §5): COMPONENTS table_io enables C for FindHDF5, and
# the CMake name of a table decides its namespace (the layout says name: myship, the target is vessel).
set(cxx "${WORK_DIR}/cxx-only")
file(MAKE_DIRECTORY "${cxx}")
file(WRITE "${cxx}/CMakeLists.txt" "cmake_minimum_required(VERSION 3.25)
project(cxx_only LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(thrustlut REQUIRED COMPONENTS table_io)
thrustlut_add_table(vessel LAYOUT \"${SOURCE_DIR}/examples/embed/myship.yaml\")
add_executable(main main.cpp)
target_link_libraries(main PRIVATE vessel thrustlut::runtime thrustlut::table_io)
target_compile_definitions(main PRIVATE VESSEL_H5=\"$<TARGET_PROPERTY:vessel,THRUSTLUT_TABLE_H5>\")
")
file(WRITE "${cxx}/main.cpp" [=[
#include <cstdio>
#include "thrustlut/allocator.hpp"
#include "thrustlut/table_io.hpp"
#include "vessel.hpp"
int main() {
  const thrustlut::TableData& compiled = thrustlut::tables::vessel::kTable;
  const thrustlut::Table loaded = thrustlut::LoadTable(VESSEL_H5);
  const thrustlut::TableView view = thrustlut::TableView::Create(compiled);
  std::printf("namespace vessel, layout %s, %d thrusters\n", loaded.layout.name.c_str(), loaded.thrusters());
  return view.valid() && loaded.layout.name == "vessel" && loaded.thrusters() == compiled.thrusters ? 0 : 1;
}
]=])
run(${CMAKE_COMMAND} -S "${cxx}" -B "${cxx}/build" "-DCMAKE_PREFIX_PATH=${prefix}" ${consumer_args})
run(${CMAKE_COMMAND} --build "${cxx}/build" -j 2)
run("${cxx}/build/main")
message(STATUS "LANGUAGES CXX consumer: ${last_output}")

# Without HDF5 the required component fails and says what is missing.
execute_process(COMMAND ${CMAKE_COMMAND} -S "${cxx}" -B "${cxx}/build-no-hdf5" "-DCMAKE_PREFIX_PATH=${prefix}" ${consumer_args}
                        -DCMAKE_DISABLE_FIND_PACKAGE_HDF5=ON
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "component table_io \\(thrustlut::table_io\\) needs what was not found: HDF5 C")
  message(FATAL_ERROR "COMPONENTS table_io without HDF5: expected a failure naming HDF5, got ${rc}:\n${out}\n${err}")
endif()

# A table name that cannot be a namespace is refused at configure time.
file(WRITE "${cxx}/bad/CMakeLists.txt" "cmake_minimum_required(VERSION 3.25)
project(bad_name LANGUAGES CXX)
find_package(thrustlut REQUIRED)
thrustlut_add_table(MyShip LAYOUT \"${SOURCE_DIR}/examples/embed/myship.yaml\")
")
execute_process(COMMAND ${CMAKE_COMMAND} -S "${cxx}/bad" -B "${cxx}/bad/build" "-DCMAKE_PREFIX_PATH=${prefix}" ${consumer_args}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "thrustlut_add_table\\(MyShip\\): the name must match")
  message(FATAL_ERROR "thrustlut_add_table(MyShip): expected a refusal, got ${rc}:\n${out}\n${err}")
endif()
message(STATUS "staging install: examples built and agree\n${cpp}")

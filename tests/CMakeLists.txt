# The test suite (GoogleTest through ctest). One file per component; fragments *.cmake add the
# tests of a component where that keeps this file short.
find_package(GTest REQUIRED)
include(GoogleTest)

# A MUMPS abort inside Ipopt can end a process with status 0: make it a failure.
set(THRUSTLUT_TEST_FAIL_REGEX "MPI_ABORT|Fortran runtime error")

# thrustlut_add_gtest(NAME SOURCES ... LIBS ...): a gtest executable with the shared settings.
function(thrustlut_add_gtest NAME)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "" "SOURCES;LIBS")
  add_executable(${NAME} ${ARG_SOURCES})
  target_link_libraries(${NAME} PRIVATE ${ARG_LIBS} GTest::gtest_main thrustlut_warnings)
  target_include_directories(${NAME} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${NAME} PRIVATE
    THRUSTLUT_EXE="$<TARGET_FILE:thrustlut>"
    THRUSTLUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    KAJIWARA_H5="$<TARGET_PROPERTY:kajiwara2009,THRUSTLUT_TABLE_H5>"
    QUAD_H5="$<TARGET_PROPERTY:quad_azimuth,THRUSTLUT_TABLE_H5>")
  add_dependencies(${NAME} thrustlut kajiwara2009 quad_azimuth)
  gtest_discover_tests(${NAME} DISCOVERY_TIMEOUT 60
                       PROPERTIES FAIL_REGULAR_EXPRESSION "${THRUSTLUT_TEST_FAIL_REGEX}")
endfunction()

# ---- runtime (issue 3)
thrustlut_add_gtest(runtime_test SOURCES runtime_test.cpp
                    LIBS thrustlut_runtime thrustlut_table_io thrustlut_solve kajiwara2009 quad_azimuth)

# ---- thrust limits and saturation (issue 9)
thrustlut_add_gtest(limits_test SOURCES limits_test.cpp
                    LIBS thrustlut_runtime thrustlut_table_io thrustlut_solve kajiwara2009_limited
                         quad_azimuth_limited hexa_drillship_limited)
target_compile_definitions(limits_test PRIVATE
  KAJIWARA_LIMITED_H5="$<TARGET_PROPERTY:kajiwara2009_limited,THRUSTLUT_TABLE_H5>"
  QUAD_LIMITED_H5="$<TARGET_PROPERTY:quad_azimuth_limited,THRUSTLUT_TABLE_H5>"
  HEXA_LIMITED_H5="$<TARGET_PROPERTY:hexa_drillship_limited,THRUSTLUT_TABLE_H5>")

# ---- shell tables (issue 10)
thrustlut_add_gtest(shells_test SOURCES shells_test.cpp
                    LIBS thrustlut_runtime thrustlut_table_io thrustlut_solve hdf5::hdf5 kajiwara2009_shells
                         quad_azimuth_shells quad_azimuth_limited_shells)
target_compile_definitions(shells_test PRIVATE
  KAJIWARA_SHELLS_H5="$<TARGET_PROPERTY:kajiwara2009_shells,THRUSTLUT_TABLE_H5>"
  QUAD_SHELLS_H5="$<TARGET_PROPERTY:quad_azimuth_shells,THRUSTLUT_TABLE_H5>"
  QUAD_LIMITED_SHELLS_H5="$<TARGET_PROPERTY:quad_azimuth_limited_shells,THRUSTLUT_TABLE_H5>")

# No heap: this executable replaces malloc and operator new with counting versions.
add_executable(runtime_noheap_test noheap_test.cpp alloc_counter.cpp)
target_link_libraries(runtime_noheap_test PRIVATE thrustlut_runtime thrustlut_runtime_c kajiwara2009
                      quad_azimuth_limited_shells kajiwara2009_biased
                      GTest::gtest_main thrustlut_warnings)
target_include_directories(runtime_noheap_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
gtest_discover_tests(runtime_noheap_test PROPERTIES FAIL_REGULAR_EXPRESSION "${THRUSTLUT_TEST_FAIL_REGEX}")

# The C API, from C99.
add_executable(runtime_c_test runtime_c_test.c)
set_target_properties(runtime_c_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(runtime_c_test PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(runtime_c_test PRIVATE thrustlut_runtime_c kajiwara2009 m)
add_test(NAME runtime_c_api COMMAND runtime_c_test)

# The runtime headers and a generated header compile on their own (no project flags, no other
# headers), as a controller's build would see them.
foreach(header table_view.hpp allocator.hpp)
  add_test(NAME runtime_header_standalone.${header}
           COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -Wall -Wextra -Wpedantic -Werror -fno-exceptions -fno-rtti
                   -fsyntax-only -I${PROJECT_SOURCE_DIR}/runtime/include
                   -include ${PROJECT_SOURCE_DIR}/runtime/include/thrustlut/${header} -x c++ /dev/null)
endforeach()
add_test(NAME runtime_header_standalone.runtime.h
         COMMAND ${CMAKE_C_COMPILER} -std=c99 -Wall -Wextra -Wpedantic -Werror -fsyntax-only
                 -include ${PROJECT_SOURCE_DIR}/runtime/include/thrustlut/runtime.h -x c /dev/null)
add_test(NAME generated_header_standalone
         COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -Wall -Wextra -Werror -fsyntax-only
                 -I${PROJECT_SOURCE_DIR}/runtime/include
                 -include $<TARGET_PROPERTY:kajiwara2009,THRUSTLUT_TABLE_HPP> -x c++ /dev/null)
add_test(NAME generated_c_header_standalone
         COMMAND ${CMAKE_C_COMPILER} -std=c99 -Wall -Wextra -Wpedantic -Werror -fsyntax-only
                 -I${PROJECT_SOURCE_DIR}/runtime/include
                 -include $<TARGET_PROPERTY:kajiwara2009,THRUSTLUT_TABLE_H> -x c /dev/null)

if(THRUSTLUT_FUZZ)
  add_subdirectory(fuzz)         # libFuzzer targets and their smoke tests (issue 11)
endif()

include(gen.cmake)                 # generator, model, table files, generate/check/allocate CLI (issue 2)
include(sim_dp.cmake)              # DP simulator (issue 4)
include(autopilot.cmake)           # relay tuner and autopilot (issue 5)

# Staging install (issue 6): install, build examples/embed with find_package(thrustlut), run them.
# The examples are built with this build's compilers; in a sanitized (or fuzz) build also with its
# sanitizer flags, since the installed static libraries are instrumented and need their runtime.
set(_consumer_flags "")
if(THRUSTLUT_SANITIZE)
  list(JOIN THRUSTLUT_SANITIZE_FLAGS " " _consumer_flags)
endif()
if(THRUSTLUT_FUZZ)
  string(APPEND _consumer_flags " -fsanitize=fuzzer-no-link")
endif()
add_test(NAME install_staging
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_staging
                 -DC_COMPILER=${CMAKE_C_COMPILER} -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 "-DCONSUMER_FLAGS=${_consumer_flags}" -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(install_staging PROPERTIES TIMEOUT 300)

# The h5py snippets of docs/formats.md run against a generated table (issue 6).
add_test(NAME docs_h5py_snippet
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/doc_snippet_test.py
                 ${PROJECT_SOURCE_DIR}/docs/formats.md $<TARGET_PROPERTY:kajiwara2009,THRUSTLUT_TABLE_H5>
                 $<TARGET_PROPERTY:kajiwara2009_shells,THRUSTLUT_TABLE_H5>)

# The GNU Octave snippet of docs/formats.md (issue 11 §5); skipped without octave-cli and h5copy.
add_test(NAME docs_octave_snippet
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/octave_snippet_test.py
                 ${PROJECT_SOURCE_DIR}/docs/formats.md $<TARGET_PROPERTY:kajiwara2009,THRUSTLUT_TABLE_H5>)
set_tests_properties(docs_octave_snippet PROPERTIES SKIP_RETURN_CODE 77)

# The bad-input matrix in README.md is what the executable does now (issue 11 §5).
add_test(NAME bad_input_matrix
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/bad-input-matrix --exe $<TARGET_FILE:thrustlut>
                 --readme ${PROJECT_SOURCE_DIR}/README.md --check)
set_tests_properties(bad_input_matrix PROPERTIES TIMEOUT 120)

# The main job's pipeline (scripts/demo without build and timing) and its report (issue 6).
add_test(NAME demo_report
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demo_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/demo_report)
# Under the sanitizers the pipeline (generation, simulations, checks) runs several times slower:
# measured 300 s not enough with GCC's ASan; the sanitized build gives it more time instead of skipping it.
if(THRUSTLUT_SANITIZE)
  set_tests_properties(demo_report PROPERTIES TIMEOUT 1500)
else()
  set_tests_properties(demo_report PROPERTIES TIMEOUT 300)
endif()

# docs/cli.md is the executable's own --help text (scripts/cli-reference): it must not drift.
add_test(NAME docs_cli_reference
         COMMAND sh -c "'${PROJECT_SOURCE_DIR}/scripts/cli-reference' '$<TARGET_FILE:thrustlut>' | diff -u '${PROJECT_SOURCE_DIR}/docs/cli.md' - && echo 'docs/cli.md matches --help'")

# The repository stands on its own (issue 11 §5): no file cites the maintainers' pages outside it
# (the sibling shared folder, its SPEC and ARCHITECTURE pages), and every docs/*.md reference,
# Markdown link and #anchor resolves.
add_test(NAME docs_links
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs_links_test.py ${PROJECT_SOURCE_DIR})

# ---- biased objective (issue 12)
thrustlut_add_gtest(biased_test SOURCES biased_test.cpp
                    LIBS thrustlut_runtime thrustlut_runtime_c thrustlut_table_io thrustlut_solve
                         kajiwara2009_biased kajiwara2009_limited_biased)
target_compile_definitions(biased_test PRIVATE
  KAJIWARA_BIASED_H5="$<TARGET_PROPERTY:kajiwara2009_biased,THRUSTLUT_TABLE_H5>"
  KAJIWARA_LIMITED_BIASED_H5="$<TARGET_PROPERTY:kajiwara2009_limited_biased,THRUSTLUT_TABLE_H5>")

# Command-line layer (cli/): generate / check / allocate end to end, the CSV row parser, the
# bad-input matrix, the demo pipeline and the staging install a library user would do.
thrustlut_add_gtest(gen_cli_test SOURCES cli_generate_test.cpp LIBS thrustlut_table_io thrustlut_codegen thrustlut_model)
# A test compiles a generated header as a controller's build would.
# THRUSTLUT_PROJECT_VERSION: the version --version and the banner must say, from project() itself.
target_compile_definitions(gen_cli_test PRIVATE THRUSTLUT_PROJECT_VERSION="${PROJECT_VERSION}"
                           THRUSTLUT_CXX_COMPILER="${CMAKE_CXX_COMPILER}"
                           THRUSTLUT_RUNTIME_INCLUDE="${PROJECT_SOURCE_DIR}/runtime/include")
# GCC's manual (-fsanitize=address): sanitizers raise the rate of false -Wmaybe-uninitialized
# warnings; GCC 12 gives one inside <regex> (std::function in _State) when this file is built
# with THRUSTLUT_SANITIZE. The normal build keeps the warning (and -Werror).
if(THRUSTLUT_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(gen_cli_test PRIVATE -Wno-maybe-uninitialized)
endif()

# The CSV row parser of `thrustlut allocate` (issue 11: factored out to be fuzzed).
thrustlut_add_gtest(gen_csv_row_test SOURCES csv_row_test.cpp LIBS thrustlut_cli_csv)

# The bad-input matrix of the user guide (docs/user-guide.md#bad-input) is what the executable does
# now (issue 11 §5).
add_test(NAME bad_input_matrix
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/bad-input-matrix --exe $<TARGET_FILE:thrustlut>
                 --doc ${PROJECT_SOURCE_DIR}/docs/user-guide.md --check)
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
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_staging -DEXPECTED_VERSION=${PROJECT_VERSION}
                 -DC_COMPILER=${CMAKE_C_COMPILER} -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 "-DCONSUMER_FLAGS=${_consumer_flags}" -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(install_staging PROPERTIES TIMEOUT 300)

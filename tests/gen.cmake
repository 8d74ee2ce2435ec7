# Tests of the table generator (issue 2): allocation model, layout files, node solve, table
# files and generated headers, and the generate / check / allocate command line.
# Suite names start with "Gen", so `ctest -R '^Gen'` runs exactly these.
thrustlut_add_gtest(gen_model_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/model_test.cpp
                    ${CMAKE_CURRENT_LIST_DIR}/layout_test.cpp
                    LIBS thrustlut_model)
thrustlut_add_gtest(gen_solve_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/solve_test.cpp
                    LIBS thrustlut_solve thrustlut_model)
thrustlut_add_gtest(gen_table_io_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/table_io_test.cpp
                    LIBS thrustlut_table_io thrustlut_solve thrustlut_codegen thrustlut_model hdf5::hdf5
                         kajiwara2009 quad_azimuth)
thrustlut_add_gtest(gen_cli_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/cli_generate_test.cpp
                    LIBS thrustlut_table_io thrustlut_model)
# A test compiles a generated header as a controller's build would.
target_compile_definitions(gen_cli_test PRIVATE THRUSTLUT_CXX_COMPILER="${CMAKE_CXX_COMPILER}"
                           THRUSTLUT_RUNTIME_INCLUDE="${PROJECT_SOURCE_DIR}/runtime/include")
# GCC's manual (-fsanitize=address): sanitizers raise the rate of false -Wmaybe-uninitialized
# warnings; GCC 12 gives one inside <regex> (std::function in _State) when this file is built
# with THRUSTLUT_SANITIZE. The normal build keeps the warning (and -Werror).
if(THRUSTLUT_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(gen_cli_test PRIVATE -Wno-maybe-uninitialized)
endif()

# Objectives beyond the paper's (issue 12): layout keys, the bias allocation.
thrustlut_add_gtest(gen_objective_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/objective_test.cpp
                    LIBS thrustlut_solve thrustlut_model thrustlut_table_io)
thrustlut_add_gtest(gen_power_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/power_test.cpp
                    LIBS thrustlut_solve thrustlut_model)
# Crash safety of `generate` (issue 11 §4): SIGKILL and SIGINT at the test points of
# THRUSTLUT_TEST_STOP_AT, concurrent runs, stale temporaries, a file size limit (RLIMIT_FSIZE).
add_test(NAME GenCrashSafety
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/crash_safety_test.py $<TARGET_FILE:thrustlut>
                 ${PROJECT_SOURCE_DIR}/tables/layouts/kajiwara2009.yaml)
set_tests_properties(GenCrashSafety PROPERTIES TIMEOUT 900)
# The CSV row parser of `thrustlut allocate` (issue 11: factored out to be fuzzed).
thrustlut_add_gtest(gen_csv_row_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/csv_row_test.cpp LIBS thrustlut_cli_csv)

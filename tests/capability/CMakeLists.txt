# Capability layer (capability/): redundancy groups, the attainability LP, the capability analysis
# and its command (issue 22).
thrustlut_add_gtest(capability_test SOURCES capability_test.cpp
                    LIBS thrustlut_capability thrustlut_solve thrustlut_model nlohmann_json::nlohmann_json)
target_compile_definitions(capability_test PRIVATE MSS_OSV_360_H5="$<TARGET_PROPERTY:mss_osv_360,THRUSTLUT_TABLE_H5>"
                           MSS_OSV_360_FAILURES_H5="$<TARGET_PROPERTY:mss_osv_360_failures,THRUSTLUT_TABLE_H5>")
add_dependencies(capability_test mss_osv_360 mss_osv_360_failures)

# Failure tables: the set, its file, the runtime's configuration switch and consequence analysis.
thrustlut_add_gtest(failure_tables_test SOURCES failure_tables_test.cpp ${THRUSTLUT_TEST_COMMON_DIR}/alloc_counter.cpp
                    LIBS thrustlut_solve thrustlut_table_io thrustlut_verify thrustlut_codegen thrustlut_model
                         thrustlut_runtime_c mss_osv_360_failures nlohmann_json::nlohmann_json)
target_compile_definitions(failure_tables_test PRIVATE
                           MSS_OSV_360_FAILURES_H5="$<TARGET_PROPERTY:mss_osv_360_failures,THRUSTLUT_TABLE_H5>"
                           THRUSTLUT_C_COMPILER="${CMAKE_C_COMPILER}")

# Failure tables of a layout with forbidden zones: combination sets per configuration (format 5).
thrustlut_add_gtest(combination_failure_test SOURCES combination_failure_test.cpp ${THRUSTLUT_TEST_COMMON_DIR}/alloc_counter.cpp
                    LIBS thrustlut_solve thrustlut_table_io thrustlut_verify thrustlut_codegen thrustlut_model
                         thrustlut_runtime_c mss_osv_refit_failures)
target_compile_definitions(combination_failure_test PRIVATE
                           MSS_OSV_REFIT_FAILURES_H5="$<TARGET_PROPERTY:mss_osv_refit_failures,THRUSTLUT_TABLE_H5>")

# The force the commands produce, whatever the status (issue 32): the committed failure sets and
# sets with infeasible nodes, through the C++ allocators, the C API and thrustlut allocate. The
# infeasible fixtures are built once here (not in each test process: generating them is most of
# the cost, most of all under the sanitizers); their layouts name the groups, so they are failure sets.
thrustlut_add_table(quad_narrow_failures LAYOUT layouts/quad-narrow.yaml ALLOW_INFEASIBLE)
thrustlut_add_table(quad_narrow_small_failures LAYOUT layouts/quad-narrow-small.yaml ALLOW_INFEASIBLE)
thrustlut_add_table(quad_narrow_large_failures LAYOUT layouts/quad-narrow-large.yaml ALLOW_INFEASIBLE)
thrustlut_add_table(quad_narrow_zone_failures LAYOUT layouts/quad-narrow-zone.yaml ALLOW_INFEASIBLE)
thrustlut_add_gtest(produced_force_test SOURCES produced_force_test.cpp ${THRUSTLUT_TEST_COMMON_DIR}/alloc_counter.cpp
                    LIBS thrustlut_table_io thrustlut_model thrustlut_runtime_c)
target_compile_definitions(produced_force_test PRIVATE
                           MSS_OSV_360_FAILURES_H5="$<TARGET_PROPERTY:mss_osv_360_failures,THRUSTLUT_TABLE_H5>"
                           MSS_OSV_REFIT_FAILURES_H5="$<TARGET_PROPERTY:mss_osv_refit_failures,THRUSTLUT_TABLE_H5>"
                           QUAD_NARROW_H5="$<TARGET_PROPERTY:quad_narrow_failures,THRUSTLUT_TABLE_H5>"
                           QUAD_NARROW_SMALL_H5="$<TARGET_PROPERTY:quad_narrow_small_failures,THRUSTLUT_TABLE_H5>"
                           QUAD_NARROW_LARGE_H5="$<TARGET_PROPERTY:quad_narrow_large_failures,THRUSTLUT_TABLE_H5>"
                           QUAD_NARROW_ZONE_H5="$<TARGET_PROPERTY:quad_narrow_zone_failures,THRUSTLUT_TABLE_H5>")
add_dependencies(produced_force_test mss_osv_360_failures mss_osv_refit_failures quad_narrow_failures
                 quad_narrow_small_failures quad_narrow_large_failures quad_narrow_zone_failures)

# capability/plot_capability.py: the polar plot in the standard form, its checks, reproducible bytes.
add_test(NAME plot_capability
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_capability_test.py
                 --script ${PROJECT_SOURCE_DIR}/capability/plot_capability.py
                 --out ${CMAKE_CURRENT_BINARY_DIR}/plot_capability)

# The generated failure-set header compiles on its own, as a controller's build would see it.
add_test(NAME generated_failure_header_standalone
         COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -Wall -Wextra -Werror -fno-exceptions -fno-rtti -fsyntax-only
                 -I${PROJECT_SOURCE_DIR}/runtime/include
                 -include $<TARGET_PROPERTY:mss_osv_360_failures,THRUSTLUT_TABLE_HPP> -x c++ /dev/null)

# The generated failure-set C header from C99: it compiles on its own (pedantic), and its set serves
# the C API's configuration allocator (failed units zero, exact force, consequence bits).
add_test(NAME generated_failure_c_header_standalone
         COMMAND ${CMAKE_C_COMPILER} -std=c99 -Wall -Wextra -Wpedantic -Werror -fsyntax-only
                 -I${PROJECT_SOURCE_DIR}/runtime/include
                 -include $<TARGET_PROPERTY:mss_osv_360_failures,THRUSTLUT_TABLE_H> -x c /dev/null)
add_executable(failure_set_c_test failure_set_c_test.c)
set_target_properties(failure_set_c_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(failure_set_c_test PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(failure_set_c_test PRIVATE thrustlut_runtime_c mss_osv_360_failures m)
add_test(NAME failure_set_c_api COMMAND failure_set_c_test)

# The refit OSV's failure set of combination sets through its C99 header and the C API.
add_test(NAME generated_combination_failure_c_header_standalone
         COMMAND ${CMAKE_C_COMPILER} -std=c99 -Wall -Wextra -Wpedantic -Werror -fsyntax-only
                 -I${PROJECT_SOURCE_DIR}/runtime/include
                 -include $<TARGET_PROPERTY:mss_osv_refit_failures,THRUSTLUT_TABLE_H> -x c /dev/null)
add_executable(combination_failure_c_test combination_failure_c_test.c)
set_target_properties(combination_failure_c_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(combination_failure_c_test PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(combination_failure_c_test PRIVATE thrustlut_runtime_c mss_osv_refit_failures m)
add_test(NAME combination_failure_c_api COMMAND combination_failure_c_test)

# The capability analysis against a reference LP written in the test (issue 32): three asymmetric
# layouts, 36 headings, intact and every group failure.
thrustlut_add_gtest(capability_reference_test SOURCES capability_reference_test.cpp
                    LIBS thrustlut_capability thrustlut_model PkgConfig::CLP)

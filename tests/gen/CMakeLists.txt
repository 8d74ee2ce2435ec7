# Generator layer (gen/): allocation model, layout files, node solve, table files and generated
# headers, objectives, thrust limits, shell tables, crash safety of `generate`.
# Suite names start with "Gen" where they test one gen library, so `ctest -R '^Gen'` runs those.
thrustlut_add_gtest(gen_model_test SOURCES model_test.cpp layout_test.cpp layout_warnings_test.cpp LIBS thrustlut_model)
thrustlut_add_gtest(gen_solve_test SOURCES solve_test.cpp LIBS thrustlut_solve thrustlut_model)
thrustlut_add_gtest(gen_table_io_test SOURCES table_io_test.cpp
                    LIBS thrustlut_table_io thrustlut_solve thrustlut_codegen thrustlut_model hdf5::hdf5
                         kajiwara2009 quad_azimuth)
# The version the generator attribute and the banner must say, from project() itself.
target_compile_definitions(gen_table_io_test PRIVATE THRUSTLUT_PROJECT_VERSION="${PROJECT_VERSION}")

# Objectives beyond the paper's (issue 12): layout keys, the bias allocation, power.
thrustlut_add_gtest(gen_objective_test SOURCES objective_test.cpp
                    LIBS thrustlut_verify thrustlut_solve thrustlut_model thrustlut_table_io)
thrustlut_add_gtest(gen_power_test SOURCES power_test.cpp LIBS thrustlut_verify thrustlut_solve thrustlut_model)

# The saturation factor by one LP against the exact bisection (issue 19).
thrustlut_add_gtest(gen_saturation_test SOURCES saturation_test.cpp LIBS thrustlut_verify thrustlut_solve thrustlut_model)
target_compile_definitions(gen_saturation_test PRIVATE THRUSTLUT_LAYOUTS_DIR="${PROJECT_SOURCE_DIR}/tables/layouts")

# Thin sectors generate and pass their check down to the layout minimum of 0.1 deg; below, exit 2.
add_test(NAME GenThinSectors
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/thin_sector_test.py $<TARGET_FILE:thrustlut>
                 ${PROJECT_SOURCE_DIR}/tables/layouts ${CMAKE_CURRENT_BINARY_DIR}/thin_sectors)
set_tests_properties(GenThinSectors PROPERTIES TIMEOUT 600)

# Thrust limits and saturation (issue 9).
thrustlut_add_gtest(limits_test SOURCES limits_test.cpp
                    LIBS thrustlut_runtime thrustlut_table_io thrustlut_verify thrustlut_solve kajiwara2009_limited
                         quad_azimuth_limited hexa_drillship_limited)
target_compile_definitions(limits_test PRIVATE
  KAJIWARA_LIMITED_H5="$<TARGET_PROPERTY:kajiwara2009_limited,THRUSTLUT_TABLE_H5>"
  QUAD_LIMITED_H5="$<TARGET_PROPERTY:quad_azimuth_limited,THRUSTLUT_TABLE_H5>"
  HEXA_LIMITED_H5="$<TARGET_PROPERTY:hexa_drillship_limited,THRUSTLUT_TABLE_H5>")

# Shell tables (issue 10).
thrustlut_add_gtest(shells_test SOURCES shells_test.cpp
                    LIBS thrustlut_runtime thrustlut_table_io thrustlut_verify thrustlut_solve hdf5::hdf5
                         kajiwara2009_shells quad_azimuth_shells quad_azimuth_limited_shells)
target_compile_definitions(shells_test PRIVATE
  KAJIWARA_SHELLS_H5="$<TARGET_PROPERTY:kajiwara2009_shells,THRUSTLUT_TABLE_H5>"
  QUAD_SHELLS_H5="$<TARGET_PROPERTY:quad_azimuth_shells,THRUSTLUT_TABLE_H5>"
  QUAD_LIMITED_SHELLS_H5="$<TARGET_PROPERTY:quad_azimuth_limited_shells,THRUSTLUT_TABLE_H5>")

# Biased objective (issue 12), with its generated headers and the C API.
thrustlut_add_gtest(biased_test SOURCES biased_test.cpp
                    LIBS thrustlut_runtime thrustlut_runtime_c thrustlut_table_io thrustlut_solve thrustlut_verify
                         kajiwara2009_biased kajiwara2009_limited_biased)
target_compile_definitions(biased_test PRIVATE
  THRUSTLUT_LAYOUTS="${PROJECT_SOURCE_DIR}/tables/layouts"
  KAJIWARA_BIASED_H5="$<TARGET_PROPERTY:kajiwara2009_biased,THRUSTLUT_TABLE_H5>"
  KAJIWARA_LIMITED_BIASED_H5="$<TARGET_PROPERTY:kajiwara2009_limited_biased,THRUSTLUT_TABLE_H5>")

# Thruster types, the convex stage of issue 20: tunnels and 360-degree azimuths on the MSS OSV.
thrustlut_add_gtest(types_test SOURCES types_test.cpp
                    LIBS thrustlut_runtime thrustlut_runtime_c thrustlut_table_io thrustlut_verify thrustlut_solve
                         mss_osv mss_osv_360)
target_compile_definitions(types_test PRIVATE
  THRUSTLUT_LAYOUTS="${PROJECT_SOURCE_DIR}/tables/layouts"
  MSS_OSV_H5="$<TARGET_PROPERTY:mss_osv,THRUSTLUT_TABLE_H5>"
  MSS_OSV_360_H5="$<TARGET_PROPERTY:mss_osv_360,THRUSTLUT_TABLE_H5>")
# Non-convex allowed sets (issue 20): pieces, the combination set's file, its runtime and the
# refit MSS OSV's acceptance, in kN and scaled by 1e-3 and 1e5.
thrustlut_add_gtest(combination_test SOURCES combination_test.cpp
                    LIBS thrustlut_runtime thrustlut_runtime_c thrustlut_table_io thrustlut_verify thrustlut_solve
                         thrustlut_codegen mss_osv_refit hdf5::hdf5)
target_compile_definitions(combination_test PRIVATE
  THRUSTLUT_LAYOUTS="${PROJECT_SOURCE_DIR}/tables/layouts"
  MSS_OSV_REFIT_H5="$<TARGET_PROPERTY:mss_osv_refit,THRUSTLUT_TABLE_H5>")
set_tests_properties(${combination_test_TESTS} PROPERTIES TIMEOUT 900)
# Capacity shells (issue 19): the default grid of every committed limited layout, header = HDF5,
# the view's refusals.
thrustlut_add_gtest(capacity_shells_test SOURCES capacity_shells_test.cpp
                    LIBS thrustlut_runtime thrustlut_table_io thrustlut_verify thrustlut_solve
                         kajiwara2009_limited_capacity)
target_compile_definitions(capacity_shells_test PRIVATE
  KAJIWARA_LIMITED_CAPACITY_H5="$<TARGET_PROPERTY:kajiwara2009_limited_capacity,THRUSTLUT_TABLE_H5>")
set_tests_properties(${capacity_shells_test_TESTS} PROPERTIES TIMEOUT 900)

# Crash safety of `generate` (issue 11 §4): SIGKILL and SIGINT at the test points of
# THRUSTLUT_TEST_STOP_AT, concurrent runs, stale temporaries, a file size limit (RLIMIT_FSIZE).
add_test(NAME GenCrashSafety
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/crash_safety_test.py $<TARGET_FILE:thrustlut>
                 ${PROJECT_SOURCE_DIR}/tables/layouts/kajiwara2009.yaml)
set_tests_properties(GenCrashSafety PROPERTIES TIMEOUT 900)

# Units do not change the verdicts (docs/allocation.md#scales): every committed layout as written,
# with forces x 1e-3, and with positions x 100 and forces x 1e5, on small grids; `check` and
# `check --accuracy` compared item by item.
add_test(NAME GenScaledUnits
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scaled_units_test.py $<TARGET_FILE:thrustlut>
                 ${PROJECT_SOURCE_DIR}/tables/layouts ${CMAKE_CURRENT_BINARY_DIR}/scaled_units)
set_tests_properties(GenScaledUnits PROPERTIES TIMEOUT 900)

# Combination switches under a DP controller's noisy demand (issue 20): scripts/zone-switching on
# the refit MSS OSV, stateless against hysteresis.
add_test(NAME zone_switching
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/zone_switching_test.py
                 ${PROJECT_SOURCE_DIR}/scripts/zone-switching $<TARGET_FILE:thrustlut>
                 $<TARGET_PROPERTY:mss_osv_refit,THRUSTLUT_TABLE_H5> $<TARGET_PROPERTY:mss_osv,THRUSTLUT_TABLE_H5>
                 ${CMAKE_CURRENT_BINARY_DIR})

# The least-squares saturation policy (issue 32): one-sided layouts against an independent dual bound.
thrustlut_add_gtest(least_squares_test SOURCES least_squares_test.cpp
                    LIBS thrustlut_runtime thrustlut_verify thrustlut_solve thrustlut_model)

# Uniquely determined layouts (null space {0}) and one thrust scale for tunnel ranges (issue 33).
thrustlut_add_gtest(degenerate_test SOURCES degenerate_test.cpp
                    LIBS thrustlut_runtime thrustlut_table_io thrustlut_verify thrustlut_solve thrustlut_model)

# Fixed one-way thrusters (issue 33): nodes against a one-free-variable reference, the runtime's one-way commands.
thrustlut_add_gtest(fixed_test SOURCES fixed_test.cpp
                    LIBS thrustlut_runtime thrustlut_table_io thrustlut_verify thrustlut_solve thrustlut_model)

# thrustlut-bench: allocation latency (lut, pinv, activeset, nlopt, ipopt), DP simulation speed and
# table generation throughput. Run: build/bin/thrustlut-bench [--quick] [benchmark flags]
add_executable(thrustlut-bench bench.cpp)
target_link_libraries(thrustlut-bench PRIVATE thrustlut_runtime thrustlut_solve thrustlut_sim
                      kajiwara2009 hexa_drillship kajiwara2009_limited hexa_drillship_limited kajiwara2009_shells mss_osv_refit
                      thrustlut_capability thrustlut_table_io benchmark::benchmark thrustlut_warnings)
target_compile_definitions(thrustlut-bench PRIVATE
  THRUSTLUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  THRUSTLUT_BENCH_OSV_FAILURES_H5="$<TARGET_PROPERTY:mss_osv_360_failures,THRUSTLUT_TABLE_H5>"
  THRUSTLUT_BENCH_REFIT_FAILURES_H5="$<TARGET_PROPERTY:mss_osv_refit_failures,THRUSTLUT_TABLE_H5>")
add_dependencies(thrustlut-bench mss_osv_360_failures mss_osv_refit_failures)

# The benchmark executable runs (a few iterations each, --quick); its timings are never asserted.
if(BUILD_TESTING)
  add_test(NAME bench_smoke COMMAND thrustlut-bench --quick --benchmark_min_time=0.01)
endif()

# Simulation layer (sim/): the DP simulator (issue 4) and the relay-tuned autopilot (issue 5).
thrustlut_add_gtest(sim_dp_test SOURCES sim_dp_test.cpp
                    LIBS thrustlut_sim thrustlut_table_io nlohmann_json::nlohmann_json)

# The autopilot study: exact cycle, simulation, estimates, bias correction, safety, other ships,
# course changes, and the `simulate autopilot` command.
add_executable(autopilot_test autopilot_test.cpp)
target_link_libraries(autopilot_test PRIVATE GTest::gtest_main thrustlut_sim nlohmann_json::nlohmann_json
                      thrustlut_warnings)
target_include_directories(autopilot_test PRIVATE ${THRUSTLUT_TEST_COMMON_DIR})
target_compile_definitions(autopilot_test PRIVATE THRUSTLUT_EXE="$<TARGET_FILE:thrustlut>"
                           THRUSTLUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(autopilot_test thrustlut)
gtest_discover_tests(autopilot_test PROPERTIES FAIL_REGULAR_EXPRESSION "${THRUSTLUT_TEST_FAIL_REGEX}")

# Command line. Each component's subcommand is one file; main.cpp wires them.
add_library(thrustlut_cli_common STATIC run.cpp generate_command.cpp)
target_link_libraries(thrustlut_cli_common
  PUBLIC CLI11::CLI11 thrustlut_table_io thrustlut_model
  PRIVATE thrustlut_verify thrustlut_solve thrustlut_codegen thrustlut_warnings)

# The CSV row parser of `allocate`, apart so that tests and the fuzz target link it alone.
add_library(thrustlut_cli_csv STATIC csv_row.cpp)
target_include_directories(thrustlut_cli_csv PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(thrustlut_cli_csv PRIVATE thrustlut_warnings)

# The generator alone, used at build time by thrustlut_add_table() in this tree.
add_executable(thrustlut-generate generate_main.cpp)
target_link_libraries(thrustlut-generate PRIVATE thrustlut_cli_common thrustlut_warnings)

add_executable(thrustlut main.cpp check_command.cpp allocate_command.cpp attainable_command.cpp capability_command.cpp simulate_command.cpp
               simulate_dp_command.cpp simulate_vessel.cpp simulate_autopilot_command.cpp)
# `capability` draws its figures with capability/plot_capability.py, found at run time where the
# install puts it relative to the executable (BINDIR/../share/thrustlut/capability/); the build
# copies it to the same place relative to bin/ in its own tree.
file(RELATIVE_PATH THRUSTLUT_DATA_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR})
target_compile_definitions(thrustlut PRIVATE THRUSTLUT_DATA_FROM_BIN="${THRUSTLUT_DATA_FROM_BIN}")
get_filename_component(plot_in_build ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/${THRUSTLUT_DATA_FROM_BIN}/thrustlut/capability
                       ABSOLUTE)
configure_file(${PROJECT_SOURCE_DIR}/capability/plot_capability.py ${plot_in_build}/plot_capability.py COPYONLY)
target_link_libraries(thrustlut PRIVATE thrustlut_cli_common thrustlut_cli_csv thrustlut_verify thrustlut_solve thrustlut_table_io
                      thrustlut_sim thrustlut_capability nlohmann_json::nlohmann_json thrustlut_warnings)

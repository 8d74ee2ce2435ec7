# thrustlut::solve — exact active-set QP, the saturation LP (Clp), Ipopt / NLopt node solvers, polish, table building.
add_library(thrustlut_solve STATIC src/qp.cpp src/objective.cpp src/power.cpp src/node_solver.cpp
            src/saturation.cpp src/least_squares.cpp src/table_builder.cpp src/build_estimate.cpp src/capacity.cpp
            src/table_set_builder.cpp src/attainability.cpp src/failure_set_builder.cpp)
add_library(thrustlut::solve ALIAS thrustlut_solve)
set_target_properties(thrustlut_solve PROPERTIES EXPORT_NAME solve OUTPUT_NAME thrustlut_solve)
target_include_directories(thrustlut_solve PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(thrustlut_solve
  PUBLIC thrustlut_model
  PRIVATE PkgConfig::IPOPT PkgConfig::CLP ${NLOPT_LIBRARIES} nlohmann_json::nlohmann_json $<BUILD_INTERFACE:thrustlut_warnings>)

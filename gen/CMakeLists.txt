# thrustlut::model — layouts, the allocation model (docs/allocation.md), owning tables, layout hash, atomic files.
add_library(thrustlut_model STATIC src/layout.cpp src/allocation_model.cpp src/table.cpp src/atomic_file.cpp)
add_library(thrustlut::model ALIAS thrustlut_model)
set_target_properties(thrustlut_model PROPERTIES EXPORT_NAME model OUTPUT_NAME thrustlut_model)
target_include_directories(thrustlut_model PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(thrustlut_model
  PUBLIC thrustlut_runtime Eigen3::Eigen
  PRIVATE yaml-cpp OpenSSL::Crypto $<BUILD_INTERFACE:thrustlut_warnings>)

# thrustlut::solve — exact active-set QP, Ipopt / NLopt node solvers, polish, table building.
add_library(thrustlut_solve STATIC src/qp.cpp src/objective.cpp src/power.cpp src/node_solver.cpp src/table_builder.cpp src/accuracy.cpp
            src/table_check.cpp)
add_library(thrustlut::solve ALIAS thrustlut_solve)
target_link_libraries(thrustlut_solve
  PUBLIC thrustlut_model
  PRIVATE PkgConfig::IPOPT ${NLOPT_LIBRARIES} nlohmann_json::nlohmann_json thrustlut_warnings)

# thrustlut::table_io — HDF5 table files, format v1.
add_library(thrustlut_table_io STATIC src/table_io.cpp)
add_library(thrustlut::table_io ALIAS thrustlut_table_io)
set_target_properties(thrustlut_table_io PROPERTIES EXPORT_NAME table_io OUTPUT_NAME thrustlut_table_io)
target_link_libraries(thrustlut_table_io
  PUBLIC thrustlut_model
  PRIVATE hdf5::hdf5 $<BUILD_INTERFACE:thrustlut_warnings>)

# thrustlut::codegen — generated C++ and C headers.
add_library(thrustlut_codegen STATIC src/codegen.cpp)
add_library(thrustlut::codegen ALIAS thrustlut_codegen)
target_link_libraries(thrustlut_codegen PUBLIC thrustlut_model PRIVATE thrustlut_warnings)

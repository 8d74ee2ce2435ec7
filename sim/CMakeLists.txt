# thrustlut::sim — closed-loop simulators: the DP vessel (paper 001 §3; docs/dp.md) and the
# relay-tuned autopilot (paper 000; docs/autopilot.md), your own vessel from vessel, environment and
# scenario files (docs/vessels.md): plant models driven through the runtime's
# allocators and tuner, scenarios, metrics, CSV/JSON outputs.
add_library(thrustlut_sim STATIC src/dp.cpp src/dp_allocators.cpp src/builtin_table.cpp
            src/autopilot.cpp src/autopilot_report.cpp
            src/vessel.cpp src/environment.cpp src/scenario.cpp src/vessel_dp.cpp src/vessel_allocators.cpp src/wind.cpp)
add_library(thrustlut::sim ALIAS thrustlut_sim)
set_target_properties(thrustlut_sim PROPERTIES EXPORT_NAME sim OUTPUT_NAME thrustlut_sim)
target_include_directories(thrustlut_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The built-in paper table (builtin_table.cpp) is compiled in: only its generated header is used.
target_include_directories(thrustlut_sim PRIVATE $<TARGET_PROPERTY:kajiwara2009,INTERFACE_INCLUDE_DIRECTORIES>)
add_dependencies(thrustlut_sim kajiwara2009)
target_link_libraries(thrustlut_sim
  PUBLIC thrustlut_runtime thrustlut_model nlohmann_json::nlohmann_json
  PRIVATE thrustlut_solve yaml-cpp $<BUILD_INTERFACE:thrustlut_warnings>)

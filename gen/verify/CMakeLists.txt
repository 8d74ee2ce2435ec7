# thrustlut::verify — `thrustlut check` (every certificate a table file can be checked for) and
# the accuracy report against the exact solver (check --accuracy).
add_library(thrustlut_verify STATIC src/accuracy.cpp src/table_check.cpp src/set_check.cpp src/utilisation_check.cpp)
add_library(thrustlut::verify ALIAS thrustlut_verify)
target_include_directories(thrustlut_verify PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(thrustlut_verify
  PUBLIC thrustlut_solve thrustlut_model
  PRIVATE thrustlut_warnings)

# thrustlut::codegen — generated C++ and C headers.
add_library(thrustlut_codegen STATIC src/codegen.cpp)
add_library(thrustlut::codegen ALIAS thrustlut_codegen)
target_include_directories(thrustlut_codegen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(thrustlut_codegen PUBLIC thrustlut_model PRIVATE thrustlut_warnings)

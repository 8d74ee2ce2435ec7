# thrustlut::runtime: header-only, C++17, standard library only (what a controller embeds).
# The headers are listed as the target's sources (CMake >= 3.19) so that tools, and the
# architecture test, see which files belong to it; an INTERFACE library compiles none of them.
add_library(thrustlut_runtime INTERFACE include/thrustlut/allocator.hpp include/thrustlut/relay_tuner.hpp
            include/thrustlut/runtime.h include/thrustlut/table_view.hpp)
add_library(thrustlut::runtime ALIAS thrustlut_runtime)
set_target_properties(thrustlut_runtime PROPERTIES EXPORT_NAME runtime)
target_include_directories(thrustlut_runtime INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(thrustlut_runtime INTERFACE cxx_std_17)

# thrustlut::runtime_c: the C API (thrustlut/runtime.h) over the same code, for controllers in C.
add_library(thrustlut_runtime_c STATIC src/runtime_c.cpp)
add_library(thrustlut::runtime_c ALIAS thrustlut_runtime_c)
set_target_properties(thrustlut_runtime_c PROPERTIES EXPORT_NAME runtime_c OUTPUT_NAME thrustlut_runtime_c)
target_link_libraries(thrustlut_runtime_c PUBLIC thrustlut_runtime PRIVATE $<BUILD_INTERFACE:thrustlut_warnings>)
target_compile_options(thrustlut_runtime_c PRIVATE -fno-exceptions -fno-rtti)

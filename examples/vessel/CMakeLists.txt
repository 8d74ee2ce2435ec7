# Your vessel in the DP loop from C++ against an installed thrustlut (docs/user-guide.md#your-own-vessel):
#   cmake -S examples/vessel -B build-vessel -DCMAKE_PREFIX_PATH=/opt/thrustlut && cmake --build build-vessel
#   build-vessel/simosv /opt/thrustlut/share/thrustlut/sim/vessels/mss-osv.yaml \
#                       /opt/thrustlut/share/thrustlut/sim/scenarios/simosv.yaml 60
cmake_minimum_required(VERSION 3.25)
project(thrustlut_vessel_example LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(thrustlut REQUIRED COMPONENTS sim)
add_executable(simosv simosv.cpp)
target_link_libraries(simosv PRIVATE thrustlut::sim)

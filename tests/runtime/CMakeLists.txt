# Runtime layer: table view and allocator against the exact solver, the C API, the relay tuner, no
# heap in any runtime call, and every runtime header compiling on its own.

# Table view and allocator (issue 3), checked against the generator's exact solver.
thrustlut_add_gtest(runtime_test SOURCES runtime_test.cpp
                    LIBS thrustlut_runtime thrustlut_table_io thrustlut_solve thrustlut_verify kajiwara2009
                         quad_azimuth)

# No heap: this executable replaces malloc and operator new with counting versions.
add_executable(runtime_noheap_test noheap_test.cpp relay_tuner_noheap_test.cpp
               ${THRUSTLUT_TEST_COMMON_DIR}/alloc_counter.cpp)
target_link_libraries(runtime_noheap_test PRIVATE thrustlut_runtime thrustlut_runtime_c kajiwara2009
                      quad_azimuth_limited_shells kajiwara2009_biased kajiwara2009_limited_capacity
                      mss_osv_refit GTest::gtest_main thrustlut_warnings)
target_include_directories(runtime_noheap_test PRIVATE ${THRUSTLUT_TEST_COMMON_DIR})
gtest_discover_tests(runtime_noheap_test PROPERTIES FAIL_REGULAR_EXPRESSION "${THRUSTLUT_TEST_FAIL_REGEX}")

# The C API, from C99.
add_executable(runtime_c_test runtime_c_test.c)
set_target_properties(runtime_c_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(runtime_c_test PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(runtime_c_test PRIVATE thrustlut_runtime_c kajiwara2009 m)
add_test(NAME runtime_c_api COMMAND runtime_c_test)

# The relay tuner against closed forms, synthetic signals and the simulated ship (issue 5).
add_executable(relay_tuner_test relay_tuner_test.cpp)
target_link_libraries(relay_tuner_test PRIVATE GTest::gtest_main thrustlut_sim thrustlut_warnings)
target_include_directories(relay_tuner_test PRIVATE ${THRUSTLUT_TEST_COMMON_DIR})
gtest_discover_tests(relay_tuner_test PROPERTIES FAIL_REGULAR_EXPRESSION "${THRUSTLUT_TEST_FAIL_REGEX}")

# The runtime headers and a generated header compile on their own (no project flags, no other
# headers), as a controller's build would see them.
foreach(header table_view.hpp command_projection.hpp allocator.hpp combination_allocator.hpp configuration_allocator.hpp)
  add_test(NAME runtime_header_standalone.${header}
           COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -Wall -Wextra -Wpedantic -Werror -fno-exceptions -fno-rtti
                   -fsyntax-only -I${PROJECT_SOURCE_DIR}/runtime/include
                   -include ${PROJECT_SOURCE_DIR}/runtime/include/thrustlut/${header} -x c++ /dev/null)
endforeach()
add_test(NAME runtime_header_standalone.relay_tuner.hpp
         COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -Wall -Wextra -Wpedantic -Wshadow -Werror -fno-exceptions -fno-rtti
                 -fsyntax-only -I${PROJECT_SOURCE_DIR}/runtime/include
                 -include ${PROJECT_SOURCE_DIR}/runtime/include/thrustlut/relay_tuner.hpp -x c++ /dev/null)
add_test(NAME runtime_header_standalone.runtime.h
         COMMAND ${CMAKE_C_COMPILER} -std=c99 -Wall -Wextra -Wpedantic -Werror -fsyntax-only
                 -include ${PROJECT_SOURCE_DIR}/runtime/include/thrustlut/runtime.h -x c /dev/null)
add_test(NAME generated_header_standalone
         COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -Wall -Wextra -Werror -fsyntax-only
                 -I${PROJECT_SOURCE_DIR}/runtime/include
                 -include $<TARGET_PROPERTY:kajiwara2009,THRUSTLUT_TABLE_HPP> -x c++ /dev/null)
add_test(NAME generated_c_header_standalone
         COMMAND ${CMAKE_C_COMPILER} -std=c99 -Wall -Wextra -Wpedantic -Werror -fsyntax-only
                 -I${PROJECT_SOURCE_DIR}/runtime/include
                 -include $<TARGET_PROPERTY:kajiwara2009,THRUSTLUT_TABLE_H> -x c /dev/null)

# The generated combination-set C header compiles on its own (C99, pedantic); the C API over it is
# checked against the C++ allocator in combination_test (Combinations.CApiOverTheCHeader...).
add_test(NAME generated_set_c_header_standalone
         COMMAND ${CMAKE_C_COMPILER} -std=c99 -Wall -Wextra -Wpedantic -Werror -fsyntax-only
                 -I${PROJECT_SOURCE_DIR}/runtime/include
                 -include $<TARGET_PROPERTY:mss_osv_refit,THRUSTLUT_TABLE_H> -x c /dev/null)

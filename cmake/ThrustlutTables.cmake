# thrustlut_add_table(NAME LAYOUT <file.yaml> [GRID_POINTS <n>] [SOLVER ipopt|nlopt]
#                     [SET | FAILURE_TABLES | NO_FAILURE_TABLES] [ALLOW_INFEASIBLE])
#
# Generates, at build time, NAME.h5 (HDF5 table), NAME.hpp (C++17 header, namespace
# thrustlut::tables::NAME) and NAME.h (C99 header for the C API, thrustlut_NAME_table()) into
# ${CMAKE_CURRENT_BINARY_DIR}/thrustlut_tables/NAME/, and creates an INTERFACE target NAME whose
# include path holds them and which links thrustlut::runtime:
#
#   thrustlut_add_table(myship LAYOUT myship.yaml)
#   target_link_libraries(ctrl PRIVATE myship thrustlut::runtime)   # #include "myship.hpp"
#
# NAME decides the table's name, whatever the layout's `name:` says (generate --name NAME), so the
# target, the files, the namespace and the C prefix agree; it must be a valid layout name,
# [a-z][a-z0-9_-]* ('-' becomes '_' in C++ and C identifiers).
#
# The target's properties THRUSTLUT_TABLE_H5, THRUSTLUT_TABLE_HPP and THRUSTLUT_TABLE_H give the
# file paths. The generator is the executable (or imported target) named by THRUSTLUT_GENERATOR.
include_guard(GLOBAL)

function(thrustlut_add_table NAME)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "SET;FAILURE_TABLES;NO_FAILURE_TABLES;ALLOW_INFEASIBLE"
                        "LAYOUT;GRID_POINTS;SOLVER" "")
  if(NOT ARG_LAYOUT)
    message(FATAL_ERROR "thrustlut_add_table(${NAME}): LAYOUT <file.yaml> is required")
  endif()
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "thrustlut_add_table(${NAME}): unknown arguments ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(ARG_FAILURE_TABLES AND ARG_NO_FAILURE_TABLES)
    message(FATAL_ERROR "thrustlut_add_table(${NAME}): FAILURE_TABLES and NO_FAILURE_TABLES exclude each other")
  endif()
  if(NOT THRUSTLUT_GENERATOR)
    message(FATAL_ERROR "thrustlut_add_table(${NAME}): THRUSTLUT_GENERATOR is not set (find_package(thrustlut) sets it)")
  endif()
  if(NOT NAME MATCHES "^[a-z][a-z0-9_-]*$")
    message(FATAL_ERROR "thrustlut_add_table(${NAME}): the name must match [a-z][a-z0-9_-]* (it becomes the "
                        "table's name: files, the namespace thrustlut::tables::<name> and the C prefix)")
  endif()
  get_filename_component(layout "${ARG_LAYOUT}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  set(dir "${CMAKE_CURRENT_BINARY_DIR}/thrustlut_tables/${NAME}")
  set(h5 "${dir}/${NAME}.h5")
  set(hpp "${dir}/${NAME}.hpp")
  set(h "${dir}/${NAME}.h")
  set(extra "")
  if(ARG_GRID_POINTS)
    list(APPEND extra --grid-points ${ARG_GRID_POINTS})
  endif()
  if(ARG_SOLVER)
    list(APPEND extra --solver ${ARG_SOLVER})
  endif()
  file(MAKE_DIRECTORY "${dir}")
  # SET: a layout with non-convex allowed sets gives a combination set (HDF5, the C++ header's kSet
  # for thrustlut::CombinationAllocator, the C header's thrustlut_<name>_table_set() for
  # thrustlut_combination_allocator_init; docs/formats.md#combination-sets).
  # FAILURE_TABLES: the intact table and one per redundancy group failure (a failure set; HDF5, the
  # C++ header, whose kFailureSet serves thrustlut::ConfigurationAllocator, and the C header, whose
  # thrustlut_<name>_failure_set() serves thrustlut_configuration_allocator_init;
  # docs/formats.md#failure-sets). For a layout with forbidden zones or wide sectors the set holds a
  # combination set per configuration: kFailureSet serves thrustlut::CombinationConfigurationAllocator
  # and thrustlut_<name>_failure_set(tables, sets) thrustlut_combination_configuration_allocator_init.
  # (SET itself passes nothing: the generator makes a set of any layout that needs one.)
  # A layout that names redundancy_groups gets its failure set without FAILURE_TABLES, as plain
  # `thrustlut generate` writes it; NO_FAILURE_TABLES makes the intact table (or set) alone.
  if(ARG_FAILURE_TABLES)
    list(APPEND extra --failure-tables)
  endif()
  if(ARG_NO_FAILURE_TABLES)
    list(APPEND extra --no-failure-tables)
  endif()
  # ALLOW_INFEASIBLE: nodes no allocation within the sectors produces are stored with status
  # infeasible (generate --allow-infeasible) instead of failing the build.
  if(ARG_ALLOW_INFEASIBLE)
    list(APPEND extra --allow-infeasible)
  endif()
  add_custom_command(
    OUTPUT "${h5}" "${hpp}" "${h}"
    COMMAND ${THRUSTLUT_GENERATOR} generate "${layout}" -o "${h5}" --cpp "${hpp}" --c-header "${h}" --name ${NAME} --quiet ${extra}
    DEPENDS "${layout}" ${THRUSTLUT_GENERATOR}
    COMMENT "thrustlut: generating table ${NAME} from ${ARG_LAYOUT}"
    VERBATIM)
  add_custom_target(${NAME}_thrustlut_generate DEPENDS "${h5}" "${hpp}" "${h}")
  add_library(${NAME} INTERFACE)
  add_dependencies(${NAME} ${NAME}_thrustlut_generate)
  target_include_directories(${NAME} INTERFACE "${dir}")
  if(TARGET thrustlut::runtime)
    target_link_libraries(${NAME} INTERFACE thrustlut::runtime)
  endif()
  set_target_properties(${NAME} PROPERTIES THRUSTLUT_TABLE_H5 "${h5}" THRUSTLUT_TABLE_HPP "${hpp}"
                                           THRUSTLUT_TABLE_H "${h}")
endfunction()

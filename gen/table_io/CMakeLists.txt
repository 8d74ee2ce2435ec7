# thrustlut::table_io — HDF5 table files (docs/formats.md), one source per job: the writer, the
# checked reader of attributes and datasets, its storage checks, the loader, the version-1
# conversion, the isolated (child-process) reader. src/*.hpp are internal to the library.
add_library(thrustlut_table_io STATIC
  src/table_writer.cpp
  src/file_reader.cpp
  src/storage_checks.cpp
  src/table_loader.cpp
  src/v1_conversion.cpp
  src/isolated_reader.cpp)
add_library(thrustlut::table_io ALIAS thrustlut_table_io)
set_target_properties(thrustlut_table_io PROPERTIES EXPORT_NAME table_io OUTPUT_NAME thrustlut_table_io)
target_include_directories(thrustlut_table_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(thrustlut_table_io
  PUBLIC thrustlut_model
  PRIVATE hdf5::hdf5 $<BUILD_INTERFACE:thrustlut_warnings>)

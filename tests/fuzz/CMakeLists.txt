# libFuzzer targets (issue 11), built when THRUSTLUT_FUZZ=ON (clang). Each is
# tests/fuzz/fuzz_<target>.cpp, linked with -fsanitize=fuzzer on top of the project's sanitizers,
# and has a smoke test: a fixed-seed run over the committed corpus tests/fuzz/corpus/<target>/ that
# fails on any crash, leak, timeout or sanitizer report. New inputs of a smoke run go to a scratch
# folder in the build tree, never into the source tree (scripts/fuzz --merge adds them on request);
# so do its artifacts (crash-*, leak-*, slow-unit-*, ...: -artifact_prefix), and the run's current
# folder is that scratch folder too, for anything written relative to it.
set(THRUSTLUT_FUZZ_RUNS 4000 CACHE STRING "Executions per fuzz smoke test (after the corpus)")
# The HDF5 loader is slow (a file per input): fewer executions keep its smoke test at a few seconds.
set(THRUSTLUT_FUZZ_LOADER_RUNS 60 CACHE STRING "Executions of the table_loader fuzz smoke test")
set(_supp ${PROJECT_SOURCE_DIR}/tests/sanitizers)
set(_fuzz_env
    "ASAN_OPTIONS=halt_on_error=1:abort_on_error=1:detect_leaks=1:strict_string_checks=1:check_initialization_order=1"
    "UBSAN_OPTIONS=halt_on_error=1:abort_on_error=1:print_stacktrace=1:suppressions=${_supp}/ubsan.supp"
    "LSAN_OPTIONS=suppressions=${_supp}/lsan.supp:print_suppressions=0")

# thrustlut_add_fuzzer(TARGET LIBS ... [DICT file] [ASAN extra-options]): fuzz_<TARGET> and its
# ctest fuzz_smoke.<TARGET>.
function(thrustlut_add_fuzzer TARGET)
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "DICT;ASAN;RUNS;SOURCE;CORPUS" "LIBS;DEFINES;FLAGS")
  if(NOT ARG_RUNS)
    set(ARG_RUNS ${THRUSTLUT_FUZZ_RUNS})
  endif()
  set(exe fuzz_${TARGET})
  if(NOT ARG_CORPUS)
    set(ARG_CORPUS ${TARGET})
  endif()
  if(NOT ARG_SOURCE)
    set(ARG_SOURCE ${exe}.cpp)
  endif()
  add_executable(${exe} ${ARG_SOURCE})
  target_link_libraries(${exe} PRIVATE ${ARG_LIBS} thrustlut_warnings)
  target_compile_definitions(${exe} PRIVATE ${ARG_DEFINES})
  target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  set(scratch ${CMAKE_CURRENT_BINARY_DIR}/smoke/${TARGET})
  set(dict "")
  if(ARG_DICT)
    set(dict "-dict=${CMAKE_CURRENT_SOURCE_DIR}/${ARG_DICT}")
  endif()
  # sh: the scratch corpus folder must exist (libFuzzer writes new inputs to the first folder).
  add_test(NAME fuzz_smoke.${TARGET}
           COMMAND sh -c "rm -rf '${scratch}' && mkdir -p '${scratch}' && cd '${scratch}' && exec \"$0\" \"$@\""
                   $<TARGET_FILE:${exe}> -seed=1 -runs=${ARG_RUNS} -max_total_time=120 -timeout=20
                   -print_final_stats=1 ${dict} ${ARG_FLAGS} -artifact_prefix=${scratch}/
                   ${scratch} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${ARG_CORPUS})
  set(env ${_fuzz_env})
  if(ARG_ASAN)
    list(TRANSFORM env REPLACE "^ASAN_OPTIONS=(.*)" "ASAN_OPTIONS=\\1:${ARG_ASAN}")
  endif()
  set_tests_properties(fuzz_smoke.${TARGET} PROPERTIES ENVIRONMENT "${env}" TIMEOUT 300 LABELS fuzz)
endfunction()

thrustlut_add_fuzzer(layout LIBS thrustlut_model DICT layout.dict)
# The HDF5 library has no frame pointers: the slow unwinder gives the full stack of an allocation
# inside it, which the leak suppressions (tests/sanitizers/lsan.supp) match by function.
# HDF5 mallocs sizes read from the file and handles NULL as a read error (as with glibc):
# allocator_may_return_null, and libFuzzer's malloc limit raised to ASan's largest allocation, let
# it (scripts/fuzz explains). The isolated target's child is sent SIGABRT on a time-out:
# handle_abort makes ASan print where it was.
thrustlut_add_fuzzer(table_loader LIBS thrustlut_table_io thrustlut_runtime hdf5::hdf5
                     ASAN fast_unwind_on_malloc=0:allocator_may_return_null=1 FLAGS -malloc_limit_mb=1048576
                     RUNS ${THRUSTLUT_FUZZ_LOADER_RUNS})
thrustlut_add_fuzzer(table_loader_isolated SOURCE fuzz_table_loader.cpp CORPUS table_loader
                     DEFINES THRUSTLUT_FUZZ_ISOLATED LIBS thrustlut_table_io thrustlut_runtime hdf5::hdf5
                     ASAN fast_unwind_on_malloc=0:allocator_may_return_null=1:handle_abort=1
                     FLAGS -malloc_limit_mb=1048576 RUNS ${THRUSTLUT_FUZZ_LOADER_RUNS})
thrustlut_add_fuzzer(csv LIBS thrustlut_cli_csv DICT csv.dict)
thrustlut_add_fuzzer(table_view LIBS thrustlut_runtime)

# The leak suppressions' proof (tests/sanitizers/lsan.supp): a plain C program, no project code,
# reproduces each suppressed HDF5 leak on the regression input that shows it, with every HDF5
# identifier closed (it exits 3 without a leak report otherwise). Each test passes only when
# LeakSanitizer reports the suppressed function, so a suppression that stops being needed, or one
# whose leak turns out to be this project's, fails here. Its own environment: no suppressions, and
# no abort (scripts/test --sanitize exports abort_on_error=1, which would end it before the match).
add_executable(hdf5_leak_repro ${PROJECT_SOURCE_DIR}/tests/sanitizers/hdf5_leak_repro.c)
target_link_libraries(hdf5_leak_repro PRIVATE hdf5::hdf5)
foreach(_case "dataset-open;H5D__layout_oh_read" "object-type;H5O_protect")
  list(GET _case 0 _input)
  list(GET _case 1 _function)
  add_test(NAME hdf5_leak_repro.${_input}
           COMMAND hdf5_leak_repro ${CMAKE_CURRENT_SOURCE_DIR}/corpus/table_loader/regression-hdf5-leak-${_input}
                   ${PROJECT_SOURCE_DIR}/tests/sanitizers/table_datasets.txt)
  set_tests_properties(hdf5_leak_repro.${_input} PROPERTIES
                       ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:fast_unwind_on_malloc=0:abort_on_error=0;LSAN_OPTIONS=print_suppressions=0:abort_on_error=0;UBSAN_OPTIONS=abort_on_error=0"
                       PASS_REGULAR_EXPRESSION "every identifier closed; open identifiers: 0.*LeakSanitizer: detected memory leaks.*in ${_function}"
                       TIMEOUT 60 LABELS fuzz)
endforeach()

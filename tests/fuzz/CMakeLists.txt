# libFuzzer targets (issue 11), built when THRUSTLUT_FUZZ=ON (clang). Each is
# tests/fuzz/fuzz_<target>.cpp, linked with -fsanitize=fuzzer on top of the project's sanitizers,
# and has a smoke test: a fixed-seed run over the committed corpus tests/fuzz/corpus/<target>/ that
# fails on any crash, leak, timeout or sanitizer report. New inputs of a smoke run go to a scratch
# folder in the build tree, never into the source tree (scripts/fuzz --merge adds them on request).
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
  cmake_parse_arguments(PARSE_ARGV 1 ARG "" "DICT;ASAN;RUNS" "LIBS")
  if(NOT ARG_RUNS)
    set(ARG_RUNS ${THRUSTLUT_FUZZ_RUNS})
  endif()
  set(exe fuzz_${TARGET})
  add_executable(${exe} ${exe}.cpp)
  target_link_libraries(${exe} PRIVATE ${ARG_LIBS} thrustlut_warnings)
  target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  set(scratch ${CMAKE_CURRENT_BINARY_DIR}/smoke/${TARGET})
  set(dict "")
  if(ARG_DICT)
    set(dict "-dict=${CMAKE_CURRENT_SOURCE_DIR}/${ARG_DICT}")
  endif()
  # sh: the scratch corpus folder must exist (libFuzzer writes new inputs to the first folder).
  add_test(NAME fuzz_smoke.${TARGET}
           COMMAND sh -c "rm -rf '${scratch}' && mkdir -p '${scratch}' && exec \"$0\" \"$@\""
                   $<TARGET_FILE:${exe}> -seed=1 -runs=${ARG_RUNS} -max_total_time=120 -timeout=20
                   -print_final_stats=1 ${dict} -artifact_prefix=${scratch}/
                   ${scratch} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${TARGET})
  set(env ${_fuzz_env})
  if(ARG_ASAN)
    list(TRANSFORM env REPLACE "^ASAN_OPTIONS=(.*)" "ASAN_OPTIONS=\\1:${ARG_ASAN}")
  endif()
  set_tests_properties(fuzz_smoke.${TARGET} PROPERTIES ENVIRONMENT "${env}" TIMEOUT 300 LABELS fuzz)
endfunction()

thrustlut_add_fuzzer(layout LIBS thrustlut_model DICT layout.dict)
# The HDF5 library has no frame pointers: the slow unwinder gives the full stack of an allocation
# inside it, which the leak suppressions (tests/sanitizers/lsan.supp) match by function.
thrustlut_add_fuzzer(table_loader LIBS thrustlut_table_io thrustlut_runtime ASAN fast_unwind_on_malloc=0
                     RUNS ${THRUSTLUT_FUZZ_LOADER_RUNS})
thrustlut_add_fuzzer(csv LIBS thrustlut_cli_csv DICT csv.dict)
thrustlut_add_fuzzer(table_view LIBS thrustlut_runtime)

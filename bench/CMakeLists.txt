# Benchmarks: built with the rest of the tree, never run by the tests (see each folder's script).
add_subdirectory(continuum)
add_subdirectory(dem)
# libFuzzer targets: only in the clang build of bench/fuzz/run.sh.
option(GRANSEG_FUZZ "build the libFuzzer targets of bench/fuzz (clang, -fsanitize=fuzzer-no-link)" OFF)
if(GRANSEG_FUZZ)
  add_subdirectory(fuzz)
endif()

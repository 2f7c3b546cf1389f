# libFuzzer targets, one per parser of outside input (bench/fuzz/run.sh configures a clang build
# with GRANSEG_FUZZ=ON and -fsanitize=fuzzer-no-link,address,undefined for the whole tree).
foreach(parser case closure dump dem_h5 sweep_set)
  add_executable(fuzz_${parser} fuzz_target.cpp)
  target_compile_definitions(fuzz_${parser} PRIVATE GRANSEG_FUZZ_${parser} GRANSEG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_libraries(fuzz_${parser} PRIVATE granseg_calibration)
  target_link_options(fuzz_${parser} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(fuzz_make_dump make_dump.cpp)
target_link_libraries(fuzz_make_dump PRIVATE granseg_dem)

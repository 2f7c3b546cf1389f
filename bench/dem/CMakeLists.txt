# The DEM throughput driver of throughput.sh: settles a case, optionally exports the settled scene
# for LAMMPS, then times repeated chunks of shearing steps.
add_executable(bench_dem bench_dem.cpp)
target_link_libraries(bench_dem PRIVATE granseg_dem granseg_common)
set_target_properties(bench_dem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

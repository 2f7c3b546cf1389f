# The in-process timing driver of work_precision.py.
find_package(CLI11 REQUIRED)
add_executable(bench_continuum bench_continuum.cpp)
target_link_libraries(bench_continuum PRIVATE granseg_continuum granseg_common CLI11::CLI11)
set_target_properties(bench_continuum PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

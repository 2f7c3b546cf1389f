granseg_library(granseg_dem dem)
target_link_libraries(granseg_dem PUBLIC granseg_common OpenMP::OpenMP_CXX)
# The blocked pair kernel (pair_kernel.cpp) is vector code only if sqrt need not set errno and
# the selects of its branch-free contact law may evaluate both sides; neither changes a result.
target_compile_options(granseg_dem PRIVATE -fno-math-errno -fno-trapping-math)

# The engine's instruction set, one level above the rest where the machine runs it (see the
# top-level CMakeLists.txt: same numbers, more throughput). Later than the Release flags on the
# command line, so it wins.
if(CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT granseg_dem_march STREQUAL granseg_march)
  target_compile_options(granseg_dem PRIVATE -march=${granseg_dem_march})
endif()

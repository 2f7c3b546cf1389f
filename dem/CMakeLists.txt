granseg_library(granseg_dem dem)
target_link_libraries(granseg_dem PUBLIC granseg_common OpenMP::OpenMP_CXX)
# The blocked pair kernel (pair_kernel.cpp) is vector code only if sqrt need not set errno and
# the selects of its branch-free contact law may evaluate both sides; neither changes a result.
target_compile_options(granseg_dem PRIVATE -fno-math-errno -fno-trapping-math)

granseg_library(granseg_dem dem)
target_link_libraries(granseg_dem PUBLIC granseg_common OpenMP::OpenMP_CXX)

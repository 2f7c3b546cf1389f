granseg_library(granseg_continuum continuum)
target_link_libraries(granseg_continuum PUBLIC granseg_common
  SUNDIALS::cvodes SUNDIALS::nvecserial SUNDIALS::sunmatrixband SUNDIALS::sunlinsolband
  GSL::gsl Eigen3::Eigen OpenMP::OpenMP_CXX)

granseg_library(granseg_calibration calibration)
target_link_libraries(granseg_calibration PUBLIC granseg_continuum granseg_dem GSL::gsl Eigen3::Eigen)

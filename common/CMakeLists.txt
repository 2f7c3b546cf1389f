granseg_library(granseg_common common)
add_dependencies(granseg_common granseg_git_stamp)
target_include_directories(granseg_common PUBLIC ${HDF5_INCLUDE_DIRS} PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(granseg_common PRIVATE
  GRANSEG_VERSION="${PROJECT_VERSION}" GRANSEG_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} -march=${granseg_march}"
  GRANSEG_SUNDIALS_VERSION="${SUNDIALS_VERSION}")
target_link_libraries(granseg_common PUBLIC ${HDF5_LIBRARIES} nlohmann_json::nlohmann_json GSL::gsl Eigen3::Eigen OpenMP::OpenMP_CXX)

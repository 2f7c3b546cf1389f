cmake_minimum_required(VERSION 3.25)
project(granseg VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Size segregation in confined sheared granular flows: DEM, calibration, continuum")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -ffp-contract=off: identical results for the same seed and thread count across builds
# (no compiler-chosen fused multiply-adds); -fno-math-errno lets sqrt inline.
add_compile_options(-Wall -Wextra -Wpedantic -ffp-contract=off -fno-math-errno)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG -march=x86-64-v2")

find_package(SUNDIALS REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(GSL REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(GTest REQUIRED)

# Provenance: the git commit (with a dirty flag) is read at configure time and on every build.
add_custom_target(granseg_git_stamp
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/git_stamp.hpp
          -P ${CMAKE_SOURCE_DIR}/scripts/git_stamp.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/git_stamp.hpp)

# Each library collects its own sources, so adding a file needs no edit here.
function(granseg_library name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT srcs)  # a library folder still being written: keep the tree configurable
    set(srcs ${CMAKE_BINARY_DIR}/generated/empty_${name}.cpp)
    file(WRITE ${srcs} "// ${dir}/ has no sources yet\n")
  endif()
  add_library(${name} STATIC ${srcs})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR})
endfunction()

add_subdirectory(common)
add_subdirectory(continuum)
add_subdirectory(dem)
add_subdirectory(calibration)
add_subdirectory(app)
# Benchmark drivers (bench/<stage>/), never run by the tests.
if(EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

enable_testing()
add_subdirectory(tests)

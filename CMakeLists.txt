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
# Instruction set: x86-64-v3 (AVX2, three-operand VEX code: about 15 % fewer instructions in the
# DEM pair loop) when the build machine runs it, else x86-64-v2. With -ffp-contract=off both give
# the same numbers. GRANSEG_MARCH overrides the choice (e.g. -DGRANSEG_MARCH=x86-64-v2 for a
# binary that must run on older machines than the one that builds it).
set(GRANSEG_MARCH "" CACHE STRING "-march value for Release builds (empty: x86-64-v3 if this machine runs it)")
if(GRANSEG_MARCH STREQUAL "")
  include(CheckCXXSourceRuns)
  set(CMAKE_REQUIRED_FLAGS "-march=x86-64-v3")
  check_cxx_source_runs("int main() { return __builtin_cpu_supports(\"avx2\") && __builtin_cpu_supports(\"fma\") ? 0 : 1; }"
                        GRANSEG_HOST_RUNS_X86_64_V3)
  # The DEM library alone goes one level higher, to x86-64-v4 (AVX-512), where the machine runs
  # it: about 6-10 % more DEM throughput on the AMD EPYC hosts here, and the same numbers as v3
  # (checked bit for bit on a DEM run; the engine has no vector reductions). The rest stays on
  # v3: Eigen's reductions in calibration/ and continuum/ sum in a packet-width order, so v4
  # would change their last bits.
  set(CMAKE_REQUIRED_FLAGS "-march=x86-64-v4")
  check_cxx_source_runs("int main() { return __builtin_cpu_supports(\"avx512f\") && __builtin_cpu_supports(\"avx512bw\") &&
                                      __builtin_cpu_supports(\"avx512cd\") && __builtin_cpu_supports(\"avx512dq\") &&
                                      __builtin_cpu_supports(\"avx512vl\") ? 0 : 1; }"
                        GRANSEG_HOST_RUNS_X86_64_V4)
  unset(CMAKE_REQUIRED_FLAGS)
  set(granseg_march x86-64-v2)
  if(GRANSEG_HOST_RUNS_X86_64_V3)
    set(granseg_march x86-64-v3)
  endif()
  set(granseg_dem_march ${granseg_march})
  if(GRANSEG_HOST_RUNS_X86_64_V3 AND GRANSEG_HOST_RUNS_X86_64_V4)
    set(granseg_dem_march x86-64-v4)
  endif()
else()
  set(granseg_march ${GRANSEG_MARCH})
  set(granseg_dem_march ${GRANSEG_MARCH})
endif()
message(STATUS "granseg: Release builds use -march=${granseg_march} (the DEM library -march=${granseg_dem_march})")
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG -march=${granseg_march}")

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

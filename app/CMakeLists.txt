file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(granseg ${app_srcs})
target_link_libraries(granseg PRIVATE granseg_calibration granseg_continuum granseg_dem granseg_common CLI11::CLI11)
set_target_properties(granseg PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# Where the plot scripts are when the binary runs away from its build folder (app/cli_paths.cpp).
target_compile_definitions(granseg PRIVATE GRANSEG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

include(GoogleTest)
# One test program per library; tests/<lib>/ mirrors <lib>/.
foreach(lib common continuum dem calibration)
  file(GLOB test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/*.cpp)
  if(test_srcs)
    add_executable(test_${lib} ${test_srcs})
    target_link_libraries(test_${lib} PRIVATE granseg_${lib} GTest::gtest_main)
    target_compile_definitions(test_${lib} PRIVATE
      GRANSEG_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GRANSEG_BINARY="$<TARGET_FILE:granseg>")
    add_dependencies(test_${lib} granseg)
    gtest_discover_tests(test_${lib} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endif()
endforeach()

# app/ is an executable; its one helper (app/cli_paths.cpp) is compiled into its own test program.
file(GLOB app_test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
add_executable(test_app ${app_test_srcs} ${CMAKE_SOURCE_DIR}/app/cli_paths.cpp)
target_link_libraries(test_app PRIVATE granseg_common GTest::gtest_main)
target_compile_definitions(test_app PRIVATE GRANSEG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(test_app DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

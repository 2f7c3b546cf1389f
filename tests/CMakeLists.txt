include(GoogleTest)
# Every test program is built by one target, granseg_tests (with the granseg command the tests run),
# so that a build of "the tests" (scripts/sanitize.sh) cannot leave a new program out. Register a
# test program only through granseg_test_program: one registered with gtest_discover_tests
# directly is not part of granseg_tests and shows in ctest as <program>_NOT_BUILT, which
# scripts/sanitize.sh rejects.
add_custom_target(granseg_tests)
add_dependencies(granseg_tests granseg)
function(granseg_test_program target)
  add_dependencies(granseg_tests ${target})
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

# One test program per library; tests/<lib>/ mirrors <lib>/.
foreach(lib common continuum dem calibration)
  file(GLOB test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/*.cpp)
  if(test_srcs)
    add_executable(test_${lib} ${test_srcs})
    target_link_libraries(test_${lib} PRIVATE granseg_${lib} GTest::gtest_main)
    target_compile_definitions(test_${lib} PRIVATE
      GRANSEG_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GRANSEG_BINARY="$<TARGET_FILE:granseg>")
    add_dependencies(test_${lib} granseg)
    granseg_test_program(test_${lib})
  endif()
endforeach()

# app/ is an executable; its one helper (app/cli_paths.cpp) is compiled into its own test program.
file(GLOB app_test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
add_executable(test_app ${app_test_srcs} ${CMAKE_SOURCE_DIR}/app/cli_paths.cpp)
target_link_libraries(test_app PRIVATE granseg_common GTest::gtest_main)
target_compile_definitions(test_app PRIVATE GRANSEG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
granseg_test_program(test_app)

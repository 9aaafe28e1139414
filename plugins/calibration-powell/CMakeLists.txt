# The algorithm is a static library so that its unit tests need no plugin loading.
add_library(calibration-powell-core STATIC
  mean_deviation.cpp
  powell_calibration.cpp
  powell_minimiser.cpp)
target_include_directories(calibration-powell-core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(calibration-powell-core PUBLIC seamtrack::sdk)
set_target_properties(calibration-powell-core PROPERTIES CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

seamtrack_add_plugin(calibration-powell SOURCES calibration_powell.cpp)
target_link_libraries(calibration-powell PRIVATE calibration-powell-core)

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(calibration_powell_tests
    line_search_test.cpp
    powell_calibration_test.cpp
    powell_minimiser_test.cpp)
  target_link_libraries(calibration_powell_tests PRIVATE calibration-powell-core
    calibration-test-table GTest::gtest_main)
  gtest_discover_tests(calibration_powell_tests DISCOVERY_TIMEOUT 60)
endif()

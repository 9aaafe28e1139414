# The algorithm is a static library so that its unit tests need no plugin loading.
find_package(Ceres REQUIRED)
add_library(calibration-lm-core STATIC
  least_squares.cpp
  lm_calibration.cpp
  observability.cpp
)
target_include_directories(calibration-lm-core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(calibration-lm-core PUBLIC seamtrack::sdk Ceres::ceres)
set_target_properties(calibration-lm-core PROPERTIES CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

seamtrack_add_plugin(calibration-lm SOURCES calibration_lm.cpp)
target_link_libraries(calibration-lm PRIVATE calibration-lm-core)
# Ceres brings glog and gflags, whose static registries are not freed when they are unloaded
# (LeakSanitizer reports them after every `seamtrack plugins`): once loaded, this plugin stays
# loaded (dlclose keeps it, and with it those libraries).
target_link_options(calibration-lm PRIVATE "LINKER:-z,nodelete")

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(calibration_lm_tests lm_calibration_test.cpp observability_test.cpp
    least_squares_test.cpp)
  target_link_libraries(calibration_lm_tests PRIVATE calibration-lm-core calibration-test-table
    GTest::gtest_main)
  gtest_discover_tests(calibration_lm_tests DISCOVERY_TIMEOUT 60)
endif()

# Weld paths and real-time seam tracking: the reference path with its frames, path teaching from a
# pre-scan, the look-ahead buffer indexed by travelled distance and the tracker that turns it into
# limited, filtered corrections. Pure code (no threads, no clock of its own): a static library for
# the seamtrack program and the tracking benchmark; not part of the SDK.
add_library(seamtrack-tracking STATIC src/path.cpp src/tracker.cpp)
add_library(seamtrack::tracking ALIAS seamtrack-tracking)
target_include_directories(seamtrack-tracking PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(seamtrack-tracking
  PUBLIC seamtrack::sdk
  PRIVATE nlohmann_json::nlohmann_json)
set_target_properties(seamtrack-tracking PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(tracking_tests tests/path_test.cpp tests/tracker_test.cpp)
  target_link_libraries(tracking_tests PRIVATE seamtrack-tracking GTest::gtest_main)
  gtest_discover_tests(tracking_tests DISCOVERY_TIMEOUT 60)
endif()

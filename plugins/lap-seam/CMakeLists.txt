# The lap-joint detection is a static library so that its tests (and the tracking bench) need no
# plugin loading.
add_library(lap-seam-core STATIC lap_seam_detector.cpp)
target_include_directories(lap-seam-core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lap-seam-core PUBLIC profile-features PRIVATE fmt::fmt)
set_target_properties(lap-seam-core PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

seamtrack_add_plugin(lap-seam SOURCES lap_seam.cpp)
target_link_libraries(lap-seam PRIVATE lap-seam-core)
target_link_options(lap-seam PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map")

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(lap_seam_tests lap_seam_detector_test.cpp)
  target_link_libraries(lap_seam_tests PRIVATE lap-seam-core line-extraction seamtrack-virtual
    GTest::gtest_main)
  gtest_discover_tests(lap_seam_tests DISCOVERY_TIMEOUT 60)
endif()

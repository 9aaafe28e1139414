# The profile-feature core (segments, steps, corners): a static library the seam detectors link
# (lap-seam, and the v-groove detector after it).
add_library(profile-features STATIC profile_features.cpp)
target_include_directories(profile-features PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(profile-features PUBLIC Eigen3::Eigen)
set_target_properties(profile-features PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(profile_features_tests profile_features_test.cpp)
  target_link_libraries(profile_features_tests PRIVATE profile-features GTest::gtest_main)
  gtest_discover_tests(profile_features_tests DISCOVERY_TIMEOUT 60)
endif()

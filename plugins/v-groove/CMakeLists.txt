# The V-groove detection is a static library so that its tests (and the weld job) need no plugin
# loading.
add_library(v-groove-core STATIC v_groove_detector.cpp)
target_include_directories(v-groove-core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(v-groove-core PUBLIC profile-features PRIVATE fmt::fmt)
set_target_properties(v-groove-core PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

seamtrack_add_plugin(v-groove SOURCES v_groove.cpp)
target_link_libraries(v-groove PRIVATE v-groove-core)
target_link_options(v-groove PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map")

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(v_groove_tests v_groove_detector_test.cpp)
  # The planner too: the plan from measured grooves against the plan from the exact ones.
  target_link_libraries(v_groove_tests PRIVATE v-groove-core multilayer-fill-core line-extraction
    seamtrack-virtual GTest::gtest_main)
  gtest_discover_tests(v_groove_tests DISCOVERY_TIMEOUT 60)
endif()

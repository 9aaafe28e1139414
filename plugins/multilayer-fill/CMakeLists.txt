# The planner is a static library so that its unit tests (and the weld job) need no plugin loading.
add_library(multilayer-fill-core STATIC layer_planner.cpp)
target_include_directories(multilayer-fill-core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(multilayer-fill-core PUBLIC seamtrack::sdk PRIVATE fmt::fmt)
set_target_properties(multilayer-fill-core PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

seamtrack_add_plugin(multilayer-fill SOURCES multilayer_fill.cpp)
target_link_libraries(multilayer-fill PRIVATE multilayer-fill-core)
target_link_options(multilayer-fill PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map")

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(multilayer_fill_tests layer_planner_test.cpp)
  target_link_libraries(multilayer_fill_tests PRIVATE multilayer-fill-core GTest::gtest_main)
  gtest_discover_tests(multilayer_fill_tests DISCOVERY_TIMEOUT 60)
endif()

# Laser-line extraction: a library for the profilometer plugins (not a plugin itself).
add_library(line-extraction STATIC line_extraction.cpp)
target_include_directories(line-extraction PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(line-extraction PUBLIC seamtrack::sdk)
set_target_properties(line-extraction PROPERTIES CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(line_extraction_tests line_extraction_test.cpp)
  target_link_libraries(line_extraction_tests PRIVATE line-extraction GTest::gtest_main)
  gtest_discover_tests(line_extraction_tests DISCOVERY_TIMEOUT 60)
endif()

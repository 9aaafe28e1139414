# Laser-line extraction: a library for the profilometer plugins (not a plugin itself).
add_library(line-extraction STATIC line_extraction.cpp column_maxima.cpp stripe_lanes.cpp
  column_scan.cpp)
target_include_directories(line-extraction PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(line-extraction PUBLIC seamtrack::sdk)
# simd.hpp: vectors passed by value to always-inlined helpers; GCC's ABI notes do not apply.
target_compile_options(line-extraction PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-psabi>)
set_target_properties(line-extraction PROPERTIES CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

# The benchmark core behind `seamtrack bench extraction`: ours against a memory floor and OpenCV.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_library(line-extraction-bench STATIC extraction_bench.cpp)
target_link_libraries(line-extraction-bench PUBLIC line-extraction
  PRIVATE opencv_core opencv_imgproc Threads::Threads)
set_target_properties(line-extraction-bench PROPERTIES CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(line_extraction_tests line_extraction_test.cpp extraction_bench_test.cpp)
  target_link_libraries(line_extraction_tests PRIVATE line-extraction-bench GTest::gtest_main)
  gtest_discover_tests(line_extraction_tests DISCOVERY_TIMEOUT 60)
endif()

# The calibration report writer: report.html with the paper's Fig. 5 statistics, the deviation
# histograms and the deviations per pose as PNGs. A static library for the seamtrack command; not
# part of the SDK.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

add_library(seamtrack-report STATIC calibration_report.cpp validation_plot.cpp)
add_library(seamtrack::report ALIAS seamtrack-report)
target_include_directories(seamtrack-report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(seamtrack-report
  PUBLIC seamtrack::sdk Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt opencv_core opencv_imgproc opencv_imgcodecs)

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(report_tests calibration_report_test.cpp)
  target_link_libraries(report_tests PRIVATE seamtrack-report opencv_core opencv_imgcodecs
    GTest::gtest_main)
  gtest_discover_tests(report_tests DISCOVERY_TIMEOUT 60)
endif()

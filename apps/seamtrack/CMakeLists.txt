add_subdirectory(report)
add_executable(seamtrack
  main.cpp
  output.cpp
  calibration_job.cpp
  calibration_plan.cpp
  command_bench.cpp
  command_calibrate.cpp
  command_check.cpp
  command_history.cpp
  command_demo.cpp
  command_plugins.cpp
  command_scan.cpp
  command_validate.cpp
  command_track.cpp
  command_weld.cpp
  seam_job.cpp
  weld_job.cpp
  weld_inspection.cpp
  weld_report.cpp
  lap_validation.cpp
  scan_job.cpp
  cell_session.cpp
  point_cloud.cpp
  scanner.cpp
  tracking_bench.cpp
  svg_chart.cpp
  virtual_controller.cpp
  manifest_report.hpp)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
target_link_libraries(seamtrack PRIVATE seamtrack_host seamtrack-virtual line-extraction-bench
  yrc-emulator yaskawa-hses-bench
  seamtrack-history seamtrack::report seamtrack::tracking
  CLI11::CLI11 nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
target_compile_definitions(seamtrack PRIVATE
  SEAMTRACK_SOURCE_CELLS_DIR="${PROJECT_SOURCE_DIR}/examples/cells"
  SEAMTRACK_INSTALL_CELLS_DIR="${CMAKE_INSTALL_DATADIR}/seamtrack/cells")
install(TARGETS seamtrack RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(weld_inspection_tests weld_inspection.cpp weld_inspection_test.cpp)
  target_link_libraries(weld_inspection_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
  gtest_discover_tests(weld_inspection_tests DISCOVERY_TIMEOUT 60)
  add_executable(calibration_plan_tests calibration_plan.cpp calibration_plan_test.cpp)
  target_include_directories(calibration_plan_tests PRIVATE ${PROJECT_SOURCE_DIR}/framework/include)
  target_link_libraries(calibration_plan_tests PRIVATE Eigen3::Eigen fmt::fmt GTest::gtest_main)
  gtest_discover_tests(calibration_plan_tests DISCOVERY_TIMEOUT 60)
endif()

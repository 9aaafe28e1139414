# The detection itself is a static library so that its tests need no plugin loading.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_library(cone-plate-core STATIC cone_detector.cpp)
target_include_directories(cone-plate-core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cone-plate-core PUBLIC seamtrack::sdk seamtrack-world
  PRIVATE opencv_core opencv_imgproc)
set_target_properties(cone-plate-core PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# Its loops run over a million points per scan: at -O3 (after the build type's -O2, so it wins)
# the calibration's processing is about 5 % faster, with the same calibration (DEV and hold-out to
# the last digit on seed 7; docs/calibration.md, session 12).
target_compile_options(cone-plate-core PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3>)

seamtrack_add_plugin(cone-plate SOURCES cone_plate.cpp)
target_link_libraries(cone-plate PRIVATE cone-plate-core)

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(cone_plate_tests cone_detector_test.cpp)
  target_link_libraries(cone_plate_tests PRIVATE cone-plate-core seamtrack-virtual
    GTest::gtest_main)
  gtest_discover_tests(cone_plate_tests DISCOVERY_TIMEOUT 60)
endif()
# Only the descriptor is exported (the linker otherwise adds _edata, _end and __bss_start here).
target_link_options(cone-plate PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map")

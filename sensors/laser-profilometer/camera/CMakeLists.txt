# laser-profilometer-camera: the GenICam camera through Aravis 0.8, and the in-process fake GigE
# Vision camera the virtual cell and the tests use (README.md).
find_package(PkgConfig REQUIRED)
# aravis-0.8.pc has `Requires.private: libusb-1.0`: libusb-1.0-0-dev must be installed too.
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)

add_library(laser-profilometer-camera STATIC camera.cpp aravis_camera.cpp fake_camera.cpp)
target_include_directories(laser-profilometer-camera PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(laser-profilometer-camera PUBLIC seamtrack::sdk seamtrack::gpio
                      PRIVATE PkgConfig::ARAVIS)
set_target_properties(laser-profilometer-camera PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(camera_tests tests/camera_test.cpp tests/aravis_camera_test.cpp)
  target_link_libraries(camera_tests PRIVATE laser-profilometer-camera GTest::gtest_main)
  # One fake camera per host at a time (the GVCP port): the tests never run in parallel.
  gtest_discover_tests(camera_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES RESOURCE_LOCK aravis_fake_camera TIMEOUT 120)
endif()

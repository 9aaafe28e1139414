# The laser profilometer (issue 6; design: docs/profilometer.md): the head over CAN (head/), the
# GenICam camera through Aravis (camera/), and the plugin that composes them with the GPIO trigger.
add_subdirectory(head)
add_subdirectory(camera)

# The plugin: camera, head and trigger composed from the manifest; on the virtual cell, the fake
# camera, the simulated head and the simulated trigger line.
seamtrack_add_plugin(laser-profilometer SOURCES laser_profilometer.cpp exposure_queue.cpp)
target_link_libraries(laser-profilometer PRIVATE laser-profilometer-camera laser-head-client
                      laser-head-emulator seamtrack::can seamtrack::gpio line-extraction
                      seamtrack-virtual)
# Aravis brings GLib, whose type system and thread pools are not torn down when unloaded: once
# loaded, this plugin stays loaded (as calibration-lm does for glog), so that LeakSanitizer does not
# report GLib's registries after every `seamtrack plugins`.
target_link_options(laser-profilometer PRIVATE "LINKER:-z,nodelete")

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  # The exposure bookkeeping alone, on made-up frames.
  add_executable(exposure_queue_tests tests/exposure_queue_test.cpp exposure_queue.cpp)
  target_include_directories(exposure_queue_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(exposure_queue_tests PRIVATE seamtrack::sdk GTest::gtest_main)
  gtest_discover_tests(exposure_queue_tests DISCOVERY_TIMEOUT 60)

  add_executable(laser_profilometer_tests tests/laser_profilometer_test.cpp)
  target_link_libraries(laser_profilometer_tests PRIVATE seamtrack_host yaml-cpp GTest::gtest_main)
  target_compile_definitions(laser_profilometer_tests PRIVATE
    LASER_PROFILOMETER_PLUGIN="$<TARGET_FILE:laser-profilometer>")
  add_dependencies(laser_profilometer_tests laser-profilometer)
  # One fake camera per host at a time (its GVCP port).
  gtest_discover_tests(laser_profilometer_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES RESOURCE_LOCK aravis_fake_camera TIMEOUT 60)
endif()

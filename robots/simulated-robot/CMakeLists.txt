# The motion model is a static library so that its unit tests need no plugin loading.
add_library(simulated-robot-core STATIC simulated_arm.cpp simulated_axis.cpp)
target_include_directories(simulated-robot-core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(simulated-robot-core PUBLIC seamtrack::sdk)
set_target_properties(simulated-robot-core PROPERTIES CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

seamtrack_add_plugin(simulated-robot SOURCES simulated_robot.cpp)
target_link_libraries(simulated-robot PRIVATE simulated-robot-core seamtrack-virtual)

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(simulated_robot_tests simulated_arm_test.cpp simulated_axis_test.cpp)
  target_link_libraries(simulated_robot_tests PRIVATE simulated-robot-core GTest::gtest_main)
  gtest_discover_tests(simulated_robot_tests DISCOVERY_TIMEOUT 60)
endif()

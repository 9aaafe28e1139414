# The HSES protocol codec: pure functions, shared by the robot link and the controller emulator.
add_library(yaskawa-hses-codec STATIC
  hses_codes.cpp
  hses_datagram.cpp
  hses_messages.cpp
  hses_move.cpp
  hses_plural.cpp
  hses_position.cpp)
target_include_directories(yaskawa-hses-codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(yaskawa-hses-codec PUBLIC seamtrack::sdk)
set_target_properties(yaskawa-hses-codec PROPERTIES CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

# The client: UDP on CLOCK_MONOTONIC deadlines, one request outstanding, replies matched.
add_library(yaskawa-hses-client STATIC hses_client.cpp udp_socket.cpp)
target_include_directories(yaskawa-hses-client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(yaskawa-hses-client PUBLIC yaskawa-hses-codec)
set_target_properties(yaskawa-hses-client PROPERTIES CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON POSITION_INDEPENDENT_CODE ON)

# The controller emulator (yrc-sim and the tests): HSES state model over UDP, driving an arm.
add_library(yrc-emulator STATIC
  controller_emulator.cpp
  controller_state.cpp
  emulated_arm.cpp
  emulator_options.cpp)
target_include_directories(yrc-emulator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(yrc-emulator PUBLIC yaskawa-hses-client simulated-robot-core Threads::Threads)
set_target_properties(yrc-emulator PROPERTIES CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(hses_codec_tests hses_codec_test.cpp)
  target_link_libraries(hses_codec_tests PRIVATE yaskawa-hses-codec GTest::gtest_main)
  gtest_discover_tests(hses_codec_tests DISCOVERY_TIMEOUT 60)
  add_executable(hses_client_tests hses_client_test.cpp)
  target_link_libraries(hses_client_tests PRIVATE yaskawa-hses-client GTest::gtest_main)
  gtest_discover_tests(hses_client_tests DISCOVERY_TIMEOUT 60)
  add_executable(controller_emulator_tests controller_emulator_test.cpp)
  target_link_libraries(controller_emulator_tests PRIVATE yrc-emulator GTest::gtest_main)
  gtest_discover_tests(controller_emulator_tests DISCOVERY_TIMEOUT 60)
endif()

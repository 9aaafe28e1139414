# laser_head_tests: the codec against CiA 301 byte layouts, and the client against the emulator
# end to end over an in-memory bus, on a stepped clock; tshark decodes the conversation.
add_executable(laser_head_tests canopen_test.cpp head_emulator_test.cpp
  head_client_test.cpp head_socketpair_test.cpp wireshark_test.cpp)
target_link_libraries(laser_head_tests PRIVATE laser-head-emulator laser-head-client GTest::gtest_main)
gtest_discover_tests(laser_head_tests DISCOVERY_TIMEOUT 60)
target_compile_definitions(laser_head_tests PRIVATE
  SEAMTRACK_LASER_HEAD_README="${CMAKE_CURRENT_SOURCE_DIR}/../README.md")

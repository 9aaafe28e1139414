# Unit tests of the SDK and the framework, next to their code.
add_executable(framework_tests
  error_test.cpp
  options_test.cpp
  params_test.cpp
  pose_test.cpp
  text_test.cpp)
target_link_libraries(framework_tests PRIVATE seamtrack_host GTest::gtest_main)
gtest_discover_tests(framework_tests DISCOVERY_TIMEOUT 60)

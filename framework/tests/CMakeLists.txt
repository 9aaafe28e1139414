# Unit tests of the SDK and the framework, next to their code.
add_executable(framework_tests
  calibration_test.cpp
  cone_calibration_test.cpp
  elf_reader_test.cpp
  error_test.cpp
  options_test.cpp
  model_test.cpp
  params_test.cpp
  pose_buffer_test.cpp
  pose_test.cpp
  text_test.cpp)
target_link_libraries(framework_tests PRIVATE seamtrack_host GTest::gtest_main)
target_compile_definitions(framework_tests PRIVATE
  SEAMTRACK_FRAMEWORK_LIBRARY="$<TARGET_FILE:seamtrack_framework>"
  SEAMTRACK_SIMULATED_ROBOT_PLUGIN="$<TARGET_FILE:simulated-robot>")
add_dependencies(framework_tests simulated-robot)
gtest_discover_tests(framework_tests DISCOVERY_TIMEOUT 60)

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

# `seamtrack bench hses`: the client against the emulator, beside a bare UDP echo.
add_library(yaskawa-hses-bench STATIC hses_bench.cpp)
target_include_directories(yaskawa-hses-bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(yaskawa-hses-bench PUBLIC yrc-emulator)

# The robot link.
seamtrack_add_plugin(yaskawa-hses SOURCES yaskawa_hses.cpp)
target_link_libraries(yaskawa-hses PRIVATE yaskawa-hses-client seamtrack-virtual)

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
  add_executable(yaskawa_hses_tests yaskawa_hses_test.cpp)
  target_link_libraries(yaskawa_hses_tests PRIVATE yrc-emulator seamtrack_host GTest::gtest_main)
  target_compile_definitions(yaskawa_hses_tests PRIVATE
    SEAMTRACK_YASKAWA_PLUGIN="$<TARGET_FILE:yaskawa-hses>")
  add_dependencies(yaskawa_hses_tests yaskawa-hses)
  gtest_discover_tests(yaskawa_hses_tests DISCOVERY_TIMEOUT 60)
endif()

# The decoders' libFuzzer target. libFuzzer comes with clang, so it is built with clang apart
# from the main toolchain (against the same SDK library); `ctest -R hses.fuzz` runs it for a
# bounded time. Without clang the test is not defined and the README says so. Not in the
# sanitizer build: its SDK library carries GCC's ASan runtime, which cannot meet clang's.
find_program(SEAMTRACK_CLANGXX NAMES clang++ clang++-14)
if(SEAMTRACK_CLANGXX AND SEAMTRACK_BUILD_TESTS AND BUILD_TESTING AND NOT SEAMTRACK_SANITIZE)
  set(fuzz_sources fuzz/hses_fuzz.cpp hses_codes.cpp hses_datagram.cpp hses_messages.cpp
      hses_move.cpp hses_plural.cpp hses_position.cpp)
  list(TRANSFORM fuzz_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
  set(fuzz_binary ${CMAKE_BINARY_DIR}/bin/hses_fuzz)
  set(eigen_dirs "$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>")
  add_custom_command(OUTPUT ${fuzz_binary}
    COMMAND ${SEAMTRACK_CLANGXX} -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined
            -fno-sanitize-recover=undefined -DEIGEN_MALLOC_ALREADY_ALIGNED=1
            -I${CMAKE_CURRENT_SOURCE_DIR} -I${PROJECT_SOURCE_DIR}/framework/include
            -I${PROJECT_BINARY_DIR}/generated/include "-isystem$<JOIN:${eigen_dirs},;-isystem>"
            ${fuzz_sources} $<TARGET_FILE:seamtrack_framework> -lfmt
            -Wl,-rpath,$<TARGET_FILE_DIR:seamtrack_framework> -o ${fuzz_binary}
    DEPENDS ${fuzz_sources} seamtrack_framework
    COMMAND_EXPAND_LISTS
    COMMENT "Building the HSES fuzzer with clang")
  add_custom_target(hses_fuzz ALL DEPENDS ${fuzz_binary})
  add_test(NAME hses.fuzz
           COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
                   ${fuzz_binary} -max_total_time=60 -seed=1 -rss_limit_mb=2048 -print_final_stats=1)
  set_tests_properties(hses.fuzz PROPERTIES LABELS slow TIMEOUT 180)
endif()

# Integration, end-to-end and plugin-boundary tests.
add_subdirectory(fixtures/plugins)

add_executable(integration_tests
  integration/cli_test.cpp
  integration/detector_pool_test.cpp
  integration/instance_test.cpp
  integration/manifest_test.cpp
  integration/plugin_host_test.cpp
  integration/virtual_robot_test.cpp)
target_include_directories(integration_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(integration_tests PRIVATE seamtrack_host seamtrack-virtual
  nlohmann_json::nlohmann_json
  GTest::gtest_main ${CMAKE_DL_LIBS})
target_compile_definitions(integration_tests PRIVATE
  SEAMTRACK_FIXTURE_PLUGIN_DIR="${FIXTURE_PLUGIN_DIR}"
  SEAMTRACK_PLUGIN_OUTPUT_DIR="${SEAMTRACK_PLUGIN_OUTPUT_DIR}"
  SEAMTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SEAMTRACK_PROGRAM="$<TARGET_FILE:seamtrack>")
get_property(fixtures GLOBAL PROPERTY SEAMTRACK_FIXTURE_PLUGINS)
get_property(plugins GLOBAL PROPERTY SEAMTRACK_PLUGINS)
add_dependencies(integration_tests seamtrack ${fixtures} ${plugins})
gtest_discover_tests(integration_tests DISCOVERY_TIMEOUT 60)

# `seamtrack scan` and `seamtrack weld` (the multilayer pipe job, some 20 s a run, and the demo) end
# to end on the virtual cell: seconds to a minute per test, so labelled slow.
foreach(suite scan weld)
  add_executable(${suite}_tests integration/${suite}_test.cpp)
  target_include_directories(${suite}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${suite}_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(${suite}_tests PRIVATE
    SEAMTRACK_FIXTURE_PLUGIN_DIR="${FIXTURE_PLUGIN_DIR}"
    SEAMTRACK_PLUGIN_OUTPUT_DIR="${SEAMTRACK_PLUGIN_OUTPUT_DIR}"
    SEAMTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SEAMTRACK_PROGRAM="$<TARGET_FILE:seamtrack>")
  add_dependencies(${suite}_tests seamtrack ${plugins})
endforeach()
gtest_discover_tests(scan_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS slow TIMEOUT 600)
# The demo's emulated controller listens on 127.0.0.1:10040.
gtest_discover_tests(weld_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS slow TIMEOUT 900 RESOURCE_LOCK hses_port_10040)

# `seamtrack calibrate` end to end on the virtual cell: half a minute or more per test, so every
# suite that solves a whole calibration is labelled slow (the quick loop keeps the Solve.* unit tests).
foreach(suite calibrate calibrate_slow profilometer_cell)
  add_executable(${suite}_tests integration/${suite}_test.cpp)
  target_include_directories(${suite}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/integration
    ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${suite}_tests PRIVATE seamtrack-world nlohmann_json::nlohmann_json
    GTest::gtest_main)
  target_compile_definitions(${suite}_tests PRIVATE
    SEAMTRACK_FIXTURE_PLUGIN_DIR="${FIXTURE_PLUGIN_DIR}"
    SEAMTRACK_PLUGIN_OUTPUT_DIR="${SEAMTRACK_PLUGIN_OUTPUT_DIR}"
    SEAMTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SEAMTRACK_PROGRAM="$<TARGET_FILE:seamtrack>")
  add_dependencies(${suite}_tests seamtrack ${plugins})
endforeach()
gtest_discover_tests(calibrate_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS slow TIMEOUT 900)
gtest_discover_tests(calibrate_slow_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS slow TIMEOUT 1800)
# The laser-profilometer plugin on the virtual cell: one fake GigE Vision camera at a time.
gtest_discover_tests(profilometer_cell_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS slow TIMEOUT 1800 RESOURCE_LOCK aravis_fake_camera)

# yrc-sim answers a client that shares no code with ours: tests/yaskawa/hses_peer.py, written in
# Python from the HSES tables, reads status and position and writes and reads back P005; once
# with no reply delay and once with a real controller's 15-20 ms.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  foreach(variant IN ITEMS no_delay real_delay)
    set(delay_args "")
    if(variant STREQUAL "no_delay")
      set(delay_args --delay-ms 0)
    endif()
    add_test(NAME yaskawa.hses_peer_against_yrc_sim.${variant}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/yaskawa/run_against_yrc_sim.py
                     $<TARGET_FILE:yrc-sim> ${delay_args} -- ${Python3_EXECUTABLE}
                     ${CMAKE_CURRENT_SOURCE_DIR}/yaskawa/hses_peer.py 127.0.0.1 {port})
    set_tests_properties(yaskawa.hses_peer_against_yrc_sim.${variant} PROPERTIES TIMEOUT 60)
  endforeach()
  # The conformance kit on the Yaskawa link needs a controller to activate against.
  add_test(NAME conformance.yaskawa-hses
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/yaskawa/run_against_yrc_sim.py
                   $<TARGET_FILE:yrc-sim> --delay-ms 0 -- $<TARGET_FILE:seamtrack> plugins
                   --check $<TARGET_FILE:yaskawa-hses> --params {params})
  set_tests_properties(conformance.yaskawa-hses PROPERTIES TIMEOUT 120)
else()
  message(STATUS "Python 3 not found: the HSES peer test against yrc-sim is not registered")
endif()

# The conformance kit on every plugin the project builds, and on the good fixtures.
set(plain_plugins ${plugins})
list(REMOVE_ITEM plain_plugins cone-plate)    # needs its required `plate`
list(REMOVE_ITEM plain_plugins yaskawa-hses)  # needs a controller: run against yrc-sim above
foreach(plugin ${plain_plugins} fixture-robot fixture-sensor fixture-optimiser)
  add_test(NAME conformance.${plugin}
           COMMAND seamtrack plugins --check $<TARGET_FILE:${plugin}>)
endforeach()
# The fake GigE Vision camera holds the GVCP port: one at a time.
set_tests_properties(conformance.laser-profilometer PROPERTIES RESOURCE_LOCK aravis_fake_camera)
# `seamtrack bench acquisition` runs and reports both runs and the ratio (no timing asserted).
add_test(NAME cli.bench_acquisition
         COMMAND seamtrack bench acquisition --rate 100 --profiles 20 --json -)
set_tests_properties(cli.bench_acquisition PROPERTIES RESOURCE_LOCK aravis_fake_camera TIMEOUT 120
  PASS_REGULAR_EXPRESSION "\"one_at_a_time\": {[^}]*\"profiles_per_s\": [0-9].*\"speedup\": [0-9]")
# `seamtrack bench tracking` runs both runs and reports the acceptance fields (no timing asserted).
add_test(NAME cli.bench_tracking
         COMMAND seamtrack bench tracking --profiles 500 --json -)
set_tests_properties(cli.bench_tracking PROPERTIES TIMEOUT 120
  PASS_REGULAR_EXPRESSION "\"detection_only\": {[^}]*}.*\"latency_median_ms\": [0-9].*\"latency_p99_ms\": [0-9].*\"profiles_per_s\": [0-9]")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/cone-plate-params.yaml "plate: cone-plate-small\n")
add_test(NAME conformance.cone-plate
         COMMAND seamtrack plugins --check $<TARGET_FILE:cone-plate>
                 --params ${CMAKE_CURRENT_BINARY_DIR}/cone-plate-params.yaml)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/fixture-detector-params.yaml "threshold_dn: 20\n")
add_test(NAME conformance.fixture-detector
         COMMAND seamtrack plugins --check $<TARGET_FILE:fixture-detector>
                 --params ${CMAKE_CURRENT_BINARY_DIR}/fixture-detector-params.yaml)

# Every public SDK header compiles on its own with only the SDK's include path (so no internal
# header can leak in), and abi.h is valid C.
file(GLOB_RECURSE sdk_headers RELATIVE ${PROJECT_SOURCE_DIR}/framework/include
     ${PROJECT_SOURCE_DIR}/framework/include/seamtrack/*.hpp)
set(header_sources)
foreach(header ${sdk_headers})
  string(MAKE_C_IDENTIFIER ${header} stem)
  set(source ${CMAKE_CURRENT_BINARY_DIR}/headers/${stem}.cpp)
  file(WRITE ${source} "#include \"${header}\"\n#include \"${header}\"  // include guard\n")
  list(APPEND header_sources ${source})
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/headers/abi_c.c "#include \"seamtrack/abi.h\"\n")
add_library(sdk_headers_compile_alone OBJECT ${header_sources} ${CMAKE_CURRENT_BINARY_DIR}/headers/abi_c.c)
target_include_directories(sdk_headers_compile_alone PRIVATE
  ${PROJECT_SOURCE_DIR}/framework/include ${PROJECT_BINARY_DIR}/generated/include)
target_link_libraries(sdk_headers_compile_alone PRIVATE Eigen3::Eigen fmt::fmt)
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/headers/abi_c.c PROPERTIES
  COMPILE_OPTIONS "-std=c99;-pedantic-errors")

# The SDK as a vendor gets it: install, build the example out of tree, load it (slow: a full
# install and a second CMake project).
set(example_flags "")
if(SEAMTRACK_SANITIZE)
  set(example_flags "-fsanitize=address,undefined -fno-omit-frame-pointer")
endif()
add_test(NAME sdk.install_and_build_example
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sdk/install_and_build_example.sh
                 ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${example_flags})
set_tests_properties(sdk.install_and_build_example PROPERTIES LABELS slow TIMEOUT 600)

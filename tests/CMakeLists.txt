# Integration, end-to-end and plugin-boundary tests.
add_subdirectory(fixtures/plugins)

add_executable(integration_tests
  integration/cli_test.cpp
  integration/instance_test.cpp
  integration/manifest_test.cpp
  integration/plugin_host_test.cpp)
target_include_directories(integration_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(integration_tests PRIVATE seamtrack_host nlohmann_json::nlohmann_json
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

# The conformance kit on every plugin the project builds, and on the good fixtures.
foreach(plugin ${plugins} fixture-robot fixture-sensor fixture-optimiser)
  add_test(NAME conformance.${plugin}
           COMMAND seamtrack plugins --check $<TARGET_FILE:${plugin}>)
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/fixture-detector-params.yaml "threshold_dn: 20\n")
add_test(NAME conformance.fixture-detector
         COMMAND seamtrack plugins --check $<TARGET_FILE:fixture-detector>
                 --params ${CMAKE_CURRENT_BINARY_DIR}/fixture-detector-params.yaml)

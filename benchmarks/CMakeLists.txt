# Benchmarks, apart from the tests. Each runs a baseline side by side and prints ratios.
find_package(benchmark REQUIRED)
add_executable(plugin_call_bench plugin_call_bench.cpp)
target_link_libraries(plugin_call_bench PRIVATE seamtrack_host benchmark::benchmark)
target_compile_definitions(plugin_call_bench PRIVATE
  SEAMTRACK_FIXTURE_PLUGIN_DIR="${FIXTURE_PLUGIN_DIR}")
add_dependencies(plugin_call_bench fixture-robot fixture-detector)

add_executable(seamtrack
  main.cpp
  output.cpp
  command_check.cpp
  command_demo.cpp
  command_plugins.cpp
  svg_chart.cpp
  manifest_report.hpp)
target_link_libraries(seamtrack PRIVATE seamtrack_host CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(seamtrack PRIVATE
  SEAMTRACK_SOURCE_CELLS_DIR="${PROJECT_SOURCE_DIR}/examples/cells"
  SEAMTRACK_INSTALL_CELLS_DIR="${CMAKE_INSTALL_DATADIR}/seamtrack/cells")
install(TARGETS seamtrack RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

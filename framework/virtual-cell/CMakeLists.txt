# The virtual cell's runtime: world configuration, simulated clock, true sensor, laser renderer.
# A shared library, so that the simulated robot and the simulated profilometer (two plugins, loaded
# RTLD_LOCAL) and the host share one world.
add_library(seamtrack-virtual SHARED
  src/renderer.cpp
  src/world.cpp
  src/world_config.cpp)
add_library(seamtrack::virtual ALIAS seamtrack-virtual)
target_include_directories(seamtrack-virtual PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(seamtrack-virtual PUBLIC seamtrack-world seamtrack_host yaml-cpp)
set_target_properties(seamtrack-virtual PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)
install(TARGETS seamtrack-virtual LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(virtual_cell_tests tests/renderer_test.cpp tests/world_config_test.cpp)
  target_link_libraries(virtual_cell_tests PRIVATE seamtrack-virtual line-extraction
    GTest::gtest_main)
  gtest_discover_tests(virtual_cell_tests DISCOVERY_TIMEOUT 60)
endif()

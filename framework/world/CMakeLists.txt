# The virtual world: the scenes the simulated profilometer renders (cone plates, lap joint, V-groove
# pipe), read from data/scenes/*.yaml. A static library for the simulators; not part of the SDK.
add_library(seamtrack-world STATIC
  src/cone_plate.cpp
  src/lap_joint.cpp
  src/scene.cpp
  src/scene_file.cpp
  src/scene_reader.cpp
  src/v_groove_pipe.cpp
  src/weld_metal.cpp)
add_library(seamtrack::world ALIAS seamtrack-world)
target_include_directories(seamtrack-world
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${PROJECT_SOURCE_DIR}/framework/internal)  # host/text.hpp: did-you-mean
target_link_libraries(seamtrack-world PUBLIC seamtrack::sdk PRIVATE yaml-cpp)
set_target_properties(seamtrack-world PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
# Built-in scene names are looked up after SEAMTRACK_SCENE_PATH in the source tree, then installed.
target_compile_definitions(seamtrack-world PRIVATE
  SEAMTRACK_SOURCE_SCENE_DIR="${PROJECT_SOURCE_DIR}/data/scenes"
  SEAMTRACK_INSTALL_SCENE_DIR="${CMAKE_INSTALL_FULL_DATADIR}/seamtrack/scenes")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/scenes/
  DESTINATION ${CMAKE_INSTALL_DATADIR}/seamtrack/scenes FILES_MATCHING PATTERN "*.yaml")

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_executable(world_tests
    tests/cone_plate_test.cpp
    tests/cone_plate_defects_test.cpp
    tests/lap_joint_test.cpp
    tests/scene_file_test.cpp
    tests/v_groove_pipe_test.cpp
    tests/weld_metal_test.cpp
    tests/consistency_test.cpp)
  target_link_libraries(world_tests PRIVATE seamtrack-world GTest::gtest_main)
  target_compile_definitions(world_tests PRIVATE
    SEAMTRACK_SCENE_DIR="${PROJECT_SOURCE_DIR}/data/scenes")
  gtest_discover_tests(world_tests DISCOVERY_TIMEOUT 60)
  if(SEAMTRACK_BUILD_BENCHMARKS)
    find_package(benchmark REQUIRED)
    add_executable(world_bench benchmarks/world_bench.cpp)
    target_link_libraries(world_bench PRIVATE seamtrack-world benchmark::benchmark)
  endif()
endif()

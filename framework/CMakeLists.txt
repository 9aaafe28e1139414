# libseamtrack: the SDK (installed headers in include/seamtrack/) and the framework behind it.
configure_file(include/seamtrack/version.hpp.in
               ${PROJECT_BINARY_DIR}/generated/include/seamtrack/version.hpp @ONLY)

# The soname follows the plugin ABI, not the release: plugins built against any SDK with the same
# ABI link the same libseamtrack.so.N (newer APIs are refused by the descriptor handshake).
file(STRINGS include/seamtrack/abi.h abi_line REGEX "^#define SEAMTRACK_ABI_VERSION ")
string(REGEX MATCH "[0-9]+" SEAMTRACK_ABI_VERSION "${abi_line}")

add_library(seamtrack_framework SHARED
  src/sdk/atomic_file.cpp
  src/sdk/calibration.cpp
  src/sdk/component.cpp
  src/sdk/cone_calibration.cpp
  src/sdk/error.cpp
  src/sdk/model.cpp
  src/sdk/options.cpp
  src/sdk/params.cpp
  src/sdk/pose.cpp
  src/sdk/pose_buffer.cpp
  src/sdk/time.cpp
  src/host/cell.cpp
  src/host/conformance.cpp
  src/host/detector_pool.cpp
  src/host/elf_reader.cpp
  src/host/instance.cpp
  src/host/logging.cpp
  src/host/manifest.cpp
  src/host/plugin_library.cpp
  src/host/plugin_registry.cpp
  src/host/text.cpp)
add_library(seamtrack::sdk ALIAS seamtrack_framework)
set_target_properties(seamtrack_framework PROPERTIES
  OUTPUT_NAME seamtrack
  EXPORT_NAME sdk
  VERSION ${PROJECT_VERSION}
  SOVERSION ${SEAMTRACK_ABI_VERSION})
target_compile_features(seamtrack_framework PUBLIC cxx_std_20)
target_include_directories(seamtrack_framework
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/internal)
target_link_libraries(seamtrack_framework
  PUBLIC Eigen3::Eigen fmt::fmt
  PRIVATE yaml-cpp spdlog::spdlog nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_definitions(seamtrack_framework PRIVATE
  SEAMTRACK_SONAME="libseamtrack.so.${SEAMTRACK_ABI_VERSION}"
  SEAMTRACK_BUILD_LIB_DIR="${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}"
  SEAMTRACK_BUILD_PLUGIN_DIR="${SEAMTRACK_PLUGIN_OUTPUT_DIR}")

# In-tree consumers (apps, tests) also use the framework's internal headers; these are not installed.
add_library(seamtrack_host INTERFACE)
target_include_directories(seamtrack_host INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/internal)
target_link_libraries(seamtrack_host INTERFACE seamtrack_framework yaml-cpp spdlog::spdlog)

install(TARGETS seamtrack_framework EXPORT seamtrackTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/seamtrack DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
install(FILES ${PROJECT_BINARY_DIR}/generated/include/seamtrack/version.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/seamtrack)

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_subdirectory(tests)
endif()

# The virtual world (scenes) and the virtual cell built on it.
add_subdirectory(world)
add_subdirectory(virtual-cell)
# The calibration history (SQLite) behind `seamtrack history`.
add_subdirectory(calibration-history)
# Hardware I/O for sensor plugins: CAN and the GPIO trigger line.
add_subdirectory(io)
# Weld paths, path teaching and real-time seam tracking.
add_subdirectory(tracking)

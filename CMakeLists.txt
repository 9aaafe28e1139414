cmake_minimum_required(VERSION 3.22)
project(seamtrack VERSION 0.1.0 DESCRIPTION "Open seam tracking for welding robots" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(SEAMTRACK_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(SEAMTRACK_BUILD_TESTS "Build the test suite" ON)
option(SEAMTRACK_BUILD_BENCHMARKS "Build the benchmarks" ON)

include(GNUInstallDirs)
include(CTest)

# One layout for the build tree and the install tree: lib/, lib/seamtrack/plugins/, bin/. The host
# finds the plugin directory next to the framework library in both.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR})
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR})
set(SEAMTRACK_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/seamtrack/plugins)
set(SEAMTRACK_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/${SEAMTRACK_PLUGIN_INSTALL_DIR})
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
# The build tree has the install tree's layout, so the relative install RPATH serves both. (CMake's
# padded build RPATH would otherwise hold empty entries, which mean the current directory.)
set(CMAKE_BUILD_WITH_INSTALL_RPATH ON)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
if(SEAMTRACK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # Eigen assumes an unaligned malloc under ASan and then allocates with its own aligned
  # allocator, while Debian's (uninstrumented) Ceres frees the same Eigen types with plain free:
  # one template, two allocators, a bad free. ASan's malloc is 16-byte aligned on x86-64 like
  # glibc's, so tell Eigen so, and both agree.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

include(cmake/SeamtrackPlugin.cmake)

add_subdirectory(framework)
add_subdirectory(robots)
add_subdirectory(sensors)
add_subdirectory(plugins)
add_subdirectory(apps)

if(SEAMTRACK_BUILD_TESTS AND BUILD_TESTING)
  add_subdirectory(tests)
  if(SEAMTRACK_BUILD_BENCHMARKS)
    add_subdirectory(benchmarks)  # they use the fixture plugins
  endif()
endif()

# --- the installed SDK -----------------------------------------------------------------------------
include(CMakePackageConfigHelpers)
set(SEAMTRACK_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/seamtrack)
install(EXPORT seamtrackTargets NAMESPACE seamtrack:: DESTINATION ${SEAMTRACK_CMAKE_DIR})
configure_package_config_file(cmake/seamtrackConfig.cmake.in
  ${PROJECT_BINARY_DIR}/seamtrackConfig.cmake INSTALL_DESTINATION ${SEAMTRACK_CMAKE_DIR}
  PATH_VARS SEAMTRACK_PLUGIN_INSTALL_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/seamtrackConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/seamtrackConfig.cmake
              ${PROJECT_BINARY_DIR}/seamtrackConfigVersion.cmake
              cmake/SeamtrackPlugin.cmake
        DESTINATION ${SEAMTRACK_CMAKE_DIR})
file(RELATIVE_PATH SEAMTRACK_PC_TO_PREFIX ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
configure_file(cmake/seamtrack.pc.in ${PROJECT_BINARY_DIR}/seamtrack.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/seamtrack.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
install(DIRECTORY examples/cells examples/jobs DESTINATION ${CMAKE_INSTALL_DATADIR}/seamtrack)

// Where the test binaries find the fixture plugins and the seamtrack program (set by CMake).
#pragma once

#include <filesystem>

namespace testpaths {

inline const std::filesystem::path kFixtureDir = SEAMTRACK_FIXTURE_PLUGIN_DIR;
inline const std::filesystem::path kPluginDir = SEAMTRACK_PLUGIN_OUTPUT_DIR;
inline const std::filesystem::path kSourceDir = SEAMTRACK_SOURCE_DIR;
inline const std::filesystem::path kSeamtrack = SEAMTRACK_PROGRAM;

inline std::filesystem::path fixture(const char* name) {
  return kFixtureDir / (std::string(name) + ".so");
}

}  // namespace testpaths

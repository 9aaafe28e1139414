// Files that are either fully written or not there at all: a calibration, a report, a job journal
// must never be left half-written by a crash or a full disk.
#pragma once

#include <filesystem>
#include <string_view>

#include "seamtrack/error.hpp"

namespace seamtrack {

// Writes `bytes` to `file` through a temporary file in the same directory, fsync, rename, and an
// fsync of the directory. On failure the previous content of `file` is untouched and the
// temporary file is removed.
Status write_file_atomically(const std::filesystem::path& file, std::string_view bytes);

}  // namespace seamtrack

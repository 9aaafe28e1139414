// Runs the seamtrack program as a user would, through the shell, in a given directory.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "fixture_paths.hpp"

namespace testcli {

struct CliRun {
  int code = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `seamtrack <args>` with `env` assignments in front, run in `dir` (created if missing); stdout and
// stderr are captured in dir/out.txt and dir/err.txt.
inline CliRun run_in(const std::filesystem::path& dir, const std::string& args,
                     const std::string& env = "") {
  std::filesystem::create_directories(dir);
  const std::string command = "cd '" + dir.string() + "' && { " + env + " '" +
                              testpaths::kSeamtrack.string() + "' " + args +
                              "; } >out.txt 2>err.txt";
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir / "out.txt"),
          slurp(dir / "err.txt")};
}

inline bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace testcli

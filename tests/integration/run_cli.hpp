// Runs the seamtrack program as a user would, through the shell, in a given directory.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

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

// A test with a scratch folder of its own (dir_: /tmp/seamtrack-PREFIX-PID-TEST), kept when the
// test fails so that its files can be looked at.
class ScratchTest : public ::testing::Test {
 protected:
  explicit ScratchTest(std::string prefix) : prefix_(std::move(prefix)) {}
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("seamtrack-" + prefix_ + "-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(dir_);
  }
  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

}  // namespace testcli

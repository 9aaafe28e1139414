// What every seamtrack command shares: exit codes, human output, the --json result.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "seamtrack/atomic_file.hpp"
#include "seamtrack/error.hpp"

namespace seamtrack::cli {

// 0 success, 2 invalid input (bad manifest, refused plugin, bad file), 1 a runtime failure.
enum ExitCode : int { kSuccess = 0, kRuntimeFailure = 1, kInvalidInput = 2 };

ExitCode exit_code_for(const Error& error);

class Output {
 public:
  // json_target: "" for none, "-" for standard output (human text then goes to stderr), or a file.
  explicit Output(std::string json_target) : json_target_(std::move(json_target)) {}

  // Human-readable lines.
  template <class... Args>
  void say(fmt::format_string<Args...> format, Args&&... args) const {
    std::FILE* out = json_target_ == "-" ? stderr : stdout;
    fmt::print(out, format, std::forward<Args>(args)...);
    std::fputc('\n', out);
  }
  // "error: ..." on stderr, plus what to do next when given.
  void fail(const Error& error, std::string_view next = {}) const;

  // Writes the machine-readable result (atomically when it is a file); returns `code`, or
  // kRuntimeFailure when the file cannot be written.
  int finish(nlohmann::json result, int code) const;

 private:
  std::string json_target_;
};

// Indented JSON text; bytes that are not UTF-8 (a Latin-1 manifest, a binary plugin name) become
// U+FFFD instead of aborting the program.
std::string json_text(const nlohmann::json& value);

}  // namespace seamtrack::cli

// Logging from inside a plugin. The host gives every instance a Logger whose lines it prefixes with
// the instance's manifest id (and sends to spdlog), so a plugin never needs to name itself.
#pragma once

#include <string_view>
#include <utility>

#include <fmt/format.h>

#include "seamtrack/abi.h"

namespace seamtrack {

enum class LogLevel : int { trace = 0, debug = 1, info = 2, warn = 3, error = 4 };

class Logger {
 public:
  Logger() = default;  // discards everything
  explicit Logger(seamtrack_log_sink sink) : sink_(sink) {}

  void write(LogLevel level, std::string_view message) const noexcept {
    if (sink_.write != nullptr)
      sink_.write(sink_.context, static_cast<int>(level), message.data(), message.size());
  }

  template <class... Args>
  void debug(fmt::format_string<Args...> format, Args&&... args) const {
    emit(LogLevel::debug, format, std::forward<Args>(args)...);
  }
  template <class... Args>
  void info(fmt::format_string<Args...> format, Args&&... args) const {
    emit(LogLevel::info, format, std::forward<Args>(args)...);
  }
  template <class... Args>
  void warn(fmt::format_string<Args...> format, Args&&... args) const {
    emit(LogLevel::warn, format, std::forward<Args>(args)...);
  }
  template <class... Args>
  void error(fmt::format_string<Args...> format, Args&&... args) const {
    emit(LogLevel::error, format, std::forward<Args>(args)...);
  }

 private:
  template <class... Args>
  void emit(LogLevel level, fmt::format_string<Args...> format, Args&&... args) const {
    if (sink_.write == nullptr) return;
    write(level, fmt::format(format, std::forward<Args>(args)...));
  }
  seamtrack_log_sink sink_{nullptr, nullptr};
};

}  // namespace seamtrack

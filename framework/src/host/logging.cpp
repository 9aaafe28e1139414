#include "seamtrack/host/logging.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace seamtrack::host {
namespace {

spdlog::level::level_enum to_spdlog(int level) {
  switch (level) {
    case 0:
      return spdlog::level::trace;
    case 1:
      return spdlog::level::debug;
    case 2:
      return spdlog::level::info;
    case 3:
      return spdlog::level::warn;
    default:
      return spdlog::level::err;
  }
}

spdlog::logger& logger() {
  static std::shared_ptr<spdlog::logger> instance = [] {
    auto l = spdlog::stderr_color_mt("seamtrack");
    l->set_pattern("%H:%M:%S.%e %^%-5l%$ %v");
    l->set_level(spdlog::level::info);
    return l;
  }();
  return *instance;
}

void write_plugin_line(void* context, int level, const char* message, std::size_t length) {
  const auto* id = static_cast<const std::string*>(context);
  logger().log(to_spdlog(level), "[{}] {}", *id, std::string_view(message, length));
}

void write_host_line(void*, int level, const char* message, std::size_t length) {
  logger().log(to_spdlog(level), "{}", std::string_view(message, length));
}

}  // namespace

void configure_logging(LogLevel threshold) {
  logger().set_level(to_spdlog(static_cast<int>(threshold)));
}

seamtrack_log_sink plugin_log_sink(const std::string* instance_id) {
  return seamtrack_log_sink{const_cast<std::string*>(instance_id), &write_plugin_line};
}

Logger host_logger() {
  return Logger(seamtrack_log_sink{nullptr, &write_host_line});
}

}  // namespace seamtrack::host

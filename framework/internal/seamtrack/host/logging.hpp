// Host logging (spdlog). Every line a plugin writes is prefixed with its manifest id: "[r1] ...".
#pragma once

#include <string>

#include "seamtrack/abi.h"
#include "seamtrack/log.hpp"

namespace seamtrack::host {

// Sets the threshold and the line pattern of the default logger (stderr). Idempotent.
void configure_logging(LogLevel threshold);

// A sink for a plugin instance; `instance_id` must outlive every use of the sink.
seamtrack_log_sink plugin_log_sink(const std::string* instance_id);

// The host's own logger, for the framework and the apps.
Logger host_logger();

}  // namespace seamtrack::host

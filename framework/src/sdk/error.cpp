#include "seamtrack/error.hpp"

namespace seamtrack {

std::string_view to_string(ErrorCode code) noexcept {
  switch (code) {
    case ErrorCode::invalid_argument:
      return "invalid argument";
    case ErrorCode::invalid_state:
      return "invalid state";
    case ErrorCode::not_found:
      return "not found";
    case ErrorCode::incompatible:
      return "incompatible";
    case ErrorCode::unavailable:
      return "unavailable";
    case ErrorCode::timeout:
      return "timeout";
    case ErrorCode::io:
      return "I/O error";
    case ErrorCode::plugin_failure:
      return "plugin failure";
    case ErrorCode::internal:
      return "internal error";
  }
  return "unknown error";
}

std::string Error::what() const {
  return source.empty() ? message : source + ": " + message;
}

Error Error::with_source(std::string_view new_source) const& {
  Error copy = *this;
  if (copy.source.empty()) copy.source = std::string(new_source);
  return copy;
}

}  // namespace seamtrack

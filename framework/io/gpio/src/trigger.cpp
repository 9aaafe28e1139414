#include "seamtrack/io/trigger.hpp"

namespace seamtrack::io {

std::string_view to_string(EdgeType type) noexcept {
  return type == EdgeType::rising ? "rising" : "falling";
}

}  // namespace seamtrack::io

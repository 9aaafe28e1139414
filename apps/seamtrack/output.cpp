#include "output.hpp"

namespace seamtrack::cli {

ExitCode exit_code_for(const Error& error) {
  switch (error.code) {
    case ErrorCode::invalid_argument:
    case ErrorCode::incompatible:
    case ErrorCode::not_found:
      return kInvalidInput;
    default:
      return kRuntimeFailure;
  }
}

void Output::fail(const Error& error, std::string_view next) const {
  fmt::print(stderr, "error: {}\n", error.what());
  if (!next.empty()) fmt::print(stderr, "  {}\n", next);
}

int Output::finish(nlohmann::json result, int code) const {
  if (json_target_.empty()) return code;
  result["exit_code"] = code;
  const std::string text = json_text(result);
  if (json_target_ == "-") {
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fflush(stdout);
    return code;
  }
  if (Status s = write_file_atomically(json_target_, text); !s) {
    fail(s.error(), "choose a --json path in a writable directory");
    return kRuntimeFailure;
  }
  return code;
}

std::string json_text(const nlohmann::json& value) {
  return value.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace seamtrack::cli

#include "output.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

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

Status write_file_atomically(const std::filesystem::path& file, const std::string& text) {
  const std::filesystem::path temp = file.string() + ".tmp";
  // errno is read before any clean-up call can change it.
  auto fail = [&](std::string_view what, int fd) {
    const int error = errno;
    if (fd >= 0) ::close(fd);
    ::unlink(temp.c_str());
    return Status(make_error(ErrorCode::io, fmt::format("{}: {}", what, std::strerror(error)),
                             file.string()));
  };
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return fail("cannot create the temporary file", -1);
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return fail("cannot write", fd);
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) return fail("cannot flush", fd);
  if (::close(fd) != 0) return fail("cannot close", -1);
  if (std::rename(temp.c_str(), file.c_str()) != 0) return fail("cannot rename into place", -1);
  return {};
}

}  // namespace seamtrack::cli

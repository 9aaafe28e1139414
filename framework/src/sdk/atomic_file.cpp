#include "seamtrack/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include <fmt/format.h>

namespace seamtrack {

Status write_file_atomically(const std::filesystem::path& file, std::string_view bytes) {
  // Unique per process and call, so that two threads writing one file do not share a temporary.
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path temp =
      fmt::format("{}.tmp.{}.{}", file.string(), ::getpid(), counter.fetch_add(1));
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
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n == 0) errno = EIO;  // write() made no progress without saying why
    if (n <= 0) return fail("cannot write", fd);
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) return fail("cannot flush", fd);
  if (::close(fd) != 0) return fail("cannot close", -1);
  if (std::rename(temp.c_str(), file.c_str()) != 0) return fail("cannot rename into place", -1);
  // The rename itself is durable only once the directory is flushed.
  const std::filesystem::path dir = file.has_parent_path() ? file.parent_path() : ".";
  if (const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
  return {};
}

}  // namespace seamtrack

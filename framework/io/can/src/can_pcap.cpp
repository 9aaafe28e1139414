#include "seamtrack/io/can_pcap.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

#include "seamtrack/io/can_codec.hpp"

namespace seamtrack::io {
namespace {

template <class T>
void put(std::vector<std::uint8_t>& out, T value) {  // host byte order
  const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
  out.insert(out.end(), p, p + sizeof value);
}

void put_big_endian(std::vector<std::uint8_t>& out, std::uint32_t value) {
  for (int shift = 24; shift >= 0; shift -= 8)
    out.push_back(static_cast<std::uint8_t>(value >> shift));
}

std::int64_t clock_ns(clockid_t clock) {
  timespec t{};
  ::clock_gettime(clock, &t);
  return std::int64_t{t.tv_sec} * 1'000'000'000 + t.tv_nsec;
}

Status write_all(int fd, std::span<const std::uint8_t> bytes, const std::filesystem::path& path) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      return make_error(ErrorCode::io, fmt::format("cannot write: {}", std::strerror(errno)),
                        path.string());
    bytes = bytes.subspan(static_cast<std::size_t>(n));
  }
  return {};
}

}  // namespace

std::vector<std::uint8_t> encode_pcap_file_header() {
  std::vector<std::uint8_t> out;
  put<std::uint32_t>(out, kPcapMagicNanoseconds);
  put<std::uint16_t>(out, 2);  // version 2.4
  put<std::uint16_t>(out, 4);
  put<std::int32_t>(out, 0);                                              // thiszone
  put<std::uint32_t>(out, 0);                                             // sigfigs
  put<std::uint32_t>(out, static_cast<std::uint32_t>(kCanFdRecordSize));  // snaplen
  put<std::uint32_t>(out, kLinktypeCanSocketcan);
  return out;
}

Result<std::vector<std::uint8_t>> encode_pcap_can_record(const CanFrame& frame,
                                                         std::int64_t wall_time_ns) {
  if (Status s = validate(frame); !s) return std::move(s).error();
  const std::size_t size = frame.fd ? kCanFdRecordSize : kCanRecordSize;
  std::vector<std::uint8_t> out;
  out.reserve(16 + size);
  const std::int64_t ns = std::max<std::int64_t>(0, wall_time_ns);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(ns / 1'000'000'000));
  put<std::uint32_t>(out, static_cast<std::uint32_t>(ns % 1'000'000'000));
  put<std::uint32_t>(out, static_cast<std::uint32_t>(size));  // captured
  put<std::uint32_t>(out, static_cast<std::uint32_t>(size));  // on the wire
  put_big_endian(out, raw_can_id(frame));
  out.push_back(frame.len);
  out.push_back(frame.fd
                    ? static_cast<std::uint8_t>(CANFD_FDF | (frame.bitrate_switch ? CANFD_BRS : 0) |
                                                (frame.error_state_indicator ? CANFD_ESI : 0))
                    : 0);
  out.push_back(0);  // reserved
  out.push_back(0);  // reserved (len8_dlc)
  const std::size_t data_at = out.size();
  out.resize(data_at + size - 8, 0);
  if (!frame.remote) std::memcpy(out.data() + data_at, frame.data.data(), frame.len);
  return out;
}

Result<std::unique_ptr<CanPcapWriter>> CanPcapWriter::create(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    return make_error(ErrorCode::io,
                      fmt::format("cannot create the capture file: {}", std::strerror(errno)),
                      path.string());
  if (Status s = write_all(fd, encode_pcap_file_header(), path); !s) {
    ::close(fd);
    return std::move(s).error();
  }
  const std::int64_t offset = clock_ns(CLOCK_REALTIME) - clock_ns(CLOCK_MONOTONIC);
  return std::unique_ptr<CanPcapWriter>(new CanPcapWriter(fd, path, offset));
}

CanPcapWriter::~CanPcapWriter() {
  if (fd_ >= 0) ::close(fd_);
}

Status CanPcapWriter::write(const CanFrame& frame, Timestamp time) {
  auto record = encode_pcap_can_record(frame, time.ns() + offset_ns_);
  if (!record) return std::move(record).error().with_source(path_.string());
  if (Status s = write_all(fd_, *record, path_); !s) return s;
  ++frames_;
  return {};
}

CapturingCanChannel::CapturingCanChannel(std::unique_ptr<CanChannel> inner,
                                         std::unique_ptr<CanPcapWriter> writer)
    : inner_(std::move(inner)), writer_(std::move(writer)) {}

std::string CapturingCanChannel::describe() const {
  return fmt::format("{} (captured to {})", inner_->describe(), writer_->path().string());
}

void CapturingCanChannel::capture(const CanFrame& frame, Timestamp time) {
  if (Status s = writer_->write(frame, time); !s) {
    ++capture_failures_;
    if (!capture_error_) capture_error_ = s.error();
  }
}

Status CapturingCanChannel::send(const CanFrame& frame) {
  Status s = inner_->send(frame);
  if (s) capture(frame, Timestamp::now());
  return s;
}

Result<std::optional<ReceivedCanFrame>> CapturingCanChannel::receive(Timestamp deadline) {
  auto got = inner_->receive(deadline);
  if (got && *got) capture((*got)->frame, (*got)->time);
  return got;
}

}  // namespace seamtrack::io

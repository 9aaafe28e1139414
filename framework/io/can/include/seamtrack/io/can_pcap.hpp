// CAN traffic as a pcap file that tcpdump, Wireshark and tshark read: classic pcap with nanosecond
// timestamps (magic 0xA1B23C4D), LINKTYPE_CAN_SOCKETCAN (227). Each record is libpcap's 8-byte
// SocketCAN pseudo-header, then the data padded to 8 bytes (classic) or 64 (FD):
//   can_id with CAN_EFF/RTR/ERR flags, 4 bytes **big-endian** (network order, unlike the kernel's
//   struct can_frame); payload length (1); FD flags (1: 0x04 FDF, 0x01 BRS, 0x02 ESI); 2 reserved.
// Every record goes out in one write(), so a crash loses at most the frame being written.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "seamtrack/error.hpp"
#include "seamtrack/io/can.hpp"

namespace seamtrack::io {

inline constexpr std::uint32_t kLinktypeCanSocketcan = 227;
inline constexpr std::uint32_t kPcapMagicNanoseconds = 0xA1B23C4D;

// The 24-byte pcap file header (host byte order, as the magic tells readers).
std::vector<std::uint8_t> encode_pcap_file_header();
// One pcap record (16-byte record header + pseudo-header + data) for a frame at `wall_time_ns`
// (nanoseconds since the Unix epoch). Refuses an invalid frame.
Result<std::vector<std::uint8_t>> encode_pcap_can_record(const CanFrame& frame,
                                                         std::int64_t wall_time_ns);

// Writes a capture file. Frame times are CLOCK_MONOTONIC; the file wants wall-clock times, so the
// writer maps them with the offset between the two clocks taken when it was created (spacing
// between frames stays exact; a later step of the wall clock does not move them).
class CanPcapWriter {
 public:
  // Creates (truncates) `path` and writes the file header.
  static Result<std::unique_ptr<CanPcapWriter>> create(const std::filesystem::path& path);
  ~CanPcapWriter();
  CanPcapWriter(const CanPcapWriter&) = delete;
  CanPcapWriter& operator=(const CanPcapWriter&) = delete;

  Status write(const CanFrame& frame, Timestamp time);
  [[nodiscard]] std::uint64_t frames_written() const { return frames_; }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  CanPcapWriter(int fd, std::filesystem::path path, std::int64_t wall_minus_monotonic_ns)
      : fd_(fd), path_(std::move(path)), offset_ns_(wall_minus_monotonic_ns) {}
  int fd_ = -1;
  std::filesystem::path path_;
  std::int64_t offset_ns_ = 0;
  std::uint64_t frames_ = 0;
};

// A CanChannel that records every frame it sends (stamped when sent) and receives (with its receive
// time) to a pcap file, and otherwise is `inner`. A failing capture never breaks the CAN traffic:
// it is counted, and the first error is kept.
class CapturingCanChannel final : public CanChannel {
 public:
  CapturingCanChannel(std::unique_ptr<CanChannel> inner, std::unique_ptr<CanPcapWriter> writer);

  Status send(const CanFrame& frame) override;
  Result<std::optional<ReceivedCanFrame>> receive(Timestamp deadline) override;
  [[nodiscard]] int fd() const override { return inner_->fd(); }
  // "socketpair (captured to can.pcap)"
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] CanChannelCounters counters() const override { return inner_->counters(); }

  [[nodiscard]] CanChannel& inner() { return *inner_; }
  [[nodiscard]] std::uint64_t capture_failures() const { return capture_failures_; }
  // The first capture failure, if there was one.
  [[nodiscard]] const std::optional<Error>& capture_error() const { return capture_error_; }

 private:
  void capture(const CanFrame& frame, Timestamp time);

  std::unique_ptr<CanChannel> inner_;
  std::unique_ptr<CanPcapWriter> writer_;
  std::uint64_t capture_failures_ = 0;
  std::optional<Error> capture_error_;
};

}  // namespace seamtrack::io

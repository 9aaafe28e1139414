// slcan, the Lawicel ASCII protocol of serial and USB CAN adapters (Lawicel CAN232/CANUSB, USBtin,
// CANable slcan firmware, CanHacker firmwares; the Linux slcan driver and python-can speak it too).
// Every PDU ends with CR; the adapter answers CR for OK and BEL for an error.
//   tiiiL<data>      11-bit data frame (L = 0..8, two hex digits per byte)
//   TiiiiiiiiL<data> 29-bit data frame
//   riiiL, RiiiiiiiiL  remote frames (no data)
//   d/D, b/B         CAN FD without / with bitrate switch (CANable 2.0 extension; L is a DLC 0..F)
//   optional 4 (Z1, ms 0..EA5F) or 8 (Z2) hex digits of adapter time after a received frame
//   Sn bitrate, O open, L open listen-only, C close; z/Z answer a sent t/T on Lawicel devices
// Here: the pure codec, a line assembler for a byte stream, and SlcanChannel over a serial port or
// a pty with the opener that sends the set-up sequence and checks the replies.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "seamtrack/error.hpp"
#include "seamtrack/io/can.hpp"

namespace seamtrack::io {

// --- bitrates ------------------------------------------------------------------------------------

// The implementations disagree on S7: 800 kbit/s for Lawicel, the CanHacker documentation and the
// Linux kernel's slcan driver; 750 kbit/s for the CANable 2.0 firmware and python-can 4.1. S9
// (83.3 kbit/s) is a common extension in both. S0..S6 and S8 agree: 10k, 20k, 50k, 100k, 125k,
// 250k, 500k, 1M.
enum class SlcanBitrateTable { lawicel, canable };

// The S-code digit for a bitrate in bit/s ('6' for 500000), or nullopt.
std::optional<char> slcan_bitrate_code(std::uint32_t bitrate,
                                       SlcanBitrateTable table = SlcanBitrateTable::lawicel);
// The bitrate an S-code digit stands for, or nullopt.
std::optional<std::uint32_t> slcan_bitrate(char code,
                                           SlcanBitrateTable table = SlcanBitrateTable::lawicel);
// "S6\r"; an unknown bitrate is an error listing the ones the table has.
Result<std::string> encode_slcan_bitrate(std::uint32_t bitrate,
                                         SlcanBitrateTable table = SlcanBitrateTable::lawicel);

inline constexpr std::string_view kSlcanOpen = "O\r";
inline constexpr std::string_view kSlcanListenOnly = "L\r";
inline constexpr std::string_view kSlcanClose = "C\r";

// --- frames --------------------------------------------------------------------------------------

// "t1233112233\r" (upper-case hex, as Lawicel and python-can write it). FD frames use d/D/b/B.
// Refuses what slcan cannot carry: error frames, ESI, and any frame validate() refuses.
Result<std::string> encode_slcan_frame(const CanFrame& frame);

// One line from an adapter, decoded.
struct SlcanMessage {
  enum class Kind {
    frame,          // t, T, r, R, d, D, b, B
    ok,             // an empty line: CR alone, the answer to a command
    transmit_ack,   // z or Z: a sent frame was queued (Lawicel)
    status_flags,   // Fxx
    version,        // Vhhss, vxxxx
    serial_number,  // Nxxxx
    bus_error,      // e<len><codes> (Linux slcan driver)
    bus_state,      // s<a|w|p|b><rx><tx> (Linux slcan driver)
  };
  Kind kind = Kind::ok;
  CanFrame frame;                                 // for Kind::frame
  std::optional<std::uint32_t> device_timestamp;  // as sent: Z1 ms 0..59999, or a Z2 8-digit value
  std::string text;                               // the rest of the line for the other kinds
};

// Decodes one line without its terminator. Anything that is not a well-formed PDU is an error
// naming the line and the rule (an id out of range, a DLC over 8, a data length that disagrees with
// the DLC, non-hex digits, trailing characters, an unknown command letter).
Result<SlcanMessage> decode_slcan_line(std::string_view line);

// Cuts a byte stream into PDUs: a CR ends a line, a BEL is an error reply of its own (and ends a
// line that was pending, as in the kernel driver). LF is ignored (some adapters send CR LF). A line
// longer than kMaxLine is dropped up to its terminator and reported once as overlong.
class SlcanLineAssembler {
 public:
  static constexpr std::size_t kMaxLine = 160;  // longest PDU: B + 8 + 1 + 128 + 8 = 146
  struct Token {
    enum class Kind { line, bel, overlong };
    Kind kind = Kind::line;
    std::string line;  // for Kind::line, without the CR
  };

  void feed(std::span<const std::uint8_t> bytes);
  void feed(std::string_view text);
  // The next complete token, or nullopt until more bytes are fed.
  std::optional<Token> next();
  // Bytes of a line that is not complete yet.
  [[nodiscard]] std::size_t pending() const { return line_.size(); }

 private:
  std::deque<Token> ready_;
  std::string line_;
  bool overlong_ = false;
};

// --- the channel ---------------------------------------------------------------------------------

struct SlcanOptions {
  std::string device;              // /dev/ttyACM0, /dev/ttyUSB0, a pty slave
  std::uint32_t bitrate = 500000;  // the CAN bitrate in bit/s (an S-code of `table`)
  SlcanBitrateTable table = SlcanBitrateTable::lawicel;
  std::uint32_t serial_baud = 115200;  // the serial line; USB CDC adapters and ptys ignore it
  bool listen_only = false;            // open with L: receive only, no ACKs on the bus
  bool fd_frames = false;              // allow sending FD frames (adapters with the d/b extension)
  bool check_replies = true;           // wait for CR (or BEL) after each set-up command
  std::chrono::milliseconds reply_timeout{500};
  std::chrono::milliseconds send_timeout{100};

  [[nodiscard]] Status validate() const;
};

// What an slcan adapter answered besides frames; malformed lines count in CanChannelCounters.
struct SlcanCounters {
  std::uint64_t ok_replies = 0;      // CR alone
  std::uint64_t transmit_acks = 0;   // z/Z
  std::uint64_t error_replies = 0;   // BEL: the adapter refused a command or a frame
  std::uint64_t status_reports = 0;  // F, V, N, e, s lines
};

// A CanChannel speaking slcan on a byte-stream fd it owns (a serial port, a pty, a socket). Frames
// are stamped with CLOCK_MONOTONIC when the read that completed their line returned; an adapter's
// own timestamp is parsed but not used (as python-can and the Linux driver do). The destructor
// sends C (close the bus), as the Linux driver does on link down.
class SlcanChannel final : public CanChannel {
 public:
  // Takes `fd` (O_NONBLOCK is set on it); no set-up is sent. `options.device` names it.
  static Result<std::unique_ptr<SlcanChannel>> adopt(int fd, SlcanOptions options);
  ~SlcanChannel() override;

  Status send(const CanFrame& frame) override;
  Result<std::optional<ReceivedCanFrame>> receive(Timestamp deadline) override;
  [[nodiscard]] int fd() const override { return fd_; }
  // "slcan /dev/ttyACM0 @ 500 kbit/s"
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] CanChannelCounters counters() const override { return counters_; }
  [[nodiscard]] SlcanCounters slcan_counters() const { return slcan_counters_; }

  // Sends one set-up command (with its CR) and waits for its reply: ok on CR, an error naming the
  // command on BEL (unless `bel_is_ok`) or on timeout. Frames arriving meanwhile are dropped and
  // counted as filtered (the bus is not open yet). Without check_replies it only sends.
  Status command(std::string_view command, bool bel_is_ok = false);

 private:
  SlcanChannel(int fd, SlcanOptions options) : fd_(fd), options_(std::move(options)) {}
  Status write_all(std::string_view bytes);
  // Reads what is there into the assembler, waiting until `deadline`: false on timeout.
  Result<bool> fill(Timestamp deadline);
  Error failure(ErrorCode code, std::string_view what) const;
  [[nodiscard]] std::string who() const { return "slcan " + options_.device; }

  int fd_ = -1;
  SlcanOptions options_;
  SlcanLineAssembler assembler_;
  CanChannelCounters counters_;
  SlcanCounters slcan_counters_;
  Timestamp last_read_;
};

// Opens `options.device` (raw mode and `serial_baud` when it is a tty), then sends C (a BEL,
// "already closed", is fine), S<n> and O (or L), checking each reply when `check_replies`. Errors
// name the device, the command and what came back.
Result<std::unique_ptr<SlcanChannel>> open_slcan(const SlcanOptions& options);

}  // namespace seamtrack::io

#include "seamtrack/io/slcan.hpp"

#include <fcntl.h>
#include <linux/can/error.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <utility>

#include <fmt/format.h>

#include "fd_wait.hpp"

#include "seamtrack/io/can_codec.hpp"

namespace seamtrack::io {
namespace {

struct BitrateCode {
  char code;
  std::uint32_t bitrate;
};

constexpr std::array<BitrateCode, 10> kLawicel{{{'0', 10000},
                                                {'1', 20000},
                                                {'2', 50000},
                                                {'3', 100000},
                                                {'4', 125000},
                                                {'5', 250000},
                                                {'6', 500000},
                                                {'7', 800000},
                                                {'8', 1000000},
                                                {'9', 83300}}};

std::uint32_t bitrate_at(std::size_t i, SlcanBitrateTable table) {
  return (table == SlcanBitrateTable::canable && kLawicel[i].code == '7') ? 750000
                                                                          : kLawicel[i].bitrate;
}

Error bad_line(std::string_view line, std::string_view rule) {
  std::string shown;
  for (const char c : line.substr(0, 40))
    shown += (c >= 0x20 && c < 0x7F) ? std::string(1, c) : fmt::format("\\x{:02X}", c & 0xFF);
  if (line.size() > 40) shown += "…";
  return make_error(ErrorCode::invalid_argument, fmt::format("slcan line `{}`: {}", shown, rule));
}

std::optional<std::uint32_t> parse_hex(std::string_view digits) {
  if (digits.empty()) return std::nullopt;
  std::uint32_t v = 0;
  for (const char c : digits) {
    int d = -1;
    if (c >= '0' && c <= '9') d = c - '0';
    if (c >= 'A' && c <= 'F') d = c - 'A' + 10;
    if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
    if (d < 0) return std::nullopt;
    v = (v << 4) | static_cast<std::uint32_t>(d);
  }
  return v;
}

Result<SlcanMessage> decode_frame(std::string_view line) {
  const char kind = line[0];
  const bool extended = kind == 'T' || kind == 'R' || kind == 'D' || kind == 'B';
  const bool remote = kind == 'r' || kind == 'R';
  const bool fd = kind == 'd' || kind == 'D' || kind == 'b' || kind == 'B';
  const std::size_t id_digits = extended ? 8 : 3;
  if (line.size() < 1 + id_digits + 1)
    return bad_line(line,
                    fmt::format("too short for `{}` ({} id digits and a DLC)", kind, id_digits));
  SlcanMessage m;
  m.kind = SlcanMessage::Kind::frame;
  CanFrame& f = m.frame;
  f.extended = extended;
  f.remote = remote;
  f.fd = fd;
  f.bitrate_switch = kind == 'b' || kind == 'B';
  const auto id = parse_hex(line.substr(1, id_digits));
  if (!id) return bad_line(line, "the identifier is not hex");
  if (*id > (extended ? kCanExtendedIdMax : kCanStandardIdMax))
    return bad_line(line,
                    fmt::format("id 0x{:X} does not fit in {} bits", *id, extended ? 29 : 11));
  f.id = *id;
  const auto dlc = parse_hex(line.substr(1 + id_digits, 1));
  if (!dlc) return bad_line(line, "the DLC is not a hex digit");
  if (fd) {
    f.len = *can_fd_dlc_to_length(static_cast<std::uint8_t>(*dlc));
  } else {
    if (*dlc > kCanMaxData) return bad_line(line, fmt::format("DLC {} exceeds 8", *dlc));
    f.len = static_cast<std::uint8_t>(*dlc);
  }
  std::string_view rest = line.substr(2 + id_digits);
  if (!remote) {
    if (rest.size() < 2u * f.len)
      return bad_line(line, fmt::format("DLC {} needs {} data digits, there are {}", *dlc,
                                        2 * f.len, rest.size()));
    for (std::size_t i = 0; i < f.len; ++i) {
      const auto byte = parse_hex(rest.substr(2 * i, 2));
      if (!byte) return bad_line(line, fmt::format("data byte {} is not hex", i));
      f.data[i] = static_cast<std::uint8_t>(*byte);
    }
    rest.remove_prefix(2u * f.len);
  }
  if (!rest.empty()) {
    const auto stamp = parse_hex(rest);
    if ((rest.size() != 4 && rest.size() != 8) || !stamp)
      return bad_line(line,
                      fmt::format("{} characters after the frame: neither a 4- nor an 8-digit "
                                  "timestamp",
                                  rest.size()));
    m.device_timestamp = *stamp;
  }
  return m;
}

// `e<n><codes>` (the Linux driver's error report): each code a protocol or controller error.
Result<SlcanMessage> decode_bus_error(std::string_view line) {
  if (line.size() < 2 || line[1] < '0' || line[1] > '9' ||
      line.size() != 2 + static_cast<std::size_t>(line[1] - '0'))
    return bad_line(line, "an error report is e, a count digit and that many codes");
  SlcanMessage m;
  m.kind = SlcanMessage::Kind::bus_error;
  m.text = std::string(line.substr(1));
  m.frame = CanFrame::error_frame(0);
  CanFrame& f = m.frame;
  for (const char code : line.substr(2)) {
    switch (code) {
      case 'a':
        f.id |= CAN_ERR_ACK;
        break;
      case 'b':
        f.id |= CAN_ERR_PROT;
        f.data[2] |= CAN_ERR_PROT_BIT0;
        break;
      case 'B':
        f.id |= CAN_ERR_PROT;
        f.data[2] |= CAN_ERR_PROT_BIT1;
        break;
      case 'c':
        f.id |= CAN_ERR_PROT;
        f.data[3] = CAN_ERR_PROT_LOC_CRC_SEQ;
        break;
      case 'f':
        f.id |= CAN_ERR_PROT;
        f.data[2] |= CAN_ERR_PROT_FORM;
        break;
      case 's':
        f.id |= CAN_ERR_PROT;
        f.data[2] |= CAN_ERR_PROT_STUFF;
        break;
      case 'o':
        f.id |= CAN_ERR_CRTL;
        f.data[1] |= CAN_ERR_CRTL_RX_OVERFLOW;
        break;
      case 'O':
        f.id |= CAN_ERR_CRTL;
        f.data[1] |= CAN_ERR_CRTL_TX_OVERFLOW;
        break;
      default:
        return bad_line(line, fmt::format("`{}` is not an error code (a b B c f s o O)", code));
    }
  }
  return m;
}

// `s<a|w|p|b>[<rx errors, 3 digits><tx errors, 3 digits>]` (the Linux driver's state report).
Result<SlcanMessage> decode_bus_state(std::string_view line) {
  if (line.size() < 2 || std::string_view("awpb").find(line[1]) == std::string_view::npos)
    return bad_line(line, "a state report is s and one of a, w, p, b");
  SlcanMessage m;
  m.kind = SlcanMessage::Kind::bus_state;
  m.text = std::string(line.substr(1));
  std::optional<std::uint32_t> rx, tx;
  if (line.size() == 8) {
    auto decimal = [](std::string_view d) -> std::optional<std::uint32_t> {
      std::uint32_t v = 0;
      for (const char c : d) {
        if (c < '0' || c > '9') return std::nullopt;
        v = v * 10 + static_cast<std::uint32_t>(c - '0');
      }
      return v;
    };
    rx = decimal(line.substr(2, 3));
    tx = decimal(line.substr(5, 3));
    if (!rx || !tx || *rx > 255 || *tx > 255)
      return bad_line(line, "the error counters are two 3-digit decimals up to 255");
  } else if (line.size() != 2) {
    return bad_line(line, "a state report is s<state> or s<state><rx 3 digits><tx 3 digits>");
  }
  m.frame = CanFrame::error_frame(0);
  CanFrame& f = m.frame;
  const bool tx_side = !rx || *tx >= *rx;
  const bool rx_side = !rx || *rx >= *tx;
  switch (line[1]) {
    case 'a':
      f.id |= CAN_ERR_CRTL;
      f.data[1] = CAN_ERR_CRTL_ACTIVE;
      break;
    case 'w':
      f.id |= CAN_ERR_CRTL;
      f.data[1] = (tx_side ? CAN_ERR_CRTL_TX_WARNING : 0) | (rx_side ? CAN_ERR_CRTL_RX_WARNING : 0);
      break;
    case 'p':
      f.id |= CAN_ERR_CRTL;
      f.data[1] = (tx_side ? CAN_ERR_CRTL_TX_PASSIVE : 0) | (rx_side ? CAN_ERR_CRTL_RX_PASSIVE : 0);
      break;
    default:
      f.id |= CAN_ERR_BUSOFF;
      break;
  }
  if (rx) {  // the counters, as can_change_state() reports them
    f.id |= CAN_ERR_CNT;
    f.data[6] = static_cast<std::uint8_t>(*tx);
    f.data[7] = static_cast<std::uint8_t>(*rx);
  }
  return m;
}

// write(), without SIGPIPE when the fd is a socket whose peer is gone (EPIPE instead).
ssize_t write_some(int fd, const void* data, std::size_t size) {
  const ssize_t n = ::send(fd, data, size, MSG_NOSIGNAL);
  if (n >= 0 || errno != ENOTSOCK) return n;
  return ::write(fd, data, size);
}

speed_t speed_of(std::uint32_t baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 500000:
      return B500000;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 2000000:
      return B2000000;
    case 3000000:
      return B3000000;
    case 4000000:
      return B4000000;
    default:
      return B0;
  }
}

}  // namespace

std::optional<char> slcan_bitrate_code(std::uint32_t bitrate, SlcanBitrateTable table) {
  for (std::size_t i = 0; i < kLawicel.size(); ++i)
    if (bitrate_at(i, table) == bitrate) return kLawicel[i].code;
  return std::nullopt;
}

std::optional<std::uint32_t> slcan_bitrate(char code, SlcanBitrateTable table) {
  for (std::size_t i = 0; i < kLawicel.size(); ++i)
    if (kLawicel[i].code == code) return bitrate_at(i, table);
  return std::nullopt;
}

Result<std::string> encode_slcan_bitrate(std::uint32_t bitrate, SlcanBitrateTable table) {
  if (const auto code = slcan_bitrate_code(bitrate, table)) return fmt::format("S{}\r", *code);
  std::string known;
  for (std::size_t i = 0; i < kLawicel.size(); ++i)
    known += fmt::format("{}{}", i ? ", " : "", bitrate_at(i, table));
  return make_error(
      ErrorCode::invalid_argument,
      fmt::format("bitrate {} bit/s has no slcan S-code in the {} table (S0..S9: {})", bitrate,
                  table == SlcanBitrateTable::lawicel ? "Lawicel" : "CANable", known));
}

Result<std::string> encode_slcan_frame(const CanFrame& f) {
  if (f.error) return make_error(ErrorCode::invalid_argument, "slcan cannot send error frames");
  if (f.error_state_indicator)
    return make_error(ErrorCode::invalid_argument,
                      "slcan cannot send the error state indicator (ESI): the controller sets it");
  if (Status s = validate(f); !s) return std::move(s).error();
  char kind = f.extended ? 'T' : 't';
  if (f.remote) kind = f.extended ? 'R' : 'r';
  if (f.fd) kind = f.bitrate_switch ? (f.extended ? 'B' : 'b') : (f.extended ? 'D' : 'd');
  const std::uint8_t dlc = f.fd ? *can_fd_length_to_dlc(f.len) : f.len;
  std::string out = f.extended ? fmt::format("{}{:08X}{:X}", kind, f.id, dlc)
                               : fmt::format("{}{:03X}{:X}", kind, f.id, dlc);
  if (!f.remote)
    for (const std::uint8_t b : f.payload()) out += fmt::format("{:02X}", b);
  out += '\r';
  return out;
}

Result<SlcanMessage> decode_slcan_line(std::string_view line) {
  SlcanMessage m;
  if (line.empty()) return m;  // Kind::ok
  using Kind = SlcanMessage::Kind;
  m.text = std::string(line.substr(1));
  switch (line[0]) {
    case 't':
    case 'T':
    case 'r':
    case 'R':
    case 'd':
    case 'D':
    case 'b':
    case 'B':
      return decode_frame(line);
    case 'z':
    case 'Z':
      if (line.size() != 1) return bad_line(line, "a transmit acknowledgement is `z` or `Z` alone");
      m.kind = Kind::transmit_ack;
      return m;
    case 'F':
      if (line.size() != 3 || !parse_hex(line.substr(1)))
        return bad_line(line, "status flags are F and two hex digits");
      m.kind = Kind::status_flags;
      return m;
    case 'V':
    case 'v':
      m.kind = Kind::version;
      return m;
    case 'N':
      m.kind = Kind::serial_number;
      return m;
    case 'e':
      return decode_bus_error(line);
    case 's':
      return decode_bus_state(line);
    default:
      return bad_line(line, "not an slcan PDU (t, T, r, R, d, D, b, B, z, Z, F, V, N, e, s)");
  }
}

void SlcanLineAssembler::feed(std::string_view text) {
  for (const char c : text) {
    if (c == '\r' || c == '\a') {
      if (overlong_) {
        ready_.push_back({Token::Kind::overlong, {}});
      } else if (c == '\r' || !line_.empty()) {
        ready_.push_back({Token::Kind::line, std::move(line_)});
      }
      line_.clear();
      overlong_ = false;
      if (c == '\a') ready_.push_back({Token::Kind::bel, {}});
      continue;
    }
    if (c == '\n' || overlong_) continue;
    if (line_.size() == kMaxLine) {
      overlong_ = true;
      line_.clear();
      continue;
    }
    line_ += c;
  }
}

void SlcanLineAssembler::feed(std::span<const std::uint8_t> bytes) {
  feed(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

std::optional<SlcanLineAssembler::Token> SlcanLineAssembler::next() {
  if (ready_.empty()) return std::nullopt;
  Token t = std::move(ready_.front());
  ready_.pop_front();
  return t;
}

// --- the channel ---------------------------------------------------------------------------------

Status SlcanOptions::validate() const {
  auto invalid = [](std::string m) {
    return make_error(ErrorCode::invalid_argument, std::move(m));
  };
  if (device.empty())
    return invalid("device is empty: name the adapter's serial port (/dev/ttyACM0)");
  if (!slcan_bitrate_code(bitrate, table)) return encode_slcan_bitrate(bitrate, table).error();
  if (speed_of(serial_baud) == B0)
    return invalid(fmt::format("serial_baud {} is not a supported serial speed (9600 .. 4000000)",
                               serial_baud));
  if (reply_timeout.count() <= 0)
    return invalid(
        fmt::format("reply_timeout is {} ms: it must be positive", reply_timeout.count()));
  if (send_timeout.count() < 0)
    return invalid(
        fmt::format("send_timeout is {} ms: it must not be negative", send_timeout.count()));
  return {};
}

Result<std::unique_ptr<SlcanChannel>> SlcanChannel::adopt(int fd, SlcanOptions options) {
  const std::string who = fmt::format("slcan {}", options.device);
  if (fd < 0)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("fd {} is not a file descriptor", fd), who);
  if (Status s = options.validate(); !s) {
    ::close(fd);
    return std::move(s).error().with_source(who);
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0) {
    Error e = make_error(ErrorCode::io,
                         fmt::format("cannot set O_NONBLOCK: {}", std::strerror(errno)), who);
    ::close(fd);
    return e;
  }
  return std::unique_ptr<SlcanChannel>(new SlcanChannel(fd, std::move(options)));
}

SlcanChannel::~SlcanChannel() {
  if (fd_ < 0) return;
  // Best effort: the bus is left closed.
  (void)write_some(fd_, kSlcanClose.data(), kSlcanClose.size());
  ::close(fd_);
}

std::string SlcanChannel::describe() const {
  return fmt::format("slcan {} @ {} kbit/s", options_.device, options_.bitrate / 1000.0);
}

Error SlcanChannel::failure(ErrorCode code, std::string_view what) const {
  return make_error(code, fmt::format("{}: {}", what, std::strerror(errno)), who());
}

Status SlcanChannel::write_all(std::string_view bytes) {
  const Timestamp deadline = Timestamp::now() + options_.send_timeout;
  while (!bytes.empty()) {
    const ssize_t n = write_some(fd_, bytes.data(), bytes.size());
    if (n > 0) {
      bytes.remove_prefix(static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EIO || errno == EPIPE || errno == ECONNRESET))
      return failure(ErrorCode::unavailable, "the adapter is gone");
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK)
      return failure(ErrorCode::io, "cannot write");
    auto ready = detail::wait_until(fd_, POLLOUT, deadline, who());
    if (!ready) return std::move(ready).error();
    if (!*ready)
      return make_error(ErrorCode::timeout,
                        fmt::format("the adapter took no more bytes for {} ms ({} left unsent)",
                                    options_.send_timeout.count(), bytes.size()),
                        who());
  }
  return {};
}

Result<bool> SlcanChannel::fill(Timestamp deadline) {
  for (;;) {
    std::array<std::uint8_t, 512> buffer;
    const ssize_t n = ::read(fd_, buffer.data(), buffer.size());
    if (n > 0) {
      last_read_ = Timestamp::now();
      assembler_.feed(std::span(buffer.data(), static_cast<std::size_t>(n)));
      return true;
    }
    if (n == 0)
      return make_error(ErrorCode::unavailable, "the adapter is gone (end of file)", who());
    if (errno == EINTR) continue;
    // EIO: a tty whose other side is gone (USB adapter unplugged, pty master closed).
    if (errno == EIO || errno == ECONNRESET)
      return failure(ErrorCode::unavailable, "the adapter is gone");
    if (errno != EAGAIN && errno != EWOULDBLOCK) return failure(ErrorCode::io, "cannot read");
    auto ready = detail::wait_until(fd_, POLLIN, deadline, who());
    if (!ready) return std::move(ready).error();
    if (!*ready) return false;
  }
}

Status SlcanChannel::send(const CanFrame& frame) {
  if (frame.fd && !options_.fd_frames)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("cannot send an FD frame (id 0x{:X}, len {}): fd_frames is off "
                                  "(only adapters with the d/b extension carry CAN FD)",
                                  frame.id, frame.len),
                      who());
  auto line = encode_slcan_frame(frame);
  if (!line) return std::move(line).error().with_source(who());
  if (Status s = write_all(*line); !s) return s;
  ++counters_.sent;
  return {};
}

Result<std::optional<ReceivedCanFrame>> SlcanChannel::receive(Timestamp deadline) {
  using Received = std::optional<ReceivedCanFrame>;
  for (;;) {
    while (auto token = assembler_.next()) {
      if (token->kind == SlcanLineAssembler::Token::Kind::bel) {
        ++slcan_counters_.error_replies;
        continue;
      }
      if (token->kind == SlcanLineAssembler::Token::Kind::overlong) {
        ++counters_.malformed;
        continue;
      }
      auto message = decode_slcan_line(token->line);
      if (!message) {
        ++counters_.malformed;
        continue;
      }
      switch (message->kind) {
        case SlcanMessage::Kind::bus_error:
        case SlcanMessage::Kind::bus_state:
          ++slcan_counters_.status_reports;
          [[fallthrough]];
        case SlcanMessage::Kind::frame:
          if (!passes(options_.filters, options_.error_mask, message->frame) ||
              (message->frame.fd && !options_.fd_frames)) {
            ++counters_.filtered;
            break;
          }
          ++counters_.received;
          return Received(ReceivedCanFrame{message->frame, last_read_});
        case SlcanMessage::Kind::ok:
          ++slcan_counters_.ok_replies;
          break;
        case SlcanMessage::Kind::transmit_ack:
          ++slcan_counters_.transmit_acks;
          break;
        default:
          ++slcan_counters_.status_reports;
          break;
      }
    }
    auto more = fill(deadline);
    if (!more) return std::move(more).error();
    if (!*more) return Received();
  }
}

Status SlcanChannel::command(std::string_view command, bool bel_is_ok) {
  const std::string_view shown = command.substr(0, command.find('\r'));
  if (Status s = write_all(command); !s) return s;
  if (!options_.check_replies) return {};
  const Timestamp deadline = Timestamp::now() + options_.reply_timeout;
  for (;;) {
    while (auto token = assembler_.next()) {
      using Kind = SlcanLineAssembler::Token::Kind;
      if (token->kind == Kind::bel) {
        if (bel_is_ok) return {};
        return make_error(ErrorCode::unavailable,
                          fmt::format("the adapter refused `{}` (answered BEL)", shown), who());
      }
      if (token->kind == Kind::line && token->line.empty()) return {};
      ++counters_.filtered;  // a frame or report before the bus is open: not ours yet
    }
    auto more = fill(deadline);
    if (!more) return std::move(more).error();
    if (!*more)
      return make_error(ErrorCode::unavailable,
                        fmt::format("no reply to `{}` within {} ms: is it an slcan adapter, at "
                                    "serial_baud {}? (check_replies off for adapters that do not "
                                    "answer)",
                                    shown, options_.reply_timeout.count(), options_.serial_baud),
                        who());
  }
}

Result<std::unique_ptr<SlcanChannel>> open_slcan(const SlcanOptions& options) {
  const std::string who = fmt::format("slcan {}", options.device);
  if (Status s = options.validate(); !s) return std::move(s).error().with_source(who);
  const int fd = ::open(options.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const ErrorCode code = errno == ENOENT ? ErrorCode::not_found : ErrorCode::unavailable;
    return make_error(code, fmt::format("cannot open the adapter: {}", std::strerror(errno)), who);
  }
  if (::isatty(fd)) {
    termios t{};
    if (::tcgetattr(fd, &t) != 0) {
      Error e = make_error(ErrorCode::io, fmt::format("tcgetattr: {}", std::strerror(errno)), who);
      ::close(fd);
      return e;
    }
    ::cfmakeraw(&t);
    t.c_cflag |= CLOCAL | CREAD;
    t.c_cc[VMIN] = 1;  // with 0, a non-blocking read of an empty tty returns 0, not EAGAIN
    t.c_cc[VTIME] = 0;
    ::cfsetispeed(&t, speed_of(options.serial_baud));
    ::cfsetospeed(&t, speed_of(options.serial_baud));
    if (::tcsetattr(fd, TCSANOW, &t) != 0) {
      Error e = make_error(ErrorCode::io,
                           fmt::format("cannot set raw mode at {} baud: {}", options.serial_baud,
                                       std::strerror(errno)),
                           who);
      ::close(fd);
      return e;
    }
    ::tcflush(fd, TCIOFLUSH);  // what an earlier user left behind
  }
  auto channel = SlcanChannel::adopt(fd, options);
  if (!channel) return std::move(channel).error();
  SlcanChannel& c = **channel;
  // C first: an adapter left open ignores S; a BEL here means "already closed", which is fine.
  if (Status s = c.command(kSlcanClose, true); !s) return std::move(s).error();
  if (Status s = c.command(*encode_slcan_bitrate(options.bitrate, options.table)); !s)
    return std::move(s).error();
  if (Status s = c.command(options.listen_only ? kSlcanListenOnly : kSlcanOpen); !s)
    return std::move(s).error();
  return channel;
}

}  // namespace seamtrack::io

#include "seamtrack/io/gpiod_trigger.hpp"

#include <poll.h>
#include <sys/stat.h>
#include <sys/utsname.h>

#include <algorithm>
#include <bitset>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <gpiod.hpp>

#include "edge_sequencer.hpp"

namespace seamtrack::io {
namespace {

constexpr std::string_view kSource = "gpiod";

std::int64_t clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

bool all_digits(std::string_view s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// The device node a chip name refers to, for messages; empty for a label.
std::string device_path(const std::string& chip) {
  if (!chip.empty() && chip.front() == '/') return chip;
  if (all_digits(chip)) return "/dev/gpiochip" + chip;
  if (chip.starts_with("gpiochip")) return "/dev/" + chip;
  return {};
}

std::vector<std::string> chips_present() {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with("gpiochip")) found.push_back(entry.path().string());
  }
  std::sort(found.begin(), found.end());
  return found;
}

// What the chips that exist are, for "unknown chip" messages.
std::string describe_chips() {
  std::vector<std::string> names;
  try {
    for (const auto& c : gpiod::make_chip_iter())
      names.push_back(fmt::format("{} [{}, {} lines]", c.name(), c.label(), c.num_lines()));
  } catch (const std::exception& e) {
    return fmt::format("the chips cannot be listed: {}", e.what());
  }
  if (names.empty()) return "no chip can be opened";
  return fmt::format("chips here: {}", fmt::join(names, ", "));
}

Error open_error(const GpiodTriggerOptions& options, const std::system_error& e) {
  const std::string path = device_path(options.chip);
  const std::vector<std::string> present = chips_present();
  std::error_code ec;
  if (present.empty() && !std::filesystem::exists("/sys/bus/gpio", ec))
    return make_error(
        ErrorCode::unavailable,
        fmt::format("no {}: this kernel has no GPIO (CONFIG_GPIOLIB); run on a machine "
                    "with a GPIO chip, or use the simulated trigger line",
                    path.empty() ? "/dev/gpiochip*" : path),
        std::string(kSource));
  return make_error(e.code().value() == ENOENT ? ErrorCode::not_found : ErrorCode::unavailable,
                    fmt::format("cannot open GPIO chip `{}`: {} ({})", options.chip,
                                std::strerror(e.code().value()), describe_chips()),
                    std::string(kSource));
}

std::string line_text(const gpiod::chip& chip, unsigned offset) {
  return fmt::format("line {} of {}", offset, chip.name());
}

}  // namespace

EventClock kernel_event_clock(std::string_view release) {
  int major = 0;
  int minor = 0;
  const char* p = release.data();
  const char* end = release.data() + release.size();
  auto r = std::from_chars(p, end, major);
  if (r.ec == std::errc() && r.ptr < end && *r.ptr == '.') std::from_chars(r.ptr + 1, end, minor);
  // Linux 5.7 (commit f8850206e160) moved line-event stamps to ktime_get_ns().
  return major > 5 || (major == 5 && minor >= 7) ? EventClock::monotonic : EventClock::realtime;
}

Timestamp detail::realtime_to_monotonic(std::int64_t realtime_ns) {
  const std::int64_t offset = clock_ns(CLOCK_REALTIME) - clock_ns(CLOCK_MONOTONIC);
  return Timestamp::from_ns(realtime_ns - offset);
}

Status GpiodTriggerOptions::validate() const {
  if (chip.empty())
    return make_error(ErrorCode::invalid_argument, "chip = \"\": name a GPIO chip (gpiochip0)",
                      std::string(kSource));
  if (!output_offset && !input_offset)
    return make_error(ErrorCode::invalid_argument,
                      "neither output_offset nor input_offset is set: the line would do nothing",
                      std::string(kSource));
  if (output_offset && input_offset && *output_offset == *input_offset)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("output_offset = input_offset = {}: one line cannot be both "
                                  "(wire the output to another line for loopback)",
                                  *output_offset),
                      std::string(kSource));
  return {};
}

struct GpiodTriggerLine::State {
  GpiodTriggerOptions options;
  gpiod::chip chip;
  gpiod::line output;
  gpiod::line input;
  EventClock event_clock = EventClock::monotonic;
  detail::EdgeSequencer sequencer;
  mutable std::mutex mutex;
  TriggerCounters counters;
};

Result<std::unique_ptr<GpiodTriggerLine>> GpiodTriggerLine::open(
    const GpiodTriggerOptions& options) {
  if (Status s = options.validate(); !s) return s.error();
  auto state = std::make_unique<State>();
  state->options = options;
  try {
    state->chip = gpiod::chip(options.chip);
  } catch (const std::system_error& e) {
    return open_error(options, e);
  } catch (const std::exception& e) {
    return make_error(ErrorCode::unavailable,
                      fmt::format("cannot open GPIO chip `{}`: {}", options.chip, e.what()),
                      std::string(kSource));
  }
  utsname u{};
  ::uname(&u);
  state->event_clock = kernel_event_clock(u.release);

  const std::bitset<32> flags = options.active_low ? gpiod::line_request::FLAG_ACTIVE_LOW : 0;
  auto request = [&](std::optional<unsigned> offset, int type, gpiod::line& line) -> Status {
    if (!offset) return {};
    const unsigned lines = state->chip.num_lines();
    if (*offset >= lines)
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("offset {} on {} [{}]: the chip has lines 0..{}", *offset,
                                    state->chip.name(), state->chip.label(), lines - 1),
                        std::string(kSource));
    try {
      line = state->chip.get_line(*offset);
      line.request({options.consumer, type, flags}, 0);
    } catch (const std::system_error& e) {
      std::string holder;
      try {
        if (line && line.is_used()) holder = fmt::format(" (held by `{}`)", line.consumer());
      } catch (const std::exception&) {
      }
      return make_error(
          ErrorCode::unavailable,
          fmt::format("cannot request {} as {}: {}{}", line_text(state->chip, *offset),
                      type == gpiod::line_request::DIRECTION_OUTPUT ? "output" : "both-edges input",
                      std::strerror(e.code().value()), holder),
          std::string(kSource));
    }
    return {};
  };
  if (Status s =
          request(options.output_offset, gpiod::line_request::DIRECTION_OUTPUT, state->output);
      !s)
    return s.error();
  if (Status s = request(options.input_offset, gpiod::line_request::EVENT_BOTH_EDGES, state->input);
      !s)
    return s.error();
  if (state->input) {
    try {
      state->sequencer = detail::EdgeSequencer(state->input.get_value() != 0 ? EdgeType::rising
                                                                             : EdgeType::falling);
    } catch (const std::system_error&) {
      // Level unknown: the first edge cannot be checked.
    }
  }
  return std::unique_ptr<GpiodTriggerLine>(new GpiodTriggerLine(std::move(state)));
}

GpiodTriggerLine::GpiodTriggerLine(std::unique_ptr<State> state) : state_(std::move(state)) {}

GpiodTriggerLine::~GpiodTriggerLine() {
  try {
    if (state_->output) state_->output.set_value(0);
    if (state_->output) state_->output.release();
    if (state_->input) state_->input.release();
  } catch (const std::exception&) {
    // The chip is gone; the kernel releases the lines when the descriptors close.
  }
}

Result<Timestamp> GpiodTriggerLine::pulse(Duration width) {
  if (!state_->output)
    return make_error(ErrorCode::invalid_state,
                      fmt::format("{}: no output_offset configured, nothing to pulse", describe()),
                      std::string(kSource));
  if (width.count() <= 0)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("pulse width {} ns: must be positive", width.count()),
                      std::string(kSource));
  Timestamp rising;
  try {
    state_->output.set_value(1);
    rising = Timestamp::now();
    std::this_thread::sleep_for(width);
    state_->output.set_value(0);
  } catch (const std::system_error& e) {
    return make_error(
        ErrorCode::io,
        fmt::format("cannot drive {}: {}", line_text(state_->chip, *state_->options.output_offset),
                    std::strerror(e.code().value())),
        std::string(kSource));
  }
  std::lock_guard lock(state_->mutex);
  ++state_->counters.pulses;
  return rising;
}

Result<std::optional<Edge>> GpiodTriggerLine::wait_edge(Timestamp deadline) {
  if (!state_->input)
    return make_error(
        ErrorCode::invalid_state,
        fmt::format("{}: no input_offset configured, no edges to wait for", describe()),
        std::string(kSource));
  const int event_fd = fd();
  for (;;) {
    const Duration left = deadline - Timestamp::now();
    pollfd p{event_fd, POLLIN, 0};
    // Rounded up to whole milliseconds, so that a deadline 0.3 ms away is waited for.
    const int timeout_ms =
        left.count() <= 0 ? 0 : static_cast<int>((left.count() + 999'999) / 1'000'000);
    const int rc = ::poll(&p, 1, timeout_ms);
    if (rc < 0 && errno == EINTR) continue;
    if (rc < 0)
      return make_error(
          ErrorCode::io,
          fmt::format("cannot wait for an edge on {}: {}",
                      line_text(state_->chip, *state_->options.input_offset), std::strerror(errno)),
          std::string(kSource));
    if (rc == 0) {
      if (Timestamp::now() < deadline) continue;
      std::lock_guard lock(state_->mutex);
      ++state_->counters.timeouts;
      return std::optional<Edge>();
    }
    gpiod::line_event event;
    try {
      event = state_->input.event_read();
    } catch (const std::system_error& e) {
      return make_error(ErrorCode::io,
                        fmt::format("cannot read an edge event of {}: {}",
                                    line_text(state_->chip, *state_->options.input_offset),
                                    std::strerror(e.code().value())),
                        std::string(kSource));
    }
    const std::int64_t stamp = event.timestamp.count();
    const Timestamp time = state_->event_clock == EventClock::monotonic
                               ? Timestamp::from_ns(stamp)
                               : detail::realtime_to_monotonic(stamp);
    const EdgeType type =
        event.event_type == gpiod::line_event::RISING_EDGE ? EdgeType::rising : EdgeType::falling;
    std::lock_guard lock(state_->mutex);
    Edge edge = state_->sequencer.next(type, time);
    ++state_->counters.edges;
    ++(type == EdgeType::rising ? state_->counters.rising : state_->counters.falling);
    state_->counters.lost += edge.lost_before;
    return std::optional<Edge>(edge);
  }
}

int GpiodTriggerLine::fd() const {
  if (!state_->input) return -1;
  try {
    return state_->input.event_get_fd();
  } catch (const std::exception&) {
    return -1;
  }
}

std::string GpiodTriggerLine::describe() const {
  std::string text = state_->chip.name();
  if (state_->options.output_offset) text += fmt::format(" out {}", *state_->options.output_offset);
  if (state_->options.input_offset) text += fmt::format(" in {}", *state_->options.input_offset);
  return text;
}

TriggerCounters GpiodTriggerLine::counters() const {
  std::lock_guard lock(state_->mutex);
  return state_->counters;
}

}  // namespace seamtrack::io

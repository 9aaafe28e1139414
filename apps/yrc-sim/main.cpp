// yrc-sim: a Yaskawa YRC1000 controller emulator that answers HSES (UDP) on 127.0.0.1, driving a
// simulated arm (robots/yaskawa: ControllerEmulator; docs/yaskawa.md, "Emulator rules").
#include <signal.h>

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "controller_emulator.hpp"

namespace {

using namespace seamtrack;
using namespace seamtrack::yaskawa;

constexpr int kInvalidInput = 2;
constexpr int kFailure = 1;

constexpr const char* kDescription =
    "yrc-sim: a Yaskawa YRC1000 controller emulator that speaks the High Speed Ethernet Server "
    "protocol (HSES, UDP) and drives a simulated arm.";

constexpr const char* kFooter = R"(Start it:
  yrc-sim                          127.0.0.1:10040, replies after 15-20 ms like a YRC1000
  yrc-sim --port 0 --delay-ms 0    any free port (printed on the first line of stdout), no delay
  yrc-sim --loss 0.1 --busy 0.05   drop 10 % of the requests, answer 5 % busy (0x1F / FFF6)
  yrc-sim --teach --servo-off      start in teach mode with the servo off
It runs until SIGINT (Ctrl-C) or SIGTERM, then prints its counters on stdout.

What it models (robots/yaskawa/README.md, "Emulator"):
  header checks in the protocol's order with its error codes (E4A6 identifier, E4A5 header size,
  E4A7 data size, E4A3 division, E4A2 ACK, ...); a datagram shorter than 32 bytes gets no reply.
  Status 0x72 (teach/play, remote, servo, hold, alarm, error, running), alarms 0x70/0x71, alarm
  reset 0x82, hold/servo/HLOCK 0x83, position 0x75 (R1 Cartesian, instance 101: the arm's pose in
  the base frame, tool 0; pulse instance 1: zeros, there is no joint model), B/I/D/R variables
  0x7A-0x7D (0-99), P variables 0x7F (0-127; an unwritten one is undefined, B001), plural
  0x302-0x307, job select 0x87 and start 0x86 (a job table; a started job only sets the running
  bit for its duration), Cartesian moves 0x8A (linear absolute and incremental, and joint moves as
  straight lines) on a trapezoidal speed profile. Job start and moves need remote (else 2100),
  play (2080), servo on (2070), no hold (2050) and no alarm or error (2060). Pulse moves 0x8B,
  I/O and M registers answer 0x08 (not modelled). A request arriving while another one waits for
  its reply is answered busy (FFF6) at once.

Exit codes: 0 stopped by a signal, 2 invalid options, 1 the socket could not be bound.)";

// Log lines on stderr; debug lines (every refusal, with why) only with --verbose.
struct StderrSink {
  bool verbose = false;
  static void write(void* context, int level, const char* message, std::size_t length) {
    const auto* sink = static_cast<const StderrSink*>(context);
    if (level < static_cast<int>(LogLevel::info) && !sink->verbose) return;
    const char* tag = level >= static_cast<int>(LogLevel::warn) ? "warning: " : "";
    std::cerr << "yrc-sim: " << tag << std::string_view(message, length) << std::endl;
  }
};

// "NAME=SECONDS" or "NAME" (1 s).
EmulatedJob parse_job(const std::string& text) {
  const auto equals = text.find('=');
  if (equals == std::string::npos) return {text, 1.0};
  EmulatedJob job{text.substr(0, equals), 0};
  try {
    std::size_t used = 0;
    job.duration_s = std::stod(text.substr(equals + 1), &used);
    if (used != text.size() - equals - 1) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    throw CLI::ValidationError("--job", fmt::format("`{}`: expected NAME=SECONDS", text));
  }
  return job;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app(kDescription, "yrc-sim");
  app.footer(kFooter);
  EmulatorOptions options;
  sim::SimulatedArmOptions arm_options = StandaloneArm::default_options();
  int port = options.port;
  std::vector<double> delay_ms = {options.reply_delay_min_ms, options.reply_delay_max_ms};
  std::vector<double> home(arm_options.home.begin(), arm_options.home.end());
  std::vector<std::string> jobs;
  bool teach = false, no_remote = false, servo_off = false, verbose = false;
  app.add_option("--bind", options.bind_address, "IPv4 address to listen on")
      ->capture_default_str();
  app.add_option("--port", port, "UDP port; 0: any free port (printed on stdout's first line)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  app.add_option("--delay-ms", delay_ms,
                 "reply delay in ms: MS, or MIN,MAX for a uniform draw per request")
      ->delimiter(',')
      ->expected(1, 2)
      ->type_name("MIN[,MAX]")
      ->default_str("15,20");
  app.add_option("--loss", options.packet_loss, "probability that a request is dropped")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--busy", options.busy_fraction,
                 "fraction of requests answered busy (0x1F / FFF6) without being executed")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--seed", options.seed, "seed of the delay, loss and busy draws")
      ->capture_default_str();
  app.add_option("--home", home, "start pose of the flange in the base frame (mm, deg)")
      ->delimiter(',')
      ->expected(6)
      ->type_name("X,Y,Z,Rx,Ry,Rz")
      ->default_str("0,0,400,180,0,0");
  app.add_option("--position-size", options.position_reply_size,
                 "bytes of a 0x75 position reply: 44 (6 axes, as a YRC1000) or 52")
      ->check(CLI::IsMember({44, 52}))
      ->capture_default_str();
  app.add_flag("--teach", teach, "start in teach mode (default: play)");
  app.add_flag("--no-remote", no_remote, "start with command remote off");
  app.add_flag("--servo-off", servo_off, "start with the servo off");
  app.add_option("--job", jobs,
                 "a job the controller knows and how long it runs (repeatable; replaces the "
                 "default TEST=1)")
      ->type_name("NAME=SECONDS");
  app.add_option("--max-speed", arm_options.max_speed_mm_s, "fastest linear move, mm/s")
      ->capture_default_str();
  app.add_option("--acceleration", arm_options.acceleration_mm_s2,
                 "acceleration of the trapezoidal profile, mm/s^2 (0: constant speed)")
      ->capture_default_str();
  double station_pulses_per_deg = 0;
  app.add_option("--station", station_pulses_per_deg,
                 "a station S1 (one rotary axis, a positioner) with this many pulses per degree "
                 "(default: none)")
      ->check(CLI::PositiveNumber);
  app.add_option("--station-speed", options.station_full_speed_deg_s,
                 "the station's speed at 100 %, deg/s")
      ->capture_default_str();
  app.add_flag("-v,--verbose", verbose, "log every refused request and why");

  try {
    app.parse(argc, argv);
    if (!jobs.empty()) {
      options.jobs.clear();
      for (const std::string& job : jobs) options.jobs.push_back(parse_job(job));
    }
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kInvalidInput;
  }
  options.port = static_cast<std::uint16_t>(port);
  options.reply_delay_min_ms = delay_ms.front();
  options.reply_delay_max_ms = delay_ms.back();
  options.mode = teach ? OperatingMode::teach : OperatingMode::play;
  options.remote = !no_remote;
  options.servo_on = !servo_off;
  std::copy(home.begin(), home.end(), arm_options.home.begin());
  for (const Status& s : {options.validate(), arm_options.validate()})
    if (!s) {
      std::cerr << "yrc-sim: " << s.error().what() << "\n";
      return kInvalidInput;
    }

  // Only this thread takes SIGINT and SIGTERM (the serving thread inherits the mask).
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  StderrSink sink{verbose};
  auto arm = StandaloneArm::create(arm_options, system_clock());
  if (!arm) {
    std::cerr << "yrc-sim: " << arm.error().what() << "\n";
    return kInvalidInput;
  }
  std::unique_ptr<StandaloneStation> station;
  if (station_pulses_per_deg > 0) {
    options.station_pulses_per_deg = station_pulses_per_deg;
    auto created = StandaloneStation::create(
        sim::SimulatedAxisOptions{.max_speed_deg_s = options.station_full_speed_deg_s},
        system_clock());
    if (!created) {
      std::cerr << "yrc-sim: " << created.error().what() << "\n";
      return kInvalidInput;
    }
    station = std::move(created).value();
  }
  auto emulator = ControllerEmulator::start(
      options, **arm, Logger(seamtrack_log_sink{&sink, &StderrSink::write}), station.get());
  if (!emulator) {
    std::cerr << "yrc-sim: " << emulator.error().what() << "\n";
    return kFailure;
  }
  const Endpoint bound = (*emulator)->endpoint();
  std::cout << bound.port << std::endl;  // the first line: scripts read the port from it
  std::string job_names;
  for (const EmulatedJob& job : options.jobs)
    job_names +=
        fmt::format("{}{} ({} s)", job_names.empty() ? "" : ", ", job.name, job.duration_s);
  std::cerr << fmt::format(
                   "yrc-sim: HSES on {}; {}, remote {}, servo {}; replies after {}-{} ms, loss {}, "
                   "busy {}; jobs: {}{}; Ctrl-C to stop",
                   bound.text(), teach ? "teach" : "play", no_remote ? "off" : "on",
                   servo_off ? "off" : "on", options.reply_delay_min_ms, options.reply_delay_max_ms,
                   options.packet_loss, options.busy_fraction,
                   job_names.empty() ? "none" : job_names,
                   station ? fmt::format("; station S1 at {} pulses/deg", station_pulses_per_deg)
                           : "")
            << std::endl;

  int signal = 0;
  sigwait(&stop_signals, &signal);
  (*emulator)->stop();
  std::cout << "yrc-sim: stopped by " << (signal == SIGINT ? "SIGINT" : "SIGTERM") << "; "
            << (*emulator)->counters().report() << std::endl;
  return 0;
}

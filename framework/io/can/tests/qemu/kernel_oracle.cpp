// The kernel as the oracle of our filter rules: run inside a QEMU guest with vcan0 (see
// run_kernel_oracle.sh). For each receive set-up, a CAN_RAW socket opened by open_socketcan()
// receives a fixed set of frames sent on vcan0 by a second socket; what the kernel delivers must
// be exactly what passes() predicts, in order, each with a kernel timestamp. Prints one line per
// case and "kernel oracle: all N cases passed" at the end; exit code 0 on success.
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "seamtrack/io/can_codec.hpp"
#include "seamtrack/io/socketcan.hpp"

using namespace seamtrack;
using namespace seamtrack::io;

namespace {

CanFrame data(std::uint32_t id, std::uint8_t len, bool extended = false, bool fd = false) {
  CanFrame f;
  f.id = id;
  f.len = len;
  f.extended = extended;
  f.fd = fd;
  for (int i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(id + i);
  return f;
}

CanFrame remote(std::uint32_t id, bool extended) {
  CanFrame f = data(id, 0, extended);
  f.remote = true;
  f.len = 2;
  return f;
}

CanFrame error(std::uint32_t classes) {
  CanFrame f;
  f.error = true;
  f.id = classes;
  f.len = CAN_ERR_DLC;
  return f;
}

std::string show(const CanFrame& f) {
  return fmt::format("{}{}{}{}0x{:X}/{}", f.error ? "err " : "", f.fd ? "fd " : "",
                     f.extended ? "ext " : "", f.remote ? "rtr " : "", f.id, f.len);
}

struct Case {
  const char* name;
  CanReceiveRules rules;
};

}  // namespace

int main(int argc, char** argv) {
  const std::string interface = argc > 1 ? argv[1] : "vcan0";
  const std::vector<CanFrame> frames{data(0x123, 3),
                                     data(0x223, 1),
                                     remote(0x100, false),
                                     data(0x1FF, 2, true),
                                     data(0x18FF1234, 8, true),
                                     remote(0x18FF1234, true),
                                     error(CAN_ERR_BUSOFF),
                                     error(CAN_ERR_ACK),
                                     data(0x123, 12, false, true),
                                     data(0x1FF, 64, true, true)};
  const std::vector<Case> cases{
      {"defaults", {}},
      {"mask without EFF {0x100, 0x700}", {{{0x100, 0x700}}}},
      {"exact standard and extended",
       {{CanFilter::standard(0x123), CanFilter::extended(0x18FF1234)}}},
      {"inverted {0x100, 0x700}", {{CanFilter::inverted({0x100, 0x700})}}},
      {"SFF only {0x123, EFF|EFF_MASK}", {{{0x123, CAN_EFF_FLAG | CAN_EFF_MASK}}}},
      {"error mask BUSOFF", {{CanFilter::standard(0x123)}, CAN_ERR_BUSOFF}},
      {"error mask all", {{}, CAN_ERR_MASK}},
      {"no filters", {{}}},
      {"FD frames on", {{{0, 0}}, 0, true}},
      {"FD with a filter", {{CanFilter::standard(0x123)}, 0, true}},
      {"error-class filter {0, ERR|ACK}", {{{0, CAN_ERR_FLAG | CAN_ERR_ACK}}}},
      {"overlapping filters deliver once", {{{0, 0}, {0x123, 0x7FF}, CanFilter::standard(0x123)}}},
  };

  const int sender = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  const int on = 1;
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(::if_nametoindex(interface.c_str()));
  if (sender < 0 || ::setsockopt(sender, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) != 0 ||
      ::bind(sender, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    std::perror("kernel oracle: sender socket");
    return 2;
  }

  int failed = 0;
  for (const Case& c : cases) {
    SocketCanOptions o;
    o.interface = interface;
    o.rules = c.rules;
    auto receiver = open_socketcan(o);
    if (!receiver) {
      fmt::print("FAIL {}: {}\n", c.name, receiver.error().what());
      ++failed;
      continue;
    }
    std::vector<CanFrame> expected;
    for (const CanFrame& f : frames) {
      auto record = encode_socketcan(f);
      if (::write(sender, record->data(), record->size()) != static_cast<ssize_t>(record->size()))
        std::perror("kernel oracle: write");
      if (passes(c.rules, f)) expected.push_back(f);
    }
    std::vector<CanFrame> got;
    for (;;) {
      auto r = (*receiver)->receive(Timestamp::now() + std::chrono::milliseconds(200));
      if (!r || !*r) break;
      got.push_back((*r)->frame);
    }
    const bool stamped = (*receiver)->kernel_timestamps() == got.size();
    if (got == expected && stamped) {
      fmt::print("ok   {} ({} of {} frames)\n", c.name, got.size(), frames.size());
      continue;
    }
    ++failed;
    fmt::print("FAIL {}{}\n  kernel:", c.name, stamped ? "" : " (frames without SO_TIMESTAMP)");
    for (const CanFrame& f : got) fmt::print(" {}", show(f));
    fmt::print("\n  passes():");
    for (const CanFrame& f : expected) fmt::print(" {}", show(f));
    fmt::print("\n");
  }
  SocketCanOptions missing;
  missing.interface = "nosuch0";
  auto none = open_socketcan(missing);
  if (none || none.error().code != ErrorCode::not_found) {
    fmt::print("FAIL an unknown interface is not_found\n");
    ++failed;
  }
  if (failed == 0)
    fmt::print("kernel oracle: all {} cases passed\n", cases.size() + 1);
  else
    fmt::print("kernel oracle: {} failed\n", failed);
  return failed == 0 ? 0 : 1;
}

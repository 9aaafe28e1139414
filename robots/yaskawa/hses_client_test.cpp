// The client rules (docs/yaskawa.md) against a scripted controller on 127.0.0.1.
#include <atomic>
#include <functional>
#include <thread>

#include <gtest/gtest.h>

#include "hses_client.hpp"

namespace seamtrack::yaskawa {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// A controller that answers each request through `script` (request number, request) on its own
// thread; the script sends what it likes through `send` (any number of datagrams, from the
// controller's socket or from a stranger's).
class ScriptedController {
 public:
  using Send = std::function<void(const Reply&, bool from_stranger)>;
  using Script = std::function<void(int n, const Request& request, const Send& send)>;

  explicit ScriptedController(Script script)
      : socket_(std::move(UdpSocket::bind({0x7F000001, 0}).value())),
        stranger_(std::move(UdpSocket::bind({0x7F000001, 0}).value())),
        script_(std::move(script)),
        thread_([this](std::stop_token stop) { serve(stop); }) {}
  ~ScriptedController() { thread_.request_stop(); }

  [[nodiscard]] Endpoint endpoint() const { return socket_.local(); }
  [[nodiscard]] int requests() const { return requests_.load(); }

 private:
  void serve(const std::stop_token& stop) {
    std::array<std::uint8_t, 600> buffer{};
    while (!stop.stop_requested()) {
      auto got = socket_.receive(buffer, Clock::now() + 20ms);
      if (!got || !*got) continue;
      auto request = decode_request(std::span(buffer.data(), (*got)->size));
      if (!request) continue;
      const Endpoint client = (*got)->from;
      const int n = requests_++;
      script_(n, *request, [&](const Reply& reply, bool from_stranger) {
        const auto bytes = encode(reply).value();
        (void)(from_stranger ? stranger_ : socket_).send_to(client, bytes);
      });
    }
  }

  UdpSocket socket_, stranger_;
  Script script_;
  std::atomic<int> requests_{0};
  std::jthread thread_;
};

RobotStatus play_remote_servo_on() {
  RobotStatus s;
  s.play = s.remote = s.servo_on = s.one_cycle = true;
  return s;
}

Reply status_reply(const Request& request) {
  return to_reply(request.header, play_remote_servo_on()).value();
}

std::unique_ptr<HsesClient> client_of(const ScriptedController& controller,
                                      std::chrono::milliseconds timeout = 100ms) {
  ClientOptions options;
  options.controller = controller.endpoint();
  options.timeout = timeout;
  options.busy_pause = 1ms;
  auto client = HsesClient::open(options);
  EXPECT_TRUE(client.ok()) << client.error().what();
  return std::move(client).value();
}

TEST(HsesClient, ReadsTheStatusWithTheRoundTripsTimes) {
  ScriptedController controller([](int, const Request& r, const ScriptedController::Send& send) {
    send(status_reply(r), false);
  });
  auto client = client_of(controller);
  const auto before = Clock::now();
  auto status = client->read(StatusRead{});
  ASSERT_TRUE(status.ok()) << status.error().what();
  EXPECT_EQ(status->value, play_remote_servo_on());
  EXPECT_LE(before, status->sent);
  EXPECT_LE(status->sent, status->midpoint());
  EXPECT_LE(status->midpoint(), status->received);
  EXPECT_EQ(client->counters().requests, 1u);
  EXPECT_EQ(client->counters().replies, 1u);
}

TEST(HsesClient, EachRequestTakesTheNextRequestId) {
  std::vector<int> ids;
  ScriptedController controller([&](int, const Request& r, const ScriptedController::Send& send) {
    ids.push_back(r.header.request_id);
    send(status_reply(r), false);
  });
  auto client = client_of(controller);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(client->read(StatusRead{}).ok());
  EXPECT_EQ(ids, (std::vector<int>{0, 1, 2}));
}

TEST(HsesClient, DropsStaleDuplicateAndForeignRepliesAndTakesTheMatchingOne) {
  ScriptedController controller([](int, const Request& r, const ScriptedController::Send& send) {
    Reply stale = status_reply(r);
    stale.header.request_id = static_cast<std::uint8_t>(r.header.request_id - 1);
    send(stale, false);           // a late answer to an earlier request
    send(status_reply(r), true);  // the right ID, from another port
    Reply right = status_reply(r);
    send(right, false);  // the one
    send(right, false);  // a duplicate: stale for the next request
  });
  auto client = client_of(controller);
  ASSERT_TRUE(client->read(StatusRead{}).ok());
  ASSERT_TRUE(client->read(StatusRead{}).ok());
  const ClientCounters c = client->counters();
  EXPECT_EQ(c.replies, 2u);
  EXPECT_EQ(c.foreign, 2u);
  EXPECT_EQ(c.stale, 3u);  // two earlier-ID answers and the first duplicate
}

TEST(HsesClient, RetriesAReadAfterATimeout) {
  ScriptedController controller([](int n, const Request& r, const ScriptedController::Send& send) {
    if (n == 0) return;  // the first request is lost
    send(status_reply(r), false);
  });
  auto client = client_of(controller, 50ms);
  auto status = client->read(StatusRead{});
  ASSERT_TRUE(status.ok()) << status.error().what();
  EXPECT_EQ(controller.requests(), 2);
  EXPECT_EQ(client->counters().timeouts, 1u);
}

TEST(HsesClient, GivesUpOnAReadAfterItsRetriesWithATimeout) {
  ScriptedController controller([](int, const Request&, const ScriptedController::Send&) {});
  auto client = client_of(controller, 30ms);
  auto status = client->read(StatusRead{});
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, ErrorCode::timeout);
  EXPECT_NE(status.error().message.find("3 attempts"), std::string::npos) << status.error().message;
  EXPECT_EQ(controller.requests(), 3);
}

TEST(HsesClient, NeverSendsACommandTwiceAfterATimeoutAndSaysItIsNotConfirmed) {
  ScriptedController controller([](int, const Request&, const ScriptedController::Send&) {});
  auto client = client_of(controller, 30ms);
  const Status s = client->command(JobStart{});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::timeout);
  EXPECT_NE(s.error().message.find("not confirmed"), std::string::npos) << s.error().message;
  std::this_thread::sleep_for(60ms);
  EXPECT_EQ(controller.requests(), 1);
}

TEST(HsesClient, SendsACommandAgainOnlyAfterABusyReply) {
  ScriptedController controller([](int n, const Request& r, const ScriptedController::Send& send) {
    if (n < 2) {
      send(refusal_reply(r.header, {status::error, added_status::too_many_requests, "busy"}),
           false);
      return;
    }
    send(reply_to(r.header), false);
  });
  auto client = client_of(controller);
  const Status s = client->command(JobStart{});
  ASSERT_TRUE(s.ok()) << s.error().what();
  EXPECT_EQ(controller.requests(), 3);
  EXPECT_EQ(client->counters().busy, 2u);
}

TEST(HsesClient, ARefusalIsAnErrorWithTheControllersReason) {
  ScriptedController controller([](int, const Request& r, const ScriptedController::Send& send) {
    send(refusal_reply(r.header, {status::error, 0x2070, "servo off"}), false);
  });
  auto client = client_of(controller);
  const Status s = client->command(JobStart{});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("2070"), std::string::npos) << s.error().message;
  EXPECT_EQ(controller.requests(), 1);
}

TEST(HsesClient, RefusesANonPositiveTimeout) {
  ClientOptions options;
  options.controller = {0x7F000001, 10040};
  options.timeout = 0ms;
  EXPECT_FALSE(HsesClient::open(options).ok());
}

TEST(UdpSocket, ReceiveWaitsUntilTheDeadlineAndNoLonger) {
  auto socket = UdpSocket::bind({0x7F000001, 0});
  ASSERT_TRUE(socket.ok());
  std::array<std::uint8_t, 16> buffer{};
  const auto start = Clock::now();
  auto got = socket->receive(buffer, start + 30ms);
  ASSERT_TRUE(got.ok());
  EXPECT_FALSE(got->has_value());
  EXPECT_GE(Clock::now() - start, 30ms);
}

TEST(UdpSocket, ResolvesNumericAddressesAndNamesTheOnesItCannot) {
  auto e = resolve("127.0.0.1", 10040);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->text(), "127.0.0.1:10040");
  auto bad = resolve("", 10040);  // fails without asking a name server: tests stay on loopback
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("cannot resolve"), std::string::npos) << bad.error().message;
}

}  // namespace
}  // namespace seamtrack::yaskawa

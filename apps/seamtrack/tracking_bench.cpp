#include "tracking_bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <numbers>
#include <random>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "seamtrack/host/instance.hpp"
#include "seamtrack/host/manifest.hpp"
#include "seamtrack/host/plugin_registry.hpp"
#include "seamtrack/tracking/tracker.hpp"
#include "seamtrack/virtual/world.hpp"

namespace seamtrack::cli {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

// One profile on its way from the producer to the tracker.
struct Item {
  Profile profile;
  TimedPose flange;
};

// A bounded queue between the producer and the consumer: a full queue drops the new profile (a
// real frame grabber drops frames it has no buffer for) and counts it.
class ProfileQueue {
 public:
  explicit ProfileQueue(std::size_t capacity) : capacity_(capacity) {}
  void push(Item item) {
    {
      std::lock_guard lock(mutex_);
      if (items_.size() >= capacity_) {
        ++dropped_;
        return;
      }
      items_.push_back(std::move(item));
    }
    ready_.notify_one();
  }
  void close() {
    {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    ready_.notify_one();
  }
  // Waits for the next item; false once closed and empty.
  bool pop(Item& item) {
    std::unique_lock lock(mutex_);
    ready_.wait(lock, [&] { return !items_.empty() || closed_; });
    if (items_.empty()) return false;
    item = std::move(items_.front());
    items_.pop_front();
    return true;
  }
  [[nodiscard]] std::size_t dropped() const {
    std::lock_guard lock(mutex_);
    return dropped_;
  }

 private:
  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<Item> items_;
  std::size_t dropped_ = 0;
  bool closed_ = false;
};

// Lap-joint profiles in the sensor frame, one point per column: the upper sheet nearer the head
// (z = 110 mm) on −y, the lower one 2 mm further on +y, the edge swaying by 0.5 mm from profile to
// profile, 0.01 mm of noise and now and then a spatter spike.
std::vector<Profile> lap_profiles(int count, int points, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 0.01);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Profile> profiles(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    Profile& p = profiles[static_cast<std::size_t>(k)];
    const double edge = 0.5 * std::sin(k / 40.0);
    p.points.resize(static_cast<std::size_t>(points));
    p.sensor_points.resize(static_cast<std::size_t>(points));
    for (int i = 0; i < points; ++i) {
      const double y = -20 + 40.0 * i / (points - 1);
      double z = (y < edge ? 110.0 : 112.0) + noise(rng);
      if (u(rng) < 0.002) z -= 1 + 2 * u(rng);  // spatter towards the head
      p.points[static_cast<std::size_t>(i)] = {static_cast<double>(i), 512, 200, 3};
      p.sensor_points[static_cast<std::size_t>(i)] = Eigen::Vector3d(0, y, z);
    }
  }
  return profiles;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

// The plugin `name` from the registry, configured with `params` (YAML) over its defaults and
// activated.
template <class Instance>
Result<std::unique_ptr<Instance>> start_plugin(host::PluginRegistry& registry, const char* name,
                                               const char* id, const char* params) {
  auto library = registry.find(name);
  if (!library) return library.error();
  std::vector<host::Diagnostic> diagnostics;
  const ParamSet p =
      host::validate_params(YAML::Load(params), (*library)->info(), "params", {}, diagnostics);
  if (!diagnostics.empty())
    return make_error(ErrorCode::invalid_argument, diagnostics.front().message);
  auto instance = host::instantiate<Instance>(*library, id);
  if (!instance) return instance.error();
  if (Status s = (*instance)->configure(p); !s) return s.error();
  if (Status s = (*instance)->activate(); !s) return s.error();
  return instance;
}

struct RunResult {
  std::vector<double> latency_ms, detect_us, track_us, correct_us;
  std::size_t dropped = 0, corrections = 0, edges = 0;
  double seconds = 0;
  tracking::TrackerStats stats;
};

// One run; `chain` false stops after detection (the baseline).
Result<RunResult> run(const TrackingBenchOptions& o, const std::vector<Profile>& profiles,
                      host::DetectorInstance& detector, host::RobotLinkInstance& robot,
                      bool chain) {
  const model::Parameters head = virtual_cell::virtual_head_datasheet();
  const Pose hand_eye = model::hand_eye_pose(head);
  // The flange looks straight down and travels along +X of the base at the bench's speed.
  Pose flange0 = pose_from_yaskawa({500, 0, 400, 180, 0, 0});
  const Eigen::Vector3d travel = Eigen::Vector3d::UnitX();
  const auto flange_at = [&](double t_s) {
    Pose f = flange0;
    f.translation() += o.speed_mm_s * t_s * travel;
    return f;
  };
  // The reference: the nominal seam, where the sensor frame's (0, 0, 110) mm runs.
  const double length = o.speed_mm_s * o.profiles / o.rate_hz + 2 * o.look_ahead_mm + 10;
  const Eigen::Vector3d seam0 = flange0 * hand_eye * Eigen::Vector3d(0, 0, 110);
  auto reference = tracking::SeamPath::straight(seam0 - o.look_ahead_mm * travel,
                                                seam0 + length * travel, Eigen::Vector3d::UnitZ());
  if (!reference) return reference.error();
  tracking::Tracker tracker(*reference, {});

  ProfileQueue queue(256);
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o.rate_hz));
  const Clock::time_point start = Clock::now() + std::chrono::milliseconds(20);
  std::thread producer([&] {
    for (int k = 0; k < o.profiles; ++k) {
      std::this_thread::sleep_until(start + k * period);
      Item item{profiles[static_cast<std::size_t>(k) % profiles.size()], {}};
      item.profile.trigger_time = Timestamp::now();
      item.profile.frame_id = static_cast<std::uint64_t>(k);
      item.flange = {item.profile.trigger_time, flange_at(k / o.rate_hz)};
      queue.push(std::move(item));
    }
    queue.close();
  });

  RunResult r;
  r.latency_ms.reserve(static_cast<std::size_t>(o.profiles));
  Scan scan;
  scan.parameters = head;
  scan.profiles.resize(1);
  scan.poses.resize(1);
  Item item;
  Status failure;
  while (queue.pop(item)) {
    if (!failure) continue;  // drain after an error, so the producer can finish
    const auto t0 = Clock::now();
    scan.profiles[0] = std::move(item.profile);
    scan.poses[0] = item.flange;
    auto detection = detector.detect(scan);
    if (!detection) {
      failure = detection.error();
      continue;
    }
    const auto t1 = Clock::now();
    r.detect_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    const Timestamp trigger = scan.profiles[0].trigger_time;
    if (chain) {
      for (const Feature& f : detection->features) {
        if (f.type != "lap-edge") continue;
        tracker.add(f.point, trigger, f.confidence);
        ++r.edges;
      }
      // The torch: the programmed laser point, look-ahead behind along the travel.
      const Eigen::Vector3d laser = item.flange.pose * hand_eye * Eigen::Vector3d(0, 0, 110);
      const tracking::Correction c =
          tracker.update(tracker.torch_s(laser - o.look_ahead_mm * travel), Timestamp::now());
      const auto t2 = Clock::now();
      r.track_us.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
      if (c.state == tracking::TrackState::lost) {
        failure = make_error(ErrorCode::internal, "the bench lost its seam: " + c.message);
        continue;
      }
      if (Status s = robot.set_path_offset(c.offset_mm, c.age); !s) {
        failure = s;
        continue;
      }
      ++r.corrections;
      r.correct_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t2).count());
    }
    r.latency_ms.push_back(
        std::chrono::duration<double, std::milli>(Timestamp::now() - trigger).count());
  }
  producer.join();
  if (!failure) return failure.error();
  r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  r.dropped = queue.dropped();
  r.stats = tracker.stats();
  return r;
}

json summary(const RunResult& r) {
  return {{"latency_median_ms", percentile(r.latency_ms, 0.5)},
          {"latency_p99_ms", percentile(r.latency_ms, 0.99)},
          {"latency_max_ms", percentile(r.latency_ms, 1.0)},
          {"profiles_per_s", static_cast<double>(r.latency_ms.size()) / r.seconds},
          {"dropped", r.dropped}};
}

}  // namespace

Result<json> bench_tracking(const TrackingBenchOptions& o, const Output& out) {
  if (!(o.rate_hz > 0) || o.profiles < 100 || o.points < 64)
    return make_error(ErrorCode::invalid_argument,
                      "bench tracking needs --rate > 0, --profiles >= 100 and --points >= 64");
  host::PluginRegistry registry;
  registry.scan(host::standard_search_dirs({}, "none"));
  auto detector = start_plugin<host::DetectorInstance>(registry, "lap-seam", "edge", "{}");
  if (!detector) return detector.error();
  auto robot = start_plugin<host::RobotLinkInstance>(registry, "simulated-robot", "r1",
                                                     "{repeatability_mm: 0}");
  if (!robot) return robot.error();
  const std::vector<Profile> profiles = lap_profiles(500, o.points, 1);

  auto baseline = run(o, profiles, **detector, **robot, false);
  if (!baseline) return baseline.error();
  const json floor = summary(*baseline);
  out.say("  detection only : median {:.3f} ms, p99 {:.3f} ms, {:.0f} profiles/s, {} dropped",
          floor["latency_median_ms"].get<double>(), floor["latency_p99_ms"].get<double>(),
          floor["profiles_per_s"].get<double>(), baseline->dropped);
  auto chain = run(o, profiles, **detector, **robot, true);
  if (!chain) return chain.error();
  (void)(*robot)->deactivate();
  json result = summary(*chain);
  out.say(
      "  + buffer, tracker, path correction: median {:.3f} ms, p99 {:.3f} ms, {:.0f} profiles/s, "
      "{} dropped",
      result["latency_median_ms"].get<double>(), result["latency_p99_ms"].get<double>(),
      result["profiles_per_s"].get<double>(), chain->dropped);
  result["rate_hz"] = o.rate_hz;
  result["profiles"] = o.profiles;
  result["points_per_profile"] = o.points;
  result["corrections"] = chain->corrections;
  result["edges"] = chain->edges;
  result["limited"] = chain->stats.limited;
  result["holding"] = chain->stats.holding;
  result["stages_median_us"] = {{"detect", percentile(chain->detect_us, 0.5)},
                                {"track", percentile(chain->track_us, 0.5)},
                                {"correct", percentile(chain->correct_us, 0.5)}};
  result["detection_only"] = floor;
  result["p99_ratio"] = result["latency_p99_ms"].get<double>() /
                        std::max(1e-9, floor["latency_p99_ms"].get<double>());
  return result;
}

}  // namespace seamtrack::cli

// example-replay-robot: a vendor-style robot-link plugin written only against the installed SDK.
// It replays a recorded pose log (CSV: t_s, x_mm, y_mm, z_mm, rx_deg, ry_deg, rz_deg[, ...], with a
// header line; `seamtrack demo` writes one as poses.csv) in real time from activation, so a
// recorded robot motion can drive the rest of a cell. Everything a real plugin needs is here: a
// declared schema, configure/activate/cleanup, errors as values, logging through the host.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <vector>

#include <seamtrack/sdk.hpp>

namespace {

using namespace seamtrack;

constexpr ParamSpec kParams[] = {
    param::required(
        param::string("file", "", nullptr, "pose log to replay (CSV with a header line)")),
    param::number("speed_factor", "", 1.0, {0.01, 100.0}, "replay speed relative to the recording"),
    param::boolean("loop", false, "start again at the end instead of holding the last pose"),
};

struct Sample {
  double t_s;
  Pose pose;
};

// Reads the log; an error names the file and the line.
Result<std::vector<Sample>> read_log(const std::string& file) {
  std::ifstream in(file);
  if (!in) return make_error(ErrorCode::not_found, "cannot open the pose log", file);
  std::vector<Sample> samples;
  std::string line;
  std::getline(in, line);  // header
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    double t = 0;
    YaskawaPose p;
    if (!(fields >> t >> p.x_mm >> p.y_mm >> p.z_mm >> p.rx_deg >> p.ry_deg >> p.rz_deg))
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("line {}: expected t_s,x,y,z,rx,ry,rz", number), file);
    if (!samples.empty() && t < samples.back().t_s)
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("line {}: time goes backwards", number), file);
    samples.push_back({t, pose_from_yaskawa(p)});
  }
  if (samples.empty()) return make_error(ErrorCode::invalid_argument, "the log has no poses", file);
  return samples;
}

class ReplayRobot final : public RobotLink {
 public:
  Status on_configure(const ParamSet& params) override {
    auto file = params.get_string("file");
    auto speed = params.get_number("speed_factor");
    auto loop = params.get_bool("loop");
    if (Status s = first_error(file, speed, loop); !s) return s;
    auto samples = read_log(*file);
    if (!samples) return samples.error();
    std::lock_guard lock(mutex_);
    samples_ = std::move(samples).value();
    speed_factor_ = *speed;
    loop_ = *loop;
    log().info("{} poses over {:.2f} s from {}", samples_.size(), samples_.back().t_s, *file);
    return {};
  }
  Status on_activate() override {
    std::lock_guard lock(mutex_);
    start_ = Timestamp::now();
    return {};
  }
  Status on_deactivate() override {
    std::lock_guard lock(mutex_);
    start_.reset();  // back to the first pose; the next activation replays from the start
    return {};
  }
  Status on_cleanup() override {
    std::lock_guard lock(mutex_);
    samples_.clear();
    return {};
  }

  // While inactive the first pose; while active the recorded pose at the elapsed replay time.
  Result<TimedPose> read_pose() override {
    std::lock_guard lock(mutex_);
    const Timestamp now = Timestamp::now();
    double t = start_ ? (now - *start_).count() * 1e-9 * speed_factor_ + samples_.front().t_s
                      : samples_.front().t_s;
    const double span = samples_.back().t_s - samples_.front().t_s;
    if (loop_ && span > 0) t = samples_.front().t_s + std::fmod(t - samples_.front().t_s, span);
    auto after =
        std::find_if(samples_.begin(), samples_.end(), [t](const Sample& s) { return s.t_s >= t; });
    if (after == samples_.end()) return TimedPose{now, samples_.back().pose};
    if (after == samples_.begin()) return TimedPose{now, after->pose};
    const Sample& before = *(after - 1);
    const double s = (t - before.t_s) / std::max(after->t_s - before.t_s, 1e-12);
    return TimedPose{now, interpolate(before.pose, after->pose, s)};
  }

 private:
  std::mutex mutex_;
  std::vector<Sample> samples_;
  double speed_factor_ = 1;
  bool loop_ = false;
  std::optional<Timestamp> start_;
};

}  // namespace

SEAMTRACK_PLUGIN(ReplayRobot, "example-replay-robot", "1.0.0", "Example Vendor",
                 "replays a recorded pose log (example of an out-of-tree plugin)", kParams)

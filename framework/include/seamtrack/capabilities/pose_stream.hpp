// Capability of a robot link: a pose stream, sampled by the link's own thread at a steady rate,
// for a tracker that needs the pose at each camera trigger without a round trip per profile.
#pragma once

#include <cstdint>
#include <string_view>

#include "seamtrack/error.hpp"
#include "seamtrack/pose.hpp"
#include "seamtrack/time.hpp"

namespace seamtrack {

struct PoseStreamStats {
  std::uint64_t samples = 0;  // poses received
  std::uint64_t missed = 0;   // requests without a reply: each leaves a gap
  Duration largest_gap{0};    // longest time between two consecutive samples
  double rate_hz = 0;         // samples per second since the start
};

class PoseStream {
 public:
  static constexpr std::string_view capability_id = "seamtrack.pose-stream.v1";
  virtual ~PoseStream() = default;

  virtual Status start_streaming(double rate_hz) = 0;
  virtual Status stop_streaming() = 0;
  // The streamed pose at `t` (the link's clock): interpolated between samples, refused across a
  // gap (unavailable), never bridged silently.
  virtual Result<Pose> streamed_pose_at(Timestamp t) = 0;
  [[nodiscard]] virtual PoseStreamStats stream_stats() const = 0;
};

}  // namespace seamtrack

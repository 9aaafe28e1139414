// `seamtrack bench tracking`: a profile stream at a fixed rate (1 kHz by default) through the
// real chain in one process: the lap-seam detector plugin, the look-ahead buffer and tracker, and
// the simulated robot's path-correction capability. A producer thread stamps each profile at its
// trigger time; the latency is from that stamp to the correction accepted by the robot link. The
// baseline, run side by side on the same stream, is detection alone (the floor the tracking adds
// to).
#pragma once

#include <nlohmann/json.hpp>

#include "output.hpp"
#include "seamtrack/error.hpp"

namespace seamtrack::cli {

struct TrackingBenchOptions {
  double rate_hz = 1000;
  int profiles = 5000;        // per run
  int points = 1280;          // per profile (one per image column)
  double speed_mm_s = 20;     // travel speed
  double look_ahead_mm = 30;  // laser line ahead of the torch
};

// JSON: latency_median_ms, latency_p99_ms, latency_max_ms, profiles_per_s, dropped, corrections,
// stages_median_us (detect, track, correct), and detection_only (the baseline: latency_median_ms,
// latency_p99_ms, profiles_per_s), p99_ratio (chain over baseline).
Result<nlohmann::json> bench_tracking(const TrackingBenchOptions& options, const Output& out);

}  // namespace seamtrack::cli

// The line extraction's benchmark core (`seamtrack bench extraction`): our extractor against a
// memory floor and a straightforward OpenCV baseline, on the same rendered frames, in one process.
#pragma once

#include "seamtrack/error.hpp"

namespace seamtrack::sensors {

struct ExtractionBenchOptions {
  int width = 1280, height = 1024;
  int frames = 8;  // distinct rendered frames, reused round-robin
  double seconds_per_measurement = 1.0;
  int threads = 0;  // 0 = std::thread::hardware_concurrency()
  unsigned seed = 1;

  [[nodiscard]] Status validate() const;
};

struct ExtractionBenchResult {
  // Throughputs, each measured for about seconds_per_measurement in 5 rounds that take turns (so
  // that a change in the machine's speed costs all alike); single-thread but for the threaded one.
  double frames_per_s;           // LineExtractor::extract, reusing its output vector
  double floor_frames_per_s;     // one vectorised pass summing every byte of the frame
  double baseline_frames_per_s;  // OpenCV: transpose, then per column minMaxLoc + 3-point Gaussian
  double floor_ratio;            // our time per frame / the floor's
  double speedup_vs_baseline;    // our frames/s / the baseline's
  int threads;
  double threaded_frames_per_s;  // our extractor on `threads` threads, each on its own frames
  double scaling;                // threaded / single
  double rms_error_px;           // ours against the rendered truth, over all frames' columns
  double baseline_rms_error_px;
  int width, height;
};

// Renders the frames (stripe sigma 1.5 px, peak 200 DN, background 8 DN, noise sigma 2 DN,
// stripe_render.hpp) and measures. Fails on invalid options.
Result<ExtractionBenchResult> run_extraction_bench(const ExtractionBenchOptions& options);

}  // namespace seamtrack::sensors

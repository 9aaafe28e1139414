// The benchmark core runs end to end and reports sane values (no timing is asserted: that is for
// `seamtrack bench extraction` on a quiet machine).
#include "extraction_bench.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace seamtrack::sensors {
namespace {

TEST(ExtractionBenchOptions, DefaultsAreValid) {
  EXPECT_TRUE(ExtractionBenchOptions{}.validate().ok());
  ExtractionBenchOptions o;
  o.height = 100;  // too short for the stripe across 1280 columns
  o.frames = 0;
  const Status s = o.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("height"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("frames"), std::string::npos) << s.error().message;
  EXPECT_FALSE(run_extraction_bench(o).ok());
}

TEST(ExtractionBench, ATinyRunReportsFinitePositiveNumbers) {
  ExtractionBenchOptions o;
  o.frames = 2;
  o.seconds_per_measurement = 0.05;
  const Result<ExtractionBenchResult> r = run_extraction_bench(o);
  ASSERT_TRUE(r.ok()) << r.error().what();
  for (const double v : {r->frames_per_s, r->floor_frames_per_s, r->baseline_frames_per_s,
                         r->floor_ratio, r->speedup_vs_baseline, r->threaded_frames_per_s,
                         r->scaling, r->rms_error_px, r->baseline_rms_error_px}) {
    EXPECT_TRUE(std::isfinite(v));
    EXPECT_GT(v, 0);
  }
  EXPECT_GE(r->threads, 1);
  EXPECT_LT(r->rms_error_px, 0.05);
  EXPECT_EQ(r->width, 1280);
  EXPECT_EQ(r->height, 1024);
}

}  // namespace
}  // namespace seamtrack::sensors

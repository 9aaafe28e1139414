#include "extraction_bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <latch>
#include <limits>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

#include "line_extraction.hpp"
#include "seamtrack/options.hpp"
#include "stripe_render.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace seamtrack::sensors {
namespace {

using Clock = std::chrono::steady_clock;

// The results of every measured call end here, so that no call can be optimised away.
volatile double g_sink = 0;

// --- the memory floor: one pass over every byte, as fast as the machine reads ---------------
using ByteSum = std::uint64_t (*)(const std::uint8_t*, std::size_t);

std::uint64_t sum_bytes_scalar(const std::uint8_t* p, std::size_t n) {
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += p[i];
  return sum;
}

#if defined(__x86_64__) || defined(__i386__)
// PSADBW against zero adds 8 bytes into a 64-bit lane per instruction: one load, one SAD and one
// add per vector, the least work a read of every byte can be. Two accumulators hide the latency.
std::uint64_t sum_bytes_sse2(const std::uint8_t* p, std::size_t n) {
  const __m128i zero = _mm_setzero_si128();
  __m128i a = zero, b = zero;
  std::size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    a = _mm_add_epi64(a,
                      _mm_sad_epu8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i)), zero));
    b = _mm_add_epi64(
        b, _mm_sad_epu8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i + 16)), zero));
  }
  a = _mm_add_epi64(a, b);
  return static_cast<std::uint64_t>(_mm_cvtsi128_si64(a)) +
         static_cast<std::uint64_t>(_mm_cvtsi128_si64(_mm_unpackhi_epi64(a, a))) +
         sum_bytes_scalar(p + i, n - i);
}

__attribute__((target("avx2"))) std::uint64_t sum_bytes_avx2(const std::uint8_t* p, std::size_t n) {
  const __m256i zero = _mm256_setzero_si256();
  __m256i a = zero, b = zero;
  std::size_t i = 0;
  for (; i + 64 <= n; i += 64) {
    a = _mm256_add_epi64(
        a, _mm256_sad_epu8(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + i)), zero));
    b = _mm256_add_epi64(
        b, _mm256_sad_epu8(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + i + 32)), zero));
  }
  a = _mm256_add_epi64(a, b);
  alignas(32) std::uint64_t lanes[4];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), a);
  return lanes[0] + lanes[1] + lanes[2] + lanes[3] + sum_bytes_sse2(p + i, n - i);
}
#endif

ByteSum fastest_byte_sum() {
#if defined(__x86_64__) || defined(__i386__)
  return __builtin_cpu_supports("avx2") ? sum_bytes_avx2 : sum_bytes_sse2;
#else
  return sum_bytes_scalar;
#endif
}

std::uint64_t sum_bytes(ByteSum sum, const ImageView& image) {
  if (image.stride == image.width)
    return sum(image.data, static_cast<std::size_t>(image.width) * image.height);
  std::uint64_t total = 0;
  for (int r = 0; r < image.height; ++r) total += sum(image.data + r * image.stride, image.width);
  return total;
}

// --- the baseline: what one would write first with OpenCV -----------------------------------
// Per column the brightest pixel (cv::minMaxLoc), then a Gaussian through it and its two
// neighbours. The frame is transposed first so that each column is a contiguous row: minMaxLoc
// on a strided column ROI gives the same points, only much slower.
class OpenCvBaseline {
 public:
  void extract(const ImageView& image, std::vector<ProfilePoint>& out) {
    const cv::Mat frame(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.data),
                        static_cast<std::size_t>(image.stride));
    cv::transpose(frame, columns_);
    out.clear();
    for (int u = 0; u < image.width; ++u) {
      const cv::Mat column = columns_.row(u);
      double peak = 0;
      cv::Point at;
      cv::minMaxLoc(column, nullptr, &peak, nullptr, &at);
      const std::uint8_t* c = column.ptr<std::uint8_t>(0);
      const int r = std::clamp(at.x, 1, image.height - 2);
      auto ln = [&](int row) { return std::log(std::max<double>(c[row], 1)); };
      const double a = ln(r - 1), b = ln(r), d = ln(r + 1), curvature = a - 2 * b + d;
      const double offset = curvature < 0 ? std::clamp(0.5 * (a - d) / curvature, -0.5, 0.5) : 0;
      out.push_back(ProfilePoint{static_cast<double>(u), r + offset, static_cast<float>(peak), 0});
    }
  }

 private:
  cv::Mat columns_;
};

// --- measuring ------------------------------------------------------------------------------
struct Throughput {
  long frames = 0;
  double seconds = 0;
  [[nodiscard]] double per_second() const { return frames / seconds; }
};

// Calls work(i) for i = 0, 1, ... until `seconds` have passed (at least once).
template <class Work>
Throughput run_for(double seconds, Work&& work) {
  Throughput t;
  const Clock::time_point start = Clock::now();
  do {
    work(t.frames++);
    t.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  } while (t.seconds < seconds);
  return t;
}

void operator+=(Throughput& a, const Throughput& b) {
  a.frames += b.frames;
  a.seconds += b.seconds;
}

// extract(image, points) over all frames.
template <class Extract>
double rms_error(const std::vector<RenderedStripes>& frames, Extract&& extract) {
  double sum = 0;
  long n = 0;
  std::vector<ProfilePoint> points;
  for (const RenderedStripes& frame : frames) {
    extract(frame.view(), points);
    for (const ProfilePoint& p : points) sum += std::pow(p.v - frame.true_centre(int(p.u)), 2);
    n += static_cast<long>(points.size());
  }
  return n > 0 ? std::sqrt(sum / n) : std::numeric_limits<double>::infinity();
}

// The stripe's middle row at the image's middle row.
double centre_shift(const ExtractionBenchOptions& o) {
  return 0.5 * o.height - 500 - 0.0371 * 0.5 * o.width;
}

}  // namespace

Status ExtractionBenchOptions::validate() const {
  OptionChecker check("ExtractionBenchOptions");
  check.in_range("width", width, 1, 16384);
  // The stripe's centres span 0.0371 rows per column plus 40 rows; 64 rows to spare.
  check.in_range("height", height, std::ceil(0.0371 * width) + 40 + 64, 16384);
  check.in_range("frames", frames, 1, 1000);
  check.positive("seconds_per_measurement", seconds_per_measurement);
  check.in_range("threads", threads, 0, 1024);
  return check.status();
}

Result<ExtractionBenchResult> run_extraction_bench(const ExtractionBenchOptions& options) {
  if (Status s = options.validate(); !s) return std::move(s).error();
  const ExtractionBenchOptions& o = options;
  std::vector<RenderedStripes> frames;
  frames.reserve(static_cast<std::size_t>(o.frames));
  for (int i = 0; i < o.frames; ++i)
    frames.emplace_back(std::vector<Stripe>{{1.5, 200}}, 8, 2, o.seed + i, o.width, o.height,
                        centre_shift(o));
  auto frame = [&](long i) { return frames[static_cast<std::size_t>(i % o.frames)].view(); };

  const LineExtractor extractor;
  OpenCvBaseline baseline;
  const ByteSum byte_sum = fastest_byte_sum();
  std::vector<ProfilePoint> points;
  points.reserve(static_cast<std::size_t>(o.width));
  double checksum = 0;
  auto ours = [&](long i) {
    extractor.extract(frame(i), points);
    checksum += static_cast<double>(points.size()) + (points.empty() ? 0 : points.back().v);
  };
  auto memory_floor = [&](long i) {
    checksum += static_cast<double>(sum_bytes(byte_sum, frame(i)));
  };
  auto cv_baseline = [&](long i) {
    baseline.extract(frame(i), points);
    checksum += static_cast<double>(points.size()) + (points.empty() ? 0 : points.back().v);
  };

  // One core: OpenCV's own threads off while we measure.
  struct SingleThreadedOpenCv {
    int previous = cv::getNumThreads();
    SingleThreadedOpenCv() { cv::setNumThreads(1); }
    ~SingleThreadedOpenCv() { cv::setNumThreads(previous); }
  } single_threaded_opencv;

  ExtractionBenchResult r{};
  r.width = o.width;
  r.height = o.height;
  r.rms_error_px = rms_error(
      frames, [&](const ImageView& f, std::vector<ProfilePoint>& p) { extractor.extract(f, p); });
  r.baseline_rms_error_px = rms_error(
      frames, [&](const ImageView& f, std::vector<ProfilePoint>& p) { baseline.extract(f, p); });

  // Our extractor on `threads` threads, each with its own copy of the frames (as if from its own
  // camera) and output; one slice of `seconds` side by side.
  r.threads = o.threads > 0 ? o.threads : std::max(1, int(std::thread::hardware_concurrency()));
  std::vector<std::vector<std::vector<std::uint8_t>>> copies(static_cast<std::size_t>(r.threads));
  for (auto& copy : copies)
    for (const RenderedStripes& f : frames) {
      const ImageView v = f.view();
      copy.emplace_back(v.data, v.data + static_cast<std::size_t>(v.stride) * v.height);
    }
  auto threaded = [&](double seconds) {
    std::vector<Throughput> per_thread(copies.size());
    std::vector<double> sums(copies.size(), 0);  // each written once
    std::latch start(r.threads + 1);
    std::vector<std::thread> workers;
    for (std::size_t t = 0; t < copies.size(); ++t)
      workers.emplace_back([&, t] {
        std::vector<ProfilePoint> out;
        out.reserve(static_cast<std::size_t>(o.width));
        extractor.extract({copies[t][0].data(), o.width, o.height, o.width}, out);  // warm up
        double sum = 0;
        start.arrive_and_wait();
        per_thread[t] = run_for(seconds, [&](long i) {
          const auto& pixels = copies[t][static_cast<std::size_t>(i % o.frames)];
          extractor.extract({pixels.data(), o.width, o.height, o.width}, out);
          sum += static_cast<double>(out.size());
        });
        sums[t] = sum;
      });
    start.arrive_and_wait();
    for (std::thread& w : workers) w.join();
    Throughput all;
    for (const Throughput& t : per_thread) {
      all.frames += t.frames;
      all.seconds = std::max(all.seconds, t.seconds);  // wall time: they ran side by side
    }
    for (const double sum : sums) checksum += sum;
    return all;
  };

  // The four take turns, five rounds each, so that a change in the machine's speed (a shared or
  // throttled CPU) costs them alike.
  constexpr int kRounds = 5;
  const double slice = o.seconds_per_measurement / kRounds;
  Throughput t_ours, t_floor, t_baseline, t_threaded;
  for (int round = 0; round < kRounds; ++round) {
    t_ours += run_for(slice, ours);
    t_floor += run_for(slice, memory_floor);
    t_baseline += run_for(slice, cv_baseline);
    t_threaded += threaded(slice);
  }
  r.frames_per_s = t_ours.per_second();
  r.floor_frames_per_s = t_floor.per_second();
  r.baseline_frames_per_s = t_baseline.per_second();
  r.floor_ratio = r.floor_frames_per_s / r.frames_per_s;
  r.speedup_vs_baseline = r.frames_per_s / r.baseline_frames_per_s;
  r.threaded_frames_per_s = t_threaded.per_second();
  r.scaling = r.threaded_frames_per_s / r.frames_per_s;
  g_sink = checksum;
  return r;
}

}  // namespace seamtrack::sensors

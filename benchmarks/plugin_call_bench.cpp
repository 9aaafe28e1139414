// What the framework's side of the boundary costs per call: a managed instance checks the lifecycle
// state and wraps the call in try/catch. Baseline: the same plugin object called directly through
// its interface. Prints each pair's ratio (managed / direct) after the Google Benchmark table.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>

#include "seamtrack/host/instance.hpp"

namespace {

using namespace seamtrack;
using namespace seamtrack::host;

const std::filesystem::path kDir = SEAMTRACK_FIXTURE_PLUGIN_DIR;

std::shared_ptr<PluginLibrary> open(const char* name) {
  auto lib = PluginLibrary::open(kDir / (std::string(name) + ".so"));
  if (!lib) {
    std::fprintf(stderr, "%s\n", lib.error().what().c_str());
    std::exit(1);
  }
  return *lib;
}

ParamSet robot_params() {
  ParamSet p;
  p.set("pose", std::vector<double>{100, 0, 200, 180, 0, 0});
  p.set("mode", std::string("normal"));
  return p;
}

ParamSet detector_params() {
  ParamSet p;
  p.set("threshold_dn", 10.0);
  return p;
}

// A plugin object created through the descriptor, bypassing the managed instance.
template <class Interface>
struct Direct {
  explicit Direct(std::shared_ptr<PluginLibrary> lib, const ParamSet& params)
      : library(std::move(lib)) {
    seamtrack_create_context context{sizeof context, "bench", {nullptr, nullptr}};
    object = static_cast<Interface*>(
        static_cast<Component*>(library->descriptor().create(&context, nullptr, 0)));
    (void)object->on_configure(params);
    (void)object->on_activate();
  }
  ~Direct() { library->descriptor().destroy(static_cast<Component*>(object)); }
  std::shared_ptr<PluginLibrary> library;
  Interface* object;
};

template <class Handle>
std::unique_ptr<Handle> managed(const char* name, const ParamSet& params) {
  auto h = instantiate<Handle>(open(name), "bench");
  (void)(*h)->configure(params);
  (void)(*h)->activate();
  return std::move(h).value();
}

void read_pose_direct(benchmark::State& state) {
  Direct<RobotLink> robot(open("fixture-robot"), robot_params());
  for (auto _ : state) benchmark::DoNotOptimize(robot.object->read_pose());
}
void read_pose_managed(benchmark::State& state) {
  auto robot = managed<RobotLinkInstance>("fixture-robot", robot_params());
  for (auto _ : state) benchmark::DoNotOptimize(robot->read_pose());
}

Scan profile_scan() {
  Scan scan;
  Profile p;
  for (int u = 0; u < 1280; ++u) p.points.push_back({double(u), 500.0 + (u % 7), 120.0f, 3.0f});
  scan.profiles.push_back(p);
  return scan;
}

void detect_direct(benchmark::State& state) {
  Direct<Detector> detector(open("fixture-detector"), detector_params());
  const Scan scan = profile_scan();
  for (auto _ : state) benchmark::DoNotOptimize(detector.object->detect(scan));
}
void detect_managed(benchmark::State& state) {
  auto detector = managed<DetectorInstance>("fixture-detector", detector_params());
  const Scan scan = profile_scan();
  for (auto _ : state) benchmark::DoNotOptimize(detector->detect(scan));
}

BENCHMARK(read_pose_direct);
BENCHMARK(read_pose_managed);
BENCHMARK(detect_direct);
BENCHMARK(detect_managed);

// Collects the times so that the ratios can be printed after the usual table.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    // A single run, or the median of --benchmark_repetitions.
    for (const auto& r : runs)
      if (r.aggregate_name.empty() || r.aggregate_name == "median")
        times_[r.run_name.function_name] = r.GetAdjustedCPUTime();
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\nmanaged / direct (1.00 = no overhead):\n");
    for (const char* call : {"read_pose", "detect"}) {
      const double direct = times_[std::string(call) + "_direct"];
      const double managed = times_[std::string(call) + "_managed"];
      std::printf("  %-10s %8.1f ns vs %8.1f ns   ratio %.2f   overhead %+.1f ns\n", call, managed,
                  direct, managed / direct, managed - direct);
    }
  }

 private:
  std::map<std::string, double> times_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
}

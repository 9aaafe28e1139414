// A cell: the instances a validated manifest names, created and driven through their lifecycle
// together (robot first, then sensor, detectors, optimisers; torn down in reverse).
#pragma once

#include <memory>
#include <vector>

#include "seamtrack/host/instance.hpp"
#include "seamtrack/host/manifest.hpp"

namespace seamtrack::host {

// Creates and destroys one instance of each resolved component, unconfigured (so nothing connects
// or moves), and reports a create that fails (throws, returns null) as a diagnostic at the entry's
// `plugin` line. `seamtrack check` runs it after the schema validation.
void try_create_each(ManifestCheck& check);

class Cell {
 public:
  // Creates and configures every component of `manifest`, which must have passed load_manifest
  // without diagnostics. On the first failure the instances made so far are shut down.
  static Result<std::unique_ptr<Cell>> configure(const Manifest& manifest);

  Status activate();    // all, in order; on failure the ones activated are deactivated again
  Status deactivate();  // all active ones, in reverse order; reports the first failure
  void shutdown();      // all, in reverse order (also done by the destructor)
  ~Cell();

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] RobotLinkInstance& robot() const { return *robot_; }
  [[nodiscard]] SensorInstance* sensor() const { return sensor_.get(); }
  [[nodiscard]] const std::vector<std::unique_ptr<DetectorInstance>>& detectors() const {
    return detectors_;
  }
  [[nodiscard]] const std::vector<std::unique_ptr<OptimiserInstance>>& optimisers() const {
    return optimisers_;
  }
  // Every instance in start-up order.
  [[nodiscard]] std::vector<Instance*> instances() const;

 private:
  Cell() = default;
  std::string name_;
  std::unique_ptr<RobotLinkInstance> robot_;
  std::unique_ptr<SensorInstance> sensor_;
  std::vector<std::unique_ptr<DetectorInstance>> detectors_;
  std::vector<std::unique_ptr<OptimiserInstance>> optimisers_;
};

}  // namespace seamtrack::host

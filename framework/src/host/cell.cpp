#include "seamtrack/host/cell.hpp"

#include <utility>

#include <fmt/format.h>

#include "seamtrack/host/logging.hpp"

namespace seamtrack::host {
namespace {

template <class Derived>
Result<std::unique_ptr<Derived>> make(const ComponentEntry& entry) {
  if (!entry.library)
    return make_error(ErrorCode::internal,
                      fmt::format("`{}` was not resolved: run load_manifest first", entry.slot),
                      entry.id);
  auto instance = instantiate<Derived>(entry.library, entry.id);
  if (!instance) return instance;
  if (Status s = (*instance)->configure(entry.resolved); !s) return std::move(s).error();
  return instance;
}

}  // namespace

void try_create_each(ManifestCheck& check) {
  for (const ComponentEntry* entry : std::as_const(check.manifest).components()) {
    if (!entry->library) continue;  // not resolved: already reported
    auto instance = instantiate_any(entry->library, entry->id);
    if (!instance)
      check.diagnostics.push_back(
          {entry->slot + ".plugin", entry->plugin_mark, instance.error().message});
  }
}

Result<std::unique_ptr<Cell>> Cell::configure(const Manifest& manifest) {
  std::unique_ptr<Cell> cell(new Cell());
  cell->name_ = manifest.cell;
  if (!manifest.robot)
    return make_error(ErrorCode::invalid_argument, "the manifest has no robot",
                      manifest.file.string());
  auto robot = make<RobotLinkInstance>(*manifest.robot);
  if (!robot) return std::move(robot).error();
  cell->robot_ = std::move(robot).value();
  if (manifest.sensor) {
    auto sensor = make<SensorInstance>(*manifest.sensor);
    if (!sensor) return std::move(sensor).error();
    cell->sensor_ = std::move(sensor).value();
  }
  for (const auto& entry : manifest.detectors) {
    auto d = make<DetectorInstance>(entry);
    if (!d) return std::move(d).error();
    cell->detectors_.push_back(std::move(d).value());
  }
  for (const auto& entry : manifest.optimisers) {
    auto o = make<OptimiserInstance>(entry);
    if (!o) return std::move(o).error();
    cell->optimisers_.push_back(std::move(o).value());
  }
  return cell;
}

std::vector<Instance*> Cell::instances() const {
  std::vector<Instance*> out;
  if (robot_) out.push_back(robot_.get());
  if (sensor_) out.push_back(sensor_.get());
  for (const auto& d : detectors_) out.push_back(d.get());
  for (const auto& o : optimisers_) out.push_back(o.get());
  return out;
}

Status Cell::activate() {
  for (Instance* i : instances()) {
    if (Status s = i->activate(); !s) {
      (void)deactivate();
      return s;
    }
  }
  return {};
}

Status Cell::deactivate() {
  Status first;
  auto all = instances();
  for (auto it = all.rbegin(); it != all.rend(); ++it) {
    if ((*it)->state() != State::active) continue;
    if (Status s = (*it)->deactivate(); !s && first) first = s;
  }
  return first;
}

void Cell::shutdown() {
  auto all = instances();
  for (auto it = all.rbegin(); it != all.rend(); ++it)
    if (Status s = (*it)->shutdown(); !s) host_logger().warn("{}", s.error().what());
}

Cell::~Cell() {
  shutdown();
}

}  // namespace seamtrack::host

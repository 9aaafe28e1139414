// What every command that runs a cell does first: check the manifest (schemas and the `world:`
// section), set up the virtual world when there is one, configure and activate the components.
#pragma once

#include <filesystem>
#include <memory>

#include "output.hpp"
#include "seamtrack/clock.hpp"
#include "seamtrack/host/cell.hpp"
#include "seamtrack/host/manifest.hpp"
#include "seamtrack/virtual/world.hpp"
#include "virtual_controller.hpp"

namespace seamtrack::cli {

// load_manifest plus the `world:` section: its keys and its scene file. On success (no
// diagnostics) and when the manifest has a world, `world` holds it (not yet made current).
host::ManifestCheck check_cell_manifest(const std::filesystem::path& manifest,
                                        host::PluginRegistry& registry,
                                        std::shared_ptr<virtual_cell::World>* world = nullptr);

struct CellSession {
  host::ManifestCheck check;
  std::shared_ptr<virtual_cell::World> world;  // null on a real cell
  std::unique_ptr<host::Cell> cell;
  std::unique_ptr<VirtualController> controller;  // the world's emulated controller, if any
  Clock* clock = &system_clock();                 // the world's simulated clock on the virtual cell

  explicit CellSession(host::ManifestCheck checked) : check(std::move(checked)) {}
  CellSession(const CellSession&) = delete;
  CellSession& operator=(const CellSession&) = delete;
  ~CellSession();  // shuts the cell down, stops the controller, then forgets the world
};

// Checks, configures and activates. Errors are printed through `out`; the exit code comes with
// them (2 for an invalid manifest, 1 for a failure to start).
struct OpenedCell {
  std::unique_ptr<CellSession> session;
  int exit_code = kSuccess;
  nlohmann::json report;  // the manifest report (report_manifest), for --json
};
OpenedCell open_cell(const std::filesystem::path& manifest, const Output& out);

}  // namespace seamtrack::cli

// The manifest's `world:` section (docs/virtual-cell.md): which scene, where, which noise, which
// seed. Parsed with every problem reported at once, at its line:column.
#pragma once

#include <optional>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "seamtrack/host/manifest.hpp"
#include "seamtrack/virtual/world.hpp"

namespace seamtrack::virtual_cell {

// Appends one diagnostic per problem to `diagnostics` (paths start with "world."); returns the
// configuration when there was none. The scene file itself is loaded (and checked) by
// World::create.
std::optional<WorldConfig> parse_world_config(const YAML::Node& world,
                                              std::vector<host::Diagnostic>& diagnostics);

}  // namespace seamtrack::virtual_cell

// A manifest's diagnostics, printed and turned into JSON the same way by every command.
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include "output.hpp"
#include "seamtrack/host/manifest.hpp"

namespace seamtrack::cli {

// Prints every diagnostic ("file:line:col: path: message") and what to do next; returns the JSON
// form: {"valid", "errors": [{"path", "line", "column", "message"}], "cell", "components"}.
nlohmann::json report_manifest(const host::ManifestCheck& check);

}  // namespace seamtrack::cli

// The seamtrack subcommands. Each registers its options on the CLI11 app and returns a callable
// that runs it and yields the exit code.
#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

namespace seamtrack::cli {

struct GlobalOptions {
  std::string json;  // --json FILE, "-" for standard output
  bool verbose = false;
  bool quiet = false;
};

using Command = std::function<int()>;

Command add_plugins_command(CLI::App& app, const GlobalOptions& global);
Command add_check_command(CLI::App& app, const GlobalOptions& global);
Command add_demo_command(CLI::App& app, const GlobalOptions& global);
Command add_scan_command(CLI::App& app, const GlobalOptions& global);
Command add_bench_command(CLI::App& app, const GlobalOptions& global);
Command add_history_command(CLI::App& app, const GlobalOptions& global);
Command add_calibrate_command(CLI::App& app, const GlobalOptions& global);
Command add_validate_command(CLI::App& app, const GlobalOptions& global);
Command add_track_command(CLI::App& app, const GlobalOptions& global);
Command add_weld_command(CLI::App& app, const GlobalOptions& global);

}  // namespace seamtrack::cli

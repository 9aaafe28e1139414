// seamtrack: the command-line program of the seam-tracking framework.
#include <malloc.h>

#include <cstdio>
#include <cstdlib>
#include <string_view>

#include <fmt/format.h>

#include "commands.hpp"
#include "output.hpp"
#include "seamtrack/host/logging.hpp"
#include "seamtrack/host/plugin_library.hpp"

namespace {

std::string version_text() {
  const auto v = seamtrack::host::host_version();
  return fmt::format("seamtrack {} (plugin ABI {}, API {}; {}; {})", v.sdk_version, v.abi_version,
                     v.api_version, v.stdlib_tag, v.compiler);
}

// The --json target when the command line could not be parsed: "--json FILE" or "--json=FILE".
std::string json_target(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--json" && i + 1 < argc) return argv[i + 1];
    if (arg.starts_with("--json=")) return std::string(arg.substr(7));
  }
  return {};
}

// Memory a scan's detection frees (point grids, masks, fits: up to tens of MB per scan) stays in
// the process for the next scan, instead of going back to the kernel and faulting in again page by
// page: blocks up to 32 MB come from the heap (not a fresh mmap each), and free memory is returned
// only beyond 256 MB. On this kind of VM a page fault costs about 5 us; with glibc's defaults the
// calibration's processing spent a fifth of its time in them (docs/calibration.md). Malloc
// settings the user gave in GLIBC_TUNABLES are left as they are.
void keep_freed_memory() {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables && std::string_view(tunables).find("glibc.malloc.") != std::string_view::npos)
    return;
  if (mallopt(M_MMAP_THRESHOLD, 32 << 20) != 1 || mallopt(M_TRIM_THRESHOLD, 256 << 20) != 1)
    std::fprintf(stderr, "seamtrack: note: the malloc thresholds could not be set\n");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace seamtrack::cli;
  keep_freed_memory();
  CLI::App app(
      "seamtrack: seam tracking for welding robots (plugins, cell manifests, virtual cell).",
      "seamtrack");
  app.footer(R"(Examples:
  seamtrack demo                                   run the virtual cell end to end
  seamtrack check examples/cells/virtual-cell.yaml validate a cell manifest
  seamtrack plugins                                list the plugins found and refused
  seamtrack plugins --check ./my-robot.so          run the conformance kit on a plugin
  seamtrack check cell.yaml --json -               machine-readable result on stdout

Exit codes: 0 success, 2 invalid input (manifest, plugin, file), 1 runtime failure.
Plugins are searched in the manifest's plugin_paths, then SEAMTRACK_PLUGIN_PATH, then the build
tree, then the install directory.)");
  app.set_version_flag("--version", version_text());
  app.require_subcommand(1);
  app.fallthrough();  // --json, -v and -q may also follow the subcommand
  GlobalOptions global;
  app.add_option("--json", global.json, "also write the result as JSON to FILE ('-': stdout)")
      ->type_name("FILE");
  app.add_flag("-v,--verbose", global.verbose, "log debug messages too");
  app.add_flag("-q,--quiet", global.quiet, "log only warnings and errors");

  const Command plugins = add_plugins_command(app, global);
  const Command check = add_check_command(app, global);
  const Command demo = add_demo_command(app, global);
  const Command scan = add_scan_command(app, global);
  const Command bench = add_bench_command(app, global);
  const Command history = add_history_command(app, global);
  const Command calibrate = add_calibrate_command(app, global);
  const Command validate = add_validate_command(app, global);
  const Command track = add_track_command(app, global);
  const Command weld = add_weld_command(app, global);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    // A script that asked for JSON gets JSON even when the command line itself is wrong.
    Output(json_target(argc, argv))
        .finish({{"error", e.what()}, {"hint", "run seamtrack --help"}}, kInvalidInput);
    return kInvalidInput;
  }
  seamtrack::host::configure_logging(global.verbose ? seamtrack::LogLevel::debug
                                     : global.quiet ? seamtrack::LogLevel::warn
                                                    : seamtrack::LogLevel::info);
  try {
    for (const auto& [name, command] :
         {std::pair{"plugins", plugins}, std::pair{"check", check}, std::pair{"demo", demo},
          std::pair{"scan", scan}, std::pair{"bench", bench}, std::pair{"history", history},
          std::pair{"calibrate", calibrate}, std::pair{"validate", validate},
          std::pair{"track", track}, std::pair{"weld", weld}})
      if (app.got_subcommand(name)) return command();
  } catch (const std::exception& e) {
    // Our own bug: say so rather than abort, and leave the exit code meaningful.
    fmt::print(stderr, "internal error: {}\n  please report it with the command line and input\n",
               e.what());
    return kRuntimeFailure;
  }
  return kInvalidInput;
}

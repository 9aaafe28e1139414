// seamtrack plugins [--path DIR]... [--check LIB.so [--params FILE]]
#include <cmath>

#include <yaml-cpp/yaml.h>

#include "commands.hpp"
#include "output.hpp"
#include "seamtrack/host/conformance.hpp"
#include "seamtrack/host/plugin_registry.hpp"

namespace seamtrack::cli {
namespace {

using nlohmann::json;

json bound(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json param_json(const host::ParamInfo& p) {
  json j{{"name", p.name},
         {"type", std::string(to_string(p.type))},
         {"unit", p.unit},
         {"required", p.required},
         {"minimum", bound(p.minimum)},
         {"maximum", bound(p.maximum)},
         {"description", p.description}};
  if (!p.required) j["default"] = to_string(p.default_value);
  if (p.type == ParamType::number_list) j["size"] = p.list_size;
  if (!p.choices.empty()) j["choices"] = p.choices;
  return j;
}

json plugin_json(const host::PluginInfo& info) {
  json params = json::array();
  for (const auto& p : info.params) params.push_back(param_json(p));
  return {{"name", info.name},
          {"kind", std::string(to_string(info.kind))},
          {"version", info.version},
          {"vendor", info.vendor},
          {"description", info.description},
          {"file", info.file.string()},
          {"abi_version", info.abi_version},
          {"api_version", info.api_version},
          {"sdk_version", info.sdk_version},
          {"compiler", info.compiler},
          {"stdlib", info.stdlib_tag},
          {"params", params}};
}

std::string range_text(const host::ParamInfo& p) {
  if (!std::isfinite(p.minimum) && !std::isfinite(p.maximum)) return "";
  return fmt::format(" in [{}, {}]",
                     std::isfinite(p.minimum) ? fmt::format("{}", p.minimum) : "-inf",
                     std::isfinite(p.maximum) ? fmt::format("{}", p.maximum) : "inf");
}

int list_plugins(const Output& out, const std::vector<std::string>& extra_dirs, bool details) {
  std::vector<std::filesystem::path> dirs(extra_dirs.begin(), extra_dirs.end());
  host::PluginRegistry registry;
  registry.scan(host::standard_search_dirs(dirs, "--path"));
  json result{{"plugins", json::array()}, {"refused", json::array()}, {"searched", json::array()}};
  for (const auto& d : registry.searched())
    result["searched"].push_back({{"dir", d.dir.string()}, {"origin", d.origin}});
  for (const auto& lib : registry.plugins()) {
    const auto& info = lib->info();
    result["plugins"].push_back(plugin_json(info));
    out.say("{:<24} {:<10} {:<8} {}", info.name, to_string(info.kind), info.version,
            info.description);
    if (!details) continue;
    out.say("    {}", info.file.string());
    for (const auto& p : info.params)
      out.say("    {:<26} {}{}{}{}  {}", p.name, to_string(p.type),
              p.unit.empty() ? "" : ", " + p.unit,
              p.required ? ", required" : ", default " + to_string(p.default_value), range_text(p),
              p.description);
  }
  if (registry.plugins().empty()) out.say("no plugins found");
  for (const auto& r : registry.refusals()) {
    result["refused"].push_back(
        {{"file", r.file.string()}, {"name", r.name}, {"reason", r.error.message}});
    out.say("refused: {}: {}", r.file.string(), r.error.message);
  }
  std::vector<std::string> where;
  for (const auto& d : registry.searched()) where.push_back(d.dir.string() + " (" + d.origin + ")");
  out.say("searched: {}", fmt::join(where, ", "));
  return out.finish(result, kSuccess);
}

int check_library(const Output& out, const std::string& library, const std::string& params_file) {
  YAML::Node params;
  if (!params_file.empty()) {
    try {
      params.reset(YAML::LoadFile(params_file));
    } catch (const YAML::Exception& e) {
      out.fail(make_error(ErrorCode::invalid_argument, e.what(), params_file),
               "--params takes a YAML map of parameter names to values");
      return out.finish({{"passed", false}, {"error", e.what()}}, kInvalidInput);
    }
  }
  const host::ConformanceReport report = host::check_plugin(library, params);
  json checks = json::array();
  for (const auto& c : report.checks) {
    checks.push_back({{"name", c.name}, {"passed", c.passed}, {"detail", c.detail}});
    out.say("{} {:<60} {}", c.passed ? "PASS" : "FAIL", c.name, c.detail);
  }
  const bool passed = report.passed();
  std::size_t failed = 0;
  for (const auto& c : report.checks) failed += c.passed ? 0 : 1;
  out.say("{}: {} ({} checks, {} failed)", library, passed ? "conforms" : "DOES NOT CONFORM",
          report.checks.size(), failed);
  json result{{"file", library}, {"passed", passed}, {"checks", checks}};
  if (report.plugin) result["plugin"] = plugin_json(*report.plugin);
  return out.finish(result, passed ? kSuccess : kInvalidInput);
}

}  // namespace

Command add_plugins_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand("plugins", "list the plugins found (and refused), or check one");
  struct Options {
    std::vector<std::string> paths;
    std::string check;
    std::string params;
    bool details = false;
  };
  auto options = std::make_shared<Options>();
  cmd->add_option("--path", options->paths, "also search DIR first (repeatable)")->type_name("DIR");
  cmd->add_option("--check", options->check, "run the conformance kit on one plugin library")
      ->type_name("LIB.so");
  cmd->add_option("--params", options->params, "YAML map of parameters for --check")
      ->type_name("FILE");
  cmd->add_flag("-l,--long", options->details, "show each plugin's file and parameters");
  cmd->footer(R"(Examples:
  seamtrack plugins -l
  seamtrack plugins --check build/lib/seamtrack/plugins/simulated-robot.so
  seamtrack plugins --check ./acme-robot.so --params acme.yaml --json report.json)");
  return [options, &global] {
    Output out(global.json);
    if (!options->check.empty()) return check_library(out, options->check, options->params);
    return list_plugins(out, options->paths, options->details);
  };
}

}  // namespace seamtrack::cli

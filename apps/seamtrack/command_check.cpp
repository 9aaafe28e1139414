// seamtrack check MANIFEST: validates a cell manifest against the plugins' schemas.
#include "cell_session.hpp"
#include "commands.hpp"
#include "manifest_report.hpp"
#include "output.hpp"
#include "seamtrack/host/cell.hpp"

namespace seamtrack::cli {

using nlohmann::json;

json report_manifest(const host::ManifestCheck& check) {
  const host::Manifest& m = check.manifest;
  json errors = json::array();
  for (const auto& d : check.diagnostics) {
    errors.push_back({{"path", d.path},
                      {"line", d.mark.line},
                      {"column", d.mark.column},
                      {"message", d.message}});
    fmt::print(stderr, "{}\n", host::format_diagnostic(d, m.file));
  }
  json components = json::array();
  for (const host::ComponentEntry* c : m.components()) {
    json params = json::object();
    for (const auto& [name, value] : c->resolved.values()) params[name] = to_string(value);
    components.push_back({{"slot", c->slot},
                          {"id", c->id},
                          {"plugin", c->plugin},
                          {"kind", std::string(to_string(c->kind))},
                          {"file", c->library ? c->library->info().file.string() : ""},
                          {"params", params}});
  }
  return {{"manifest", m.file.string()},
          {"valid", check.ok()},
          {"cell", m.cell},
          {"errors", errors},
          {"components", components}};
}

Command add_check_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "check", "validate a cell manifest, and create each component once, without configuring it");
  auto manifest = std::make_shared<std::string>();
  cmd->add_option("MANIFEST", *manifest, "the cell manifest (YAML)")->required();
  cmd->footer(R"(Examples:
  seamtrack check examples/cells/virtual-cell.yaml
  seamtrack check cell.yaml --json result.json)");
  return [manifest, &global] {
    Output out(global.json);
    host::PluginRegistry registry;
    host::ManifestCheck check = check_cell_manifest(*manifest, registry);
    if (check.ok()) host::try_create_each(check);
    json result = report_manifest(check);
    if (!check.ok()) {
      out.say("{}: {} error{}; fix them and run `seamtrack check` again", *manifest,
              check.diagnostics.size(), check.diagnostics.size() == 1 ? "" : "s");
      return out.finish(result, kInvalidInput);
    }
    out.say("{}: cell `{}` is valid", *manifest, check.manifest.cell);
    for (const host::ComponentEntry* c : check.manifest.components())
      out.say("  {:<14} {:<10} {} {} ({})", c->slot, c->id, c->plugin, c->library->info().version,
              c->library->info().file.string());
    return out.finish(result, kSuccess);
  };
}

}  // namespace seamtrack::cli

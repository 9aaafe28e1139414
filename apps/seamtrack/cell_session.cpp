#include "cell_session.hpp"

#include "manifest_report.hpp"
#include "seamtrack/virtual/world_config.hpp"

namespace seamtrack::cli {

host::ManifestCheck check_cell_manifest(const std::filesystem::path& manifest,
                                        host::PluginRegistry& registry,
                                        std::shared_ptr<virtual_cell::World>* world) {
  host::ManifestCheck check = host::load_manifest(manifest, registry);
  const YAML::Node& section = check.manifest.world;
  if (!section.IsDefined() || section.IsNull()) return check;
  auto config = virtual_cell::parse_world_config(section, check.diagnostics);
  if (config) {
    auto created = virtual_cell::World::create(*config);
    if (!created) {
      const YAML::Node scene = section["scene"];
      const YAML::Mark mark = (scene ? scene : section).Mark();
      check.diagnostics.push_back(
          {"world.scene", {mark.line + 1, mark.column + 1}, created.error().what()});
    } else if (world) {
      *world = *created;
    }
  }
  host::sort_by_position(check.diagnostics);
  return check;
}

CellSession::~CellSession() {
  cell.reset();
  controller.reset();
  if (world) virtual_cell::set_current_world(nullptr);
}

OpenedCell open_cell(const std::filesystem::path& manifest, const Output& out) {
  OpenedCell opened;
  host::PluginRegistry registry;
  std::shared_ptr<virtual_cell::World> world;
  auto session = std::make_unique<CellSession>(check_cell_manifest(manifest, registry, &world));
  session->world = std::move(world);
  opened.report = report_manifest(session->check);
  if (!session->check.ok()) {
    out.say("{}: invalid; fix the errors above (`seamtrack check` lists them too)",
            manifest.string());
    opened.exit_code = kInvalidInput;
    return opened;
  }
  if (session->world) {
    virtual_cell::set_current_world(session->world);
    session->clock = &session->world->clock();
    if (const auto& config = session->world->config().controller) {
      auto controller = VirtualController::start(*session->world, *config);
      if (!controller) {
        out.fail(controller.error().with_source("world.controller"));
        opened.exit_code = exit_code_for(controller.error());
        return opened;
      }
      session->controller = std::move(controller).value();
      out.say("virtual cell: an HSES controller on {} drives the arm",
              session->controller->endpoint().text());
    }
  }
  auto cell = host::Cell::configure(session->check.manifest);
  if (!cell) {
    out.fail(cell.error());
    opened.exit_code = exit_code_for(cell.error());
    return opened;
  }
  // The emulated controller's arm is the world's: a simulated robot would be a second one.
  if (session->controller && (*cell)->robot().plugin().name == "simulated-robot") {
    out.fail(make_error(ErrorCode::invalid_argument,
                        "`world.controller` drives the virtual arm, so the robot must be a link "
                        "to it, not the simulated robot",
                        manifest.string()),
             "use `robot: {plugin: yaskawa-hses, params: {host: 127.0.0.1, port: ...}}`, or "
             "remove `world.controller`");
    opened.exit_code = kInvalidInput;
    return opened;
  }
  // The virtual cell runs on simulated time, which only a simulated robot follows.
  if (session->world && !session->world->has_arm()) {
    out.fail(make_error(ErrorCode::invalid_argument,
                        fmt::format("a `world:` section needs the simulated robot or an emulated "
                                    "controller (`world.controller`); robot `{}` is plugin `{}`, "
                                    "which does not run in the virtual world alone",
                                    (*cell)->robot().id(), (*cell)->robot().plugin().name),
                        manifest.string()),
             "remove `world:` to drive a real robot, use `plugin: simulated-robot`, or add "
             "`controller: {protocol: hses}` to `world:` for yaskawa-hses");
    opened.exit_code = kInvalidInput;
    return opened;
  }
  if (Status s = (*cell)->activate(); !s) {
    out.fail(s.error());
    opened.exit_code = exit_code_for(s.error());
    return opened;
  }
  session->cell = std::move(*cell);
  opened.session = std::move(session);
  return opened;
}

}  // namespace seamtrack::cli

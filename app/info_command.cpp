#include "app/info_command.hpp"

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "sim/error.hpp"
#include "sim/params.hpp"
#include "sim/scene.hpp"

namespace vdwgran {
namespace {

struct InfoArgs {
  std::string scene;
  std::vector<std::string> overrides;
  bool json = false, schema = false;
};

// Every scene key with its type, unit, default and allowed range (docs/INTERFACE.md).
void print_schema(bool json) {
  if (!json) {
    std::cout << scene_keys_markdown();
    return;
  }
  nlohmann::json j = nlohmann::json::array();
  for (const SceneKey& k : scene_keys())
    j.push_back({{"key", k.name},
                 {"type", k.type},
                 {"unit", k.unit},
                 {"default", k.fallback},
                 {"allowed", k.allowed},
                 {"meaning", k.meaning}});
  std::cout << j.dump(1) << "\n";
}

void print_info(const InfoArgs& a) {
  if (a.schema) return print_schema(a.json);
  if (a.scene.empty())
    throw InputError("info: give a SCENE.toml, or --schema for the table of scene keys");
  Scene s = load_scene(a.scene, a.overrides);
  Derived d = derive(s);
  const double steps_pair = d.contact_time_pair / s.dt, steps_wall = d.contact_time_wall / s.dt;
  if (a.json) {
    nlohmann::json j;
    j["scene_hash"] = s.hash();
    j["scene"] = nlohmann::json::parse(s.canonical_json());
    for (const auto& [k, v] : d.table()) j["derived"][k] = v;
    j["derived"]["steps_per_contact_pair"] = steps_pair;
    j["derived"]["steps_per_contact_wall"] = steps_wall;
    std::cout << j.dump(1) << "\n";
    return;
  }
  std::cout << s.to_toml() << "\n# what follows from it\n";
  std::printf("scene_hash                 %s\n", s.hash().c_str());
  std::printf("N                          %ld   (filling fraction %.5f)\n", d.n_particles,
              d.filling_fraction);
  std::printf("mass m                     %.6g kg\n", d.mass);
  std::printf("gamma pair / wall          %.6g / %.6g kg/s   (m_eff = m/2, m)\n", d.gamma_pair,
              d.gamma_wall);
  std::printf("contact time pair / wall   %.6g / %.6g s\n", d.contact_time_pair,
              d.contact_time_wall);
  std::printf("steps per contact          %.1f / %.1f   at dt = %g s\n", steps_pair, steps_wall,
              s.dt);
  std::printf(
      "dt limit                   %.6g s   (t_c/10, what run.dt may be; one pair alone is stable "
      "to 2/omega_0 = %.6g s,\n"
      "                           a packing blows up below 0.7 of that)\n",
      d.dt_limit, d.dt_stability);
  std::printf("vdW law                    %s\n", to_string(s.vdw_model));
  std::printf(
      "H_shift                    %.6g J   (H_shift/H = %.6g, shift_scale %s)\n", d.hamaker_shift,
      d.shift_scale,
      s.shift_scale_mode == ShiftScaleMode::number ? "as given" : to_string(s.shift_scale_mode));
  std::printf("well depth                 %.6g J\n", d.well_depth);
  std::printf("escape / capture speed     %.6g / %.6g m/s   (relative speed of a pair)\n",
              d.escape_speed, d.capture_speed);
  std::printf("wall peak speed            %.6g m/s   (2 pi nu A)\n", d.wall_peak_speed);
  if (d.well_depth > 0)
    std::printf("wall KE / well depth       %.4g   (m (2 pi nu A)^2 / 2 over the well)\n",
                0.5 * d.mass * d.wall_peak_speed * d.wall_peak_speed / d.well_depth);
  if (steps_pair < 50 || steps_wall < 50)
    std::fprintf(
        stderr,
        "vdwgran: warning: run.dt = %g s gives %.1f steps per pair contact (< 50): the restitution "
        "will be off by more than ~1e-3\n",
        s.dt, std::min(steps_pair, steps_wall));
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* cmd = app.add_subcommand("info", "print the resolved scene and what follows from it");
  cmd->add_option("scene", args->scene, "scene file (TOML)");
  cmd->add_option("--set", args->overrides,
                  "override one scene key, e.g. --set drive.amplitude_d=0.5");
  cmd->add_flag("--json", args->json,
                "print the canonical scene, its hash and the derived quantities as JSON");
  cmd->add_flag(
      "--schema", args->schema,
      "print every scene key: type, unit, default, allowed range (Markdown, or JSON with --json)");
  cmd->callback([args] { print_info(*args); });
}

}  // namespace vdwgran

#include "sim/checkpoint.hpp"

#include <map>
#include <nlohmann/json.hpp>

#include "sim/error.hpp"
#include "sim/hash.hpp"
#include "sim/params.hpp"
#include "sim/provenance.hpp"

namespace vdwgran {
namespace {

template <class T>
void add_array(Fnv1a& h, const std::vector<T>& v) {
  h.add_value(std::uint64_t(v.size()));
  h.add_bytes(v.data(), v.size() * sizeof(T));
}

void flatten(const nlohmann::json& j, const std::string& prefix,
             std::map<std::string, nlohmann::json>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      flatten(*it, prefix.empty() ? it.key() : prefix + "." + it.key(), out);
  } else {
    out[prefix] = j;
  }
}

std::string short_dump(const nlohmann::json& j) {
  if (j.is_null()) return "(absent)";
  std::string s = j.dump();
  return s.size() > 40 ? s.substr(0, 37) + "..." : s;
}

}  // namespace

Checkpoint capture(const Simulation& sim, const Scene& scene) {
  Checkpoint c;
  c.scene_toml = scene.to_toml();
  c.scene_canonical = scene.canonical_json();
  c.scene_hash = scene.hash();
  c.writer = "vdwgran " + build_version();
  c.state = sim.state();
  c.reference_x = sim.neighbours().reference_x();
  c.reference_y = sim.neighbours().reference_y();
  c.reference_z = sim.neighbours().reference_z();
  c.touching = sim.neighbours().contact_states();
  c.list_builds = sim.neighbours().builds();
  c.initial_energy = sim.initial_energy();
  c.content_hash = checkpoint_content_hash(c);
  return c;
}

std::string checkpoint_content_hash(const Checkpoint& c) {
  Fnv1a h;
  h.add_value(std::int64_t(c.format));
  h.add(c.scene_hash);
  const State& s = c.state;
  h.add_value(std::int64_t(s.step));
  add_array(h, s.id);
  for (const ParticleField& p : kParticleFields) add_array(h, s.*p.array);
  add_array(h, s.wall_touching);
  const Books& b = s.books;
  for (double v : {b.wall_work, b.dissipated, b.wall_power_prev, b.dissipation_prev})
    h.add_value(v);
  h.add_value(b.collisions), h.add_value(b.wall_collisions);
  for (const auto* v : {&c.reference_x, &c.reference_y, &c.reference_z}) add_array(h, *v);
  add_array(h, c.touching);
  h.add_value(std::int64_t(c.list_builds));
  h.add_value(c.initial_energy);
  return h.hex();
}

void validate_checkpoint(const Checkpoint& c, const std::string& file) {
  auto fail = [&](const std::string& what) {
    throw InputError("checkpoint " + file + " is damaged or not a vdwgran checkpoint: " + what +
                     "; it cannot be resumed (rerun without --resume into a new directory)");
  };
  if (c.format != kCheckpointFormat)
    fail("format " + std::to_string(c.format) + ", this vdwgran reads format " +
         std::to_string(kCheckpointFormat));
  const State& s = c.state;
  const std::size_t n = s.x.size();
  for (const ParticleField& p : kParticleFields)
    if ((s.*p.array).size() != n) fail("per-particle arrays of different lengths");
  for (const auto* v : {&c.reference_x, &c.reference_y, &c.reference_z})
    if (v->size() != n) fail("per-particle arrays of different lengths");
  if (s.id.size() != n || s.wall_touching.size() != n)
    fail("per-particle arrays of different lengths");
  std::vector<std::uint8_t> seen(n, 0);
  for (std::uint32_t id : s.id) {
    if (id >= n || seen[id])
      fail("the particle ids are not a permutation of 0.." + std::to_string(n) + "-1");
    seen[id] = 1;
  }
  if (s.step < 0) fail("negative step");
  if (checkpoint_content_hash(c) != c.content_hash)
    fail("content hash " + checkpoint_content_hash(c) + " does not match the stored " +
         c.content_hash);
}

std::vector<std::string> scene_differences(const std::string& canonical_a,
                                           const std::string& canonical_b) {
  std::map<std::string, nlohmann::json> a, b;
  flatten(nlohmann::json::parse(canonical_a), "", a);
  flatten(nlohmann::json::parse(canonical_b), "", b);
  std::vector<std::string> out;
  for (const auto& [key, va] : a) {
    auto it = b.find(key);
    const nlohmann::json vb = it == b.end() ? nlohmann::json() : it->second;
    if (va != vb) out.push_back(key + ": " + short_dump(va) + " -> " + short_dump(vb));
  }
  for (const auto& [key, vb] : b)
    if (!a.count(key)) out.push_back(key + ": (absent) -> " + short_dump(vb));
  return out;
}

void require_same_scene(const Checkpoint& c, const Scene& scene, const std::string& file) {
  if (c.scene_hash == scene.hash() && c.scene_canonical == scene.canonical_json()) return;
  std::string list;
  for (const auto& d : scene_differences(c.scene_canonical, scene.canonical_json()))
    list += "\n  " + d;
  if (list.empty())
    list = "\n  (same keys, different hash " + c.scene_hash + " -> " + scene.hash() + ")";
  throw InputError("--resume: scene " + scene.source + " is not the scene of checkpoint " + file +
                   " (checkpoint -> given):" + list +
                   "\na run continues only with the scene it started with; use a new run directory "
                   "for a new scene");
}

Simulation restore(const Checkpoint& c, const Scene& scene, const std::string& file) {
  require_same_scene(c, scene, file);
  validate_checkpoint(c, file);
  if (std::size_t(particle_count(scene)) != c.state.size())
    throw InputError("checkpoint " + file + " holds " + std::to_string(c.state.size()) +
                     " particles, the scene asks for " + std::to_string(particle_count(scene)));
  State reference;
  reference.x = c.reference_x, reference.y = c.reference_y, reference.z = c.reference_z;
  Simulation sim(scene, c.state, reference, c.touching, c.list_builds, c.initial_energy);
  if (sim.neighbours().entries() != c.touching.size())
    throw InputError("checkpoint " + file +
                     " is inconsistent: the neighbour list rebuilt from its reference "
                     "positions has " +
                     std::to_string(sim.neighbours().entries()) + " entries, the file " +
                     std::to_string(c.touching.size()) + " contact states");
  return sim;
}

}  // namespace vdwgran

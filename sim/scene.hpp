// What the user asked for: the scene file (docs/INTERFACE.md "Scene file"), validated once.
// Lengths with the suffix _d are in units of the particle diameter; everything else is SI.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace vdwgran {

// The index of the scene's van der Waals law in VdwLaw (pair_laws.hpp, where the laws are listed).
enum class VdwModel : std::size_t;
enum class ShiftScaleMode { number, energy, paper_printed };
// H_shift / H as printed in the paper, taken by vdw.shift_scale = "paper-printed".
inline constexpr double kPaperPrintedShiftScale = 3.125e9;
enum class InitMode { gas, explicit_state };

struct ScheduleStep {
  double time_s;
  double amplitude_d;
};

struct Scene {
  std::string source = "<scene>";  // file name, for error messages

  // [particles]
  double diameter = 70e-6;  // m
  double density = 8900.0;  // kg/m^3
  double filling_fraction = 0.20;
  long count = 0;            // > 0 when given instead of filling_fraction
  bool count_given = false;  // exactly one of count / filling_fraction decides N

  // [box]
  std::array<double, 3> size_d{160.0, 20.0, 18.5};

  // [contact]
  double stiffness = 0.5;  // N/m
  double restitution = 0.9;

  // [vdw]
  VdwModel vdw_model{};      // the first law of VdwLaw, the shifted one
  double hamaker = 8.0e-20;  // J
  double cutoff_d = 0.25;
  double saturation = 1e-9;  // m
  double shift_c = 8.0;
  ShiftScaleMode shift_scale_mode = ShiftScaleMode::number;
  double shift_scale = 3.125e5;  // H_shift / H when mode == number

  // [drive]
  double amplitude_d = 0.46;
  double frequency = 50.0;  // Hz
  double gravity = 0.0;     // m/s^2 along -z
  std::vector<ScheduleStep> schedule;

  // [init]
  InitMode init_mode = InitMode::gas;
  double init_speed = 0.0;  // m/s r.m.s.; 0 means 2 pi nu A
  std::vector<std::array<double, 3>> positions_d;
  std::vector<std::array<double, 3>> velocities;

  // [run]
  double dt = 1e-6;  // s
  long steps = 100000000;
  std::uint64_t seed = 1;
  long thermo_every = 10000;
  long snapshot_every = 1000000;
  long checkpoint_every = 10000000;
  double skin_d = 0.1;  // Verlet skin (chosen from measured rebuild rates); changes summation
                        // order, not the physics

  // The resolved scene as TOML, every default written out (the run directory's scene.toml).
  std::string to_toml() const;
  // Sorted keys, shortest round-trip floats, integers distinct from floats: the hashed form.
  std::string canonical_json() const;
  std::string hash() const;
};

// Parses and validates a scene file; `overrides` are "key.path=value" strings (--set),
// applied before validation. Throws InputError naming the file, key, value and range.
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});
Scene parse_scene_text(const std::string& text, const std::string& source,
                       const std::vector<std::string>& overrides = {});

// A double as a TOML float: shortest round-trip digits, always with a '.' or an exponent.
std::string toml_number(double v);

// One key of the scene file, as the parser accepts it (`vdwgran info --schema` prints the
// table, docs/INTERFACE.md holds a copy that tests/interface checks).
struct SceneKey {
  std::string name;      // section.key
  std::string type;      // number, integer, string, or the shape of an array
  std::string unit;      // "-" for pure numbers; _d keys are in particle diameters
  std::string fallback;  // the default, as scene.toml writes it ("-": see `allowed`)
  std::string allowed;   // the range the parser checks, including conditions on other keys
  std::string meaning;
  // The fixed bounds of a numeric key (of each element of box.size_d); +-inf when none.
  double lo, hi;
  bool lo_closed, hi_closed;
};
const std::vector<SceneKey>& scene_keys();
// The table as Markdown (one row per key), what `vdwgran info --schema` prints.
std::string scene_keys_markdown();

// Edit distance between two names (did-you-mean suggestions).
std::size_t edit_distance(const std::string& a, const std::string& b);

const char* to_string(VdwModel m);
const char* to_string(ShiftScaleMode m);
const char* to_string(InitMode m);

}  // namespace vdwgran

// Scene parsing and validation: every key is checked for type and range here, once,
// and an error names the file, the key, the value and what is allowed.
#include "sim/scene.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include "sim/error.hpp"
#include "sim/hash.hpp"
#include "sim/params.hpp"

namespace vdwgran {
namespace {

constexpr double kInf = INFINITY;

// Every key the scene may hold: its type, unit, the fixed bounds the parser checks (lo, hi,
// closed or open; +-inf for none) and, in words, what else it checks. The parser takes the
// bounds from here (bounds() below), `vdwgran info --schema` prints the table, and
// docs/INTERFACE.md holds a copy that tests/interface compares with both.
struct KeySpec {
  const char *section, *key, *type, *unit;
  double lo, hi;
  bool lo_closed, hi_closed;
  const char *more, *meaning;
};
const KeySpec kKeys[] = {
    {"particles", "diameter", "number", "m", 0, 1, false, false, "", "particle diameter d"},
    {"particles", "density", "number", "kg/m^3", 0, kInf, false, false, "",
     "material density; m = density pi d^3 / 6"},
    {"particles", "filling_fraction", "number", "-", 0, 0.74, false, false,
     "not with particles.count or init.mode = \"explicit\"; init.mode = \"gas\" takes N pi / 6 / "
     "(Lx Ly Lz) <= 0.34",
     "phi: N = round(phi Lx Ly Lz / (pi / 6))"},
    {"particles", "count", "integer", "-", 1, 1e8, true, true,
     "instead of filling_fraction; with init.mode = \"explicit\" it must equal the rows of "
     "init.positions_d",
     "N, the number of particles"},
    {"box", "size_d", "[Lx, Ly, Lz] numbers", "d", 0, 1e6, false, true,
     "each; Lz > 1; Lx and Ly > 2 (1 + vdw.cutoff_d + run.skin_d)",
     "box edges; x and y periodic, walls at z = z_w(t) and Lz + z_w(t)"},
    {"contact", "stiffness", "number", "N/m", 0, kInf, false, false, "",
     "k of Eqs. (2) and (5), pairs and walls"},
    {"contact", "restitution", "number", "-", 0, 1, false, true, "",
     "eps, pairs and walls; gives gamma_pp (m_eff = m/2) and gamma_pw (m_eff = m)"},
    // The choices and their meanings come from VdwLaw (scene_keys).
    {"vdw", "model", "string", "-", -kInf, kInf, false, false, "", "van der Waals law: "},
    {"vdw", "hamaker", "number", "J", 0, 1e-15, true, true, "", "Hamaker constant H"},
    {"vdw", "cutoff_d", "number", "d", 0, 1, false, true, "",
     "no vdW force beyond the gap h_c = cutoff_d d"},
    {"vdw", "saturation", "number", "m", 0, kInf, false, false,
     "< vdw.cutoff_d * particles.diameter", "h0 of Eq. (3): the force is constant for 0 < h <= h0"},
    {"vdw", "shift_c", "number", "-", 0, 1e6, false, true, "",
     "c of Eq. (4): the law is shifted by d / c"},
    {"vdw", "shift_scale", "number or string", "-", 0, 1e12, false, true,
     "or \"energy\" | \"paper-printed\" (3.125e9)",
     "H_shift / H of Eq. (4); \"energy\": equal well energies of Eqs. (3) and (4), by quadrature"},
    {"drive", "amplitude_d", "number", "d", 0, kInf, true, false, "< box.size_d[2] / 2",
     "A of z_w(t) = A sin(2 pi nu t)"},
    {"drive", "frequency", "number", "Hz", 0, 1e6, false, true, "run.dt <= 1 / (20 frequency)",
     "nu"},
    {"drive", "gravity", "number", "m/s^2", 0, 1e3, true, true, "", "g, along -z"},
    {"drive", "schedule", "[[time_s, amplitude_d], ...]", "s, d", -kInf, kInf, false, false,
     "times >= 0 and increasing, amplitudes >= 0 and < box.size_d[2] / 2",
     "amplitude steps; each takes effect at the first period boundary at or after its time"},
    {"init", "mode", "string", "-", -kInf, kInf, false, false, "\"gas\" | \"explicit\"",
     "seeded random gas, or the positions (and velocities) given below"},
    {"init", "speed", "number", "m/s", 0, 1e3, true, true, "",
     "r.m.s. speed of the gas; 0 means 2 pi nu A"},
    {"init", "positions_d", "[[x, y, z], ...]", "d", -kInf, kInf, false, false,
     "init.mode = \"explicit\" only; 0 <= x < Lx, 0 <= y < Ly, 0 < z < Lz",
     "one row per particle, from the box corner"},
    {"init", "velocities", "[[vx, vy, vz], ...]", "m/s", -kInf, kInf, false, false,
     "init.mode = \"explicit\" only; one row per particle or none (at rest); |v| run.dt <= 0.1 d",
     "initial velocities"},
    {"run", "dt", "number", "s", 0, kInf, false, false,
     "<= t_c / 10 (t_c: pair contact time, `vdwgran info`) and <= 1 / (20 drive.frequency)",
     "velocity-Verlet time step"},
    {"run", "steps", "integer", "-", 0, 1e13, true, true, "", "steps to run"},
    {"run", "seed", "integer", "-", 0, 9.2e18, true, true, "",
     "seeds the initial gas (positions and velocities)"},
    {"run", "thermo_every", "integer", "steps", 1, 1e13, true, true, "",
     "rows of /observables every this many steps"},
    {"run", "snapshot_every", "integer", "steps", 1, 1e13, true, true, "",
     "trajectory frames every this many steps"},
    {"run", "checkpoint_every", "integer", "steps", 1, 1e13, true, true, "",
     "checkpoint.h5 every this many steps"},
    {"run", "skin_d", "number", "d", 0, 2, false, true, "",
     "neighbour-list skin; sets the summation order, so it is part of the scene (and its hash)"},
};

// Every key the scene may hold, by section (from kKeys).
const std::map<std::string, std::vector<std::string>>& schema() {
  static const std::map<std::string, std::vector<std::string>> s = [] {
    std::map<std::string, std::vector<std::string>> m;
    for (const KeySpec& k : kKeys) m[k.section].push_back(k.key);
    return m;
  }();
  return s;
}

// A name or value from the input as a message shows it: at most 60 characters (a 5 MB key is
// not echoed whole).
std::string shown(const std::string& text) {
  if (text.size() <= 60) return text;
  return text.substr(0, 60) + "... (" + std::to_string(text.size()) + " bytes)";
}

std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = 1000;
  for (const auto& c : candidates) {
    std::size_t dist = edit_distance(name, c);
    if (dist < best_d) best_d = dist, best = c;
  }
  if (best_d <= std::max<std::size_t>(2, name.size() / 3)) return " (did you mean '" + best + "'?)";
  return "";
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::string format_double(double v) { return toml_number(v); }

// A value as the user wrote it, short. Written here rather than by toml++'s formatter, which
// converts log10 of a float below 1 to size_t (undefined behaviour, found by tests/fuzz).
std::string node_text(const toml::node& n, int depth = 0) {
  std::string t;
  if (auto s = n.as_string())
    t = '"' + s->get() + '"';
  else if (auto i = n.as_integer())
    t = std::to_string(i->get());
  else if (auto f = n.as_floating_point())
    t = format_double(f->get());
  else if (auto b = n.as_boolean())
    t = b->get() ? "true" : "false";
  else if (auto a = n.as_array()) {
    t = "[";
    for (std::size_t k = 0; k < a->size() && k < 4; ++k)
      t += (k ? ", " : "") + (depth < 3 ? node_text((*a)[k], depth + 1) : std::string("..."));
    t += a->size() > 4 ? ", ...]" : "]";
  } else if (n.is_table())
    t = "a table";
  else
    t = "a date or time";
  if (t.size() > 60) t = t.substr(0, 57) + "...";
  return t;
}

// Explicit particles closer than this overlap by more than d/2, the largest overlap with a
// meaningful contact normal (sim/guards.cpp).
constexpr double kMinSeparation_d = 0.5;

struct ClosePair {
  std::size_t i = 0, j = 0;
  double distance = kInf;  // d
};

// The closest pair of init.positions_d closer than kMinSeparation_d (x and y periodic), if
// any: a hash grid of cells kMinSeparation_d wide, each point against its 27 cells, O(N).
ClosePair closest_explicit_pair(const Scene& s) {
  const double cell = kMinSeparation_d;
  std::array<long, 3> n{};
  for (int k = 0; k < 3; ++k) n[k] = std::max(1L, long(s.size_d[k] / cell));
  auto cell_of = [&](const std::array<double, 3>& p, int k) {
    return std::min(n[k] - 1, long(p[k] / cell));
  };
  auto key = [&](long cx, long cy, long cz) {
    return (std::uint64_t(cx) << 42) | (std::uint64_t(cy) << 21) | std::uint64_t(cz);
  };
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells;
  for (std::size_t i = 0; i < s.positions_d.size(); ++i) {
    const auto& p = s.positions_d[i];
    cells[key(cell_of(p, 0), cell_of(p, 1), cell_of(p, 2))].push_back(i);
  }
  ClosePair best;
  for (std::size_t i = 0; i < s.positions_d.size(); ++i) {
    const auto& p = s.positions_d[i];
    const long c[3] = {cell_of(p, 0), cell_of(p, 1), cell_of(p, 2)};
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          const long cz = c[2] + dz;
          if (cz < 0 || cz >= n[2]) continue;
          const auto it = cells.find(key((c[0] + dx + n[0]) % n[0], (c[1] + dy + n[1]) % n[1], cz));
          if (it == cells.end()) continue;
          for (std::size_t j : it->second) {
            if (j <= i) continue;
            double r2 = 0;
            for (int k = 0; k < 3; ++k) {
              double delta = s.positions_d[j][k] - p[k];
              if (k < 2) delta -= s.size_d[k] * std::nearbyint(delta / s.size_d[k]);
              r2 += delta * delta;
            }
            if (std::sqrt(r2) < best.distance) best = {i, j, std::sqrt(r2)};
          }
        }
  }
  return best;
}

// Reads typed values out of the parsed TOML and raises InputError with the key's full name.
class SceneReader {
 public:
  SceneReader(const toml::table& root, std::string source)
      : root_(root), source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError("scene " + source_ + ": " + key + " " + what);
  }

  const toml::node* find(const std::string& section, const std::string& key) const {
    const toml::table* t = root_[section].as_table();
    return t ? t->get(key) : nullptr;
  }

  double number(const std::string& section, const std::string& key, double fallback) const {
    const toml::node* n = find(section, key);
    if (!n) return fallback;
    if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) return *v;
    fail(section + "." + key, "must be a number, got " + node_text(*n));
  }

  long integer(const std::string& section, const std::string& key, long fallback) const {
    const toml::node* n = find(section, key);
    if (!n) return fallback;
    if (n->is_integer()) return static_cast<long>(n->as_integer()->get());
    if (n->is_floating_point()) {
      double v = n->as_floating_point()->get();
      if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 9.2e18)
        return static_cast<long>(v);
    }
    fail(section + "." + key, "must be an integer, got " + node_text(*n));
  }

  std::string text(const std::string& section, const std::string& key, const std::string& fallback,
                   const std::vector<std::string>& allowed) const {
    const toml::node* n = find(section, key);
    if (!n) return fallback;
    if (!n->is_string())
      fail(section + "." + key,
           "must be a string, one of: " + join(allowed) + "; got " + node_text(*n));
    std::string v = n->as_string()->get();
    if (std::find(allowed.begin(), allowed.end(), v) == allowed.end())
      fail(section + "." + key,
           "= \"" + v + "\" is not allowed: one of " + join(allowed) + did_you_mean(v, allowed));
    return v;
  }

  // An array of arrays of `width` numbers ([[x, y, z], ...]).
  std::vector<std::vector<double>> rows(const std::string& section, const std::string& key,
                                        std::size_t width) const {
    std::vector<std::vector<double>> out;
    const toml::node* n = find(section, key);
    if (!n) return out;
    const toml::array* a = n->as_array();
    if (!a)
      fail(section + "." + key,
           "must be an array of [" + std::to_string(width) + " numbers], got " + node_text(*n));
    for (std::size_t r = 0; r < a->size(); ++r) {
      const toml::array* row = (*a)[r].as_array();
      std::string where = section + "." + key + "[" + std::to_string(r) + "]";
      if (!row || row->size() != width)
        fail(where, "must be an array of " + std::to_string(width) + " numbers, got " +
                        node_text((*a)[r]));
      std::vector<double> vals;
      for (std::size_t c = 0; c < width; ++c) {
        auto v = (*row)[c].value<double>();
        if (!v || !((*row)[c].is_floating_point() || (*row)[c].is_integer()))
          fail(where, "must hold numbers, got " + node_text((*row)[c]));
        if (!std::isfinite(*v))
          fail(where, "must hold finite numbers, got " + node_text((*row)[c]));
        vals.push_back(*v);
      }
      out.push_back(std::move(vals));
    }
    return out;
  }

  void reject_unknown_keys() const {
    std::vector<std::string> sections;
    for (const auto& [name, keys] : schema()) sections.push_back(name);
    for (auto&& [k, v] : root_) {
      std::string section(k.str());
      auto it = schema().find(section);
      if (it == schema().end()) {
        throw InputError("scene " + source_ + ": unknown section [" + shown(section) + "]" +
                         did_you_mean(section, sections) + "; allowed sections: " + join(sections));
      }
      const toml::table* t = v.as_table();
      if (!t) fail(section, "must be a table [" + section + "], got " + node_text(v));
      for (auto&& [kk, vv] : *t) {
        std::string key(kk.str());
        const auto& known = it->second;
        if (std::find(known.begin(), known.end(), key) == known.end()) {
          std::string hint = did_you_mean(key, known);
          for (const auto& [other, keys] : schema())  // the right key in the wrong section
            if (hint.empty() && std::find(keys.begin(), keys.end(), key) != keys.end())
              hint = " (did you mean '" + other + "." + key + "'? it belongs to [" + other + "])";
          throw InputError("scene " + source_ + ": unknown key " + section + "." + shown(key) +
                           hint + "; allowed in [" + section + "]: " + join(known));
        }
      }
    }
  }

 private:
  const toml::table& root_;
  std::string source_;
};

// Range check that names the key: lo < v (or lo <= v when lo_closed), v < hi (or <=).
struct Range {
  double lo, hi;
  bool lo_closed, hi_closed;
  std::string describe() const {
    std::string s;
    if (std::isfinite(lo)) s += std::string(lo_closed ? ">= " : "> ") + format_double(lo);
    if (std::isfinite(hi))
      s += std::string(s.empty() ? "" : " and ") + (hi_closed ? "<= " : "< ") + format_double(hi);
    return s;
  }
  bool contains(double v) const {
    if (!std::isfinite(v)) return false;
    bool ok_lo = lo_closed ? v >= lo : v > lo;
    bool ok_hi = hi_closed ? v <= hi : v < hi;
    return ok_lo && ok_hi;
  }
};
constexpr double kMaxGasFillingFraction = 0.34;

// The fixed bounds of a key of kKeys.
Range bounds(const std::string& name) {
  for (const KeySpec& k : kKeys)
    if (name == std::string(k.section) + "." + k.key) return {k.lo, k.hi, k.lo_closed, k.hi_closed};
  throw std::logic_error("scene key " + name + " is not in kKeys");
}

void apply_override(toml::table& root, const std::string& source, const std::string& assignment) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos)
    throw InputError("--set " + shown(assignment) +
                     ": expected KEY=VALUE, e.g. --set drive.amplitude_d=0.5");
  // One line: TOML would read a newline as the end of the value and the rest as more keys.
  if (std::any_of(assignment.begin(), assignment.end(),
                  [](char c) { return c == '\n' || c == '\r' || c == '\0'; }))
    throw InputError("--set " + shown(assignment.substr(0, assignment.find_first_of("\r\n"))) +
                     "...: the value holds a line break (allowed: KEY=VALUE on one line)");
  std::string key = assignment.substr(0, eq), value = assignment.substr(eq + 1);
  auto dot = key.find('.');
  if (dot == std::string::npos || key.find('.', dot + 1) != std::string::npos)
    throw InputError("--set " + shown(assignment) +
                     ": KEY must be section.key, e.g. drive.amplitude_d");
  std::string section = key.substr(0, dot), name = key.substr(dot + 1);
  toml::table parsed;
  try {
    const std::string doc = "v = " + value;
    parsed = toml::parse(std::string_view(doc), std::string_view("--set"));
  } catch (const toml::parse_error&) {
    parsed = toml::table{{"v", value}};  // a bare word: take it as a string (vdw.model=off)
  }
  if (!root.contains(section)) root.insert(section, toml::table{});
  toml::table* t = root[section].as_table();
  if (!t) throw InputError("scene " + source + ": [" + section + "] is not a table");
  const toml::node* v = parsed.get("v");
  if (!v || parsed.size() != 1)
    throw InputError("--set " + shown(assignment) + ": VALUE is not one TOML value");
  t->insert_or_assign(name, *v);
}

}  // namespace

std::string toml_number(double v) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, res.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// Levenshtein distance, for the did-you-mean suggestions of the scene and the command line.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
      diag = up;
    }
  }
  return row[b.size()];
}

const char* to_string(VdwModel m) {
  return std::size_t(m) < kVdwModels ? kVdwTexts[std::size_t(m)].name : "?";
}
const char* to_string(ShiftScaleMode m) {
  switch (m) {
    case ShiftScaleMode::number:
      return "number";
    case ShiftScaleMode::energy:
      return "energy";
    case ShiftScaleMode::paper_printed:
      return "paper-printed";
  }
  return "?";
}
const char* to_string(InitMode m) { return m == InitMode::gas ? "gas" : "explicit"; }

// Characters toml++ 3.3 must not see (found by tests/fuzz): control characters other than tab
// (TOML forbids them), which trip its internal assertions, and non-ASCII characters, which can
// reach an "unreachable" branch of its whitespace test (undefined behaviour) even from a
// comment after a syntax error. No scene value may hold one (the only strings are ASCII
// names), so they are refused, with the line and column, except in comments, where they are
// replaced by '?' (same byte positions) before parsing.
static std::string reject_unsafe_characters(std::string text, const std::string& what) {
  long line = 1, column = 0;
  enum { plain, comment, basic, literal, basic3, literal3 } mode = plain;
  auto fail = [&](unsigned char c, const char* why) {
    char code[8];
    std::snprintf(code, sizeof code, "%02X", unsigned(c));
    throw InputError(what + ": not valid TOML at line " + std::to_string(line) + ", column " +
                     std::to_string(column) + ": byte 0x" + code + " " + why);
  };
  for (std::size_t k = 0; k < text.size(); ++k) {
    const unsigned char c = static_cast<unsigned char>(text[k]);
    ++column;
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f)
      fail(c, "(a control character) is not allowed");
    if (c >= 0x80) {
      if (mode != comment) fail(c, "(non-ASCII) is allowed only in comments");
      text[k] = '?';
    }
    auto triple = [&](char q) {
      return k + 2 < text.size() && text[k + 1] == q && text[k + 2] == q;
    };
    switch (mode) {
      case plain:
        if (c == '#')
          mode = comment;
        else if (c == '"')
          mode = triple('"') ? (k += 2, basic3) : basic;
        else if (c == '\'')
          mode = triple('\'') ? (k += 2, literal3) : literal;
        break;
      case comment:
        break;
      case basic:
        if (c == '\\' && k + 1 < text.size() && text[k + 1] != '\n')
          ++k;
        else if (c == '"')
          mode = plain;
        break;
      case literal:
        if (c == '\'') mode = plain;
        break;
      case basic3:
        if (c == '\\' && k + 1 < text.size())
          ++k;
        else if (c == '"' && triple('"'))
          k += 2, mode = plain;
        break;
      case literal3:
        if (c == '\'' && triple('\'')) k += 2, mode = plain;
        break;
    }
    if (c == '\n') {
      ++line, column = 0;
      if (mode == comment || mode == basic || mode == literal)
        mode = plain;  // single-line forms end
    }
  }
  return text;
}

Scene parse_scene_text(const std::string& text, const std::string& source,
                       const std::vector<std::string>& overrides) {
  const std::string safe = reject_unsafe_characters(text, "scene " + source);
  toml::table root;
  try {
    root = toml::parse(std::string_view(safe), std::string_view(source));
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << "scene " << source << ": not valid TOML at line " << e.source().begin.line << ", column "
       << e.source().begin.column << ": " << e.description();
    throw InputError(os.str());
  }
  for (const auto& o : overrides)
    apply_override(root, source, reject_unsafe_characters(o, "--set " + o.substr(0, 40)));

  SceneReader r(root, source);
  r.reject_unknown_keys();
  Scene s;
  s.source = source;
  auto check = [&](const std::string& key, double v, Range range, const std::string& unit = "") {
    if (!range.contains(v))
      r.fail(key, "= " + format_double(v) + " is out of range: must be " + range.describe() + unit);
  };

  s.diameter = r.number("particles", "diameter", s.diameter);
  check("particles.diameter", s.diameter, bounds("particles.diameter"), " m");
  s.density = r.number("particles", "density", s.density);
  check("particles.density", s.density, bounds("particles.density"), " kg/m^3");
  bool has_phi = r.find("particles", "filling_fraction") != nullptr;
  bool has_count = r.find("particles", "count") != nullptr;
  if (has_phi && has_count)
    r.fail("particles.count",
           "and particles.filling_fraction are both given: give exactly one of the two");
  s.filling_fraction = r.number("particles", "filling_fraction", s.filling_fraction);
  check("particles.filling_fraction", s.filling_fraction, bounds("particles.filling_fraction"));
  s.count_given = has_count;
  s.count = r.integer("particles", "count", 0);
  if (has_count) check("particles.count", double(s.count), bounds("particles.count"));

  if (const toml::node* n = r.find("box", "size_d")) {
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3)
      r.fail("box.size_d", "must be [Lx, Ly, Lz] in diameters, got " + node_text(*n));
    for (int k = 0; k < 3; ++k) {
      auto v = (*a)[k].value<double>();
      if (!v || !((*a)[k].is_floating_point() || (*a)[k].is_integer()))
        r.fail("box.size_d", "must hold 3 numbers, got " + node_text(*n));
      s.size_d[k] = *v;
    }
  }
  const char* axis[3] = {"box.size_d[0] (Lx)", "box.size_d[1] (Ly)", "box.size_d[2] (Lz)"};
  for (int k = 0; k < 3; ++k) check(axis[k], s.size_d[k], bounds("box.size_d"), " diameters");
  if (s.size_d[2] <= 1.0)
    r.fail("box.size_d[2] (Lz)",
           "= " + format_double(s.size_d[2]) + " is thinner than a particle: must be > 1 diameter");

  s.stiffness = r.number("contact", "stiffness", s.stiffness);
  check("contact.stiffness", s.stiffness, bounds("contact.stiffness"), " N/m");
  s.restitution = r.number("contact", "restitution", s.restitution);
  check("contact.restitution", s.restitution, bounds("contact.restitution"));

  std::vector<std::string> models;
  for (const VdwText& law : kVdwTexts) models.push_back(law.name);
  const std::string model = r.text("vdw", "model", models.front(), models);
  s.vdw_model = VdwModel(std::find(models.begin(), models.end(), model) - models.begin());
  s.hamaker = r.number("vdw", "hamaker", s.hamaker);
  check("vdw.hamaker", s.hamaker, bounds("vdw.hamaker"), " J");
  s.cutoff_d = r.number("vdw", "cutoff_d", s.cutoff_d);
  check("vdw.cutoff_d", s.cutoff_d, bounds("vdw.cutoff_d"), " diameters");
  s.saturation = r.number("vdw", "saturation", s.saturation);
  check("vdw.saturation", s.saturation, {0, s.cutoff_d * s.diameter, false, false},
        " m (h0 must lie below the cutoff vdw.cutoff_d * diameter)");
  s.shift_c = r.number("vdw", "shift_c", s.shift_c);
  check("vdw.shift_c", s.shift_c, bounds("vdw.shift_c"));
  if (const toml::node* n = r.find("vdw", "shift_scale")) {
    if (n->is_string()) {
      std::string v = r.text("vdw", "shift_scale", "", {"energy", "paper-printed"});
      s.shift_scale_mode = v == "energy" ? ShiftScaleMode::energy : ShiftScaleMode::paper_printed;
      s.shift_scale = v == "energy" ? 0.0 : kPaperPrintedShiftScale;
    } else {
      s.shift_scale = r.number("vdw", "shift_scale", s.shift_scale);
      check("vdw.shift_scale", s.shift_scale, bounds("vdw.shift_scale"),
            " (H_shift / H), or \"energy\" | \"paper-printed\"");
    }
  }

  s.amplitude_d = r.number("drive", "amplitude_d", s.amplitude_d);
  check("drive.amplitude_d", s.amplitude_d, {0, 0.5 * s.size_d[2], true, false},
        " diameters (below half the wall gap)");
  s.frequency = r.number("drive", "frequency", s.frequency);
  check("drive.frequency", s.frequency, bounds("drive.frequency"), " Hz");
  s.gravity = r.number("drive", "gravity", s.gravity);
  check("drive.gravity", s.gravity, bounds("drive.gravity"), " m/s^2 (along -z)");
  double last_t = -1;
  auto sched = r.rows("drive", "schedule", 2);
  for (std::size_t k = 0; k < sched.size(); ++k) {
    std::string where = "drive.schedule[" + std::to_string(k) + "]";
    double t = sched[k][0], a = sched[k][1];
    if (!(t > last_t && t >= 0))
      r.fail(where, "time " + format_double(t) + " s must be >= 0 and increase along the schedule");
    check(where + " amplitude", a, {0, 0.5 * s.size_d[2], true, false}, " diameters");
    s.schedule.push_back({t, a});
    last_t = t;
  }

  std::string mode = r.text("init", "mode", "gas", {"gas", "explicit"});
  s.init_mode = mode == "gas" ? InitMode::gas : InitMode::explicit_state;
  s.init_speed = r.number("init", "speed", s.init_speed);
  check("init.speed", s.init_speed, bounds("init.speed"), " m/s");
  for (auto& row : r.rows("init", "positions_d", 3))
    s.positions_d.push_back({row[0], row[1], row[2]});
  for (auto& row : r.rows("init", "velocities", 3))
    s.velocities.push_back({row[0], row[1], row[2]});
  if (s.init_mode == InitMode::explicit_state) {
    if (s.positions_d.empty())
      r.fail("init.positions_d",
             "is empty: init.mode = \"explicit\" needs one [x, y, z] per particle");
    if (!s.velocities.empty() && s.velocities.size() != s.positions_d.size())
      r.fail("init.velocities", "has " + std::to_string(s.velocities.size()) +
                                    " rows but init.positions_d has " +
                                    std::to_string(s.positions_d.size()) +
                                    ": give one per particle or none (at rest)");
    if (has_phi)
      r.fail("particles.filling_fraction",
             "is given with init.mode = \"explicit\": N comes from init.positions_d");
    if (has_count && s.count != long(s.positions_d.size()))
      r.fail("particles.count", "= " + std::to_string(s.count) + " but init.positions_d has " +
                                    std::to_string(s.positions_d.size()) + " rows");
    s.count = long(s.positions_d.size());
    s.count_given = true;
    for (std::size_t i = 0; i < s.positions_d.size(); ++i) {
      const auto& p = s.positions_d[i];
      std::string where = "init.positions_d[" + std::to_string(i) + "]";
      for (int k = 0; k < 2; ++k)
        if (!(p[k] >= 0 && p[k] < s.size_d[k]))
          r.fail(where, "x/y = " + format_double(p[k]) + " lies outside the periodic box [0, " +
                            format_double(s.size_d[k]) + ")");
      if (!(p[2] > 0 && p[2] < s.size_d[2]))
        r.fail(where, "z = " + format_double(p[2]) + " lies outside the walls (0, " +
                          format_double(s.size_d[2]) + ")");
    }
    if (const auto pair = closest_explicit_pair(s); pair.distance < kMinSeparation_d)
      r.fail("init.positions_d[" + std::to_string(pair.j) + "]",
             "is " + format_double(pair.distance) + " d from init.positions_d[" +
                 std::to_string(pair.i) + "]: centres must be at least " +
                 format_double(kMinSeparation_d) +
                 " d apart (an overlap beyond d/2 has no meaningful contact normal; coincident "
                 "centres have none)");
  } else if (!s.positions_d.empty() || !s.velocities.empty()) {
    r.fail("init.positions_d",
           "is given but init.mode = \"gas\": set init.mode = \"explicit\" or remove it");
  }

  s.dt = r.number("run", "dt", s.dt);
  s.steps = r.integer("run", "steps", s.steps);
  check("run.steps", double(s.steps), bounds("run.steps"));
  long seed = r.integer("run", "seed", long(s.seed));
  check("run.seed", double(seed), bounds("run.seed"));
  s.seed = std::uint64_t(seed);
  s.thermo_every = r.integer("run", "thermo_every", s.thermo_every);
  check("run.thermo_every", double(s.thermo_every), bounds("run.thermo_every"), " steps");
  s.snapshot_every = r.integer("run", "snapshot_every", s.snapshot_every);
  check("run.snapshot_every", double(s.snapshot_every), bounds("run.snapshot_every"), " steps");
  s.checkpoint_every = r.integer("run", "checkpoint_every", s.checkpoint_every);
  check("run.checkpoint_every", double(s.checkpoint_every), bounds("run.checkpoint_every"),
        " steps");
  s.skin_d = r.number("run", "skin_d", s.skin_d);
  check("run.skin_d", s.skin_d, bounds("run.skin_d"), " diameters");

  // The time step (docs/MODEL.md "Time integration"). Velocity Verlet on one pair's contact spring
  // is stable for dt < 2 / omega_0, omega_0 = sqrt(k / m_eff), m_eff = m/2; in a dense packing
  // the fastest normal mode is faster (an FCC block of springs blows up at 0.7 x 2/omega_0 and
  // loses 40 % of its energy at 0.5 x, tests/sim/test_hard_cases.cpp), and a contact must be
  // resolved. The limit enforced is t_c / 10, ten steps per pair contact: below both stability
  // limits, and the restitution is still within a few percent there (a warning at run time below 50
  // steps).
  {
    const double mass = s.density * M_PI * std::pow(s.diameter, 3) / 6.0;
    const double gamma = restitution_to_damping(s.restitution, s.stiffness, 0.5 * mass);
    const double t_c = contact_time(s.stiffness, gamma, 0.5 * mass);
    const double dt_verlet = 2.0 / std::sqrt(s.stiffness / (0.5 * mass));
    check("run.dt", s.dt, {0, t_c / 10, false, true},
          " s: the stability limit of velocity Verlet is 2/omega_0 = " + format_double(dt_verlet) +
              " s for one pair, less in a dense packing (an FCC block blows up at 0.7 of it), and "
              "a contact (t_c = " +
              format_double(t_c) + " s) needs at least 10 steps");
    // An explicit velocity that crosses a tenth of a diameter per step cannot be resolved by
    // any contact (and one that crosses the box breaks the periodic wrap).
    for (std::size_t i = 0; i < s.velocities.size(); ++i) {
      const auto& v = s.velocities[i];
      const double per_step =
          std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) * s.dt / s.diameter;
      if (per_step > 0.1)
        r.fail("init.velocities[" + std::to_string(i) + "]",
               "moves the particle " + format_double(per_step) +
                   " d per step of run.dt: at most 0.1 d per step is resolved");
    }
    const double period = 1.0 / s.frequency;
    if (s.dt > period / 20)
      r.fail("run.dt",
             "= " + format_double(s.dt) +
                 " s does not resolve the drive: drive.frequency = " + format_double(s.frequency) +
                 " Hz needs at least 20 steps per period, run.dt <= " + format_double(period / 20) +
                 " s");
  }

  // The minimum-image convention needs each periodic side longer than two interaction ranges.
  double reach = 1.0 + s.cutoff_d + s.skin_d;
  for (int k = 0; k < 2; ++k)
    if (s.size_d[k] <= 2 * reach)
      r.fail(axis[k], "= " + format_double(s.size_d[k]) +
                          " is too small: must be > 2 (1 + vdw.cutoff_d + run.skin_d) = " +
                          format_double(2 * reach) + " diameters");

  // Whether the particles fit. A random gas is placed by random sequential addition, which
  // jams near phi = 0.38 and slows down long before (tests/sim/test_guards.cpp times it).
  const long n = particle_count(s);
  const double phi = double(n) * M_PI / 6.0 / (s.size_d[0] * s.size_d[1] * s.size_d[2]);
  const char* n_key = s.count_given ? "particles.count" : "particles.filling_fraction";
  if (n > kMaxParticles)
    r.fail(n_key, "gives N = " + std::to_string(n) + " particles in a box of " +
                      format_double(s.size_d[0]) + " x " + format_double(s.size_d[1]) + " x " +
                      format_double(s.size_d[2]) + " d: at most " +
                      format_double(double(kMaxParticles)) + " (the bound of particles.count)");
  // The neighbour cells are numbered in 32 bits (sim/neighbour.hpp): a box that needs more
  // cells than that would need more memory than any machine has too.
  const double cells = neighbour_cells(s);
  if (cells > kMaxNeighbourCells)
    r.fail("box.size_d", "= [" + format_double(s.size_d[0]) + ", " + format_double(s.size_d[1]) +
                             ", " + format_double(s.size_d[2]) + "] needs " + format_double(cells) +
                             " neighbour cells (edge 1 + vdw.cutoff_d + run.skin_d): at most " +
                             format_double(kMaxNeighbourCells));
  if (n < 1)
    r.fail(n_key, "gives N = " + std::to_string(n) + " particles in a box of " +
                      format_double(s.size_d[0]) + " x " + format_double(s.size_d[1]) + " x " +
                      format_double(s.size_d[2]) + " d: at least 1 is needed");
  if (s.init_mode == InitMode::gas && phi > kMaxGasFillingFraction)
    r.fail(
        n_key,
        "= " + (s.count_given ? std::to_string(s.count) : format_double(s.filling_fraction)) +
            " (N = " + std::to_string(n) + ", phi = " + format_double(phi) +
            ") is too high to place a random gas: random sequential addition jams near phi = 0.38, "
            "so init.mode = \"gas\" takes phi <= " +
            format_double(kMaxGasFillingFraction) +
            "; use init.mode = \"explicit\" for denser states");
  return s;
}

// The largest scene file read: a scene is text (explicit positions of 1e7 particles are
// ~600 MB); more is not a scene (and /dev/zero never ends).
constexpr std::uintmax_t kMaxSceneBytes = std::uintmax_t(1) << 30;

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (fs::exists(status) && !fs::is_regular_file(status))
    throw InputError("scene " + path + ": is " +
                     (fs::is_directory(status) ? "a directory" : "not a regular file") +
                     " (allowed: a TOML file)");
  if (fs::is_regular_file(status) && fs::file_size(path, ec) > kMaxSceneBytes)
    throw InputError("scene " + path + ": is " + std::to_string(fs::file_size(path, ec)) +
                     " bytes (allowed: at most " + std::to_string(kMaxSceneBytes) + ")");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("scene " + path + ": cannot be read (no such file or no permission)");
  std::ostringstream os;
  os << in.rdbuf();
  return parse_scene_text(os.str(), path, overrides);
}

std::string Scene::to_toml() const {
  std::ostringstream o;
  auto f = [](double v) { return format_double(v); };
  auto rows = [&](const std::vector<std::array<double, 3>>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i)
      s += std::string(i ? ",\n  " : "\n  ") + "[" + f(v[i][0]) + ", " + f(v[i][1]) + ", " +
           f(v[i][2]) + "]";
    return s + (v.empty() ? "]" : "\n]");
  };
  o << "# resolved scene written by vdwgran: every key, defaults included\n";
  o << "[particles]\ndiameter = " << f(diameter) << "\ndensity = " << f(density) << "\n";
  if (count_given)
    o << "count = " << count << "\n";
  else
    o << "filling_fraction = " << f(filling_fraction) << "\n";
  o << "\n[box]\nsize_d = [" << f(size_d[0]) << ", " << f(size_d[1]) << ", " << f(size_d[2])
    << "]\n";
  o << "\n[contact]\nstiffness = " << f(stiffness) << "\nrestitution = " << f(restitution) << "\n";
  o << "\n[vdw]\nmodel = \"" << to_string(vdw_model) << "\"\nhamaker = " << f(hamaker)
    << "\ncutoff_d = " << f(cutoff_d) << "\nsaturation = " << f(saturation)
    << "\nshift_c = " << f(shift_c) << "\nshift_scale = ";
  if (shift_scale_mode == ShiftScaleMode::number)
    o << f(shift_scale) << "\n";
  else
    o << '"' << to_string(shift_scale_mode) << "\"\n";
  o << "\n[drive]\namplitude_d = " << f(amplitude_d) << "\nfrequency = " << f(frequency)
    << "\ngravity = " << f(gravity) << "\nschedule = [";
  for (std::size_t k = 0; k < schedule.size(); ++k)
    o << (k ? ", " : "") << "[" << f(schedule[k].time_s) << ", " << f(schedule[k].amplitude_d)
      << "]";
  o << "]\n";
  o << "\n[init]\nmode = \"" << to_string(init_mode) << "\"\nspeed = " << f(init_speed) << "\n";
  o << "positions_d = " << rows(positions_d) << "\nvelocities = " << rows(velocities) << "\n";
  o << "\n[run]\ndt = " << f(dt) << "\nsteps = " << steps << "\nseed = " << seed
    << "\nthermo_every = " << thermo_every << "\nsnapshot_every = " << snapshot_every
    << "\ncheckpoint_every = " << checkpoint_every << "\nskin_d = " << f(skin_d) << "\n";
  return o.str();
}

std::string Scene::canonical_json() const {
  using nlohmann::json;
  auto rows = [](const std::vector<std::array<double, 3>>& v) {
    json a = json::array();
    for (const auto& r : v) a.push_back({r[0], r[1], r[2]});
    return a;
  };
  json j;
  j["particles"] = {{"diameter", diameter}, {"density", density}};
  if (count_given)
    j["particles"]["count"] = count;
  else
    j["particles"]["filling_fraction"] = filling_fraction;
  j["box"] = {{"size_d", {size_d[0], size_d[1], size_d[2]}}};
  j["contact"] = {{"stiffness", stiffness}, {"restitution", restitution}};
  j["vdw"] = {{"model", to_string(vdw_model)},
              {"hamaker", hamaker},
              {"cutoff_d", cutoff_d},
              {"saturation", saturation},
              {"shift_c", shift_c}};
  if (shift_scale_mode == ShiftScaleMode::number)
    j["vdw"]["shift_scale"] = shift_scale;
  else
    j["vdw"]["shift_scale"] = to_string(shift_scale_mode);
  json sched = json::array();
  for (const auto& st : schedule) sched.push_back({st.time_s, st.amplitude_d});
  j["drive"] = {{"amplitude_d", amplitude_d},
                {"frequency", frequency},
                {"gravity", gravity},
                {"schedule", sched}};
  j["init"] = {{"mode", to_string(init_mode)},
               {"speed", init_speed},
               {"positions_d", rows(positions_d)},
               {"velocities", rows(velocities)}};
  j["run"] = {{"dt", dt},
              {"steps", steps},
              {"seed", seed},
              {"thermo_every", thermo_every},
              {"snapshot_every", snapshot_every},
              {"checkpoint_every", checkpoint_every},
              {"skin_d", skin_d}};
  return j.dump();
}

std::string Scene::hash() const { return fnv1a_hex(canonical_json()); }

const std::vector<SceneKey>& scene_keys() {
  static const std::vector<SceneKey> keys = [] {
    // The defaults as scene.toml writes them: the resolved form of an empty scene.
    std::map<std::string, std::string> fallback;
    std::istringstream toml_text(parse_scene_text("", "<defaults>").to_toml());
    std::string line, section;
    while (std::getline(toml_text, line)) {
      if (line.size() > 2 && line.front() == '[' && line.back() == ']')
        section = line.substr(1, line.size() - 2);
      const auto eq = line.find(" = ");
      if (eq != std::string::npos && line[0] != '#')
        fallback[section + "." + line.substr(0, eq)] = line.substr(eq + 3);
    }
    std::vector<SceneKey> out;
    for (const KeySpec& k : kKeys) {
      SceneKey key;
      key.name = std::string(k.section) + "." + k.key;
      key.type = k.type;
      key.unit = k.unit;
      key.fallback = fallback.count(key.name) ? fallback[key.name] : "-";
      key.allowed = Range{k.lo, k.hi, k.lo_closed, k.hi_closed}.describe();
      if (*k.more) key.allowed += (key.allowed.empty() ? "" : "; ") + std::string(k.more);
      key.meaning = k.meaning;
      if (key.name == "vdw.model") {  // the choices, from the list of laws (pair_laws.hpp)
        std::string names, meanings;
        for (const VdwText& law : kVdwTexts) {
          names += (names.empty() ? "\"" : " | \"") + std::string(law.name) + "\"";
          meanings += (meanings.empty() ? "" : ", ") + std::string(law.meaning);
        }
        key.allowed = names;
        key.meaning += meanings;
      }
      key.lo = k.lo, key.hi = k.hi, key.lo_closed = k.lo_closed, key.hi_closed = k.hi_closed;
      out.push_back(key);
    }
    return out;
  }();
  return keys;
}

std::string scene_keys_markdown() {
  auto cell = [](const std::string& text) {
    std::string out;
    for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
    return out;
  };
  std::string md =
      "| key | type | unit | default | allowed | meaning |\n|---|---|---|---|---|---|\n";
  for (const SceneKey& k : scene_keys())
    md += "| `" + k.name + "` | " + cell(k.type) + " | " + cell(k.unit) + " | " + cell(k.fallback) +
          " | " + cell(k.allowed) + " | " + cell(k.meaning) + " |\n";
  return md;
}

}  // namespace vdwgran

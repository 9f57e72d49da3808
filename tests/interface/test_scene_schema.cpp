// The table of scene keys (sim/scene.cpp kKeys, printed by `vdwgran info --schema` and copied
// into docs/INTERFACE.md) against what the parser does: the same keys, the same defaults,
// and each fixed bound accepted or refused as the table says.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <sstream>
#include <string>

#include "sim/error.hpp"
#include "sim/scene.hpp"

namespace vdwgran {
namespace {

// The keys a resolved scene.toml writes (every key but the one of count / filling_fraction
// that was not given).
std::set<std::string> written_keys(const Scene& s) {
  std::set<std::string> keys;
  std::istringstream in(s.to_toml());
  std::string line, section;
  while (std::getline(in, line)) {
    if (line.size() > 2 && line.front() == '[' && line.back() == ']')
      section = line.substr(1, line.size() - 2);
    const auto eq = line.find(" = ");
    if (eq != std::string::npos && line[0] != '#') keys.insert(section + "." + line.substr(0, eq));
  }
  return keys;
}

std::string section_of(const std::string& name) { return name.substr(0, name.find('.')); }
std::string key_of(const std::string& name) { return name.substr(name.find('.') + 1); }

// The message of parsing `text`, "" when it parses.
std::string parse_error(const std::string& text) {
  try {
    parse_scene_text(text, "probe.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string number_text(double v) { return toml_number(v); }

TEST(SceneSchema, TableHasExactlyTheKeysTheParserWrites) {
  std::set<std::string> table;
  for (const SceneKey& k : scene_keys()) table.insert(k.name);
  std::set<std::string> written = written_keys(parse_scene_text("", "defaults"));
  for (const std::string& k : written)
    EXPECT_TRUE(table.count(k)) << k << " is written to scene.toml but missing from the table";
  const std::set<std::string> with_count =
      written_keys(parse_scene_text("[particles]\ncount = 100\n", "count"));
  written.insert(with_count.begin(), with_count.end());
  for (const std::string& k : table)
    EXPECT_TRUE(written.count(k)) << k << " is in the table but the parser does not write it";
}

TEST(SceneSchema, EveryKeyOfTheTableIsAcceptedAndAnOtherIsNot) {
  for (const SceneKey& k : scene_keys()) {
    if (k.fallback == "-") continue;  // particles.count: tested with a value below
    const std::string text =
        "[" + section_of(k.name) + "]\n" + key_of(k.name) + " = " + k.fallback + "\n";
    EXPECT_EQ(parse_error(text), "") << k.name << " = " << k.fallback;
  }
  EXPECT_EQ(parse_error("[particles]\ncount = 100\n"), "");
  EXPECT_NE(parse_error("[run]\nnot_a_key = 1\n").find("unknown key run.not_a_key"),
            std::string::npos);
}

// The default column is what an empty scene resolves to, key by key.
TEST(SceneSchema, DefaultsAreTheParsersDefaults) {
  const Scene d = parse_scene_text("", "defaults");
  for (const SceneKey& k : scene_keys()) {
    if (k.fallback == "-") continue;
    const std::string text =
        "[" + section_of(k.name) + "]\n" + key_of(k.name) + " = " + k.fallback + "\n";
    EXPECT_EQ(parse_scene_text(text, "one key").hash(), d.hash()) << k.name << " = " << k.fallback;
  }
}

// Each fixed bound: a value on the bound is accepted when the bound is closed and refused as
// out of range when it is open; a value just beyond it is refused. (A value may still be
// refused for another reason, e.g. a gas too dense to place: only "out of range" counts.)
TEST(SceneSchema, FixedBoundsAreTheParsersBounds) {
  int probed = 0;
  for (const SceneKey& k : scene_keys()) {
    const bool numeric = k.type == "number" || k.type == "integer" ||
                         k.type == "number or string" || k.type == "[Lx, Ly, Lz] numbers";
    if (!numeric) continue;
    const bool integer = k.type == "integer";
    auto scene_with = [&](double v) {
      std::string value = integer ? std::to_string(static_cast<long long>(v)) : number_text(v);
      if (k.name == "box.size_d")
        value = "[160.0, 20.0, " + value + "]";  // the bound of each side, on Lz
      std::string text = "[" + section_of(k.name) + "]\n" + key_of(k.name) + " = " + value + "\n";
      if (k.name == "particles.count") text = "[particles]\ncount = " + value + "\n";
      return text;
    };
    const std::string out_of_range =
        k.name == "box.size_d" ? "box.size_d[2] (Lz) =" : k.name + " =";
    auto refused_as_out_of_range = [&](double v) {
      const std::string e = parse_error(scene_with(v));
      return e.find(out_of_range) != std::string::npos &&
             e.find("out of range") != std::string::npos;
    };
    for (int side = 0; side < 2; ++side) {
      const double bound = side == 0 ? k.lo : k.hi;
      const bool closed = side == 0 ? k.lo_closed : k.hi_closed;
      if (!std::isfinite(bound)) continue;
      // Just beyond: one unit for integers, a relative 1e-9 (or 1e-300 at zero) for numbers.
      const double step = integer ? 1.0 : (bound == 0 ? 1e-300 : std::fabs(bound) * 1e-9);
      const double beyond = side == 0 ? bound - step : bound + step;
      if (!(integer && k.name == "run.seed" && side == 1)) {  // 9.2e18 + 1 is not a long
        EXPECT_TRUE(refused_as_out_of_range(beyond))
            << k.name << " = " << number_text(beyond) << ": " << k.allowed;
      }
      if (k.name == "box.size_d" && side == 0)
        continue;  // Lz must also be > 1: the bound 0 is never reached
      EXPECT_EQ(refused_as_out_of_range(bound), !closed)
          << k.name << " = " << number_text(bound) << " (" << (closed ? "closed" : "open")
          << "): " << k.allowed << "\n  parser: " << parse_error(scene_with(bound));
      ++probed;
    }
  }
  EXPECT_GE(probed, 25);
}

TEST(SceneSchema, MarkdownHasOneRowPerKey) {
  const std::string md = scene_keys_markdown();
  std::size_t rows = 0;
  for (char c : md) rows += c == '\n';
  EXPECT_EQ(rows, scene_keys().size() + 2);
  EXPECT_NE(md.find("| `vdw.shift_scale` | number or string | - | 312500.0 |"), std::string::npos)
      << md;
}

}  // namespace
}  // namespace vdwgran

// The table of observables (sim/observables.hpp) drives their outputs: each series
// /observables/NAME of traj.h5 holds its Thermo field at every thermo step, with the field's
// type, and the end event's "final" holds the step and exactly the rows marked in_final.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "h5/h5.hpp"
#include "sim/observables.hpp"
#include "sim/run.hpp"
#include "sim/scene.hpp"
#include "sim/simulation.hpp"

namespace vdwgran {
namespace {

namespace fs = std::filesystem;

const char* kSmall =
    "[particles]\ncount = 50\n[box]\nsize_d = [8.0, 8.0, 8.0]\n[drive]\ngravity = 1.0\n"
    "[run]\nsteps = 200\nthermo_every = 50\nsnapshot_every = 100\n";

// The rows the run writes: step 0 and every thermo_every steps, as the run takes its steps.
std::vector<Thermo> thermo_rows(const Scene& scene) {
  Simulation sim(scene);
  std::vector<Thermo> rows = {sim.thermo()};
  for (long next = 1; next <= scene.steps; ++next) {
    const bool thermo = next % scene.thermo_every == 0;
    sim.step(thermo);
    if (thermo) rows.push_back(sim.thermo());
  }
  return rows;
}

// Whether `dataset` stores values of the type T (counts as integers, the rest as doubles).
template <class T>
bool stores(const h5::Handle& dataset, T Thermo::*) {
  const h5::Handle type(H5Dget_type(dataset));
  return H5Tequal(type, h5::native_type<T>()) > 0;
}

TEST(Observables, EachRowDrivesItsSeriesAndTheFinalTotals) {
  const fs::path dir =
      fs::temp_directory_path() / ("vdwgran-test-observables-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const Scene scene = parse_scene_text(kSmall, "<test>", {});
  RunOptions options;
  options.directory = dir.string();
  options.progress = false;
  run_in_directory(scene, options);
  const std::vector<Thermo> rows = thermo_rows(scene);
  ASSERT_EQ(rows.size(), 5u);

  const h5::Handle file = h5::open_file((dir / "traj.h5").string(), h5::Mode::read);
  std::set<std::string> names, in_final = {"step"};
  for (const Observable& o : kObservables) {
    EXPECT_TRUE(names.insert(o.name).second) << o.name << " twice";
    if (o.in_final) in_final.insert(o.name);
    const std::string path = std::string("observables/") + o.name + "/value";
    std::visit(
        [&](auto member) {
          using T = std::decay_t<decltype(rows[0].*member)>;
          std::vector<T> expected;
          for (const Thermo& t : rows) expected.push_back(t.*member);
          EXPECT_EQ(h5::read_dataset<T>(file, path), expected) << o.name;
          EXPECT_TRUE(stores(h5::open_dataset(file, path), member)) << o.name;
        },
        o.field);
  }
  // Every series of /observables is a row of the table, but the walls' (written per frame).
  H5G_info_t info;
  ASSERT_GE(H5Gget_info(h5::open_group(file, "observables"), &info), 0);
  EXPECT_EQ(info.nlinks, names.size() + 1);

  std::ifstream events(dir / "events.jsonl");
  std::string line, last;
  while (std::getline(events, line))
    if (!line.empty()) last = line;
  const nlohmann::json final = nlohmann::json::parse(last).at("final");
  std::set<std::string> keys;
  for (const auto& [key, value] : final.items()) keys.insert(key);
  EXPECT_EQ(keys, in_final);
  EXPECT_EQ(final.at("step"), scene.steps);
  for (const Observable& o : kObservables)
    if (o.in_final)
      visit_value(o, rows.back(), [&](const auto& value) { EXPECT_EQ(final.at(o.name), value); });
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vdwgran

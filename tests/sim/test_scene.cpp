// Scene parsing: defaults, overrides, the canonical form, and bad input named precisely.
#include <gtest/gtest.h>

#include "sim/error.hpp"
#include "sim/params.hpp"
#include "test_helpers.hpp"

namespace vdwgran {
namespace {

// Expects InputError whose message contains every fragment.
void expect_rejected(const std::string& toml, const std::vector<std::string>& fragments,
                     const std::vector<std::string>& overrides = {}) {
  try {
    Scene s = test::scene(toml, overrides);
    if (s.init_mode == InitMode::gas) Simulation sim(s);  // placement is checked at start-up
    ADD_FAILURE() << "accepted:\n" << toml;
  } catch (const InputError& e) {
    for (const auto& f : fragments)
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

TEST(Scene, DefaultsAreThePapersValues) {
  Scene s = test::scene("");
  EXPECT_EQ(s.diameter, 70e-6);
  EXPECT_EQ(s.size_d[0], 160.0);
  EXPECT_EQ(s.dt, 1e-6);
  EXPECT_EQ(s.vdw_model, vdw_model_of<VdwShifted>());
  EXPECT_EQ(s.shift_scale, 3.125e5);
  EXPECT_EQ(s.steps, 100000000);
}

TEST(Scene, ResolvedTomlRoundTripsToTheSameHash) {
  Scene s = test::scene(
      "[drive]\namplitude_d = 0.5\nschedule = [[1.0, 0.3]]\n[vdw]\nshift_scale = \"energy\"\n");
  Scene back = parse_scene_text(s.to_toml(), "<resolved>");
  EXPECT_EQ(s.canonical_json(), back.canonical_json());
  EXPECT_EQ(s.hash(), back.hash());
  EXPECT_NE(s.hash(), test::scene("").hash());
}

TEST(Scene, OverridesApply) {
  Scene s = test::scene("", {"drive.amplitude_d=0.5", "vdw.model=off", "run.steps=10"});
  EXPECT_EQ(s.amplitude_d, 0.5);
  EXPECT_EQ(s.vdw_model, vdw_model_of<VdwOff>());
  EXPECT_EQ(s.steps, 10);
}

TEST(Scene, IntegersAndFloatsHashDifferently) {
  // 'count = 100' and 'filling_fraction' are different requests even when N agrees.
  EXPECT_NE(test::scene("[particles]\ncount = 22613\n").hash(), test::scene("").hash());
}

TEST(Scene, BadInputNamesTheKey) {
  expect_rejected("[vdw]\ncutof_d = 0.3\n", {"vdw.cutof_d", "did you mean 'cutoff_d'"});
  expect_rejected("[drvie]\namplitude_d = 0.3\n", {"[drvie]", "did you mean 'drive'"});
  expect_rejected("[particles]\ndiameter = \"big\"\n",
                  {"particles.diameter", "must be a number", "\"big\""});
  expect_rejected("[particles]\ndiameter = -70e-6\n", {"particles.diameter", "-7e-05", "> 0"});
  expect_rejected("[vdw]\nmodel = \"hamacker\"\n", {"vdw.model", "did you mean 'hamaker'"});
  expect_rejected("[box]\nsize_d = [20.0, 20.0, 0.5]\n",
                  {"box.size_d[2]", "thinner than a particle"});
  expect_rejected("[particles]\nfilling_fraction = 0.45\n[box]\nsize_d = [10.0, 10.0, 10.0]\n",
                  {"particles.filling_fraction", "too high to place"});
  expect_rejected("[run]\ndt = 1e-4\n", {"run.dt", "stability"});
  expect_rejected("[run]\nsteps = 1.5\n", {"run.steps", "integer"});
  expect_rejected("[particles]\ncount = 10\nfilling_fraction = 0.1\n", {"exactly one"});
  expect_rejected("[vdw]\nsaturation = 1e-3\n", {"vdw.saturation", "cutoff"});
  expect_rejected("x = [", {"not valid TOML", "line 1"});
  expect_rejected("", {"drive.amplitude_d", "-1"}, {"drive.amplitude_d=-1"});
}

}  // namespace
}  // namespace vdwgran

// The same scene and seed give the same bits, for 1 and 2 threads and on repeated runs.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>

#include "sim/cpu.hpp"
#include "test_helpers.hpp"

namespace vdwgran {
namespace {

// 2,000 particles (phi = 0.2 in 40 x 10 x 10 d: N = 1528 -> count = 2000 set explicitly).
const char* kScene =
    "[particles]\ncount = 2000\n[box]\nsize_d = [40.0, 12.0, 14.0]\n[drive]\namplitude_d = 0.45\n"
    "[run]\nseed = 11\n";

std::string hash_after(int threads, long steps) {
  omp_set_num_threads(threads);
  Simulation sim(test::scene(kScene));
  for (long k = 0; k < steps; ++k) sim.step(k % 100 == 99);
  return sim.state_hash();
}

TEST(Determinism, SameBitsForOneAndTwoThreads) {
  std::string one = hash_after(1, 2000), two = hash_after(2, 2000), again = hash_after(2, 2000);
  EXPECT_EQ(one, two);
  EXPECT_EQ(two, again);
}

// More threads than cores, and runs of one or two blocks (8 blocks in all): the waiting blocks
// are taken by the thread before, by their own (the last run's last blocks, named across the
// periodic ends of x by the first run), or, where their pairs are not done, after all pairs.
TEST(Determinism, SameBitsForThreeAndFiveThreads) {
  const std::string one = hash_after(1, 1000);
  EXPECT_EQ(one, hash_after(3, 1000));
  EXPECT_EQ(one, hash_after(5, 1000));
}

// A dilute gas (phi = 0.09, about one incidence per particle) sums its incidences one by one
// (groups of one), the denser gas of kScene in groups of two: the same bits for 1 and 2
// threads, and the same bits when any group is forced on either.
TEST(Determinism, IncidenceGroupsGiveTheSameBits) {
  const char* dilute =
      "[particles]\ncount = 1200\n[box]\nsize_d = [40.0, 12.0, 14.0]\n[drive]\namplitude_d = 0.45\n"
      "[run]\nseed = 3\n";
  for (auto [text, chosen] : {std::pair<const char*, std::size_t>{dilute, 1}, {kScene, 2}}) {
    std::vector<std::string> hashes;
    for (std::size_t forced : {0, 0, 1, 2, 4}) {
      NeighbourList::force_incidence_group(forced);
      omp_set_num_threads(hashes.empty() ? 1 : 2);
      Simulation sim(test::scene(text));
      for (long k = 0; k < 1500; ++k) sim.step(k % 100 == 99);
      EXPECT_EQ(sim.neighbours().incidence_group(), forced ? forced : chosen);
      hashes.push_back(sim.state_hash());
    }
    NeighbourList::force_incidence_group(0);
    for (std::size_t f = 1; f < hashes.size(); ++f) EXPECT_EQ(hashes[0], hashes[f]) << "run " << f;
  }
  EXPECT_THROW(NeighbourList::force_incidence_group(3), std::invalid_argument);
}

// Every form of the pair loop (scalar, vector at each width, the default, and the per-block
// choice between scalar and vector, which follows timings) gives the same bits, on a gas at
// phi = 0.26 and one at 0.33, and the same collision counts and contact state of every
// listed pair (the vector form fills them in after its loop), near pairs among them.
TEST(Determinism, PairLoopFormsGiveTheSameBits) {
  const char* dense =
      "[particles]\ncount = 1700\n[box]\nsize_d = [16.0, 12.0, 14.0]\n[drive]\namplitude_d = 0.45\n"
      "[run]\nseed = 5\n";
  std::vector<PairKernel> forms = {PairKernel::scalar, PairKernel::vector_baseline, PairKernel::automatic,
                                   PairKernel::timed_baseline};
  if (cpu_has_avx2()) forms.push_back(PairKernel::vector_avx2);
  if (cpu_has_avx512()) forms.push_back(PairKernel::vector_avx512);
  for (const char* text : {kScene, dense}) {
    std::vector<std::string> hashes;
    std::vector<std::vector<std::uint64_t>> counts;
    std::vector<std::vector<std::uint8_t>> states;
    for (PairKernel form : forms) {
      set_pair_kernel(form);
      omp_set_num_threads(2);
      Simulation sim(test::scene(text));
      long contacts = 0;
      for (long k = 0; k < 1500; ++k) {
        sim.step(k % 100 == 99);
        if (k % 100 == 99) contacts += sim.thermo().contacts;
      }
      EXPECT_GT(contacts, 0) << "the scene must have touching pairs";
      hashes.push_back(sim.state_hash());
      counts.push_back({sim.state().books.collisions, sim.state().books.wall_collisions});
      states.push_back(sim.neighbours().contact_states());
    }
    set_pair_kernel(PairKernel::automatic);
    EXPECT_GT(std::count(states[0].begin(), states[0].end(), kNear), 0) << "the scene must have near pairs";
    for (std::size_t f = 1; f < forms.size(); ++f) {
      EXPECT_EQ(hashes[0], hashes[f]) << "form " << f;
      EXPECT_EQ(counts[0], counts[f]) << "form " << f;
      EXPECT_EQ(states[0], states[f]) << "form " << f;
    }
  }
}

// The golden hash pins the trajectory: it changes only when the physics or the numerics
// change on purpose (then update it here and say why in the commit).
TEST(Regression, GoldenStateHash) {
  EXPECT_EQ(hash_after(2, 2000), "13c3347a66127435");
}

}  // namespace
}  // namespace vdwgran

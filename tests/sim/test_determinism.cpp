// The same scene and seed give the same bits, for 1 and 2 threads and on repeated runs.
#include <gtest/gtest.h>
#include <omp.h>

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

// The golden hash pins the trajectory: it changes only when the physics or the numerics
// change on purpose (then update it here and say why in the commit).
TEST(Regression, GoldenStateHash) {
  EXPECT_EQ(hash_after(2, 2000), "25feca8d44d50377");
}

}  // namespace
}  // namespace vdwgran

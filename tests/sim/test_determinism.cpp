// The same scene and seed give the same bits, for 1 and 2 threads and on repeated runs.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "sim/cpu.hpp"
#include "sim/drive.hpp"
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

// The slots naming each particle are subtracted in groups padded with a slot of force +0.0:
// groups of two in a dilute gas (phi = 0.09, about half an entry naming each particle), of
// four in the denser gas of kScene (about one and a half): the same bits for 1 and 2 threads,
// and the same bits when any group is forced on either.
TEST(Determinism, NamedGroupsGiveTheSameBits) {
  const char* dilute =
      "[particles]\ncount = 1200\n[box]\nsize_d = [40.0, 12.0, 14.0]\n[drive]\namplitude_d = 0.45\n"
      "[run]\nseed = 3\n";
  for (auto [text, chosen] : {std::pair<const char*, std::size_t>{dilute, 2}, {kScene, 4}}) {
    std::vector<std::string> hashes;
    for (std::size_t forced : {0, 0, 1, 2, 4}) {
      NeighbourList::force_named_group(forced);
      omp_set_num_threads(hashes.empty() ? 1 : 2);
      Simulation sim(test::scene(text));
      for (long k = 0; k < 1500; ++k) sim.step(k % 100 == 99);
      EXPECT_EQ(sim.neighbours().named_group(), forced ? forced : chosen);
      hashes.push_back(sim.state_hash());
    }
    NeighbourList::force_named_group(0);
    for (std::size_t f = 1; f < hashes.size(); ++f) EXPECT_EQ(hashes[0], hashes[f]) << "run " << f;
  }
  EXPECT_THROW(NeighbourList::force_named_group(3), std::invalid_argument);
}

// The forces of the transposed layout are the bits of the plain row-wise sum of the pair laws:
// for each particle, the forces of its own entries (it is the lower slot), then minus those of
// the entries naming it, in entry order; then its walls and gravity. Checked at t = 0 (the
// dashpots on v(0)) on a jittered, slightly compressed cubic block in a gas: touching pairs,
// pairs in the van der Waals range and listed pairs beyond it, for every form of the loop.
TEST(Determinism, ForcesAreTheRowWiseSumsOfThePairLaws) {
  std::ostringstream pos, vel;
  int placed = 0;
  double x = 1.0;
  for (int ix = 0; ix < 9; ++ix) {
    // Touching, then within the vdW range, then listed (within reach + skin) beyond it.
    const double spacing = ix < 4 ? 0.995 : ix < 7 ? 1.08 : 1.3;
    x += ix ? spacing : 0.0;
    for (int iy = 0; iy < 6; ++iy)
      for (int iz = 0; iz < 6; ++iz, ++placed) {
        auto shake = [&](int axis) {
          return 0.03 * (2.0 * std::fmod(0.6180339887 * (3 * placed + axis + 1), 1.0) - 1.0);
        };
        pos << (placed ? "," : "") << "[" << test::num(x + shake(0)) << ", "
            << test::num(0.6 + iy * spacing + shake(1)) << ", "
            << test::num(1.0 + iz * spacing + shake(2)) << "]";
        vel << (placed ? "," : "") << "[" << test::num(0.01 * shake(2)) << ", "
            << test::num(0.01 * shake(0)) << ", " << test::num(0.01 * shake(1)) << "]";
      }
  }
  const std::string text =
      "[box]\nsize_d = [16.0, 8.0, 9.0]\n[drive]\namplitude_d = 0.3\ngravity = 9.81\n"
      "[init]\nmode = \"explicit\"\npositions_d = [" +
      pos.str() + "]\nvelocities = [" + vel.str() + "]\n";
  std::vector<PairKernel> forms = {PairKernel::scalar, PairKernel::vector_baseline,
                                   PairKernel::automatic};
  if (cpu_has_avx2()) forms.push_back(PairKernel::vector_avx2);
  if (cpu_has_avx512()) forms.push_back(PairKernel::vector_avx512);
  for (PairKernel form : forms) {
    set_pair_kernel(form);
    omp_set_num_threads(1);
    Simulation sim(test::scene(text));
    const State& s = sim.state();
    const NeighbourList& list = sim.neighbours();
    const Derived& d = sim.derived();
    const std::size_t n = s.size();
    std::vector<double> fx(n, 0.0), fy(n, 0.0), fz(n, 0.0), ex(list.entries()), ey(list.entries()),
        ez(list.entries());
    long touching = 0, attracting = 0, beyond = 0;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t e = list.first(i); e < list.first(i + 1); ++e) {
        const std::size_t j = list.partner(e);
        const double dx = PeriodicBox::wrap_delta(s.x[j] - s.x[i], d.box[0]);
        const double dy = PeriodicBox::wrap_delta(s.y[j] - s.y[i], d.box[1]);
        const double dz = s.z[j] - s.z[i];
        const double r2 = dx * dx + dy * dy + dz * dz;
        ex[e] = ey[e] = ez[e] = 0.0;
        if (!(r2 < d.reach * d.reach)) {
          ++beyond;
          continue;
        }
        const double r = std::sqrt(r2), inv = 1.0 / r, h = r - d.diameter;
        const double nx = dx * inv, ny = dy * inv, nz = dz * inv;
        const double vn =
            (s.vx[j] - s.vx[i]) * nx + (s.vy[j] - s.vy[i]) * ny + (s.vz[j] - s.vz[i]) * nz;
        const double f =
            h < 0.0 ? d.contact.eval(-h, vn).force : std::get<VdwShifted>(d.vdw).eval(h).force;
        touching += h < 0.0, attracting += h >= 0.0 && f > 0.0;
        ex[e] = f * nx, ey[e] = f * ny, ez[e] = f * nz;
      }
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t e = list.first(i); e < list.first(i + 1); ++e)
        fx[i] += ex[e], fy[i] += ey[e], fz[i] += ez[e];
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t e = 0; e < list.entries(); ++e)  // the entries naming i, in entry order
        if (list.partner(e) == i) fx[i] -= ex[e], fy[i] -= ey[e], fz[i] -= ez[e];
    const WallState w = Drive(sim.scene()).at(0.0);
    const double weight = d.mass * sim.scene().gravity;
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(s.fx[i], fx[i]) << "particle " << i << ", form " << int(form);
      ASSERT_EQ(s.fy[i], fy[i]) << "particle " << i << ", form " << int(form);
      if (s.z[i] < w.z_bottom + d.wall.radius || s.z[i] > w.z_top - d.wall.radius)
        continue;  // on a wall
      ASSERT_EQ(s.fz[i], fz[i] + (0.0 - weight)) << "particle " << i << ", form " << int(form);
    }
    EXPECT_GT(touching, 100);
    EXPECT_GT(attracting, 100);
    EXPECT_GT(beyond, 50);
  }
  set_pair_kernel(PairKernel::automatic);
}

// Every form of the pair loop (scalar, vector at each width, the default, and the per-block
// choice between scalar and vector, which follows timings) gives the same bits, on a gas at
// phi = 0.26 and one at 0.33, and the same collision counts and contact state of every
// listed pair (the vector form fills them in after its loop), near pairs among them.
TEST(Determinism, PairLoopFormsGiveTheSameBits) {
  const char* dense =
      "[particles]\ncount = 1700\n[box]\nsize_d = [16.0, 12.0, 14.0]\n[drive]\namplitude_d = 0.45\n"
      "[run]\nseed = 5\n";
  std::vector<PairKernel> forms = {PairKernel::scalar, PairKernel::vector_baseline,
                                   PairKernel::automatic, PairKernel::timed_baseline};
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
    EXPECT_GT(std::count(states[0].begin(), states[0].end(), kNear), 0)
        << "the scene must have near pairs";
    for (std::size_t f = 1; f < forms.size(); ++f) {
      EXPECT_EQ(hashes[0], hashes[f]) << "form " << f;
      EXPECT_EQ(counts[0], counts[f]) << "form " << f;
      EXPECT_EQ(states[0], states[f]) << "form " << f;
    }
  }
}

// The golden hash pins the trajectory: it changes only when the physics or the numerics
// change on purpose (then update it here and say why in the commit).
TEST(Regression, GoldenStateHash) { EXPECT_EQ(hash_after(2, 2000), "13c3347a66127435"); }

}  // namespace
}  // namespace vdwgran

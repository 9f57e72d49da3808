// Issue 20, measure before building: is a FULL neighbour list (each pair computed on both
// sides, each particle summing its own row in registers, no per-entry force store and no
// incidence gather) worth rewriting the force loop for? bench/LAYOUT.md has the answer.
//
//   build/bench/layout_probe [repetitions=15] [evaluations=100]     (about 15 s here)
//
// On the coexistence state (bench::coexistence(), bench/coexistence_state.txt), one thread:
// (Simulation has run the transposed half list since: `real` is that layout now, and `half`
// the one it replaced, built here from the rows; bench/LAYOUT.md, last section.)
//   real         Simulation::step: its CPU time, times the share of the fused force passes in
//                its StepTimers (pair loop, incidence sums, walls, second kick, next first
//                kick and drift); wall-clock shares, so noisy;
//   half         a copy of that half-list layout (pair_loop_body's vector form, AVX-512, then
//                the incidence sums in groups) on a frozen state: the same work as `real`
//                without the step around it, and the baseline of the ratios; half:pairs and
//                half:parts are its two passes alone, floor its particle pass without the
//                incidence sums (walls, gravity, kicks, drift: what every layout does);
//   full         full list by rows, eight entries at a time (AVX-512 intrinsics), the masked
//                tail naming a dummy slot beyond the range; force sums per lane in registers
//                (lane l takes entries l, l + 8, ...), then a fixed tree over the lanes;
//   full_seq     the same, the row's forces added one by one in list order;
//   full_pad     rows padded to a multiple of 8 with the dummy slot (no tail mask);
//   *_ld         the same with the partners' data read by eight scalar loads instead of the
//                vgatherdpd instruction (as GCC compiles pair_loop_body for this CPU);
//   full_auto    `full` written for GCC's auto-vectoriser (as pair_loop_body is);
//   full_flat    the full list in the present loop (flat over entries, a force per entry into
//                scratch), then a contiguous per-particle sum: no gather, no sign;
//   full_ell     the full list transposed in groups of 8 slots (ELLPACK): a lane per particle,
//                each adding its row in list order (the bits of full_seq); ell_sorted: the
//                groups formed by decreasing row length within each block (little padding);
//   ell:nodiv, ell:nogath  full_ell_ld without sqrt and divisions, or without gathers: wrong
//                forces, for the time only (what the arithmetic and the gathers cost);
//   half_ell, half_ell_srt  a side result: the HALF list in the transposed layout (unsorted,
//                sorted), the force on i summed in its lane and stored per slot for the
//                partner, which subtracts the slots naming it: the present order of the sums,
//                so the bits of Simulation.
// Every variant also does the walls, gravity, the second half kick and the next step's first
// half kick and drift (the same code), so the times compare the whole of the two passes.
// Checks: `half` and half_ell give the bits of Simulation at t = 0; the full variants agree
// with it to ~1e-14 relative, with the same contact states on both sides of every pair and
// the same new-contact count. Times are the thread's CPU time (the machine is shared),
// medians over interleaved repetitions, and the ratios are taken within each repetition.
// The list builds, half (NeighbourList::build) against a full scan, close it.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <string>
#include <variant>
#include <vector>

#include "bench/scenes.hpp"
#include "sim/cpu.hpp"
#include "sim/drive.hpp"
#include "sim/simulation.hpp"

#if defined(__x86_64__)
#include <immintrin.h>
// GCC 12 warns of the undefined source register of _mm512_i32gather_pd and _mm512_sqrt_pd.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#define AVX512 [[gnu::target("avx512f,avx512dq,avx512vl,avx512bw")]]
#define AVX2 [[gnu::target("avx2")]]
#else
#define AVX512
#define AVX2
#endif

namespace {

using namespace vdwgran;
using Clock = std::chrono::steady_clock;
using Sums = Simulation::BlockSums;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The thread's CPU seconds: the machine is shared (two long runs on its two cores, this probe
// niced), and wall time would count the slices the scheduler gives the others. A system call
// (~0.3 us): read around whole evaluations only.
double cpu_now() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// ---------------------------------------------------------------------------------------
// The frozen state both layouts work on: per-slot arrays with one dummy slot n far outside
// the box (beyond the range of every particle: the padding of the full rows names it).
struct Frozen {
  std::size_t n = 0;
  std::vector<double> x, y, z, pvx, pvy, pvz, vx, vy, vz, fx, fy, fz, rx, ry, rz;
  std::vector<double> nx, ny, nz, nvx, nvy, nvz, npvx, npvy, npvz;  // the drift's outputs
  std::vector<std::uint8_t> wall_touching;
  VdwShifted vdw;
  ContactLaw contact;
  WallLaw wall;
  WallState w;
  double d, reach2, lx, ly, gap, weight, dt, half;
};

Frozen freeze(const Simulation& sim, bool predictor_is_velocity, double t) {
  const State& s = sim.state();
  const Derived& dv = sim.derived();
  const Scene& sc = sim.scene();
  Frozen f;
  const std::size_t n = f.n = s.size();
  auto with_dummy = [&](const std::vector<double>& v, double dummy) {
    std::vector<double> out(v.begin(), v.end());
    out.push_back(dummy);
    return out;
  };
  f.x = with_dummy(s.x, 1.0), f.y = with_dummy(s.y, 1.0),
  f.z = with_dummy(s.z, 1.0);  // 1 m: out of range
  f.vx = with_dummy(s.vx, 0), f.vy = with_dummy(s.vy, 0), f.vz = with_dummy(s.vz, 0);
  f.fx = with_dummy(s.fx, 0), f.fy = with_dummy(s.fy, 0), f.fz = with_dummy(s.fz, 0);
  f.pvx = f.vx, f.pvy = f.vy, f.pvz = f.vz;
  if (!predictor_is_velocity)  // v~ = v + dt f / m: what the next evaluation would see
    for (std::size_t i = 0; i < n; ++i) {
      f.pvx[i] += sc.dt * s.fx[i] / dv.mass, f.pvy[i] += sc.dt * s.fy[i] / dv.mass;
      f.pvz[i] += sc.dt * s.fz[i] / dv.mass;
    }
  f.rx = sim.neighbours().reference_x(), f.ry = sim.neighbours().reference_y(),
  f.rz = sim.neighbours().reference_z();
  for (auto* v : {&f.nx, &f.ny, &f.nz, &f.nvx, &f.nvy, &f.nvz, &f.npvx, &f.npvy, &f.npvz})
    v->assign(n + 1, 0.0);
  f.wall_touching = s.wall_touching;
  f.vdw = std::get<VdwShifted>(dv.vdw), f.contact = dv.contact, f.wall = dv.wall;
  f.w = Drive(sc).at(t);
  f.d = dv.diameter, f.reach2 = dv.reach * dv.reach, f.lx = dv.box[0], f.ly = dv.box[1];
  f.gap = kSeparationGap_d * dv.diameter, f.weight = dv.mass * sc.gravity;
  f.dt = sc.dt, f.half = 0.5 * sc.dt / dv.mass;
  return f;
}

// ---------------------------------------------------------------------------------------
// What every variant does per particle after its pair forces, copied from
// particle_pass in simulation.cpp: walls (Eq. 5, wall_force and next_wall_states), gravity.
[[gnu::always_inline]] inline void walls_and_store(Frozen& a, std::size_t i, double fx, double fy,
                                                   double fz, Sums& sums) {
  const double zi = a.z[i], vzi = a.pvz[i];
  double f_wall = 0;
  std::uint8_t wall_now = 0;
  if (zi < a.w.z_bottom + a.wall.radius || zi > a.w.z_top - a.wall.radius) {
    const double slip = vzi - a.w.velocity;
    if (zi < a.w.z_bottom + a.wall.radius) {
      const ForceEnergy bottom = a.wall.eval(zi, a.w.z_bottom, +1.0, slip);
      f_wall += bottom.force;
      sums.wall_loss += a.wall.gamma * slip * slip;
      wall_now |= 1;
    }
    if (zi > a.w.z_top - a.wall.radius) {
      const ForceEnergy top = a.wall.eval(zi, a.w.z_top, -1.0, slip);
      f_wall += top.force;
      sums.wall_loss += a.wall.gamma * slip * slip;
      wall_now |= 2;
    }
    sums.wall_power += f_wall * a.w.velocity;
  }
  if ((wall_now | a.wall_touching[i]) != 0) {
    const std::uint8_t was_bottom = a.wall_touching[i] & 3, was_top = a.wall_touching[i] >> 2;
    const bool touch_bottom = (wall_now & 1) != 0, touch_top = (wall_now & 2) != 0;
    sums.new_wall_contacts += std::uint64_t(touch_bottom & (was_bottom == kSeparated)) +
                              std::uint64_t(touch_top & (was_top == kSeparated));
    const bool beyond_bottom = zi > a.w.z_bottom + a.wall.radius + a.gap;
    const bool beyond_top = zi < a.w.z_top - a.wall.radius - a.gap;
    a.wall_touching[i] = std::uint8_t(
        next_contact_state<unsigned>(was_bottom, contact_now(touch_bottom, beyond_bottom)) |
        next_contact_state<unsigned>(was_top, contact_now(touch_top, beyond_top)) << 2);
  }
  fz += f_wall - a.weight;
  a.fx[i] = fx, a.fy[i] = fy, a.fz[i] = fz;
}

// The second half kick and the next step's first half kick, predictor and drift of a block
// (kick_drift_body<true> of simulation.cpp, which runs its AVX2 build on this CPU).
AVX2 double kick_drift_block(Frozen& f, std::size_t begin, std::size_t end) {
  const double *x = f.x.data(), *y = f.y.data(), *z = f.z.data(), *fx = f.fx.data(),
               *fy = f.fy.data(), *fz = f.fz.data(), *rx = f.rx.data(), *ry = f.ry.data(),
               *rz = f.rz.data();
  const double *vx_in = f.vx.data(), *vy_in = f.vy.data(), *vz_in = f.vz.data();
  double *__restrict vx_now = f.nvx.data(), *__restrict vy_now = f.nvy.data(), *__restrict vz_now = f.nvz.data();
  double* __restrict x_out = f.nx.data(), * __restrict y_out = f.ny.data(), * __restrict z_out = f.nz.data();
  double *__restrict pvx = f.npvx.data(), *__restrict pvy = f.npvy.data(), *__restrict pvz = f.npvz.data();
  const double dt = f.dt, half = f.half;
  double worst = 0;
#pragma omp simd reduction(max : worst)
  for (std::size_t i = begin; i < end; ++i) {
    double vx = vx_in[i], vy = vy_in[i], vz = vz_in[i];
    vx += half * fx[i], vy += half * fy[i], vz += half * fz[i];
    // (the real pass writes v(t+dt) back into v and the drifted v into next_; here both go
    // to the scratch arrays so that the frozen state stays frozen)
    vx_now[i] = vx, vy_now[i] = vy, vz_now[i] = vz;
    vx += half * fx[i], vy += half * fy[i], vz += half * fz[i];
    pvx[i] = vx + half * fx[i], pvy[i] = vy + half * fy[i], pvz[i] = vz + half * fz[i];
    const double xn = x[i] + dt * vx, yn = y[i] + dt * vy, zn = z[i] + dt * vz;
    x_out[i] = xn, y_out[i] = yn, z_out[i] = zn;
    const double dx = xn - rx[i], dy = yn - ry[i], dz = zn - rz[i];
    const double moved = dx * dx + dy * dy + dz * dz;
    worst = moved > worst ? moved : worst;
  }
  return worst;
}

// ---------------------------------------------------------------------------------------
// (a) The present layout: a copy of pair_loop_body's vector form (simulation.cpp), AVX-512.
struct HalfList {
  std::vector<std::uint32_t> first, partner, owner, inc_first, inc;
  std::vector<std::uint8_t> was;
  std::vector<double> pf;  // 3 per entry, and the padding entry's -0.0
  std::size_t group = 4;
};

// The incidences of the rows (the layout NeighbourList kept before the transposed copy):
// each particle's own entries, then those naming it (kReverse set) in increasing order,
// padded with the extra entry to a multiple of the group (1, 2 or 4 by the mean number of
// incidences per particle, m = 2 entries / n: 1 for m < 2, 2 for m < 6, else 4).
constexpr std::uint32_t kReverse = 0x80000000u;

HalfList copy_half(const NeighbourList& nl, std::size_t n) {
  HalfList h;
  h.first.assign(nl.offsets(), nl.offsets() + n + 1);
  h.partner.assign(nl.partners(), nl.partners() + nl.entries());
  const std::size_t entries = nl.entries();
  h.owner.resize(entries);
  std::vector<std::vector<std::uint32_t>> naming(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t e = h.first[i]; e < h.first[i + 1]; ++e) {
      h.owner[e] = std::uint32_t(i);
      naming[h.partner[e]].push_back(std::uint32_t(e));
    }
  h.group = entries < n ? 1 : entries < 3 * n ? 2 : 4;
  h.inc_first.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t e = h.first[i]; e < h.first[i + 1]; ++e) h.inc.push_back(std::uint32_t(e));
    for (const std::uint32_t e : naming[i]) h.inc.push_back(e | kReverse);
    while ((h.inc.size() - h.inc_first[i]) % h.group) h.inc.push_back(std::uint32_t(entries));
    h.inc_first[i + 1] = std::uint32_t(h.inc.size());
  }
  h.was = nl.contact_states();
  h.pf.assign(3 * entries + 3, 0.0);
  std::fill_n(h.pf.end() - 3, 3, -0.0);
  return h;
}

constexpr std::size_t kPairChunk = 64;
struct PairTerms {
  double loss[kPairChunk], touch[kPairChunk];
};

AVX512 void half_pair_chunk(Frozen& f, HalfList& hl, std::size_t k0, std::size_t k1, Sums& sums,
                            PairTerms& t) {
  std::uint8_t* __restrict was = hl.was.data();
  double* __restrict pf = hl.pf.data();
  double* __restrict loss = t.loss;
  double* __restrict touching = t.touch;
  const std::uint32_t *owner = hl.owner.data(), *partner = hl.partner.data();
  const double *x = f.x.data(), *y = f.y.data(), *z = f.z.data(), *pvx = f.pvx.data(),
               *pvy = f.pvy.data(), *pvz = f.pvz.data();
  const VdwShifted vdw = f.vdw;
  const ContactLaw contact = f.contact;
  const double lx = f.lx, ly = f.ly, reach2 = f.reach2, d = f.d, gap = f.gap;
  std::uint64_t new_contacts = 0;
#pragma omp simd
  for (std::size_t k = k0; k < k1; ++k) {
    const std::uint32_t i = owner[k], j = partner[k];
    const double dx = PeriodicBox::wrap_delta_select(x[j] - x[i], lx);
    const double dy = PeriodicBox::wrap_delta_select(y[j] - y[i], ly);
    const double dz = z[j] - z[i];
    const double r2 = dx * dx + dy * dy + dz * dz;
    const bool in_range = r2 < reach2;
    const double r = std::sqrt(r2), inv = 1.0 / r;
    const double nx = dx * inv, ny = dy * inv, nz = dz * inv, h = r - d;
    const bool touch = h < 0.0;
    const bool separated = !in_range | (h > gap);
    const double dvx = pvx[j] - pvx[i], dvy = pvy[j] - pvy[i], dvz = pvz[j] - pvz[i];
    const double vn = dvx * nx + dvy * ny + dvz * nz;
    const ForceEnergy c = contact.eval(-h, vn);
    const ForceEnergy v = vdw.eval(h);
    const double fm = touch ? c.force : v.force;
    const double fx = fm * nx, fy = fm * ny, fz = fm * nz;
    pf[3 * k] = in_range ? fx : 0.0;
    pf[3 * k + 1] = in_range ? fy : 0.0;
    pf[3 * k + 2] = in_range ? fz : 0.0;
    const double rate = contact.dissipation_rate(vn);
    touching[k - k0] = touch ? 1.0 : separated ? 0.0 : 2.0;
    loss[k - k0] = touch ? rate : 0.0;
  }
  for (std::size_t k = k0; k < k1; ++k) {
    const unsigned now = unsigned(touching[k - k0]);
    new_contacts += std::uint64_t(now & (was[k] == kSeparated));
    was[k] = std::uint8_t(next_contact_state<unsigned>(was[k], now));
  }
  sums.new_contacts += new_contacts;
}

// kPasses: 3 both passes (the evaluation), 1 the pair pass only, 2 the particle pass only
// (on the entries' forces of the last evaluation), 4 the particle pass without the incidence
// sums (walls, gravity, kicks and drift: what every layout does): the split of the time.
template <std::size_t kGroup, int kPasses = 3>
void half_block(Frozen& f, HalfList& hl, std::size_t b, double& pair_s, double& particle_s) {
  const std::size_t n = f.n, begin = b * kSumBlock, end = std::min(n, begin + kSumBlock);
  const auto t0 = Clock::now();
  Sums sums;
  PairTerms terms;
  for (std::size_t k0 = hl.first[begin]; k0 < hl.first[end] && (kPasses & 1); k0 += kPairChunk) {
    const std::size_t k1 = std::min<std::size_t>(hl.first[end], k0 + kPairChunk);
    half_pair_chunk(f, hl, k0, k1, sums, terms);
    for (std::size_t k = 0; k < k1 - k0; ++k) sums.pair_loss += terms.loss[k];
  }
  const auto t1 = Clock::now();
  if constexpr (kPasses == 1) {
    pair_s += std::chrono::duration<double>(t1 - t0).count();
    return;
  }
  const std::uint32_t *inc_first = hl.inc_first.data(), *inc = hl.inc.data();
  const double* pf = hl.pf.data();
  for (std::size_t i = begin; i < end; ++i) {
    double fx = 0, fy = 0, fz = 0;
    static constexpr double kSign[2] = {1.0, -1.0};
    for (std::size_t r0 = inc_first[i]; r0 < inc_first[i + 1] && (kPasses & 2); r0 += kGroup)
      for (std::size_t r = r0; r < r0 + kGroup; ++r) {
        const std::uint32_t e = inc[r];
        const std::size_t k = e & ~kReverse;
        const double sign = kSign[e >> 31];
        fx += sign * pf[3 * k], fy += sign * pf[3 * k + 1], fz += sign * pf[3 * k + 2];
      }
    walls_and_store(f, i, fx, fy, fz, sums);
  }
  kick_drift_block(f, begin, end);
  volatile double sink = sums.pair_loss + double(sums.new_contacts);
  (void)sink;
  pair_s += std::chrono::duration<double>(t1 - t0).count();
  particle_s += seconds_since(t1);
}

// One evaluation of the present layout (or one of its passes).
template <int kPasses = 3>
void half_evaluate(Frozen& f, HalfList& hl, double& pair_s, double& particle_s) {
  const std::size_t nblocks = (f.n + kSumBlock - 1) / kSumBlock;
  for (std::size_t b = 0; b < nblocks; ++b) {
    if (hl.group == 1)
      half_block<1, kPasses>(f, hl, b, pair_s, particle_s);
    else if (hl.group == 2)
      half_block<2, kPasses>(f, hl, b, pair_s, particle_s);
    else
      half_block<4, kPasses>(f, hl, b, pair_s, particle_s);
  }
}

// ---------------------------------------------------------------------------------------
// (b) The full list: row i names every partner j != i within reach + skin, in increasing
// slot order (the order a scan of the same cell runs gives); per entry its own ContactState.
struct FullList {
  std::vector<std::uint32_t> first, partner, owner;
  std::vector<std::uint8_t> was;
  std::vector<double> pf;  // full_flat only
};

// From the half list: row i = its own partners and the owners of the entries naming it,
// sorted. `pad`: each row padded to a multiple of 8 with the dummy slot n.
FullList make_full(const HalfList& hl, std::size_t n, bool pad) {
  std::vector<std::vector<std::pair<std::uint32_t, std::uint8_t>>> rows(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t e = hl.first[i]; e < hl.first[i + 1]; ++e) {
      rows[i].push_back({hl.partner[e], hl.was[e]});
      rows[hl.partner[e]].push_back({std::uint32_t(i), hl.was[e]});
    }
  FullList fl;
  fl.first.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    std::sort(rows[i].begin(), rows[i].end());
    const std::size_t len = pad ? (rows[i].size() + 7) / 8 * 8 : rows[i].size();
    fl.first[i + 1] = std::uint32_t(fl.first[i] + len);
    for (std::size_t k = 0; k < len; ++k) {
      fl.partner.push_back(k < rows[i].size() ? rows[i][k].first : std::uint32_t(n));
      fl.was.push_back(k < rows[i].size() ? rows[i][k].second : 0);
      fl.owner.push_back(std::uint32_t(i));
    }
  }
  for (int k = 0; k < 8; ++k)
    fl.partner.push_back(std::uint32_t(n)), fl.was.push_back(0);  // a masked tail may read past
  fl.pf.assign(3 * fl.partner.size(), 0.0);
  return fl;
}

// The per-entry arithmetic of both sides, the same operations as the half list's (so f_ji is
// bitwise -f_ij: x_i - x_j is -(x_j - x_i) exactly, and so are the wrap and the products).
struct PairResult {
  double fx, fy, fz, loss, now;
};

// The constants of the pair laws, held by value in the loops (a reference into Frozen would be
// re-read: GCC then leaves the loop scalar).
struct PairConstants {
  VdwShifted vdw;
  ContactLaw contact;
  double d, reach2, lx, ly, gap;
};
PairConstants constants(const Frozen& f) {
  return {f.vdw, f.contact, f.d, f.reach2, f.lx, f.ly, f.gap};
}

[[gnu::always_inline]] inline PairResult pair_entry(const PairConstants f, const double* x,
                                                    const double* y, const double* z,
                                                    const double* pvx, const double* pvy,
                                                    const double* pvz, std::uint32_t i,
                                                    std::uint32_t j, double xi, double yi,
                                                    double zi, double vxi, double vyi, double vzi) {
  const double dx = PeriodicBox::wrap_delta_select(x[j] - xi, f.lx);
  const double dy = PeriodicBox::wrap_delta_select(y[j] - yi, f.ly);
  const double dz = z[j] - zi;
  const double r2 = dx * dx + dy * dy + dz * dz;
  const bool in_range = r2 < f.reach2;
  const double r = std::sqrt(r2), inv = 1.0 / r;
  const double nx = dx * inv, ny = dy * inv, nz = dz * inv, h = r - f.d;
  const bool touch = h < 0.0;
  const bool separated = !in_range | (h > f.gap);
  const double dvx = pvx[j] - vxi, dvy = pvy[j] - vyi, dvz = pvz[j] - vzi;
  const double vn = dvx * nx + dvy * ny + dvz * nz;
  const ForceEnergy c = f.contact.eval(-h, vn);
  const ForceEnergy v = f.vdw.eval(h);
  const double fm = touch ? c.force : v.force;
  const double rate = f.contact.dissipation_rate(vn);
  return {in_range ? fm * nx : 0.0, in_range ? fm * ny : 0.0, in_range ? fm * nz : 0.0,
          (touch & (j > i)) ? rate : 0.0,  // each pair's loss once, on the i < j side
          touch       ? 1.0
          : separated ? 0.0
                      : 2.0};
}

// A fixed tree over the eight lanes: the same bits for any vector width that computes it.
inline double lane_tree(const double* a) {
  return ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]));
}

// The eight doubles a[j[0..7]]: one vgatherdpd (kGather), or eight scalar loads put together
// (what GCC 12 emits for the half list's loop here: its default tuning does not use the
// gather instruction, slow on this CPU).
template <bool kGather>
AVX512 [[gnu::always_inline]] inline __m512d gather8(const std::uint32_t* j, __m256i jv,
                                                     const double* a) {
  if constexpr (kGather)
    return _mm512_i32gather_pd(jv, a, 8);
  else
    return _mm512_set_pd(a[j[7]], a[j[6]], a[j[5]], a[j[4]], a[j[3]], a[j[2]], a[j[1]], a[j[0]]);
}

// kMode 0: per-lane sums in registers (lane l takes entries l, l + 8, ... of the row; the
//          masked tail names the dummy slot), then a fixed tree over the lanes;
//       1: the row's forces added one by one in list order;
//       2: rows padded to a multiple of 8 (no tail mask), lane sums as 0.
// AVX-512 intrinsics, the operations of pair_entry in the same order (so the same bits per
// entry as the half list's loop: tested at t = 0 through the forces and contact states).
template <int kMode, bool kGather = true>
AVX512 void full_particles(Frozen& f, FullList& fl, std::size_t begin, std::size_t end,
                           Sums& sums) {
  const std::uint32_t *first = fl.first.data(), *partner = fl.partner.data();
  std::uint8_t* __restrict was = fl.was.data();
  const double *x = f.x.data(), *y = f.y.data(), *z = f.z.data(), *pvx = f.pvx.data(),
               *pvy = f.pvy.data(), *pvz = f.pvz.data();
  const PairConstants c = constants(f);
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const __m512d lx = _mm512_set1_pd(c.lx), ly = _mm512_set1_pd(c.ly);
  const __m512d hx = _mm512_set1_pd(0.5 * c.lx), hy = _mm512_set1_pd(0.5 * c.ly);
  const __m512d nhx = _mm512_set1_pd(-0.5 * c.lx), nhy = _mm512_set1_pd(-0.5 * c.ly);
  const __m512d reach2 = _mm512_set1_pd(c.reach2), dia = _mm512_set1_pd(c.d),
                gap = _mm512_set1_pd(c.gap);
  const __m512d minus_k = _mm512_set1_pd(-c.contact.k), gamma = _mm512_set1_pd(c.contact.gamma);
  const __m512d prefactor = _mm512_set1_pd(c.vdw.prefactor), offset = _mm512_set1_pd(c.vdw.offset);
  const __m512d cutoff = _mm512_set1_pd(c.vdw.cutoff);
  const __m512d sign_bit = _mm512_set1_pd(-0.0);
  const __m256i dummy = _mm256_set1_epi32(int(f.n));
  const __m128i byte_one = _mm_set1_epi8(1), byte_two = _mm_set1_epi8(2);
  std::uint64_t new_contacts = 0;
  for (std::size_t i = begin; i < end; ++i) {
    const __m512d xi = _mm512_set1_pd(x[i]), yi = _mm512_set1_pd(y[i]), zi = _mm512_set1_pd(z[i]);
    const __m512d vxi = _mm512_set1_pd(pvx[i]), vyi = _mm512_set1_pd(pvy[i]),
                  vzi = _mm512_set1_pd(pvz[i]);
    const __m256i self = _mm256_set1_epi32(int(i));
    __m512d ax = zero, ay = zero, az = zero, al = zero;
    double sx = 0, sy = 0, sz = 0;
    const std::size_t row_end = first[i + 1];
    for (std::size_t k0 = first[i]; k0 < row_end; k0 += 8) {
      const __mmask8 valid =
          kMode == 2 || row_end - k0 >= 8 ? __mmask8(0xff) : __mmask8((1u << (row_end - k0)) - 1);
      const __m256i j = _mm256_mask_loadu_epi32(dummy, valid, partner + k0);
      alignas(32) std::uint32_t js[8];
      _mm256_store_si256(reinterpret_cast<__m256i*>(js), j);
      const __m512d rx = _mm512_sub_pd(gather8<kGather>(js, j, x), xi);
      const __m512d ry = _mm512_sub_pd(gather8<kGather>(js, j, y), yi);
      const __m512d dz = _mm512_sub_pd(gather8<kGather>(js, j, z), zi);
      const __m512d ux = _mm512_mask_sub_pd(rx, _mm512_cmp_pd_mask(rx, hx, _CMP_GT_OQ), rx, lx);
      const __m512d dx = _mm512_mask_add_pd(ux, _mm512_cmp_pd_mask(rx, nhx, _CMP_LT_OQ), ux, lx);
      const __m512d uy = _mm512_mask_sub_pd(ry, _mm512_cmp_pd_mask(ry, hy, _CMP_GT_OQ), ry, ly);
      const __m512d dy = _mm512_mask_add_pd(uy, _mm512_cmp_pd_mask(ry, nhy, _CMP_LT_OQ), uy, ly);
      const __m512d r2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                       _mm512_mul_pd(dz, dz));
      const __mmask8 in_range = _mm512_cmp_pd_mask(r2, reach2, _CMP_LT_OQ);
      const __m512d r = _mm512_sqrt_pd(r2), inv = _mm512_div_pd(one, r);
      const __m512d nx = _mm512_mul_pd(dx, inv), ny = _mm512_mul_pd(dy, inv),
                    nz = _mm512_mul_pd(dz, inv);
      const __m512d h = _mm512_sub_pd(r, dia);
      const __mmask8 touch = _mm512_cmp_pd_mask(h, zero, _CMP_LT_OQ);
      const __mmask8 separated = __mmask8(~in_range | _mm512_cmp_pd_mask(h, gap, _CMP_GT_OQ));
      const __m512d dvx = _mm512_sub_pd(gather8<kGather>(js, j, pvx), vxi);
      const __m512d dvy = _mm512_sub_pd(gather8<kGather>(js, j, pvy), vyi);
      const __m512d dvz = _mm512_sub_pd(gather8<kGather>(js, j, pvz), vzi);
      const __m512d vn = _mm512_add_pd(
          _mm512_add_pd(_mm512_mul_pd(dvx, nx), _mm512_mul_pd(dvy, ny)), _mm512_mul_pd(dvz, nz));
      // Eq. 2: (-k) (-h) + gamma vn; Eq. 4: prefactor s s, s = 1 / (max(h, 0) + d/c), 0 < h <= h_c
      const __m512d fc = _mm512_add_pd(_mm512_mul_pd(minus_k, _mm512_xor_pd(h, sign_bit)),
                                       _mm512_mul_pd(gamma, vn));
      const __mmask8 positive = _mm512_cmp_pd_mask(h, zero, _CMP_GT_OQ);
      const __mmask8 inside = _mm512_cmp_pd_mask(h, cutoff, _CMP_LE_OQ);
      const __m512d s = _mm512_div_pd(one, _mm512_add_pd(_mm512_maskz_mov_pd(positive, h), offset));
      const __m512d fv =
          _mm512_maskz_mov_pd(positive & inside, _mm512_mul_pd(_mm512_mul_pd(prefactor, s), s));
      const __m512d fm = _mm512_mask_mov_pd(fv, touch, fc);
      const __m512d fx = _mm512_maskz_mul_pd(in_range, fm, nx),
                    fy = _mm512_maskz_mul_pd(in_range, fm, ny),
                    fz = _mm512_maskz_mul_pd(in_range, fm, nz);
      const __mmask8 upper = _mm256_cmpgt_epu32_mask(j, self);  // the i < j side counts the pair
      al = _mm512_mask_add_pd(al, touch & upper, al, _mm512_mul_pd(_mm512_mul_pd(gamma, vn), vn));
      if constexpr (kMode == 1) {
        alignas(64) double ex[8], ey[8], ez[8];
        _mm512_store_pd(ex, fx), _mm512_store_pd(ey, fy), _mm512_store_pd(ez, fz);
        const std::size_t m = std::min<std::size_t>(8, row_end - k0);
        for (std::size_t l = 0; l < m; ++l) sx += ex[l], sy += ey[l], sz += ez[l];
      } else {
        ax = _mm512_add_pd(ax, fx), ay = _mm512_add_pd(ay, fy), az = _mm512_add_pd(az, fz);
      }
      // ContactState per entry: touching -> 1; near (within the gap) -> 2 unless it was separated.
      const __m128i w = _mm_maskz_loadu_epi8(valid, was + k0);
      const __mmask8 was_separated = __mmask8(_mm_cmpeq_epi8_mask(w, _mm_setzero_si128()));
      const __mmask8 near = __mmask8(~touch & ~separated & ~was_separated);
      _mm_mask_storeu_epi8(was + k0, valid,
                           _mm_mask_mov_epi8(_mm_maskz_mov_epi8(near, byte_two), touch, byte_one));
      new_contacts +=
          std::uint64_t(__builtin_popcount(unsigned(touch & was_separated & upper & valid)));
    }
    if constexpr (kMode != 1) {
      alignas(64) double lanes[8];
      _mm512_store_pd(lanes, ax), sx = lane_tree(lanes);
      _mm512_store_pd(lanes, ay), sy = lane_tree(lanes);
      _mm512_store_pd(lanes, az), sz = lane_tree(lanes);
    }
    alignas(64) double lanes[8];
    _mm512_store_pd(lanes, al);
    sums.pair_loss += lane_tree(lanes);
    walls_and_store(f, i, sx, sy, sz, sums);
  }
  sums.new_contacts += new_contacts;
}

// The auto-vectorised form of mode 0 (GCC 12 takes it four lanes at a time, without gathers):
// for comparison only.
AVX512 void full_particles_auto(Frozen& f, FullList& fl, std::size_t begin, std::size_t end,
                                Sums& sums) {
  const PairConstants pc = constants(f);
  const std::uint32_t *first = fl.first.data(), *partner = fl.partner.data();
  std::uint8_t* __restrict was = fl.was.data();
  const double *x = f.x.data(), *y = f.y.data(), *z = f.z.data(), *pvx = f.pvx.data(),
               *pvy = f.pvy.data(), *pvz = f.pvz.data();
  const std::uint32_t dummy = std::uint32_t(f.n);
  for (std::size_t i = begin; i < end; ++i) {
    const double xi = x[i], yi = y[i], zi = z[i], vxi = pvx[i], vyi = pvy[i], vzi = pvz[i];
    alignas(64) double ax[8] = {0, 0, 0, 0, 0, 0, 0, 0}, ay[8] = {0, 0, 0, 0, 0, 0, 0, 0},
                       az[8] = {0, 0, 0, 0, 0, 0, 0, 0}, al[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    const std::size_t row_end = first[i + 1];
    for (std::size_t k0 = first[i]; k0 < row_end; k0 += 8) {
      alignas(64) double now[8];
#pragma omp simd simdlen(8)
      for (std::size_t l = 0; l < 8; ++l) {
        const std::size_t k = k0 + l;
        const std::uint32_t j = k < row_end ? partner[k] : dummy;
        const PairResult p =
            pair_entry(pc, x, y, z, pvx, pvy, pvz, std::uint32_t(i), j, xi, yi, zi, vxi, vyi, vzi);
        ax[l] += p.fx, ay[l] += p.fy, az[l] += p.fz;
        al[l] += p.loss;
        now[l] = p.now;
      }
      const std::size_t m = std::min<std::size_t>(8, row_end - k0);
      for (std::size_t l = 0; l < m; ++l) {
        const unsigned st = unsigned(now[l]);
        sums.new_contacts +=
            std::uint64_t(st & (was[k0 + l] == kSeparated) & (partner[k0 + l] > i));
        was[k0 + l] = std::uint8_t(next_contact_state<unsigned>(was[k0 + l], st));
      }
    }
    sums.pair_loss += lane_tree(al);
    walls_and_store(f, i, lane_tree(ax), lane_tree(ay), lane_tree(az), sums);
  }
}

void full_evaluate_mode(Frozen& f, FullList& fl, int mode) {
  const std::size_t nblocks = (f.n + kSumBlock - 1) / kSumBlock;
  for (std::size_t b = 0; b < nblocks; ++b) {
    const std::size_t begin = b * kSumBlock, end = std::min(f.n, begin + kSumBlock);
    Sums sums;
    switch (mode) {
      case 0:
        full_particles<0>(f, fl, begin, end, sums);
        break;
      case 1:
        full_particles<1>(f, fl, begin, end, sums);
        break;
      case 2:
        full_particles<2>(f, fl, begin, end, sums);
        break;
      case 3:
        full_particles_auto(f, fl, begin, end, sums);
        break;
      case 4:
        full_particles<0, false>(f, fl, begin, end, sums);
        break;
      default:
        full_particles<2, false>(f, fl, begin, end, sums);
        break;
    }
    kick_drift_block(f, begin, end);
    volatile double sink = sums.pair_loss + double(sums.new_contacts);
    (void)sink;
  }
}

// full_ell: the full list transposed in groups of 8 consecutive slots (ELLPACK, as GPU codes
// lay it out): column c of group g holds the c-th partner of each of its 8 particles (the
// dummy slot past a row's end), for c < the longest row of the group. Each lane is one
// particle and adds its row in list order: the plain sequential sum, with no horizontal
// reduction; the particles' own coordinates are plain loads. Slots are in cell order, so a
// group's rows are alike in length (the padding is the price). `sorted` (full_ell_sorted):
// within each block of kSumBlock slots the groups take the particles by decreasing row length
// (stable), so that a group's rows are as long as each other; the particles' coordinates are
// then eight scalar loads per group, and the forces go through a block buffer to the walls
// pass, which stays in slot order.
struct EllList {
  std::vector<std::uint32_t> column_first;  // per group: its first column
  std::vector<std::uint32_t> member;        // 8 per group: the slot of each lane (n: none)
  std::vector<std::uint32_t> partner;       // 8 per column
  std::vector<std::uint8_t> was;            // 8 per column
};

EllList make_ell(const FullList& fl, std::size_t n, bool sorted = false) {
  static_assert(kSumBlock % 8 == 0, "groups of 8 within blocks");
  EllList e;
  const std::size_t groups = (n + 7) / 8;
  e.column_first.assign(groups + 1, 0);
  e.member.assign(8 * groups, std::uint32_t(n));
  const auto length = [&](std::size_t i) { return fl.first[i + 1] - fl.first[i]; };
  for (std::size_t begin = 0; begin < n; begin += kSumBlock) {
    const std::size_t end = std::min(n, begin + kSumBlock);
    std::vector<std::uint32_t> order(end - begin);
    for (std::size_t i = begin; i < end; ++i) order[i - begin] = std::uint32_t(i);
    if (sorted)
      std::stable_sort(order.begin(), order.end(),
                       [&](std::uint32_t a, std::uint32_t b) { return length(a) > length(b); });
    std::copy(order.begin(), order.end(), e.member.begin() + std::ptrdiff_t(begin));
  }
  for (std::size_t g = 0; g < groups; ++g) {
    std::uint32_t longest = 0;
    for (std::size_t l = 0; l < 8; ++l)
      if (e.member[8 * g + l] < n) longest = std::max(longest, length(e.member[8 * g + l]));
    e.column_first[g + 1] = e.column_first[g] + longest;
    for (std::uint32_t c = 0; c < longest; ++c)
      for (std::size_t l = 0; l < 8; ++l) {
        const std::uint32_t i = e.member[8 * g + l];
        const bool real = i < n && c < length(i);
        e.partner.push_back(real ? fl.partner[fl.first[i] + c] : std::uint32_t(n));
        e.was.push_back(real ? fl.was[fl.first[i] + c] : 0);
      }
  }
  return e;
}

// kProbe: 0 the law; 3 the law, its gathers as scalar loads; for the time only (wrong forces):
// 1 as 3 without sqrt and divisions (r = r2, 1/r and 1/(h + d/c) taken as multiplications), 2
// without gathers (each column's partners' data read as eight consecutive slots): what the
// arithmetic and the gathers each cost.
template <int kProbe = 0, bool kSorted = false>
AVX512 void ell_particles(Frozen& f, EllList& el, std::size_t begin, std::size_t end, Sums& sums) {
  const std::uint32_t* partner = el.partner.data();
  std::uint8_t* __restrict was = el.was.data();
  const double *x = f.x.data(), *y = f.y.data(), *z = f.z.data(), *pvx = f.pvx.data(),
               *pvy = f.pvy.data(), *pvz = f.pvz.data();
  const PairConstants c = constants(f);
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const __m512d lx = _mm512_set1_pd(c.lx), ly = _mm512_set1_pd(c.ly);
  const __m512d hx = _mm512_set1_pd(0.5 * c.lx), hy = _mm512_set1_pd(0.5 * c.ly);
  const __m512d nhx = _mm512_set1_pd(-0.5 * c.lx), nhy = _mm512_set1_pd(-0.5 * c.ly);
  const __m512d reach2 = _mm512_set1_pd(c.reach2), dia = _mm512_set1_pd(c.d),
                gap = _mm512_set1_pd(c.gap);
  const __m512d minus_k = _mm512_set1_pd(-c.contact.k), gamma = _mm512_set1_pd(c.contact.gamma);
  const __m512d prefactor = _mm512_set1_pd(c.vdw.prefactor), offset = _mm512_set1_pd(c.vdw.offset);
  const __m512d cutoff = _mm512_set1_pd(c.vdw.cutoff);
  const __m512d sign_bit = _mm512_set1_pd(-0.0);
  const __m128i byte_one = _mm_set1_epi8(1), byte_two = _mm_set1_epi8(2);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  std::uint64_t new_contacts = 0;
  alignas(64) double block_fx[kSumBlock], block_fy[kSumBlock], block_fz[kSumBlock];
  for (std::size_t i0 = begin; i0 < end; i0 += 8) {  // blocks are multiples of 8 but the last
    const __mmask8 live = end - i0 >= 8 ? __mmask8(0xff) : __mmask8((1u << (end - i0)) - 1);
    const std::uint32_t* const members = el.member.data() + i0;
    const __m256i member = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(members));
#define own(a) \
  (kSorted ? gather8<false>(members, member, (a)) : _mm512_maskz_loadu_pd(live, (a) + i0))
    const __m512d xi = own(x), yi = own(y), zi = own(z);
    const __m512d vxi = own(pvx), vyi = own(pvy), vzi = own(pvz);
#undef own
    const __m256i self = kSorted ? member : _mm256_add_epi32(_mm256_set1_epi32(int(i0)), lane);
    __m512d ax = zero, ay = zero, az = zero, al = zero;
    const std::size_t g = i0 / 8;
    for (std::size_t col = el.column_first[g]; col < el.column_first[g + 1]; ++col) {
      const __m256i j = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(partner + 8 * col));
      const std::size_t near_slots = kProbe == 2 ? (8 * col) % (f.n - 8) : 0;
#define fetch(a)                                   \
  (kProbe == 2 ? _mm512_loadu_pd((a) + near_slots) \
               : gather8<kProbe == 0>(partner + 8 * col, j, (a)))
      const __m512d rx = _mm512_sub_pd(fetch(x), xi);
      const __m512d ry = _mm512_sub_pd(fetch(y), yi);
      const __m512d dz = _mm512_sub_pd(fetch(z), zi);
      const __m512d ux = _mm512_mask_sub_pd(rx, _mm512_cmp_pd_mask(rx, hx, _CMP_GT_OQ), rx, lx);
      const __m512d dx = _mm512_mask_add_pd(ux, _mm512_cmp_pd_mask(rx, nhx, _CMP_LT_OQ), ux, lx);
      const __m512d uy = _mm512_mask_sub_pd(ry, _mm512_cmp_pd_mask(ry, hy, _CMP_GT_OQ), ry, ly);
      const __m512d dy = _mm512_mask_add_pd(uy, _mm512_cmp_pd_mask(ry, nhy, _CMP_LT_OQ), uy, ly);
      const __m512d r2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                       _mm512_mul_pd(dz, dz));
      const __mmask8 in_range = _mm512_cmp_pd_mask(r2, reach2, _CMP_LT_OQ);
      const __m512d r = kProbe == 1 ? r2 : _mm512_sqrt_pd(r2);
      const __m512d inv = kProbe == 1 ? _mm512_mul_pd(one, r) : _mm512_div_pd(one, r);
      const __m512d nx = _mm512_mul_pd(dx, inv), ny = _mm512_mul_pd(dy, inv),
                    nz = _mm512_mul_pd(dz, inv);
      const __m512d h = _mm512_sub_pd(r, dia);
      const __mmask8 touch = _mm512_cmp_pd_mask(h, zero, _CMP_LT_OQ);
      const __mmask8 separated = __mmask8(~in_range | _mm512_cmp_pd_mask(h, gap, _CMP_GT_OQ));
      const __m512d dvx = _mm512_sub_pd(fetch(pvx), vxi);
      const __m512d dvy = _mm512_sub_pd(fetch(pvy), vyi);
      const __m512d dvz = _mm512_sub_pd(fetch(pvz), vzi);
      const __m512d vn = _mm512_add_pd(
          _mm512_add_pd(_mm512_mul_pd(dvx, nx), _mm512_mul_pd(dvy, ny)), _mm512_mul_pd(dvz, nz));
      const __m512d fc = _mm512_add_pd(_mm512_mul_pd(minus_k, _mm512_xor_pd(h, sign_bit)),
                                       _mm512_mul_pd(gamma, vn));
      const __mmask8 positive = _mm512_cmp_pd_mask(h, zero, _CMP_GT_OQ);
      const __mmask8 inside = _mm512_cmp_pd_mask(h, cutoff, _CMP_LE_OQ);
      const __m512d hs = _mm512_add_pd(_mm512_maskz_mov_pd(positive, h), offset);
      const __m512d s = kProbe == 1 ? _mm512_mul_pd(one, hs) : _mm512_div_pd(one, hs);
      const __m512d fv =
          _mm512_maskz_mov_pd(positive & inside, _mm512_mul_pd(_mm512_mul_pd(prefactor, s), s));
      const __m512d fm = _mm512_mask_mov_pd(fv, touch, fc);
#undef fetch
      ax = _mm512_mask_add_pd(ax, in_range, ax, _mm512_mul_pd(fm, nx));
      ay = _mm512_mask_add_pd(ay, in_range, ay, _mm512_mul_pd(fm, ny));
      az = _mm512_mask_add_pd(az, in_range, az, _mm512_mul_pd(fm, nz));
      const __mmask8 upper = _mm256_cmpgt_epu32_mask(j, self);
      al = _mm512_mask_add_pd(al, touch & upper, al, _mm512_mul_pd(_mm512_mul_pd(gamma, vn), vn));
      const __m128i w = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(was + 8 * col));
      const __mmask8 was_separated = __mmask8(_mm_cmpeq_epi8_mask(w, _mm_setzero_si128()));
      const __mmask8 near = __mmask8(~touch & ~separated & ~was_separated);
      _mm_storel_epi64(reinterpret_cast<__m128i*>(was + 8 * col),
                       _mm_mask_mov_epi8(_mm_maskz_mov_epi8(near, byte_two), touch, byte_one));
      new_contacts += std::uint64_t(__builtin_popcount(unsigned(touch & was_separated & upper)));
    }
    alignas(64) double fx[8], fy[8], fz[8], loss[8];
    _mm512_store_pd(fx, ax), _mm512_store_pd(fy, ay), _mm512_store_pd(fz, az),
        _mm512_store_pd(loss, al);
    sums.pair_loss += lane_tree(loss);
    if constexpr (kSorted) {
      for (std::size_t l = 0; l < 8; ++l)
        if (members[l] < f.n) {
          const std::size_t b = members[l] - begin;
          block_fx[b] = fx[l], block_fy[b] = fy[l], block_fz[b] = fz[l];
        }
    } else {
      for (std::size_t l = 0; l < 8 && i0 + l < end; ++l)
        walls_and_store(f, i0 + l, fx[l], fy[l], fz[l], sums);
    }
  }
  if constexpr (kSorted)
    for (std::size_t i = begin; i < end; ++i)
      walls_and_store(f, i, block_fx[i - begin], block_fy[i - begin], block_fz[i - begin], sums);
  sums.new_contacts += new_contacts;
}

template <int kProbe = 0, bool kSorted = false>
void ell_evaluate(Frozen& f, EllList& el) {
  const std::size_t nblocks = (f.n + kSumBlock - 1) / kSumBlock;
  for (std::size_t b = 0; b < nblocks; ++b) {
    const std::size_t begin = b * kSumBlock, end = std::min(f.n, begin + kSumBlock);
    Sums sums;
    ell_particles<kProbe, kSorted>(f, el, begin, end, sums);
    kick_drift_block(f, begin, end);
    volatile double sink = sums.pair_loss + double(sums.new_contacts);
    (void)sink;
  }
}

// half_ell: the HALF list in the same transposed layout (a side result of this probe): lane l
// of group g takes the rows (partners j > i) of particle member[8 g + l], the groups sorted by
// row length within each block when `sorted`. The force on i is summed in its lane, in list
// order, in registers, and also stored per ELL slot (contiguous: three vector stores a column)
// for the partner's share; each particle then subtracts the slots naming it in increasing
// entry order. That is the order of the present incidence sums (own entries, then those naming
// it), with the present operations per entry: the same bits as Simulation (tested at t = 0).
struct HalfEll {
  std::vector<std::uint32_t> column_first, member, partner;
  std::vector<std::uint8_t> was;
  std::vector<double> px, py, pz;             // per slot: the force on the lane's particle
  std::vector<std::uint32_t> rev_first, rev;  // per particle: the slots naming it, by entry
};

HalfEll make_half_ell(const HalfList& hl, std::size_t n, bool sorted) {
  HalfEll e;
  const std::size_t groups = (n + 7) / 8;
  e.column_first.assign(groups + 1, 0);
  e.member.assign(8 * groups, std::uint32_t(n));
  const auto length = [&](std::size_t i) { return hl.first[i + 1] - hl.first[i]; };
  for (std::size_t begin = 0; begin < n; begin += kSumBlock) {
    const std::size_t end = std::min(n, begin + kSumBlock);
    std::vector<std::uint32_t> order(end - begin);
    for (std::size_t i = begin; i < end; ++i) order[i - begin] = std::uint32_t(i);
    if (sorted)
      std::stable_sort(order.begin(), order.end(),
                       [&](std::uint32_t a, std::uint32_t b) { return length(a) > length(b); });
    std::copy(order.begin(), order.end(), e.member.begin() + std::ptrdiff_t(begin));
  }
  std::vector<std::uint32_t> slot_of_entry(hl.partner.size());
  for (std::size_t g = 0; g < groups; ++g) {
    std::uint32_t longest = 0;
    for (std::size_t l = 0; l < 8; ++l)
      if (e.member[8 * g + l] < n) longest = std::max(longest, length(e.member[8 * g + l]));
    e.column_first[g + 1] = e.column_first[g] + longest;
    for (std::uint32_t c = 0; c < longest; ++c)
      for (std::size_t l = 0; l < 8; ++l) {
        const std::uint32_t i = e.member[8 * g + l];
        const bool real = i < n && c < length(i);
        if (real) slot_of_entry[hl.first[i] + c] = std::uint32_t(e.partner.size());
        e.partner.push_back(real ? hl.partner[hl.first[i] + c] : std::uint32_t(n));
        e.was.push_back(real ? hl.was[hl.first[i] + c] : 0);
      }
  }
  e.px.assign(e.partner.size(), 0.0), e.py = e.px, e.pz = e.px;
  e.rev_first.assign(n + 1, 0);
  for (const std::uint32_t j : hl.partner) ++e.rev_first[j + 1];
  for (std::size_t j = 0; j < n; ++j) e.rev_first[j + 1] += e.rev_first[j];
  e.rev.resize(hl.partner.size());
  std::vector<std::uint32_t> fill(e.rev_first.begin(), e.rev_first.end() - 1);
  for (std::size_t k = 0; k < hl.partner.size(); ++k)  // increasing entry order
    e.rev[fill[hl.partner[k]]++] = slot_of_entry[k];
  return e;
}

template <bool kSorted>
AVX512 void half_ell_block(Frozen& f, HalfEll& el, std::size_t begin, std::size_t end, Sums& sums) {
  const std::uint32_t* partner = el.partner.data();
  std::uint8_t* __restrict was = el.was.data();
  double* __restrict px = el.px.data(), * __restrict py = el.py.data(), * __restrict pz = el.pz.data();
  const double *x = f.x.data(), *y = f.y.data(), *z = f.z.data(), *pvx = f.pvx.data(),
               *pvy = f.pvy.data(), *pvz = f.pvz.data();
  const PairConstants c = constants(f);
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const __m512d lx = _mm512_set1_pd(c.lx), ly = _mm512_set1_pd(c.ly);
  const __m512d hx = _mm512_set1_pd(0.5 * c.lx), hy = _mm512_set1_pd(0.5 * c.ly);
  const __m512d nhx = _mm512_set1_pd(-0.5 * c.lx), nhy = _mm512_set1_pd(-0.5 * c.ly);
  const __m512d reach2 = _mm512_set1_pd(c.reach2), dia = _mm512_set1_pd(c.d),
                gap = _mm512_set1_pd(c.gap);
  const __m512d minus_k = _mm512_set1_pd(-c.contact.k), gamma = _mm512_set1_pd(c.contact.gamma);
  const __m512d prefactor = _mm512_set1_pd(c.vdw.prefactor), offset = _mm512_set1_pd(c.vdw.offset);
  const __m512d cutoff = _mm512_set1_pd(c.vdw.cutoff);
  const __m512d sign_bit = _mm512_set1_pd(-0.0);
  const __m128i byte_one = _mm_set1_epi8(1), byte_two = _mm_set1_epi8(2);
  std::uint64_t new_contacts = 0;
  alignas(64) double block_fx[kSumBlock], block_fy[kSumBlock], block_fz[kSumBlock];
  for (std::size_t i0 = begin; i0 < end; i0 += 8) {
    const __mmask8 live = end - i0 >= 8 ? __mmask8(0xff) : __mmask8((1u << (end - i0)) - 1);
    const std::uint32_t* const members = el.member.data() + i0;
    const __m256i member = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(members));
#define own(a) \
  (kSorted ? gather8<false>(members, member, (a)) : _mm512_maskz_loadu_pd(live, (a) + i0))
    const __m512d xi = own(x), yi = own(y), zi = own(z);
    const __m512d vxi = own(pvx), vyi = own(pvy), vzi = own(pvz);
#undef own
    __m512d ax = zero, ay = zero, az = zero, al = zero;
    const std::size_t g = i0 / 8;
    for (std::size_t col = el.column_first[g]; col < el.column_first[g + 1]; ++col) {
      const std::uint32_t* js = partner + 8 * col;
      const __m256i j = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(js));
      const __m512d rx = _mm512_sub_pd(gather8<false>(js, j, x), xi);
      const __m512d ry = _mm512_sub_pd(gather8<false>(js, j, y), yi);
      const __m512d dz = _mm512_sub_pd(gather8<false>(js, j, z), zi);
      const __m512d ux = _mm512_mask_sub_pd(rx, _mm512_cmp_pd_mask(rx, hx, _CMP_GT_OQ), rx, lx);
      const __m512d dx = _mm512_mask_add_pd(ux, _mm512_cmp_pd_mask(rx, nhx, _CMP_LT_OQ), ux, lx);
      const __m512d uy = _mm512_mask_sub_pd(ry, _mm512_cmp_pd_mask(ry, hy, _CMP_GT_OQ), ry, ly);
      const __m512d dy = _mm512_mask_add_pd(uy, _mm512_cmp_pd_mask(ry, nhy, _CMP_LT_OQ), uy, ly);
      const __m512d r2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                       _mm512_mul_pd(dz, dz));
      const __mmask8 in_range = _mm512_cmp_pd_mask(r2, reach2, _CMP_LT_OQ);
      const __m512d r = _mm512_sqrt_pd(r2), inv = _mm512_div_pd(one, r);
      const __m512d nx = _mm512_mul_pd(dx, inv), ny = _mm512_mul_pd(dy, inv),
                    nz = _mm512_mul_pd(dz, inv);
      const __m512d h = _mm512_sub_pd(r, dia);
      const __mmask8 touch = _mm512_cmp_pd_mask(h, zero, _CMP_LT_OQ);
      const __mmask8 separated = __mmask8(~in_range | _mm512_cmp_pd_mask(h, gap, _CMP_GT_OQ));
      const __m512d dvx = _mm512_sub_pd(gather8<false>(js, j, pvx), vxi);
      const __m512d dvy = _mm512_sub_pd(gather8<false>(js, j, pvy), vyi);
      const __m512d dvz = _mm512_sub_pd(gather8<false>(js, j, pvz), vzi);
      const __m512d vn = _mm512_add_pd(
          _mm512_add_pd(_mm512_mul_pd(dvx, nx), _mm512_mul_pd(dvy, ny)), _mm512_mul_pd(dvz, nz));
      const __m512d fc = _mm512_add_pd(_mm512_mul_pd(minus_k, _mm512_xor_pd(h, sign_bit)),
                                       _mm512_mul_pd(gamma, vn));
      const __mmask8 positive = _mm512_cmp_pd_mask(h, zero, _CMP_GT_OQ);
      const __mmask8 inside = _mm512_cmp_pd_mask(h, cutoff, _CMP_LE_OQ);
      const __m512d s = _mm512_div_pd(one, _mm512_add_pd(_mm512_maskz_mov_pd(positive, h), offset));
      const __m512d fv =
          _mm512_maskz_mov_pd(positive & inside, _mm512_mul_pd(_mm512_mul_pd(prefactor, s), s));
      const __m512d fm = _mm512_mask_mov_pd(fv, touch, fc);
      const __m512d fx = _mm512_maskz_mul_pd(in_range, fm, nx),
                    fy = _mm512_maskz_mul_pd(in_range, fm, ny),
                    fz = _mm512_maskz_mul_pd(in_range, fm, nz);
      _mm512_storeu_pd(px + 8 * col, fx), _mm512_storeu_pd(py + 8 * col, fy),
          _mm512_storeu_pd(pz + 8 * col, fz);
      ax = _mm512_add_pd(ax, fx), ay = _mm512_add_pd(ay, fy), az = _mm512_add_pd(az, fz);
      al = _mm512_mask_add_pd(al, touch, al, _mm512_mul_pd(_mm512_mul_pd(gamma, vn), vn));
      const __m128i w = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(was + 8 * col));
      const __mmask8 was_separated = __mmask8(_mm_cmpeq_epi8_mask(w, _mm_setzero_si128()));
      const __mmask8 near = __mmask8(~touch & ~separated & ~was_separated);
      _mm_storel_epi64(reinterpret_cast<__m128i*>(was + 8 * col),
                       _mm_mask_mov_epi8(_mm_maskz_mov_epi8(near, byte_two), touch, byte_one));
      new_contacts += std::uint64_t(__builtin_popcount(unsigned(touch & was_separated)));
    }
    alignas(64) double ox[8], oy[8], oz[8], loss[8];
    _mm512_store_pd(ox, ax), _mm512_store_pd(oy, ay), _mm512_store_pd(oz, az),
        _mm512_store_pd(loss, al);
    sums.pair_loss += lane_tree(loss);
    for (std::size_t l = 0; l < 8; ++l)
      if (members[l] < f.n) {
        const std::size_t b = members[l] - begin;
        block_fx[b] = ox[l], block_fy[b] = oy[l], block_fz[b] = oz[l];
      }
  }
  // The partners' share: every slot naming j was written by a block <= this one (its owner is
  // the lower slot), as in the present fused passes.
  const std::uint32_t *rev_first = el.rev_first.data(), *rev = el.rev.data();
  for (std::size_t i = begin; i < end; ++i) {
    double fx = block_fx[i - begin], fy = block_fy[i - begin], fz = block_fz[i - begin];
    for (std::size_t r = rev_first[i]; r < rev_first[i + 1]; ++r)
      fx += -1.0 * px[rev[r]], fy += -1.0 * py[rev[r]], fz += -1.0 * pz[rev[r]];
    walls_and_store(f, i, fx, fy, fz, sums);
  }
  sums.new_contacts += new_contacts;
}

template <bool kSorted>
void half_ell_evaluate(Frozen& f, HalfEll& el) {
  const std::size_t nblocks = (f.n + kSumBlock - 1) / kSumBlock;
  for (std::size_t b = 0; b < nblocks; ++b) {
    const std::size_t begin = b * kSumBlock, end = std::min(f.n, begin + kSumBlock);
    Sums sums;
    half_ell_block<kSorted>(f, el, begin, end, sums);
    kick_drift_block(f, begin, end);
    volatile double sink = sums.pair_loss + double(sums.new_contacts);
    (void)sink;
  }
}

// full_flat: the present pair loop over the full list's entries (flat, force per entry), then
// each particle's contiguous entries summed in order.
AVX512 void flat_chunk(Frozen& f, FullList& fl, std::size_t k0, std::size_t k1, PairTerms& t) {
  double* __restrict pf = fl.pf.data();
  const std::uint32_t *owner = fl.owner.data(), *partner = fl.partner.data();
  const double *x = f.x.data(), *y = f.y.data(), *z = f.z.data(), *pvx = f.pvx.data(),
               *pvy = f.pvy.data(), *pvz = f.pvz.data();
  const PairConstants pc = constants(f);
  double* __restrict loss = t.loss;
  double* __restrict touch = t.touch;
#pragma omp simd
  for (std::size_t k = k0; k < k1; ++k) {
    const std::uint32_t i = owner[k];
    const PairResult p = pair_entry(pc, x, y, z, pvx, pvy, pvz, i, partner[k], x[i], y[i], z[i],
                                    pvx[i], pvy[i], pvz[i]);
    pf[3 * k] = p.fx, pf[3 * k + 1] = p.fy, pf[3 * k + 2] = p.fz;
    loss[k - k0] = p.loss, touch[k - k0] = p.now;
  }
}

void flat_evaluate(Frozen& f, FullList& fl) {
  const std::size_t nblocks = (f.n + kSumBlock - 1) / kSumBlock;
  PairTerms terms;
  for (std::size_t b = 0; b < nblocks; ++b) {
    const std::size_t begin = b * kSumBlock, end = std::min(f.n, begin + kSumBlock);
    Sums sums;
    for (std::size_t k0 = fl.first[begin]; k0 < fl.first[end]; k0 += kPairChunk) {
      const std::size_t k1 = std::min<std::size_t>(fl.first[end], k0 + kPairChunk);
      flat_chunk(f, fl, k0, k1, terms);
      for (std::size_t k = k0; k < k1; ++k) {
        sums.pair_loss += terms.loss[k - k0];
        const unsigned st = unsigned(terms.touch[k - k0]);
        sums.new_contacts +=
            std::uint64_t(st & (fl.was[k] == kSeparated) & (fl.partner[k] > fl.owner[k]));
        fl.was[k] = std::uint8_t(next_contact_state<unsigned>(fl.was[k], st));
      }
    }
    for (std::size_t i = begin; i < end; ++i) {
      double sx = 0, sy = 0, sz = 0;
      for (std::size_t k = fl.first[i]; k < fl.first[i + 1]; ++k)
        sx += fl.pf[3 * k], sy += fl.pf[3 * k + 1], sz += fl.pf[3 * k + 2];
      walls_and_store(f, i, sx, sy, sz, sums);
    }
    kick_drift_block(f, begin, end);
    volatile double sink = sums.pair_loss + double(sums.new_contacts);
    (void)sink;
  }
}

// ---------------------------------------------------------------------------------------
// The rebuild side: a full list scanned from the cells (the present build's runs of cells,
// without its "past i" cut), against NeighbourList::build on the same positions.
#if defined(__x86_64__)
AVX512 std::size_t scan_avx512(std::uint32_t j0, std::uint32_t j1, std::uint32_t i, double xi,
                               double yi, double zi, const double* x, const double* y,
                               const double* z, double lx, double ly, double rc2,
                               std::uint32_t* out) {
  const __m512d vxi = _mm512_set1_pd(xi), vyi = _mm512_set1_pd(yi), vzi = _mm512_set1_pd(zi);
  const __m512d vlx = _mm512_set1_pd(lx), vly = _mm512_set1_pd(ly), vrc2 = _mm512_set1_pd(rc2);
  const __m512d hx = _mm512_set1_pd(0.5 * lx), hy = _mm512_set1_pd(0.5 * ly);
  const __m512d nhx = _mm512_set1_pd(-0.5 * lx), nhy = _mm512_set1_pd(-0.5 * ly);
  const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i self = _mm256_set1_epi32(int(i));
  std::size_t kept = 0;
  for (std::uint32_t j = j0; j < j1; j += 8) {
    const __mmask8 valid = j1 - j >= 8 ? __mmask8(0xff) : __mmask8((1u << (j1 - j)) - 1);
    const __m512d rx = _mm512_sub_pd(_mm512_maskz_loadu_pd(valid, x + j), vxi);
    const __m512d ry = _mm512_sub_pd(_mm512_maskz_loadu_pd(valid, y + j), vyi);
    const __m512d dz = _mm512_sub_pd(_mm512_maskz_loadu_pd(valid, z + j), vzi);
    const __m512d ux = _mm512_mask_sub_pd(rx, _mm512_cmp_pd_mask(rx, hx, _CMP_GT_OQ), rx, vlx);
    const __m512d dx = _mm512_mask_add_pd(ux, _mm512_cmp_pd_mask(rx, nhx, _CMP_LT_OQ), ux, vlx);
    const __m512d uy = _mm512_mask_sub_pd(ry, _mm512_cmp_pd_mask(ry, hy, _CMP_GT_OQ), ry, vly);
    const __m512d dy = _mm512_mask_add_pd(uy, _mm512_cmp_pd_mask(ry, nhy, _CMP_LT_OQ), uy, vly);
    const __m512d r2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                     _mm512_mul_pd(dz, dz));
    const __m256i idx = _mm256_add_epi32(_mm256_set1_epi32(int(j)), lanes);
    const __mmask8 keep =
        _mm512_mask_cmp_pd_mask(valid, r2, vrc2, _CMP_LT_OQ) & ~_mm256_cmpeq_epi32_mask(idx, self);
    _mm256_mask_compressstoreu_epi32(out + kept, keep, idx);
    kept += std::size_t(__builtin_popcount(keep));
  }
  return kept;
}
#endif

int neighbour_cells(int c, int n, int out[3]) {  // as neighbour.cpp (n >= 3 here)
  int k = 0;
  if (c == n - 1) out[k++] = 0;
  if (c > 0) out[k++] = c - 1;
  out[k++] = c;
  if (c + 1 < n) out[k++] = c + 1;
  if (c == 0) out[k++] = n - 1;
  return k;
}

// Positions in cell order (the reference positions of the last build): member p is slot p.
// Carries the contact states over from `old` (same slots), as NeighbourList::build does.
FullList scan_full(const std::vector<double>& x, const std::vector<double>& y,
                   const std::vector<double>& z, double lx, double ly, double rc,
                   const FullList* old) {
  const std::size_t n = x.size();
  NeighbourList::Grid g;
  const auto [lo, hi] = std::minmax_element(z.begin(), z.end());
  g.ncx = std::max(1, int(lx / rc)), g.ncy = std::max(1, int(ly / rc));
  g.ncz = std::max(1, int((*hi - *lo) / rc) + 1);
  g.sx = g.ncx / lx, g.sy = g.ncy / ly, g.sz = 1.0 / rc, g.zmin = *lo;
  std::vector<std::uint32_t> start(g.cells() + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    int cx, cy, cz;
    g.cell_of(x[i], y[i], z[i], cx, cy, cz);
    ++start[g.index(cx, cy, cz) + 1];
  }
  for (std::size_t c = 0; c < g.cells(); ++c) start[c + 1] += start[c];
  FullList fl;
  fl.first.assign(n + 1, 0);
  fl.partner.reserve(16 * n);
  const double rc2 = rc * rc;
  for (std::size_t i = 0; i < n; ++i) {
    int cx, cy, cz;
    g.cell_of(x[i], y[i], z[i], cx, cy, cz);
    int ox[3], oy[3];
    const int nx = neighbour_cells(cx, g.ncx, ox), ny = neighbour_cells(cy, g.ncy, oy);
    const int z_first = std::max(0, cz - 1), z_last = std::min(g.ncz - 1, cz + 1);
    std::size_t kept = fl.partner.size();
    for (int a = 0; a < nx; ++a)
      for (int b = 0; b < ny; ++b) {
        const std::uint32_t j0 = start[g.index(ox[a], oy[b], z_first)],
                            j1 = start[g.index(ox[a], oy[b], z_last) + 1];
        if (j0 >= j1) continue;
        fl.partner.resize(kept + (j1 - j0));
        kept += scan_avx512(j0, j1, std::uint32_t(i), x[i], y[i], z[i], x.data(), y.data(),
                            z.data(), lx, ly, rc2, fl.partner.data() + kept);
      }
    fl.partner.resize(kept);
    fl.first[i + 1] = std::uint32_t(kept);
  }
  fl.was.assign(fl.partner.size(), 0);
  if (old)
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t e = fl.first[i]; e < fl.first[i + 1]; ++e)
        for (std::size_t m = old->first[i]; m < old->first[i + 1]; ++m)
          if (old->partner[m] == fl.partner[e]) {
            fl.was[e] = old->was[m];
            break;
          }
  return fl;
}

// ---------------------------------------------------------------------------------------
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

struct Agreement {
  double worst_rel = 0;
  bool bits = true;
};

Agreement compare(const std::vector<double>& fx, const std::vector<double>& fy,
                  const std::vector<double>& fz, const State& ref) {
  double scale = 0;
  for (std::size_t i = 0; i < ref.size(); ++i)
    scale = std::max({scale, std::fabs(ref.fx[i]), std::fabs(ref.fy[i]), std::fabs(ref.fz[i])});
  Agreement a;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const double q[3] = {fx[i], fy[i], fz[i]}, r[3] = {ref.fx[i], ref.fy[i], ref.fz[i]};
    for (int c = 0; c < 3; ++c) {
      a.bits &= q[c] == r[c];
      // relative to the particle's own force, floored at 1e-6 of the largest
      const double mag = std::max(std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]), 1e-6 * scale);
      a.worst_rel = std::max(a.worst_rel, std::fabs(q[c] - r[c]) / mag);
    }
  }
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 15;
  const int evals = argc > 2 ? std::atoi(argv[2]) : 100;
  if (!cpu_has_avx512()) {
    std::fprintf(stderr,
                 "layout_probe: needs AVX-512 (the layouts are compared at their widest)\n");
    return 2;
  }
  omp_set_num_threads(1);
  const Scene scene = bench::coexistence();
  if (scene.vdw_model != vdw_model_of<VdwShifted>()) {
    std::fprintf(stderr,
                 "layout_probe: the coexistence scene is expected to use the shifted vdW law\n");
    return 2;
  }
  set_pair_kernel(PairKernel::vector_avx512);

  // --- Checks at t = 0: Simulation's initial evaluation uses v(0) as the dashpot velocity.
  {
    Simulation sim0(scene);
    const std::size_t n = sim0.state().size();
    Frozen f = freeze(sim0, true, 0.0);
    f.wall_touching.assign(n, 0);
    // the states before the initial evaluation: all separated (a first build)
    HalfList hl = copy_half(sim0.neighbours(), n);
    std::fill(hl.was.begin(), hl.was.end(), 0);
    FullList fl[6] = {make_full(hl, n, false), make_full(hl, n, false), make_full(hl, n, true),
                      make_full(hl, n, false), make_full(hl, n, false), make_full(hl, n, true)};
    FullList flat = make_full(hl, n, false);
    double ps = 0, qs = 0;
    half_evaluate(f, hl, ps, qs);
    const Agreement ah = compare(f.fx, f.fy, f.fz, sim0.state());
    bool states_ok = hl.was == sim0.neighbours().contact_states();
    std::printf(
        "check t=0: half copy vs Simulation: forces %s (worst rel %.2e), contact states %s\n",
        ah.bits ? "bit-identical" : "DIFFER", ah.worst_rel, states_ok ? "identical" : "DIFFER");
    const char* names[7] = {"full",    "full_seq",    "full_pad", "full_auto",
                            "full_ld", "full_pad_ld", "full_flat"};
    for (int m = 0; m < 7; ++m) {
      Frozen g = freeze(sim0, true, 0.0);
      g.wall_touching.assign(n, 0);
      FullList& L = m < 6 ? fl[m] : flat;
      if (m < 6)
        full_evaluate_mode(g, L, m);
      else
        flat_evaluate(g, L);
      const Agreement a = compare(g.fx, g.fy, g.fz, sim0.state());
      // each full entry's state equals its half entry's (both sides)
      bool same = true;
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t e = hl.first[i]; e < hl.first[i + 1]; ++e) {
          const std::uint32_t j = hl.partner[e];
          for (std::uint32_t side : {std::uint32_t(i), j}) {
            const std::uint32_t other = side == i ? j : std::uint32_t(i);
            for (std::size_t k = L.first[side]; k < L.first[side + 1]; ++k)
              if (L.partner[k] == other) same &= L.was[k] == hl.was[e];
          }
        }
      std::printf(
          "check t=0: %-9s vs Simulation: worst relative force difference %.2e (%s), contact "
          "states %s\n",
          names[m], a.worst_rel, a.bits ? "bit-identical" : "summation order differs",
          same ? "identical on both sides" : "DIFFER");
    }
    // ELL: each lane sums its row in list order, as full_seq does: the same bits
    {
      Frozen g = freeze(sim0, true, 0.0), q = freeze(sim0, true, 0.0);
      g.wall_touching.assign(n, 0), q.wall_touching.assign(n, 0);
      FullList seq = make_full(hl, n, false);
      std::fill(seq.was.begin(), seq.was.end(), 0);
      EllList el = make_ell(seq, n), el_ld = make_ell(seq, n), el_sorted = make_ell(seq, n, true);
      full_evaluate_mode(q, seq, 1);
      Frozen g_ld = g, g_sorted = g;
      ell_evaluate<0>(g, el);
      ell_evaluate<3>(g_ld, el_ld);
      ell_evaluate<3, true>(g_sorted, el_sorted);
      const bool ld_same = g_ld.fx == g.fx && g_ld.fy == g.fy && g_ld.fz == g.fz &&
                           el_ld.was == el.was && g_sorted.fx == g.fx && g_sorted.fy == g.fy &&
                           g_sorted.fz == g.fz && g_sorted.wall_touching == g.wall_touching;
      const Agreement a = compare(g.fx, g.fy, g.fz, sim0.state());
      bool same_as_seq = true;
      for (std::size_t i = 0; i < n; ++i)
        same_as_seq &= g.fx[i] == q.fx[i] && g.fy[i] == q.fy[i] && g.fz[i] == q.fz[i];
      std::uint64_t touching_entries = 0;
      for (const std::uint8_t w : el.was) touching_entries += w == kTouching;
      std::printf(
          "check t=0: full_ell  vs Simulation: worst relative force difference %.2e, bits of "
          "full_seq: %s, with scalar loads and sorted by row length the same bits: %s, "
          "touching entries %llu (half list: %llu pairs)\n",
          a.worst_rel, same_as_seq ? "yes" : "NO", ld_same ? "yes" : "NO",
          (unsigned long long)touching_entries,
          (unsigned long long)std::count(hl.was.begin(), hl.was.end(), std::uint8_t(kTouching)));
    }
    // half_ell: the present order of the sums, and its operations: the bits of Simulation
    for (const bool sorted : {false, true}) {
      Frozen g = freeze(sim0, true, 0.0);
      g.wall_touching.assign(n, 0);
      HalfList h0 = copy_half(sim0.neighbours(), n);
      std::fill(h0.was.begin(), h0.was.end(), 0);
      HalfEll he = make_half_ell(h0, n, sorted);
      if (sorted)
        half_ell_evaluate<true>(g, he);
      else
        half_ell_evaluate<false>(g, he);
      const Agreement a = compare(g.fx, g.fy, g.fz, sim0.state());
      std::uint64_t touching_slots = 0;
      for (const std::uint8_t w : he.was) touching_slots += w == kTouching;
      std::printf(
          "check t=0: half_ell%s vs Simulation: forces %s (worst rel %.2e), touching "
          "slots %llu\n",
          sorted ? "_sorted" : "", a.bits ? "bit-identical" : "DIFFER", a.worst_rel,
          (unsigned long long)touching_slots);
    }
    // new-contact counts of one evaluation from all-separated: half vs full
    {
      Frozen g = freeze(sim0, true, 0.0);
      HalfList h2 = copy_half(sim0.neighbours(), n);
      std::fill(h2.was.begin(), h2.was.end(), 0);
      FullList f2 = make_full(h2, n, false);
      std::uint64_t half_new = 0, full_new = 0;
      for (std::size_t b = 0; b * kSumBlock < n; ++b) {
        Sums s1, s2;
        const std::size_t begin = b * kSumBlock, end = std::min(n, begin + kSumBlock);
        PairTerms terms;
        for (std::size_t k0 = h2.first[begin]; k0 < h2.first[end]; k0 += kPairChunk)
          half_pair_chunk(g, h2, k0, std::min<std::size_t>(h2.first[end], k0 + kPairChunk), s1,
                          terms);
        full_particles<0>(g, f2, begin, end, s2);
        half_new += s1.new_contacts, full_new += s2.new_contacts;
      }
      std::printf("check t=0: new contacts from all-separated: half %llu, full (i<j side) %llu\n",
                  (unsigned long long)half_new, (unsigned long long)full_new);
    }
  }

  // --- Timing on the state after 400 steps (a warm list, touching states evolved).
  Simulation sim(scene);
  for (int k = 0; k < 400; ++k) sim.step(false);
  const std::size_t n = sim.state().size();
  Frozen f = freeze(sim, false, sim.time());
  HalfList hl = copy_half(sim.neighbours(), n);
  FullList fl[6] = {make_full(hl, n, false), make_full(hl, n, false), make_full(hl, n, true),
                    make_full(hl, n, false), make_full(hl, n, false), make_full(hl, n, true)};
  FullList flat = make_full(hl, n, false);
  double half_entries = double(hl.partner.size()), full_entries = double(fl[0].partner.size()),
         padded_entries = double(fl[2].partner.size() - 8);
  std::printf(
      "\nN = %zu, half-list entries %.0f (%.2f per particle), full %.0f (%.2f), padded to 8: %.0f "
      "(%.2f), "
      "incidence group %zu\n",
      n, half_entries, half_entries / double(n), full_entries - 8, (full_entries - 8) / double(n),
      padded_entries, padded_entries / double(n), hl.group);

  EllList ell = make_ell(fl[0], n), ell_sorted = make_ell(fl[0], n, true);
  std::printf(
      "ELL: %zu entries (%.2f per particle, padding included); sorted by row length within "
      "blocks: %zu (%.2f)\n",
      ell.partner.size(), double(ell.partner.size()) / double(n), ell_sorted.partner.size(),
      double(ell_sorted.partner.size()) / double(n));
  HalfEll half_ell = make_half_ell(hl, n, false), half_ell_sorted = make_half_ell(hl, n, true);
  std::printf("half ELL: %zu slots (%.2f per particle), sorted: %zu (%.2f)\n",
              half_ell.partner.size(), double(half_ell.partner.size()) / double(n),
              half_ell_sorted.partner.size(), double(half_ell_sorted.partner.size()) / double(n));
  // Each variant: a name and one evaluation of it on the frozen state.
  double ps = 0, qs = 0;  // half's wall-clock split (unused: its passes are timed alone)
  struct Variant {
    const char* name;
    std::function<void()> evaluate;
  };
  const std::vector<Variant> variants = {
      {"real", nullptr},  // Simulation::step, timed apart
      {"half", [&] { half_evaluate(f, hl, ps, qs); }},
      {"half:pairs", [&] { half_evaluate<1>(f, hl, ps, qs); }},
      {"half:parts", [&] { half_evaluate<2>(f, hl, ps, qs); }},
      {"floor", [&] { half_evaluate<4>(f, hl, ps, qs); }},
      {"full", [&] { full_evaluate_mode(f, fl[0], 0); }},
      {"full_ld", [&] { full_evaluate_mode(f, fl[4], 4); }},
      {"full_seq", [&] { full_evaluate_mode(f, fl[1], 1); }},
      {"full_pad", [&] { full_evaluate_mode(f, fl[2], 2); }},
      {"full_pad_ld", [&] { full_evaluate_mode(f, fl[5], 5); }},
      {"full_auto", [&] { full_evaluate_mode(f, fl[3], 3); }},
      {"full_flat", [&] { flat_evaluate(f, flat); }},
      {"full_ell", [&] { ell_evaluate<0>(f, ell); }},
      {"full_ell_ld", [&] { ell_evaluate<3>(f, ell); }},
      {"ell_sorted", [&] { ell_evaluate<3, true>(f, ell_sorted); }},
      {"half_ell", [&] { half_ell_evaluate<false>(f, half_ell); }},
      {"half_ell_srt", [&] { half_ell_evaluate<true>(f, half_ell_sorted); }},
      {"ell:nodiv", [&] { ell_evaluate<1>(f, ell); }},
      {"ell:nogath", [&] { ell_evaluate<2>(f, ell); }},
  };
  const std::size_t kVariants = variants.size(), kReal = 0, kHalf = 1;
  std::vector<std::vector<double>> ns(kVariants), ratio(kVariants);
  std::vector<double> real_pairs_ns, real_particles_ns, real_step_ns, rebuilds;
  const double per = 1e9 / (double(evals) * double(n));
  for (int rep = 0; rep < reps; ++rep) {
    std::vector<double> t(kVariants, 0.0);
    for (std::size_t v0 = 0; v0 < kVariants; ++v0) {
      const std::size_t v = (v0 + std::size_t(rep)) % kVariants;  // rotate the order
      if (v == kReal) {
        const StepTimers a = sim.timers();
        const long builds = sim.neighbours().builds();
        const double t0 = cpu_now();
        for (int k = 0; k < evals; ++k) sim.step(false);
        const double cpu = cpu_now() - t0;
        const StepTimers& b = sim.timers();
        // the step's CPU time, shared out as its StepTimers (wall clock) share it
        const double pairs = b.pairs - a.pairs, particles = b.particles - a.particles;
        const double all =
            pairs + particles + (b.neighbours - a.neighbours) + (b.integration - a.integration);
        real_step_ns.push_back(cpu * per);
        t[v] = cpu * (pairs + particles) / all;
        real_pairs_ns.push_back(cpu * pairs / all * per);
        real_particles_ns.push_back(cpu * particles / all * per);
        rebuilds.push_back(1000.0 * double(sim.neighbours().builds() - builds) / evals);
      } else {
        const double t0 = cpu_now();
        for (int k = 0; k < evals; ++k) variants[v].evaluate();
        t[v] = cpu_now() - t0;
      }
    }
    for (std::size_t v = 0; v < kVariants; ++v) {
      ns[v].push_back(t[v] * per);
      ratio[v].push_back(t[kHalf] / t[v]);
    }
  }
  std::printf(
      "\nns per particle per evaluation (pair pass + particle pass), 1 thread (CPU time), medians "
      "of %d interleaved repetitions of %d evaluations\n",
      reps, evals);
  std::printf("%-12s %8s %8s %8s   %s\n", "variant", "median", "min", "max",
              "half/variant (median of the per-repetition ratios)");
  for (std::size_t v = 0; v < kVariants; ++v) {
    const auto [lo, hi] = std::minmax_element(ns[v].begin(), ns[v].end());
    std::printf("%-12s %8.2f %8.2f %8.2f   %.3f\n", variants[v].name, median(ns[v]), *lo, *hi,
                median(ratio[v]));
  }
  std::vector<double> real_over_half;
  for (int r = 0; r < reps; ++r) real_over_half.push_back(ns[kReal][r] / ns[kHalf][r]);
  std::printf(
      "\nreal: pairs %.2f + particles %.2f ns (StepTimers), whole step %.2f ns, %.1f rebuilds per "
      "1000 steps; "
      "real/half time %.3f\n",
      median(real_pairs_ns), median(real_particles_ns), median(real_step_ns), median(rebuilds),
      median(real_over_half));

  // --- The rebuild: NeighbourList::build (half list, its reverse and incidence lists, blocks
  // needed) against a full scan, both on the reference positions of the last build, with
  // the contact states carried over.
  {
    const NeighbourList& nl = sim.neighbours();
    State ref = sim.state();
    ref.x = nl.reference_x(), ref.y = nl.reference_y(), ref.z = nl.reference_z();
    NeighbourList fresh(nl.box(), sim.derived().reach, sim.scene().skin_d * sim.scene().diameter);
    fresh.build(ref);
    FullList full0 = scan_full(ref.x, ref.y, ref.z, nl.box().lx, nl.box().ly, nl.cutoff(), nullptr);
    // the scanned full list is the symmetrised half list
    HalfList h = copy_half(fresh, n);
    FullList sym = make_full(h, n, false);
    sym.partner.resize(sym.partner.size() - 8);
    const bool same = sym.first == full0.first && sym.partner == full0.partner;
    std::vector<double> half_build, full_build, build_ratio;
    for (int rep = 0; rep < reps; ++rep) {
      const int builds = 20;
      double t0 = cpu_now();
      for (int k = 0; k < builds; ++k) fresh.build(ref);
      const double th = cpu_now() - t0;
      t0 = cpu_now();
      for (int k = 0; k < builds; ++k) {
        FullList next =
            scan_full(ref.x, ref.y, ref.z, nl.box().lx, nl.box().ly, nl.cutoff(), &full0);
        if (k == builds - 1) full0.was.swap(next.was);
      }
      const double tf = cpu_now() - t0;
      half_build.push_back(th * 1e9 / (builds * double(n)));
      full_build.push_back(tf * 1e9 / (builds * double(n)));
      build_ratio.push_back(th / tf);
    }
    std::printf(
        "\nlist build (ns per particle per build, contact states carried): half "
        "(NeighbourList::build) %.1f, "
        "full scan %.1f, half/full %.2f; full scan = symmetrised half list: %s\n",
        median(half_build), median(full_build), median(build_ratio), same ? "yes" : "NO");
  }
  return 0;
}

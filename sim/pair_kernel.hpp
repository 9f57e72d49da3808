// The one pair loop (see PairSlots) and what it reads, for simulation.cpp and for the
// translation units that compile it for AVX2 and AVX-512 (pair_loop_avx2.cpp,
// pair_loop_avx512.cpp; lanes.hpp says why they are separate).
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "sim/drive.hpp"
#include "sim/lanes.hpp"
#include "sim/neighbour.hpp"
#include "sim/pair_laws.hpp"
#include "sim/simulation.hpp"
#include "sim/state.hpp"

namespace vdwgran {

// Everything the force loops read. The loops work on a local copy: a store through
// std::uint8_t* could otherwise alias anything, and the compiler would reload every pointer
// and constant after each such store.
template <class Vdw>
struct ForceInputs {
  std::uint64_t*
      was;  // per slot of the transposed list: its ContactState after the last evaluation
  double *px, *py, *pz;  // per slot: the force on its lane's particle (the lower slot of the pair)
  double *loss, *contact_energy, *vdw_energy;  // per slot: the terms of the ordered sums
  const std::uint32_t *first, *column_first, *entry_slot, *named_first, *named;
  const std::uint64_t *member, *partner;
  const double *x, *y, *z, *pvx, *pvy, *pvz;
  double *fx, *fy, *fz;
  std::uint8_t* wall_touching;
  Vdw vdw;
  ContactLaw contact;
  WallLaw wall;
  WallState w;
  double d, reach2, lx, ly;
  double gap;     // kSeparationGap_d * d: a contact counts only from beyond it
  double weight;  // m g
  std::size_t n;
};

// A chain of additions in a fixed order carried along a pair loop: the pair losses of an
// earlier block, in entry order (rows in slot order, each in list order), which must be added
// one after the other (the order of the row-wise loop: the same bits) and so cost the latency
// of an addition each, however fast the CPU adds. Alone, in the particle pass, such a chain
// stalls the pass on that latency; spread over the groups of the next block's pair loop, which
// is bound by its throughput, the loop's arithmetic hides it.
// The terms are loss[slot[0]], loss[slot[1]], ... loss[slot[left - 1]]; `sum` starts at the
// block's +0.0 and ends as its pair loss.
struct LossChain {
  const std::uint32_t* slot = nullptr;
  std::size_t left = 0;
  double sum = 0.0;
  // The next `count` terms (at most what is left).
  [[gnu::always_inline]] void add(const double* loss, std::size_t count) {
    count = count < left ? count : left;
    double s = sum;
    for (std::size_t e = 0; e < count; ++e) s += loss[slot[e]];
    sum = s, slot += count, left -= count;
  }
  // All the terms left; the sum.
  double finish(const double* loss) {
    add(loss, left);
    return sum;
  }
};

// The one pair loop, over groups [g0, g1) of the transposed list (see NeighbourList): each
// slot is a pair i < j, i the particle of its lane, computed by the contact law (h < 0) or the
// van der Waals law (h >= 0). The force on i goes into the slot (for j's share) and is summed
// in i's lane, in row order, into fx, fy, fz[i]. Slots listed within reach + skin but beyond
// the range, and the dummy slots past a row's end, get zero force and no terms. Each slot's
// ContactState (in `was`) follows: a new contact (a collision) is one that touches from
// kSeparated, and a pair is separated beyond the gap or beyond the range (see
// kSeparationGap_d). What must be summed in entry order (losses, energies) stays per slot, for
// the block to add up in that order after the loop.
//
// R is the number type (lanes.hpp): a vector, the lanes of a column side by side without a
// branch (where a block's pairs are in range or not, touching or not, at random, a
// mispredicted branch costs more than the arithmetic it skips): the vector form; or double,
// one slot at a time, a lane's row after the other's, skipping the slots beyond the range: the
// scalar form. Both do the same IEEE operations on each pair in the same order (no FMA:
// -ffp-contract=off), and a lane's sum starts at +0.0, to which adding the +0.0 of a skipped
// slot changes nothing: the same bits for every R, and the bits of the row-wise loop over
// entries.
template <class R, class Vdw, bool kEnergy>
struct PairSlots {
  static constexpr std::size_t kLanes = NeighbourList::kLanes;
  static constexpr std::size_t kWidth = LaneTypes<R>::kWidth;
  static_assert(kLanes % kWidth == 0, "a group's lanes in whole vectors");
  using Word = typename LaneTypes<R>::Word;
  using Mask = typename LaneTypes<R>::Mask;

  // What lanes keep over their rows: their particles' data and indices, the forces on them,
  // their new contacts and contacts, the largest overlap.
  struct Own {
    R x, y, z, vx, vy, vz;
    Word i;
    R fx, fy, fz, overlap;
    Word fresh, touching;
  };

  // The slots k, k + 1, ..., k + kWidth - 1 (kWidth lanes of a column).
  [[gnu::always_inline]] static void eval(const ForceInputs<Vdw>& a, std::size_t k, Own& own) {
    constexpr bool kScalar = kWidth == 1;
    const R zero = splat<R>(0.0);
    const std::uint64_t* const js = a.partner + k;
    auto wrap = [](R d, double l) {
      if constexpr (kScalar)
        return PeriodicBox::wrap_delta(d, l);
      else
        return PeriodicBox::wrap_delta_select(d, l);
    };
    const R dx = wrap(gather_lanes<R>(a.x, js) - own.x, a.lx);
    const R dy = wrap(gather_lanes<R>(a.y, js) - own.y, a.ly);
    const R dz = gather_lanes<R>(a.z, js) - own.z;
    // A dummy names its lane's particle: taken as twice the reach away (zero force, not
    // touching; finite, so that no special value slows the arithmetic).
    const R r2 =
        load_lanes<Word>(js) != own.i ? dx * dx + dy * dy + dz * dz : splat<R>(4.0 * a.reach2);
    const Mask in_range = r2 < splat<R>(a.reach2);
    if constexpr (kScalar) {
      if (!in_range) {
        a.was[k] = kSeparated;
        a.px[k] = a.py[k] = a.pz[k] = a.loss[k] = 0.0;
        if constexpr (kEnergy) a.contact_energy[k] = a.vdw_energy[k] = 0.0;
        return;
      }
    }
    const R r = lane_sqrt(r2), inv = 1.0 / r;
    const R nx = dx * inv, ny = dy * inv, nz = dz * inv, h = r - a.d;
    const Mask touch = h < zero;  // never beyond the range: there h > cutoff > 0
    const Mask separated =
        (!in_range) | (h > splat<R>(a.gap));  // (the scalar form left out-of-range above)
    const R dvx = gather_lanes<R>(a.pvx, js) - own.vx, dvy = gather_lanes<R>(a.pvy, js) - own.vy,
            dvz = gather_lanes<R>(a.pvz, js) - own.vz;
    const R vn = dvx * nx + dvy * ny + dvz * nz;
    const ForceEnergyOf<R> c = a.contact.eval(-h, vn);
    const ForceEnergyOf<R> v = a.vdw.eval(h);  // zero force and energy beyond the range
    const R f = touch ? c.force : v.force;
    const R fx = in_range ? f * nx : zero, fy = in_range ? f * ny : zero,
            fz = in_range ? f * nz : zero;
    store_lanes(a.px + k, fx), store_lanes(a.py + k, fy), store_lanes(a.pz + k, fz);
    own.fx += fx, own.fy += fy, own.fz += fz;
    store_lanes(a.loss + k, touch ? a.contact.dissipation_rate(vn) : zero);
    const Word was = load_lanes<Word>(a.was + k);
    own.fresh += Word(touch & (was == std::uint64_t(kSeparated)) & 1);
    store_lanes(a.was + k, next_contact_state(was, contact_now<Word>(touch, separated)));
    if constexpr (kEnergy) {
      store_lanes(a.contact_energy + k, touch ? c.energy : zero);
      store_lanes(a.vdw_energy + k, v.energy);
      own.overlap = own.overlap < -h ? -h : own.overlap;  // std::max: exact in any order
      own.touching += Word(touch & 1);
    }
  }

  // The groups [g0, g1): kWidth lanes at a time, each its particle's row, column by column.
  // `chain`: a few terms added along each column (an equal share per column), the rest at the end.
  [[gnu::always_inline]] static void groups(const ForceInputs<Vdw>& in, std::size_t g0,
                                            std::size_t g1, Simulation::BlockSums& sums,
                                            LossChain& chain) {
    const ForceInputs<Vdw> a = in;  // a local copy: the loop's stores cannot alias it
    LossChain terms = chain;        // a local copy, in registers
    const std::size_t steps = (a.column_first[g1] - a.column_first[g0]) * (kLanes / kWidth);
    const std::size_t share = steps ? (terms.left + steps - 1) / steps : 0;
    for (std::size_t g = g0; g < g1; ++g) {
      const std::uint64_t* const member = a.member + kLanes * g;
      // The last group's lanes past the last particle are copies of its first: not stored.
      const std::size_t live = a.n - kLanes * g < kLanes ? a.n - kLanes * g : kLanes;
      // No pairs (the rows are sorted by length: the last groups of a block, in a gas).
      if (a.column_first[g] == a.column_first[g + 1]) {
        for (std::size_t l = 0; l < live; ++l)
          a.fx[member[l]] = a.fy[member[l]] = a.fz[member[l]] = 0.0;
        continue;
      }
      double fx[kLanes], fy[kLanes], fz[kLanes], overlap[kLanes];
      std::uint64_t fresh[kLanes], touching[kLanes];
      for (std::size_t vector = 0; vector < kLanes / kWidth; ++vector) {
        const std::size_t l = kWidth * vector;
        const std::uint64_t* const m = member + l;
        const R zero = splat<R>(0.0);
        // Own's groups, a line each.
        // clang-format off
        Own own{gather_lanes<R>(a.x, m), gather_lanes<R>(a.y, m), gather_lanes<R>(a.z, m),
                gather_lanes<R>(a.pvx, m), gather_lanes<R>(a.pvy, m), gather_lanes<R>(a.pvz, m),
                load_lanes<Word>(m),
                zero, zero, zero, splat<R>(sums.max_overlap),
                Word{}, Word{}};
        // clang-format on
        for (std::size_t col = a.column_first[g]; col < a.column_first[g + 1]; ++col) {
          eval(a, kLanes * col + l, own);
          terms.add(a.loss, share);
        }
        store_lanes(fx + l, own.fx), store_lanes(fy + l, own.fy), store_lanes(fz + l, own.fz);
        store_lanes(overlap + l, own.overlap), store_lanes(fresh + l, own.fresh);
        store_lanes(touching + l, own.touching);
      }
      for (std::size_t l = 0; l < live; ++l) {
        a.fx[member[l]] = fx[l], a.fy[member[l]] = fy[l], a.fz[member[l]] = fz[l];
        sums.new_contacts += fresh[l];
        if constexpr (kEnergy) {
          sums.contacts += touching[l];
          sums.max_overlap = sums.max_overlap < overlap[l] ? overlap[l] : sums.max_overlap;
        }
      }
    }
    terms.add(a.loss, terms.left);
    chain = terms;
  }
};

// The pair loop over the groups [g0, g1), in the form for number type R.
template <class Vdw, bool kEnergy, class R>
void pair_loop(const ForceInputs<Vdw>& in, std::size_t g0, std::size_t g1,
               Simulation::BlockSums& sums, LossChain& chain) {
  PairSlots<R, Vdw, kEnergy>::groups(in, g0, g1, sums, chain);
}

// The vector form compiled for AVX2 (Lanes4: half a column a register) and for AVX-512
// (Lanes8: a column a register), instantiated in pair_loop_avx2.cpp and pair_loop_avx512.cpp
// for every van der Waals law, with and without energies; for CPUs that have them (cpu.hpp).
// The baseline x86-64 build of the vector form is pair_loop<Vdw, kEnergy, Lanes2> (SSE2).
template <class Vdw, bool kEnergy>
void pair_loop_avx2(const ForceInputs<Vdw>& in, std::size_t g0, std::size_t g1,
                    Simulation::BlockSums& sums, LossChain& chain);
template <class Vdw, bool kEnergy>
void pair_loop_avx512(const ForceInputs<Vdw>& in, std::size_t g0, std::size_t g1,
                      Simulation::BlockSums& sums, LossChain& chain);

}  // namespace vdwgran

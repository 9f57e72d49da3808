// The vector form of the pair loop for AVX-512 (pair_kernel.hpp), in a translation unit compiled
// for that instruction set (sim/CMakeLists.txt; lanes.hpp says why), run only where the CPU
// has it (cpu.hpp).
#include "sim/pair_kernel.hpp"

namespace vdwgran {

template <class Vdw, bool kEnergy>
void pair_loop_avx512(const ForceInputs<Vdw>& in, std::size_t g0, std::size_t g1,
                      Simulation::BlockSums& sums, LossChain& chain) {
  PairSlots<Lanes8, Vdw, kEnergy>::groups(in, g0, g1, sums, chain);
}

template void pair_loop_avx512<VdwShifted, false>(const ForceInputs<VdwShifted>&, std::size_t,
                                                  std::size_t, Simulation::BlockSums&, LossChain&);
template void pair_loop_avx512<VdwShifted, true>(const ForceInputs<VdwShifted>&, std::size_t,
                                                 std::size_t, Simulation::BlockSums&, LossChain&);
template void pair_loop_avx512<VdwHamaker, false>(const ForceInputs<VdwHamaker>&, std::size_t,
                                                  std::size_t, Simulation::BlockSums&, LossChain&);
template void pair_loop_avx512<VdwHamaker, true>(const ForceInputs<VdwHamaker>&, std::size_t,
                                                 std::size_t, Simulation::BlockSums&, LossChain&);
template void pair_loop_avx512<VdwOff, false>(const ForceInputs<VdwOff>&, std::size_t, std::size_t,
                                              Simulation::BlockSums&, LossChain&);
template void pair_loop_avx512<VdwOff, true>(const ForceInputs<VdwOff>&, std::size_t, std::size_t,
                                             Simulation::BlockSums&, LossChain&);

}  // namespace vdwgran

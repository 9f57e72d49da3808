// The vector form of the pair loop for AVX2 (pair_kernel.hpp), in a translation unit compiled
// for that instruction set (sim/CMakeLists.txt; lanes.hpp says why), run only where the CPU
// has it (cpu.hpp).
#include "sim/pair_kernel.hpp"

namespace vdwgran {

template <class Vdw, bool kEnergy>
void pair_loop_avx2(const ForceInputs<Vdw>& in, std::size_t g0, std::size_t g1,
                    Simulation::BlockSums& sums, LossChain& chain) {
  PairSlots<Lanes4, Vdw, kEnergy>::groups(in, g0, g1, sums, chain);
}

template void pair_loop_avx2<VdwShifted, false>(const ForceInputs<VdwShifted>&, std::size_t,
                                                std::size_t, Simulation::BlockSums&, LossChain&);
template void pair_loop_avx2<VdwShifted, true>(const ForceInputs<VdwShifted>&, std::size_t,
                                               std::size_t, Simulation::BlockSums&, LossChain&);
template void pair_loop_avx2<VdwHamaker, false>(const ForceInputs<VdwHamaker>&, std::size_t,
                                                std::size_t, Simulation::BlockSums&, LossChain&);
template void pair_loop_avx2<VdwHamaker, true>(const ForceInputs<VdwHamaker>&, std::size_t,
                                               std::size_t, Simulation::BlockSums&, LossChain&);
template void pair_loop_avx2<VdwOff, false>(const ForceInputs<VdwOff>&, std::size_t, std::size_t,
                                            Simulation::BlockSums&, LossChain&);
template void pair_loop_avx2<VdwOff, true>(const ForceInputs<VdwOff>&, std::size_t, std::size_t,
                                           Simulation::BlockSums&, LossChain&);

}  // namespace vdwgran

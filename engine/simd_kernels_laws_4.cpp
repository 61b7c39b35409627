// The AVX-512 passes of the laws k of kLawSpecs (materials.hpp) with
// k % kSimdShares == 4: one translation unit per share so none takes long
// to compile (simd_kernels.hpp has the kernels and the table that emits them).
#include "simd_kernels.hpp"

namespace grist {
extern const std::array<SimdPasses, simd_passes_of_share<4>().size()> kSimdPassesShare4;
const std::array<SimdPasses, simd_passes_of_share<4>().size()> kSimdPassesShare4 =
    simd_passes_of_share<4>();
}  // namespace grist

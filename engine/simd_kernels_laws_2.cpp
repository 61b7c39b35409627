// The AVX-512 passes of laws 12-17 of kLawSpecs (materials.hpp), one
// translation unit per six laws so none takes long to compile
// (simd_kernels.hpp has the kernels).
#include "simd_kernels.hpp"

GRIST_SIMD_KERNELS(12)
GRIST_SIMD_KERNELS(13)
GRIST_SIMD_KERNELS(14)
GRIST_SIMD_KERNELS(15)
GRIST_SIMD_KERNELS(16)
GRIST_SIMD_KERNELS(17)

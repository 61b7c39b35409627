// The AVX-512 passes of laws 24-29 of kLawSpecs (materials.hpp), one
// translation unit per six laws so none takes long to compile
// (simd_kernels.hpp has the kernels).
#include "simd_kernels.hpp"

GRIST_SIMD_KERNELS(24)
GRIST_SIMD_KERNELS(25)
GRIST_SIMD_KERNELS(26)
GRIST_SIMD_KERNELS(27)
GRIST_SIMD_KERNELS(28)
GRIST_SIMD_KERNELS(29)

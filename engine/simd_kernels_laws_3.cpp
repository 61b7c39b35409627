// The AVX-512 passes of laws 18-23 of kLawSpecs (materials.hpp), one
// translation unit per six laws so none takes long to compile
// (simd_kernels.hpp has the kernels).
#include "simd_kernels.hpp"

GRIST_SIMD_KERNELS(18)
GRIST_SIMD_KERNELS(19)
GRIST_SIMD_KERNELS(20)
GRIST_SIMD_KERNELS(21)
GRIST_SIMD_KERNELS(22)
GRIST_SIMD_KERNELS(23)

// The AVX-512 passes of laws 30-35 of kLawSpecs (materials.hpp), one
// translation unit per six laws so none takes long to compile
// (simd_kernels.hpp has the kernels).
#include "simd_kernels.hpp"

GRIST_SIMD_KERNELS(30)
GRIST_SIMD_KERNELS(31)
GRIST_SIMD_KERNELS(32)
GRIST_SIMD_KERNELS(33)
GRIST_SIMD_KERNELS(34)
GRIST_SIMD_KERNELS(35)

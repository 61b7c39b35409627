// The AVX-512 passes of laws 6-11 of kLawSpecs (materials.hpp), one
// translation unit per six laws so none takes long to compile
// (simd_kernels.hpp has the kernels).
#include "simd_kernels.hpp"

GRIST_SIMD_KERNELS(6)
GRIST_SIMD_KERNELS(7)
GRIST_SIMD_KERNELS(8)
GRIST_SIMD_KERNELS(9)
GRIST_SIMD_KERNELS(10)
GRIST_SIMD_KERNELS(11)

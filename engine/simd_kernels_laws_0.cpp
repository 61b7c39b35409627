// The AVX-512 passes of laws 0-5 of kLawSpecs (materials.hpp), one
// translation unit per six laws so none takes long to compile
// (simd_kernels.hpp has the kernels).
#include "simd_kernels.hpp"

GRIST_SIMD_KERNELS(0)
GRIST_SIMD_KERNELS(1)
GRIST_SIMD_KERNELS(2)
GRIST_SIMD_KERNELS(3)
GRIST_SIMD_KERNELS(4)
GRIST_SIMD_KERNELS(5)

// What the AVX-512 kernels share beyond the laws: whether this CPU runs
// them, and compact_touching's candidate test eight pairs at a time. The
// law passes are instantiated in simd_kernels_laws_*.cpp (simd_kernels.hpp).
#include "simd_kernels.hpp"

namespace grist {

bool simd_kernels_supported() {
    static const bool supported =
        __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
    return supported;
}

}  // namespace grist

#pragma GCC push_options
#pragma GCC target("avx512f,avx512vl")

namespace grist {

using avx512::D8;
using avx512::gather;
using avx512::load_lanes;
using avx512::V8;
using avx512::Width8;

// The candidate test of compact_touching for laws that act only in contact,
// eight candidates at a time: the same tests, the same order of the
// touching list, the same history reset (xi * 0 or xi * 1, as the scalar
// pass) for the spring. Laws with extra state reset it lane by lane here.
std::uint32_t compact_touching_avx512(const KernelContext& ctx, PairContacts& C, std::uint32_t lo,
                                      std::uint32_t hi, std::uint32_t& count,
                                      bool reset_normal_state, bool reset_rolling_state) {
    const ParticleStore& P = ctx.particles;
    const Vec3* x = P.position.data();
    const double* rad = P.radius.data();
    std::uint32_t* touching = C.touching.data();
    double* xi = reinterpret_cast<double*>(C.xi.data());
    const std::uint32_t k_end = lo + (hi - lo) / 8 * 8;
    // Lane e of the three xi registers of a block holds component e % 3 of contact e / 3.
    const __m512i spread0 = _mm512_setr_epi64(0, 0, 0, 1, 1, 1, 2, 2);
    const __m512i spread1 = _mm512_setr_epi64(2, 3, 3, 3, 4, 4, 4, 5);
    const __m512i spread2 = _mm512_setr_epi64(5, 5, 6, 6, 6, 7, 7, 7);
    const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    std::uint32_t n = count;
    for (std::uint32_t k = lo; k < k_end; k += 8) {
        const std::uint32_t* li = C.i.data() + k;
        const std::uint32_t* lj = C.j.data() + k;
        const __m256i i = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(li));
        const __m256i j = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(lj));
        const V8 d = load_lanes(x, lj) - load_lanes(x, li);
        const D8 rsum = gather(rad, i) + gather(rad, j);
        const __mmask8 touch = Width8::less(dot(d, d), rsum * rsum);
        // The touching candidates' indices, packed in order.
        const __m256i ks = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(k)), lane);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(touching + n),
                            _mm256_maskz_compress_epi32(touch, ks));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(C.touching_i.data() + n),
                            _mm256_maskz_compress_epi32(touch, i));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(C.touching_j.data() + n),
                            _mm256_maskz_compress_epi32(touch, j));
        n += static_cast<std::uint32_t>(__builtin_popcount(touch));
        _mm512_storeu_pd(C.overlap.data() + k, _mm512_setzero_pd());
        const __m512d keep = _mm512_maskz_mov_pd(touch, _mm512_set1_pd(1.0));
        double* xk = xi + 3 * static_cast<std::size_t>(k);
        _mm512_storeu_pd(xk,
                         _mm512_mul_pd(_mm512_loadu_pd(xk), _mm512_permutexvar_pd(spread0, keep)));
        _mm512_storeu_pd(
            xk + 8, _mm512_mul_pd(_mm512_loadu_pd(xk + 8), _mm512_permutexvar_pd(spread1, keep)));
        _mm512_storeu_pd(
            xk + 16, _mm512_mul_pd(_mm512_loadu_pd(xk + 16), _mm512_permutexvar_pd(spread2, keep)));
        if (reset_normal_state || reset_rolling_state) {
            for (int L = 0; L < 8; ++L) {
                const double kept = (touch >> L) & 1 ? 1.0 : 0.0;
                const std::uint32_t kk = k + static_cast<std::uint32_t>(L);
                if (reset_normal_state) {
                    NormalState& st = C.normal_state[kk - C.normal_state_base];
                    st.a *= kept;
                    st.b *= kept;
                    st.c *= kept;
                }
                if (reset_rolling_state) C.rolling_spring[kk - C.rolling_base] *= kept;
            }
        }
    }
    count = n;
    return k_end;
}

}  // namespace grist

#pragma GCC pop_options

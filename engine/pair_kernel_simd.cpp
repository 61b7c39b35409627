// The Hertz-Mindlin, linear-spring, hysteretic-spring and Rocky-hysteresis
// particle-pair law passes, eight contacts per AVX-512 instruction, and the
// candidate test of the laws acting only in contact. The scalar law pass
// (pair_law_pass) is bound by the latency of one contact's chain of square
// roots and divisions; eight independent contacts in the lanes of one
// register hide it. The lanes repeat the scalar operations one for one (same
// order, no fused multiply-add, the scalar branches as lane masks), so the
// results are the same bits as the scalar pass (tests/test_simd_kernels.cpp):
// the choice never changes a result. The forces are added to the particles
// lane by lane in list order, as the scalar pass does. Only this file's
// kernels are compiled for AVX-512 (#pragma GCC target), so the rest of the
// program stays generic x86-64; simd_kernels_supported() checks the CPU at
// run time. Design: docs/architecture.md, "AVX-512 pair kernels".
#include <immintrin.h>

#include <omp.h>

#include <cstddef>

#include "contact_kernels.hpp"

namespace grist {

bool simd_kernels_supported() {
    static const bool supported =
        __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
    return supported;
}

// Everything below is compiled for AVX-512F (and runs only where
// simd_kernels_supported()); the helpers are internal and always inlined.
#pragma GCC push_options
#pragma GCC target("avx512f,avx512vl")
// GCC 12's gather intrinsics start from an undefined register (`__Y`) that
// every lane then overwrites; it warns about it falsely.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#define GRIST_AVX512 __attribute__((always_inline)) inline

namespace {

// Eight doubles, one per contact, with the scalar arithmetic of vec3.hpp.
struct D8 {
    __m512d v;
};
GRIST_AVX512 D8 operator+(D8 a, D8 b) {
    return {_mm512_add_pd(a.v, b.v)};
}
GRIST_AVX512 D8 operator-(D8 a, D8 b) {
    return {_mm512_sub_pd(a.v, b.v)};
}
GRIST_AVX512 D8 operator*(D8 a, D8 b) {
    return {_mm512_mul_pd(a.v, b.v)};
}
GRIST_AVX512 D8 operator/(D8 a, D8 b) {
    return {_mm512_div_pd(a.v, b.v)};
}
// Flips the sign bit, as the scalar unary minus.
GRIST_AVX512 D8 operator-(D8 a) {
    return {_mm512_castsi512_pd(
        _mm512_xor_si512(_mm512_castpd_si512(a.v),
                         _mm512_set1_epi64(static_cast<long long>(0x8000000000000000ULL))))};
}
GRIST_AVX512 D8 splat(double s) {
    return {_mm512_set1_pd(s)};
}
GRIST_AVX512 D8 sqrt8(D8 a) {
    return {_mm512_sqrt_pd(a.v)};
}
// mask ? a : b, lane by lane.
GRIST_AVX512 D8 select(__mmask8 mask, D8 a, D8 b) {
    return {_mm512_mask_blend_pd(mask, b.v, a.v)};
}
GRIST_AVX512 __mmask8 greater(D8 a, D8 b) {
    return _mm512_cmp_pd_mask(a.v, b.v, _CMP_GT_OQ);
}
GRIST_AVX512 __mmask8 less(D8 a, D8 b) {
    return _mm512_cmp_pd_mask(a.v, b.v, _CMP_LT_OQ);
}
GRIST_AVX512 __mmask8 not_equal(D8 a, D8 b) {
    return _mm512_cmp_pd_mask(a.v, b.v, _CMP_NEQ_UQ);
}
// The scalar code's `a > 0.0 ? a : 0.0` (NaN -> 0).
GRIST_AVX512 D8 positive_part(D8 a) {
    return select(greater(a, splat(0.0)), a, splat(0.0));
}
// The scalar std::min(a, b) = b < a ? b : a.
GRIST_AVX512 D8 min8(D8 a, D8 b) {
    return select(less(b, a), b, a);
}

struct V8 {
    D8 x, y, z;
};
GRIST_AVX512 V8 operator+(const V8& a, const V8& b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
GRIST_AVX512 V8 operator-(const V8& a, const V8& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
GRIST_AVX512 V8 operator*(D8 s, const V8& a) {
    return {s * a.x, s * a.y, s * a.z};
}
GRIST_AVX512 D8 dot(const V8& a, const V8& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
GRIST_AVX512 V8 cross(const V8& a, const V8& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
GRIST_AVX512 V8 select(__mmask8 mask, const V8& a, const V8& b) {
    return {select(mask, a.x, b.x), select(mask, a.y, b.y), select(mask, a.z, b.z)};
}

// Lane L reads base[index[L]].
GRIST_AVX512 D8 gather(const double* base, __m256i index) {
    return {_mm512_i32gather_pd(index, base, 8)};
}
// Lane L reads the Vec3 base[index[L]]: eight masked 3-double loads (no
// read past a Vec3, so none past the array) and a transpose, cheaper than
// three gathers.
GRIST_AVX512 V8 load_lanes(const Vec3* base, const std::uint32_t* index) {
    auto row = [&](int lane) {
        return _mm256_maskz_loadu_pd(0x7, reinterpret_cast<const double*>(base + index[lane]));
    };
    // z_a = [x y z 0 | x y z 0] of lanes a and a + 4.
    const __m512d z0 = _mm512_insertf64x4(_mm512_castpd256_pd512(row(0)), row(4), 1);
    const __m512d z1 = _mm512_insertf64x4(_mm512_castpd256_pd512(row(1)), row(5), 1);
    const __m512d z2 = _mm512_insertf64x4(_mm512_castpd256_pd512(row(2)), row(6), 1);
    const __m512d z3 = _mm512_insertf64x4(_mm512_castpd256_pd512(row(3)), row(7), 1);
    const __m512d t0 = _mm512_unpacklo_pd(z0, z1);  // x0 x1 z0 z1 | x4 x5 z4 z5
    const __m512d t1 = _mm512_unpackhi_pd(z0, z1);  // y0 y1 .  .  | y4 y5 .  .
    const __m512d t2 = _mm512_unpacklo_pd(z2, z3);  // x2 x3 z2 z3 | x6 x7 z6 z7
    const __m512d t3 = _mm512_unpackhi_pd(z2, z3);  // y2 y3 .  .  | y6 y7 .  .
    const __m512i first = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
    const __m512i second = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
    return {{_mm512_permutex2var_pd(t0, first, t2)},
            {_mm512_permutex2var_pd(t1, first, t3)},
            {_mm512_permutex2var_pd(t0, second, t2)}};
}

// The PairParams field at byte offset `offset` of params[index[L]].
GRIST_AVX512 D8 gather_param(const PairParams* params, std::size_t offset,
                             __m256i index_in_doubles) {
    return gather(reinterpret_cast<const double*>(reinterpret_cast<const char*>(params) + offset),
                  index_in_doubles);
}

// The largest of eight non-negative ratios (as std::max over the lanes from 0).
GRIST_AVX512 double largest_lane(__m512d v) {
    alignas(64) double lanes[8];
    _mm512_store_pd(lanes, v);
    double largest = 0.0;
    for (double r : lanes) largest = std::max(largest, r);
    return largest;
}

// CDT's unit_above (ContactLaw::unit_above): w / |w| for |w|^2 > 1e-24, else 0.
GRIST_AVX512 V8 unit_above(const V8& w) {
    const D8 w2 = dot(w, w);
    const __mmask8 big = greater(w2, splat(1e-24));
    const D8 inv = splat(1.0) / sqrt8(w2);
    return select(big, inv * w, V8{splat(0.0), splat(0.0), splat(0.0)});
}

}  // namespace

static_assert(sizeof(PairParams) % sizeof(double) == 0, "PairParams is gathered in doubles");
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 is gathered as three doubles");
static_assert(sizeof(NormalState) == 3 * sizeof(double),
              "NormalState is gathered as three doubles");

// One contact's geometry (ContactGeometry), eight contacts at a time.
struct GeometryLanes {
    V8 normal;
    D8 overlap;
    V8 contact_velocity;
    D8 normal_rate_correction;
    D8 lever_i, lever_j;
    D8 radius_i, radius_j;  // walls: radius_j = 0
    D8 r_eff, m_eff;        // set only where the law needs them (kNeedsEffective)
    V8 spin_i, spin_j;      // walls: spin_j = 0
};

// The laws whose normal slot reads R* and m*.
template <NormalLaw N>
inline constexpr bool kNeedsEffective =
    N == NormalLaw::HertzMindlin || N == NormalLaw::HystereticSpring;

// A law's per-contact inputs beyond the geometry: the linear spring's k and c
// (PairContacts::lin), the hysteretic laws' state (NormalState a, b).
struct ContactInputs {
    D8 stiffness, damping;
    D8 state_a, state_b;
};

// What a law returns for eight contacts: the force on i, the torques, the
// advanced spring and the new state a (hysteretic: delta0; Rocky: F_prev;
// Rocky's b becomes the overlap).
struct LawLanes {
    V8 force_i, torque_i, torque_j, xi;
    D8 state_a;
};

// Lane k of `index` minus `base` (a law batch's offset into its arrays), times `stride`.
GRIST_AVX512 __m256i offset_index(__m256i index, std::uint32_t base, int stride) {
    return _mm256_mullo_epi32(_mm256_sub_epi32(index, _mm256_set1_epi32(static_cast<int>(base))),
                              _mm256_set1_epi32(stride));
}

// The law's per-contact inputs of the contacts `k` of list L (PairContacts or WallContacts).
template <NormalLaw N, class List>
GRIST_AVX512 ContactInputs contact_inputs(const List& L, __m256i k) {
    ContactInputs in{};
    if constexpr (N == NormalLaw::LinearSpring) {
        const __m256i lin2 = offset_index(k, L.linear_base, 2);
        const double* lin = reinterpret_cast<const double*>(L.lin.data());
        in.stiffness = gather(lin + offsetof(LinearCoefficients, stiffness) / sizeof(double), lin2);
        in.damping = gather(lin + offsetof(LinearCoefficients, damping) / sizeof(double), lin2);
    }
    if constexpr (N == NormalLaw::HystereticSpring || N == NormalLaw::RockyHysteresis) {
        const __m256i state3 = offset_index(k, L.normal_state_base, 3);
        const double* state = reinterpret_cast<const double*>(L.normal_state.data());
        in.state_a = gather(state + offsetof(NormalState, a) / sizeof(double), state3);
        in.state_b = gather(state + offsetof(NormalState, b) / sizeof(double), state3);
    }
    return in;
}

// The scalar operations of ContactLaw::apply for NormalSlot<HertzMindlin>
// (6.1.1-6.1.2), NormalSlot<LinearSpring> (6.11), NormalSlot<HystereticSpring>
// (6.9) or NormalSlot<RockyHysteresis> (6.12) and the Mindlin tangential
// spring (6.1.4), with CDT (6.1.3) for R == Cdt; see there for the formulas
// and their sources. `param(offset)` gives a PairParams field in lanes.
// Wall = true: the other body is a rigid wall (radius_j = 0, lever_j = 0).
template <NormalLaw N, RollingLaw R, bool Wall, class Param>
GRIST_AVX512 LawLanes law_lanes(const GeometryLanes& g, const ContactInputs& in, V8 xi, D8 dt,
                                Param&& param) {
    static_assert(N == NormalLaw::HertzMindlin || N == NormalLaw::LinearSpring ||
                  N == NormalLaw::HystereticSpring || N == NormalLaw::RockyHysteresis);
    static_assert(R == RollingLaw::None || R == RollingLaw::Cdt);
    const V8& n = g.normal;
    const D8 overlap = g.overlap;
    LawLanes out{};
    D8 elastic, c_n, s_t, c_t;
    if constexpr (N == NormalLaw::HertzMindlin) {
        // NormalSlot<HertzMindlin>::eval (6.1.1-6.1.2).
        const D8 a = sqrt8(g.r_eff * overlap);
        const D8 s_n = splat(2.0) * param(offsetof(PairParams, e_star)) * a;
        s_t = splat(8.0) * param(offsetof(PairParams, g_star)) * a;
        c_n = param(offsetof(PairParams, hm_damping)) * sqrt8(s_n * g.m_eff);
        elastic = splat(2.0 / 3.0) * s_n * overlap;
        c_t = c_n * param(offsetof(PairParams, hm_stiffness_ratio_sqrt));
    } else if constexpr (N == NormalLaw::HystereticSpring) {
        // NormalSlot<HystereticSpring>::eval (6.9), its three branches as masks.
        const D8 k2_ratio = param(offsetof(PairParams, hyst_k2_ratio));
        const D8 k1 = param(offsetof(PairParams, hyst_k1_per_radius)) * g.r_eff;
        const D8 k2 = k2_ratio * k1;
        const D8 delta0_old = in.state_a;
        const D8 delta = overlap;
        const __mmask8 loading = less(k1 * delta, k2 * (delta - delta0_old));
        const __mmask8 unloading = ~loading & greater(delta, delta0_old);
        elastic =
            select(loading, k1 * delta, select(unloading, k2 * (delta - delta0_old), splat(0.0)));
        out.state_a = select(loading, delta * (splat(1.0) - splat(1.0) / k2_ratio),
                             select(unloading, delta0_old, delta));
        const D8 k_n = select(loading, k1, select(unloading, k2, splat(0.0)));
        const D8 k_t = param(offsetof(PairParams, hyst_tangential_factor)) * k1;
        c_n = param(offsetof(PairParams, hyst_damping)) * sqrt8(g.m_eff * k_n);
        s_t = k_t;
        c_t = param(offsetof(PairParams, linear_damping)) * sqrt8(g.m_eff * k_t);
    } else if constexpr (N == NormalLaw::RockyHysteresis) {
        // NormalSlot<RockyHysteresis>::eval (6.12): K_nl from the particle
        // sizes (rocky_loading_stiffness: a wall takes L_j = L_i), the
        // loading or unloading branch by the sign of ds as a mask.
        const D8 l_i = splat(2.0) * g.radius_i;
        const D8 l_j = Wall ? l_i : splat(2.0) * g.radius_j;
        const D8 k_nl = splat(1.0) / (param(offsetof(PairParams, inv_youngs_i)) / l_i +
                                      param(offsetof(PairParams, inv_youngs_j)) / l_j);
        const D8 f_prev = in.state_a, s_prev = in.state_b;
        const D8 ds = overlap - s_prev;
        const D8 load = f_prev + param(offsetof(PairParams, rocky_reload_ratio)) * k_nl * ds;
        const D8 cap = k_nl * overlap;
        const D8 unload = f_prev + param(offsetof(PairParams, rocky_unload_ratio)) * k_nl * ds;
        const D8 floor = param(offsetof(PairParams, rocky_floor)) * k_nl * overlap;
        // std::min(a, b) = b < a ? b : a; std::max(a, b) = a < b ? b : a.
        elastic = select(_mm512_cmp_pd_mask(ds.v, _mm512_setzero_pd(), _CMP_GE_OQ), min8(load, cap),
                         select(less(unload, floor), floor, unload));
        out.state_a = elastic;  // the new F_n_prev (s_prev becomes the overlap)
        c_n = splat(0.0);
        s_t = param(offsetof(PairParams, rocky_tangential_ratio)) * k_nl;
        c_t = splat(0.0);
    } else {
        // NormalSlot<LinearSpring>::eval (6.11): the pair's k and c, fixed
        // when it entered the list.
        elastic = in.stiffness * overlap;
        c_n = in.damping;
        s_t = in.stiffness;
        c_t = in.damping;
    }

    // ContactLaw::apply.
    const D8 overlap_rate = dot(g.contact_velocity, n);
    const D8 f_n = elastic + c_n * (overlap_rate + g.normal_rate_correction);
    const V8 v_t = g.contact_velocity - overlap_rate * n;
    // 6.1.4 step 1: rotate the spring into the tangent plane, keep its length.
    const D8 xi_n = dot(xi, n);
    const __mmask8 off_plane = not_equal(xi_n, splat(0.0));
    if (off_plane) {
        const V8 in_plane = xi - xi_n * n;
        const D8 new2 = dot(in_plane, in_plane);
        const __mmask8 rescale = off_plane & greater(new2, splat(0.0));
        const D8 q = xi_n * xi_n / new2;
        const __mmask8 series = less(q, splat(1e-5));
        D8 factor = splat(1.0) + q * (splat(0.5) - splat(0.125) * q);
        if (rescale & ~series) factor = select(~series, sqrt8(splat(1.0) + q), factor);
        xi = select(off_plane, in_plane, xi);
        xi = select(rescale, factor * xi, xi);
    }
    // Steps 2-4: advance, trial force, Coulomb limit on spring + damping;
    // where it cuts the force, the spring keeps its direction and is
    // shortened, if longer, to mu F_n / S_t (the rule and why: ContactLaw::apply).
    xi = xi + dt * v_t;
    const D8 f_limit = param(offsetof(PairParams, friction)) * positive_part(f_n);
    V8 f_t = (-s_t) * xi - c_t * v_t;
    const D8 ft2 = dot(f_t, f_t);
    const __mmask8 slide = greater(ft2, f_limit * f_limit);
    if (slide) {
        const V8 capped = (f_limit / sqrt8(ft2)) * f_t;
        f_t = select(slide, capped, f_t);
        const D8 hold = f_limit / s_t;
        const D8 xi2 = dot(xi, xi);
        const __mmask8 shorten = slide & greater(xi2, hold * hold);
        if (shorten) xi = select(shorten, (hold / sqrt8(xi2)) * xi, xi);
    }
    out.xi = xi;
    out.force_i = f_t - f_n * n;
    const V8 n_x_ft = cross(n, f_t);
    out.torque_i = g.lever_i * n_x_ft;
    if constexpr (!Wall) out.torque_j = g.lever_j * n_x_ft;
    if constexpr (R == RollingLaw::Cdt) {
        // 6.1.3 / 6.2.1: tau = -mu_r F_el+ R unit(omega).
        const D8 f_roll = param(offsetof(PairParams, rolling_friction)) * positive_part(elastic);
        out.torque_i = out.torque_i - (f_roll * g.radius_i) * unit_above(g.spin_i);
        if constexpr (!Wall)
            out.torque_j = out.torque_j - (f_roll * g.radius_j) * unit_above(g.spin_j);
    }
    return out;
}

// The material-pair parameters of eight contacts as lanes: one broadcast
// when the eight share a material pair (the usual case), else gathered.
struct ParamLanes {
    const PairParams* params;
    alignas(32) int index[8];
    bool one_pair;
    __m256i in_doubles;
    GRIST_AVX512 explicit ParamLanes(const PairParams* p, const int* pair_index) : params(p) {
        one_pair = true;
        for (int L = 0; L < 8; ++L)
            index[L] = pair_index[L], one_pair &= pair_index[L] == pair_index[0];
        constexpr int kStride = static_cast<int>(sizeof(PairParams) / sizeof(double));
        in_doubles = _mm256_mullo_epi32(_mm256_load_si256(reinterpret_cast<const __m256i*>(index)),
                                        _mm256_set1_epi32(kStride));
    }
    GRIST_AVX512 D8 operator()(std::size_t offset) const {
        return one_pair ? splat(*reinterpret_cast<const double*>(
                              reinterpret_cast<const char*>(&params[index[0]]) + offset))
                        : gather_param(params, offset, in_doubles);
    }
};

// The particle-pair law pass: pair_law_pass's geometry, then law_lanes.
template <NormalLaw N, RollingLaw R>
std::uint32_t law_pass_avx512(const KernelContext& ctx, PairContacts& C, std::uint32_t m_lo,
                              std::uint32_t m_hi, Vec3* force, Vec3* torque, double& ratio) {
    const auto [x, v, w, hk, rad, mass, mat] = pair_kernel_fields(ctx.particles);
    const PairParams* params = ctx.table.data();
    const std::uint32_t nmat = static_cast<std::uint32_t>(ctx.table.material_count());
    const D8 dt = splat(ctx.history_dt);
    const std::uint32_t* touching = C.touching.data();
    Vec3* xi_all = C.xi.data();
    __m512d ratio8 = _mm512_set1_pd(0.0);
    const std::uint32_t m_end = m_lo + (m_hi - m_lo) / 8 * 8;
    for (std::uint32_t m = m_lo; m < m_end; m += 8) {
        const __m256i k = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(touching + m));
        const __m256i i =
            _mm256_loadu_si256(reinterpret_cast<const __m256i*>(C.touching_i.data() + m));
        const __m256i j =
            _mm256_loadu_si256(reinterpret_cast<const __m256i*>(C.touching_j.data() + m));
        alignas(32) std::uint32_t li[8], lj[8], lk[8];
        _mm256_store_si256(reinterpret_cast<__m256i*>(li), i);
        _mm256_store_si256(reinterpret_cast<__m256i*>(lj), j);
        _mm256_store_si256(reinterpret_cast<__m256i*>(lk), k);

        // Geometry (pair_law_pass).
        GeometryLanes g;
        const V8 xi_pos = load_lanes(x, li), xj_pos = load_lanes(x, lj);
        g.radius_i = gather(rad, i);
        g.radius_j = gather(rad, j);
        const V8 d = xj_pos - xi_pos;
        const D8 rsum = g.radius_i + g.radius_j;
        const D8 dist = sqrt8(dot(d, d));
        const __mmask8 apart = greater(dist, splat(0.0));
        g.normal = select(apart, (splat(1.0) / dist) * d, V8{splat(1.0), splat(0.0), splat(0.0)});
        const V8& n = g.normal;
        g.overlap = rsum - dist;
        g.lever_i = g.radius_i - splat(0.5) * g.overlap;
        g.lever_j = g.radius_j - splat(0.5) * g.overlap;
        g.spin_i = load_lanes(w, li);
        g.spin_j = load_lanes(w, lj);
        g.contact_velocity = (load_lanes(v, li) + g.lever_i * cross(g.spin_i, n)) -
                             (load_lanes(v, lj) - g.lever_j * cross(g.spin_j, n));
        g.normal_rate_correction = dot(load_lanes(hk, li) - load_lanes(hk, lj), n);
        if constexpr (kNeedsEffective<N>) {
            g.r_eff = g.radius_i * g.radius_j / rsum;
            const D8 m_i = gather(mass, i), m_j = gather(mass, j);
            g.m_eff = m_i * m_j / (m_i + m_j);
        }
        alignas(32) int pair_index[8];
        for (int L = 0; L < 8; ++L)
            pair_index[L] = static_cast<int>(mat[li[L]] * nmat + mat[lj[L]]);
        const ParamLanes param(params, pair_index);
        const LawLanes r =
            law_lanes<N, R, false>(g, contact_inputs<N>(C, k), load_lanes(xi_all, lk), dt, param);
        ratio8 = _mm512_max_pd((g.overlap / min8(g.radius_i, g.radius_j)).v, ratio8);

        // Into the particles and the history, lane by lane in list order.
        alignas(64) double out[14][8];
        const D8* parts[14] = {&r.force_i.x,  &r.force_i.y,  &r.force_i.z,  &r.torque_i.x,
                               &r.torque_i.y, &r.torque_i.z, &r.torque_j.x, &r.torque_j.y,
                               &r.torque_j.z, &r.xi.x,       &r.xi.y,       &r.xi.z,
                               &g.overlap,    &r.state_a};
        constexpr int kParts =
            N == NormalLaw::HystereticSpring || N == NormalLaw::RockyHysteresis ? 14 : 13;
        for (int c = 0; c < kParts; ++c) _mm512_store_pd(out[c], parts[c]->v);
        for (int L = 0; L < 8; ++L) {
            const Vec3 f{out[0][L], out[1][L], out[2][L]};
            force[li[L]] += f;
            force[lj[L]] -= f;
            torque[li[L]] += Vec3{out[3][L], out[4][L], out[5][L]};
            torque[lj[L]] += Vec3{out[6][L], out[7][L], out[8][L]};
            xi_all[lk[L]] = Vec3{out[9][L], out[10][L], out[11][L]};
            C.overlap[lk[L]] = out[12][L];
            if constexpr (N == NormalLaw::HystereticSpring)
                C.normal_state[lk[L] - C.normal_state_base].a = out[13][L];
            if constexpr (N == NormalLaw::RockyHysteresis) {
                NormalState& st = C.normal_state[lk[L] - C.normal_state_base];
                st.a = out[13][L];  // F_n_prev
                st.b = out[12][L];  // s_prev = the overlap
            }
        }
    }
    ratio = std::max(ratio, largest_lane(ratio8));
    return m_end;
}

// Contacts with a rigid wall (the wall and mesh passes) as columns: per
// contact its ContactGeometry's fields, the caller's Extra more values, its
// slot and its material pair. The last block is padded with copies of the
// last row, computed but never stored.
template <int Extra>
struct WallColumns {
    enum {
        Nx,
        Ny,
        Nz,
        Overlap,
        Vx,
        Vy,
        Vz,
        RateCorrection,
        Lever,
        Radius,
        Mass,
        Sx,
        Sy,
        Sz,
        kGeometry
    };
    std::vector<double> column[kGeometry + Extra];
    std::vector<std::uint32_t> slot;
    std::vector<int> pair_index;

    void clear() {
        for (auto& c : column) c.clear();
        slot.clear();
        pair_index.clear();
    }
    void push(const ContactGeometry& g, std::uint32_t s, int pair,
              const double (&extra)[Extra > 0 ? Extra : 1]) {
        const double row[kGeometry] = {g.normal.x,
                                       g.normal.y,
                                       g.normal.z,
                                       g.overlap,
                                       g.contact_velocity.x,
                                       g.contact_velocity.y,
                                       g.contact_velocity.z,
                                       g.normal_rate_correction,
                                       g.lever_i,
                                       g.radius_i,
                                       g.m_eff,
                                       g.spin_i.x,
                                       g.spin_i.y,
                                       g.spin_i.z};
        for (int c = 0; c < kGeometry; ++c) column[c].push_back(row[c]);
        for (int c = 0; c < Extra; ++c) column[kGeometry + c].push_back(extra[c]);
        slot.push_back(s);
        pair_index.push_back(pair);
    }
    // Pads to whole blocks of 8; returns the count of real rows.
    std::size_t pad() {
        const std::size_t count = slot.size();
        while (count > 0 && slot.size() % 8 != 0) {
            for (auto& c : column) c.push_back(c.back());
            slot.push_back(slot.back());
            pair_index.push_back(pair_index.back());
        }
        return count;
    }
    GRIST_AVX512 D8 lanes(int c, std::size_t m) const {
        return D8{_mm512_loadu_pd(column[c].data() + m)};
    }
    // Rows [m, m + 8) as the law's geometry: R* = R_i, m* = m_i, no second body.
    GRIST_AVX512 GeometryLanes geometry(std::size_t m) const {
        GeometryLanes g;
        g.normal = {lanes(Nx, m), lanes(Ny, m), lanes(Nz, m)};
        g.overlap = lanes(Overlap, m);
        g.contact_velocity = {lanes(Vx, m), lanes(Vy, m), lanes(Vz, m)};
        g.normal_rate_correction = lanes(RateCorrection, m);
        g.lever_i = lanes(Lever, m);
        g.lever_j = splat(0.0);
        g.radius_i = lanes(Radius, m);
        g.radius_j = splat(0.0);
        g.r_eff = g.radius_i;
        g.m_eff = lanes(Mass, m);
        g.spin_i = {lanes(Sx, m), lanes(Sy, m), lanes(Sz, m)};
        g.spin_j = {splat(0.0), splat(0.0), splat(0.0)};
        return g;
    }
};

// The particle-wall batch of wall_batch for the same laws: the geometry of
// each contact (the wall's feature distance, wall_contact_geometry) stays
// scalar and goes into columns, then law_lanes runs over eight columns'
// rows at a time. Called by every thread of a team, like the orphaned loop
// it replaces; each takes a contiguous share of [begin, end).
template <NormalLaw N, RollingLaw R>
double wall_batch_avx512(const KernelContext& ctx, WallContacts& W, std::uint32_t begin,
                         std::uint32_t end) {
    using Law = ContactLaw<N, R>;
    const ParticleStore& P = ctx.particles;
    const PairParams* params = ctx.table.data();
    const std::size_t nmat = ctx.table.material_count();
    const int team = omp_get_num_threads(), tid = omp_get_thread_num();
    const std::uint32_t span = end - begin;
    const std::uint32_t kb = begin + static_cast<std::uint32_t>(std::uint64_t{span} * tid / team);
    const std::uint32_t ke =
        begin + static_cast<std::uint32_t>(std::uint64_t{span} * (tid + 1) / team);
    static thread_local WallColumns<0> rows;
    rows.clear();
    for (std::uint32_t k = kb; k < ke; ++k) {
        const std::uint32_t p = W.particle[k];
        const Wall& wall = ctx.walls[W.wall[k]];
        const double r = P.radius[p];
        const geometry::FeatureDistance fd = wall.feature_distance(W.feature[k], P.position[p]);
        const double overlap = r - fd.distance;
        if (!(overlap > 0.0)) {  // wall_batch with reach 0
            reset_state_unless<Law>(W, k - W.normal_state_base, k - W.rolling_base, 0.0);
            W.xi[k] = Vec3{};
            W.force[k] = W.torque[k] = Vec3{};
            W.overlap[k] = 0.0;
            continue;
        }
        const ContactGeometry g = wall_contact_geometry<Law>(P, p, wall, fd.normal, overlap);
        rows.push(g, k, static_cast<int>(P.material[p] * nmat + wall.material), {0.0});
    }
    const std::size_t count = rows.pad();
    if (count == 0) return 0.0;
    const D8 dt = splat(ctx.history_dt);
    __m512d ratio8 = _mm512_set1_pd(0.0);
    for (std::size_t m = 0; m < rows.slot.size(); m += 8) {
        const GeometryLanes g = rows.geometry(m);
        const std::uint32_t* lk = rows.slot.data() + m;
        const __m256i k = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(lk));
        const ParamLanes param(params, rows.pair_index.data() + m);
        const LawLanes r = law_lanes<N, R, true>(g, contact_inputs<N>(W, k),
                                                 load_lanes(W.xi.data(), lk), dt, param);
        const int valid = static_cast<int>(std::min<std::size_t>(8, count - m));
        const D8 ratio_lanes = g.overlap / g.radius_i;
        ratio8 = _mm512_mask_max_pd(ratio8, static_cast<__mmask8>((1u << valid) - 1u),
                                    ratio_lanes.v, ratio8);
        alignas(64) double out[11][8];
        const D8* parts[11] = {&r.force_i.x,  &r.force_i.y,  &r.force_i.z, &r.torque_i.x,
                               &r.torque_i.y, &r.torque_i.z, &r.xi.x,      &r.xi.y,
                               &r.xi.z,       &g.overlap,    &r.state_a};
        constexpr int kParts =
            N == NormalLaw::HystereticSpring || N == NormalLaw::RockyHysteresis ? 11 : 10;
        for (int c = 0; c < kParts; ++c) _mm512_store_pd(out[c], parts[c]->v);
        for (int L = 0; L < valid; ++L) {
            const std::uint32_t slot = lk[L];
            W.force[slot] = Vec3{out[0][L], out[1][L], out[2][L]};
            W.torque[slot] = Vec3{out[3][L], out[4][L], out[5][L]};
            W.xi[slot] = Vec3{out[6][L], out[7][L], out[8][L]};
            W.overlap[slot] = out[9][L];
            if constexpr (N == NormalLaw::HystereticSpring)
                W.normal_state[slot - W.normal_state_base].a = out[10][L];
            if constexpr (N == NormalLaw::RockyHysteresis) {
                NormalState& st = W.normal_state[slot - W.normal_state_base];
                st.a = out[10][L];  // F_n_prev
                st.b = out[9][L];   // s_prev = the overlap
            }
        }
    }
    return largest_lane(ratio8);
}

// The particle-mesh groups of mesh_batch for the same laws: each group's
// triangle search and spring hand-over stay scalar, in group order; the
// contacts found go into columns with their handed-over springs and state;
// law_lanes runs over them eight at a time; then each group's slots and its
// force and torque sums are written in the scalar order. Orphaned like the
// loop it replaces: chunks of 64 groups shared by the team.
template <NormalLaw N, RollingLaw R>
double mesh_batch_avx512(const KernelContext& ctx, MeshContacts& M, std::uint32_t begin,
                         std::uint32_t end) {
    using Law = ContactLaw<N, R>;
    const ParticleStore& P = ctx.particles;
    const PairParams* params = ctx.table.data();
    const std::size_t nmat = ctx.table.material_count();
    constexpr bool kState = N == NormalLaw::HystereticSpring || N == NormalLaw::RockyHysteresis;
    // The handed-over spring (3) and state (2), the linear spring's k and c.
    using Rows = WallColumns<7>;
    enum { Xx = Rows::kGeometry, Xy, Xz, StateA, StateB, Stiffness, Damping };
    static thread_local Rows rows;
    constexpr std::uint32_t kChunk = 64;
    const D8 dt = splat(ctx.history_dt);
    double ratio = 0.0;
#pragma omp for schedule(dynamic, 1) nowait
    for (std::uint32_t chunk = begin; chunk < end; chunk += kChunk) {
        const std::uint32_t chunk_end = std::min(end, chunk + kChunk);
        rows.clear();
        // 1. Search and hand over, group by group (mesh_batch).
        for (std::uint32_t grp = chunk; grp < chunk_end; ++grp) {
            const std::uint32_t p = M.particle[grp];
            const Wall& wall = ctx.walls[M.wall[grp]];
            const Vec3& x = P.position[p];
            const double r = P.radius[p];
            const MeshGroupContacts<Law> found = mesh_group_contacts<Law>(M, grp, wall, x, r);
            const int count = found.count;
            const std::size_t s0 = static_cast<std::size_t>(grp) * kMeshSlots;
            const std::size_t ns0 =
                static_cast<std::size_t>(grp - M.normal_state_base) * kMeshSlots;
            LinearCoefficients lin{};
            if constexpr (N == NormalLaw::LinearSpring) lin = M.lin[grp - M.linear_base];
            const int pidx = static_cast<int>(P.material[p] * nmat + wall.material);
            for (int c = 0; c < count; ++c) {
                const std::size_t slot = s0 + static_cast<std::size_t>(c);
                const Vec3& n = found.normal[c];
                const Vec3& xi = found.xi[c];
                const NormalState& state = found.state[c];
                const ContactGeometry g =
                    wall_contact_geometry<Law>(P, p, wall, n, r - found.found[c].distance);
                M.normal[slot] = n;
                M.overlap[slot] = g.overlap;
                M.triangle[slot] = found.found[c].triangle;
                M.slot_point[slot] = x + g.lever_i * n;
                rows.push(g, static_cast<std::uint32_t>(slot), pidx,
                          {xi.x, xi.y, xi.z, state.a, state.b, lin.stiffness, lin.damping});
            }
            for (int s = count; s < kMeshSlots; ++s) {
                M.xi[s0 + s] = Vec3{};
                M.overlap[s0 + s] = 0.0;
                if constexpr (kState) M.normal_state[ns0 + s] = NormalState{};
            }
            M.live[grp] = static_cast<std::uint8_t>(count);
        }
        const std::size_t count = rows.pad();
        if (count == 0) {
            for (std::uint32_t grp = chunk; grp < chunk_end; ++grp)
                M.force[grp] = M.torque[grp] = Vec3{};
            continue;
        }
        // 2. The law, eight contacts at a time; results into the slots.
        for (std::size_t m = 0; m < rows.slot.size(); m += 8) {
            auto column = [&](int c) { return rows.lanes(c, m); };
            const GeometryLanes g = rows.geometry(m);
            const ContactInputs in{column(Stiffness), column(Damping), column(StateA),
                                   column(StateB)};
            const ParamLanes param(params, rows.pair_index.data() + m);
            const LawLanes r =
                law_lanes<N, R, true>(g, in, V8{column(Xx), column(Xy), column(Xz)}, dt, param);
            alignas(64) double out[10][8];
            const D8* parts[10] = {&r.force_i.x,  &r.force_i.y,  &r.force_i.z, &r.torque_i.x,
                                   &r.torque_i.y, &r.torque_i.z, &r.xi.x,      &r.xi.y,
                                   &r.xi.z,       &r.state_a};
            for (int c = 0; c < (kState ? 10 : 9); ++c) _mm512_store_pd(out[c], parts[c]->v);
            const int valid = static_cast<int>(std::min<std::size_t>(8, count - m));
            for (int L = 0; L < valid; ++L) {
                const std::uint32_t slot = rows.slot[m + static_cast<std::size_t>(L)];
                M.slot_force[slot] = Vec3{out[0][L], out[1][L], out[2][L]};
                M.slot_torque[slot] = Vec3{out[3][L], out[4][L], out[5][L]};
                M.xi[slot] = Vec3{out[6][L], out[7][L], out[8][L]};
                if constexpr (kState) {
                    const std::size_t grp = slot / kMeshSlots;
                    NormalState& st = M.normal_state[(grp - M.normal_state_base) * kMeshSlots +
                                                     slot % kMeshSlots];
                    st = NormalState{out[9][L],
                                     N == NormalLaw::RockyHysteresis ? M.overlap[slot] : 0.0, 0.0};
                }
                ratio = std::max(ratio, M.overlap[slot] / P.radius[M.particle[slot / kMeshSlots]]);
            }
        }
        // 3. Each group's sums over its slots, in slot order (mesh_batch).
        for (std::uint32_t grp = chunk; grp < chunk_end; ++grp) {
            Vec3 f_sum{}, t_sum{};
            const std::size_t s0 = static_cast<std::size_t>(grp) * kMeshSlots;
            for (int s = 0; s < M.live[grp]; ++s) {
                f_sum += M.slot_force[s0 + s];
                t_sum += M.slot_torque[s0 + s];
            }
            M.force[grp] = f_sum;
            M.torque[grp] = t_sum;
        }
    }
    return ratio;
}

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
        const __mmask8 touch = less(dot(d, d), rsum * rsum);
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

#define GRIST_MESH_BATCH(N, R)                                                                  \
    template double mesh_batch_avx512<N, R>(const KernelContext&, MeshContacts&, std::uint32_t, \
                                            std::uint32_t);
#define GRIST_WALL_BATCH(N, R)                                                                  \
    template double wall_batch_avx512<N, R>(const KernelContext&, WallContacts&, std::uint32_t, \
                                            std::uint32_t);
#define GRIST_LAW_PASS(N, R)                      \
    template std::uint32_t law_pass_avx512<N, R>( \
        const KernelContext&, PairContacts&, std::uint32_t, std::uint32_t, Vec3*, Vec3*, double&);
GRIST_LAW_PASS(NormalLaw::HertzMindlin, RollingLaw::None)
GRIST_WALL_BATCH(NormalLaw::HertzMindlin, RollingLaw::None)
GRIST_MESH_BATCH(NormalLaw::HertzMindlin, RollingLaw::None)
GRIST_LAW_PASS(NormalLaw::HertzMindlin, RollingLaw::Cdt)
GRIST_WALL_BATCH(NormalLaw::HertzMindlin, RollingLaw::Cdt)
GRIST_MESH_BATCH(NormalLaw::HertzMindlin, RollingLaw::Cdt)
GRIST_LAW_PASS(NormalLaw::LinearSpring, RollingLaw::None)
GRIST_WALL_BATCH(NormalLaw::LinearSpring, RollingLaw::None)
GRIST_MESH_BATCH(NormalLaw::LinearSpring, RollingLaw::None)
GRIST_LAW_PASS(NormalLaw::LinearSpring, RollingLaw::Cdt)
GRIST_WALL_BATCH(NormalLaw::LinearSpring, RollingLaw::Cdt)
GRIST_MESH_BATCH(NormalLaw::LinearSpring, RollingLaw::Cdt)
GRIST_LAW_PASS(NormalLaw::HystereticSpring, RollingLaw::None)
GRIST_WALL_BATCH(NormalLaw::HystereticSpring, RollingLaw::None)
GRIST_MESH_BATCH(NormalLaw::HystereticSpring, RollingLaw::None)
GRIST_LAW_PASS(NormalLaw::HystereticSpring, RollingLaw::Cdt)
GRIST_WALL_BATCH(NormalLaw::HystereticSpring, RollingLaw::Cdt)
GRIST_MESH_BATCH(NormalLaw::HystereticSpring, RollingLaw::Cdt)
GRIST_LAW_PASS(NormalLaw::RockyHysteresis, RollingLaw::None)
GRIST_WALL_BATCH(NormalLaw::RockyHysteresis, RollingLaw::None)
GRIST_MESH_BATCH(NormalLaw::RockyHysteresis, RollingLaw::None)
GRIST_LAW_PASS(NormalLaw::RockyHysteresis, RollingLaw::Cdt)
GRIST_WALL_BATCH(NormalLaw::RockyHysteresis, RollingLaw::Cdt)
GRIST_MESH_BATCH(NormalLaw::RockyHysteresis, RollingLaw::Cdt)
#undef GRIST_LAW_PASS
#undef GRIST_WALL_BATCH
#undef GRIST_MESH_BATCH

#undef GRIST_AVX512
#pragma GCC diagnostic pop
#pragma GCC pop_options

}  // namespace grist

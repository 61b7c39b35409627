// The AVX-512 contact kernels of every law: the lane type Width8 (eight
// contacts per instruction), the laws of contact_law_body.hpp compiled at
// that width, and the pair, wall and mesh passes that feed them. Included
// only by the simd_kernels_*.cpp files, each of which instantiates the
// passes for a share of kLawSpecs (so no translation unit takes long to
// compile). Everything here is compiled for AVX-512F+VL (#pragma GCC target)
// and runs only where simd_kernels_supported(); the rest of the program
// stays generic x86-64.
//
// Same bits as the scalar kernels: the law is the same source at width 1
// and 8, and the lanes repeat the scalar operations one for one (no fused
// multiply-add anywhere: -ffp-contract=off), the branches as lane masks.
// The geometry of pairs is the same source too (sphere_pair_geometry); that
// of walls and meshes stays scalar (wall_contact_geometry) and is moved into
// lanes. The forces go to the particles lane by lane in list order, as the
// scalar passes add them. Tests: tests/test_simd_kernels.cpp,
// Cli.NoSimdGivesTheSameBits. Design: docs/architecture.md, "AVX-512 kernels".
#pragma once

#include <immintrin.h>
#include <omp.h>

#include <cstddef>

#include "contact_kernels.hpp"

#pragma GCC push_options
#pragma GCC target("avx512f,avx512vl")
// GCC 12's gather and 256-bit insert intrinsics start from an undefined
// register (`__Y`) that every lane then overwrites; it warns about it
// falsely. Not popped: the kernels are instantiated at the end of the
// including translation unit, and only the simd_kernels*.cpp files include
// this header.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#define GRIST_AVX512 __attribute__((always_inline)) inline

namespace grist::avx512 {

// Eight doubles, one per contact, with the scalar arithmetic of vec3.hpp.
struct D8 {
    __m512d v;
};
GRIST_AVX512 D8 splat(double s) {
    return {_mm512_set1_pd(s)};
}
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
// A double beside a lane value: the same double in every lane.
GRIST_AVX512 D8 operator+(double a, D8 b) {
    return splat(a) + b;
}
GRIST_AVX512 D8 operator-(double a, D8 b) {
    return splat(a) - b;
}
GRIST_AVX512 D8 operator*(double a, D8 b) {
    return splat(a) * b;
}
GRIST_AVX512 D8 operator/(double a, D8 b) {
    return splat(a) / b;
}
GRIST_AVX512 D8 operator+(D8 a, double b) {
    return a + splat(b);
}
GRIST_AVX512 D8 operator-(D8 a, double b) {
    return a - splat(b);
}
GRIST_AVX512 D8 operator*(D8 a, double b) {
    return a * splat(b);
}
GRIST_AVX512 D8 operator/(D8 a, double b) {
    return a / splat(b);
}
// Flips the sign bit, as the scalar unary minus.
GRIST_AVX512 D8 operator-(D8 a) {
    return {_mm512_castsi512_pd(
        _mm512_xor_si512(_mm512_castpd_si512(a.v),
                         _mm512_set1_epi64(static_cast<long long>(0x8000000000000000ULL))))};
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
GRIST_AVX512 V8 operator-(const V8& a) {
    return {-a.x, -a.y, -a.z};
}
GRIST_AVX512 V8 operator*(D8 s, const V8& a) {
    return {s * a.x, s * a.y, s * a.z};
}
GRIST_AVX512 V8 operator*(double s, const V8& a) {
    return splat(s) * a;
}
GRIST_AVX512 D8 dot(const V8& a, const V8& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
GRIST_AVX512 V8 cross(const V8& a, const V8& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// The lane type of the AVX-512 laws: Width1's operations (contact_laws.hpp),
// lane by lane.
struct Width8 {
    static constexpr int width = 8;
    using Real = D8;
    using Mask = __mmask8;
    using Vec = V8;
    GRIST_AVX512 static D8 splat(double v) { return avx512::splat(v); }
    GRIST_AVX512 static D8 sqrt(D8 x) { return {_mm512_sqrt_pd(x.v)}; }
    GRIST_AVX512 static D8 abs(D8 x) {
        return {_mm512_castsi512_pd(
            _mm512_and_si512(_mm512_castpd_si512(x.v),
                             _mm512_set1_epi64(static_cast<long long>(0x7fffffffffffffffULL))))};
    }
    GRIST_AVX512 static D8 select(Mask m, D8 a, D8 b) {
        return {_mm512_mask_blend_pd(m, b.v, a.v)};
    }
    GRIST_AVX512 static V8 select(Mask m, const V8& a, const V8& b) {
        return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
    }
    GRIST_AVX512 static Mask select_mask(Mask m, Mask a, Mask b) {
        return static_cast<Mask>((m & a) | (~m & b));
    }
    GRIST_AVX512 static Mask less(D8 a, D8 b) { return _mm512_cmp_pd_mask(a.v, b.v, _CMP_LT_OQ); }
    GRIST_AVX512 static Mask greater(D8 a, D8 b) {
        return _mm512_cmp_pd_mask(a.v, b.v, _CMP_GT_OQ);
    }
    GRIST_AVX512 static Mask greater_equal(D8 a, D8 b) {
        return _mm512_cmp_pd_mask(a.v, b.v, _CMP_GE_OQ);
    }
    GRIST_AVX512 static Mask equal(D8 a, D8 b) { return _mm512_cmp_pd_mask(a.v, b.v, _CMP_EQ_OQ); }
    GRIST_AVX512 static Mask not_equal(D8 a, D8 b) {
        return _mm512_cmp_pd_mask(a.v, b.v, _CMP_NEQ_UQ);
    }
    GRIST_AVX512 static Mask both(Mask a, Mask b) { return static_cast<Mask>(a & b); }
    GRIST_AVX512 static Mask negate(Mask a) { return static_cast<Mask>(~a); }
    GRIST_AVX512 static bool any(Mask m) { return m != 0; }
    // std::min(a, b) = b < a ? b : a; std::max(a, b) = a < b ? b : a.
    GRIST_AVX512 static D8 min(D8 a, D8 b) { return select(less(b, a), b, a); }
    GRIST_AVX512 static D8 max(D8 a, D8 b) { return select(less(a, b), b, a); }
    // The scalar `a > 0.0 ? a : 0.0` (NaN -> 0).
    GRIST_AVX512 static D8 positive_part(D8 a) {
        return select(greater(a, splat(0.0)), a, splat(0.0));
    }
    // f on each lane, for what has no lane form (an integer trick on the
    // exponent bits, cbrt_from_above): the same bits as width 1.
    template <class F>
    GRIST_AVX512 static D8 lanewise(D8 x, F&& f) {
        alignas(64) double lanes[8];
        _mm512_store_pd(lanes, x.v);
        for (double& v : lanes) v = f(v);
        return {_mm512_load_pd(lanes)};
    }
};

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

// The largest of eight ratios (as std::max over the lanes from 0).
GRIST_AVX512 double largest_lane(__m512d v) {
    alignas(64) double lanes[8];
    _mm512_store_pd(lanes, v);
    double largest = 0.0;
    for (double r : lanes) largest = std::max(largest, r);
    return largest;
}

// Lane values into an array, for the lane-by-lane stores in list order.
struct Spilled {
    alignas(64) double lane[8];
};
GRIST_AVX512 Spilled spill(D8 a) {
    Spilled s;
    _mm512_store_pd(s.lane, a.v);
    return s;
}
struct SpilledVec {
    Spilled x, y, z;
    Vec3 operator[](int L) const { return {x.lane[L], y.lane[L], z.lane[L]}; }
};
GRIST_AVX512 SpilledVec spill(const V8& a) {
    return {spill(a.x), spill(a.y), spill(a.z)};
}

static_assert(sizeof(PairParams) % sizeof(double) == 0, "PairParams is gathered in doubles");
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 is gathered as three doubles");
static_assert(sizeof(grist::NormalState) == 3 * sizeof(double),
              "NormalState is gathered as three doubles");
static_assert(sizeof(grist::ContactGeometry) % sizeof(double) == 0,
              "ContactGeometry rows are gathered in doubles");

// The material-pair parameters of eight contacts: one broadcast when the
// eight share a material pair (the usual case), else gathered.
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
};
// A material-pair constant for the laws in lanes (contact_laws.hpp's param at width 1).
GRIST_AVX512 D8 param(const ParamLanes& p, double PairParams::*field) {
    const double* first = &(p.params[p.index[0]].*field);
    if (p.one_pair) return splat(*first);
    const double* base =
        reinterpret_cast<const double*>(reinterpret_cast<const char*>(first) -
                                        reinterpret_cast<const char*>(&p.params[p.index[0]]) +
                                        reinterpret_cast<const char*>(p.params));
    return gather(base, p.in_doubles);
}

#include "contact_law_body.hpp"

// The AVX-512 law of a scalar law type (the same slots and flags).
template <class Law>
using LawAt8 = ContactLaw<Law::normal_law, Law::rolling_law, Law::cohesive, Law::tangential_law,
                          Law::adhesive>;

// Lane k of `index` minus `base` (a law batch's offset into its arrays), times `stride`.
GRIST_AVX512 __m256i offset_index(__m256i index, std::uint32_t base, int stride) {
    return _mm256_mullo_epi32(_mm256_sub_epi32(index, _mm256_set1_epi32(static_cast<int>(base))),
                              _mm256_set1_epi32(stride));
}

// The per-contact inputs a law keeps beyond xi, for the contacts `k` of a
// list (PairContacts or WallContacts): the linear spring's constants, the
// normal state, the rolling spring; only those the law has.
template <class Law>
struct LawInputs {
    LinearCoefficientsT<Width8> lin{};
    NormalStateT<Width8> state{};
    V8 rolling{};
};
template <class Law, class List>
GRIST_AVX512 LawInputs<Law> list_inputs(const List& C, __m256i k, const std::uint32_t* lk) {
    LawInputs<Law> in;
    if constexpr (Law::normal_law == NormalLaw::LinearSpring) {
        const __m256i lin2 = offset_index(k, C.linear_base, 2);
        const double* lin = reinterpret_cast<const double*>(C.lin.data());
        in.lin.stiffness = gather(lin, lin2);
        in.lin.damping = gather(lin + 1, lin2);
    }
    if constexpr (Law::has_normal_state) {
        const __m256i state3 = offset_index(k, C.normal_state_base, 3);
        const double* state = reinterpret_cast<const double*>(C.normal_state.data());
        in.state.a = gather(state, state3);
        if constexpr (Law::state_fields > 1) in.state.b = gather(state + 1, state3);
        if constexpr (Law::state_fields > 2) in.state.c = gather(state + 2, state3);
    }
    if constexpr (Law::has_rolling_state) {
        alignas(32) std::uint32_t rk[8];
        for (int L = 0; L < 8; ++L) rk[L] = lk[L] - C.rolling_base;
        in.rolling = load_lanes(C.rolling_spring.data(), rk);
    }
    return in;
}

// The state a law has updated, lane L into its arrays.
template <class Law>
struct SpilledState {
    Spilled a, b, c;
    SpilledVec rolling;
};
template <class Law>
GRIST_AVX512 SpilledState<Law> spill_state(const NormalStateT<Width8>& state, const V8& rolling) {
    SpilledState<Law> s;
    if constexpr (Law::state_fields > 0) s.a = spill(state.a);
    if constexpr (Law::state_fields > 1) s.b = spill(state.b);
    if constexpr (Law::state_fields > 2) s.c = spill(state.c);
    if constexpr (Law::has_rolling_state) s.rolling = spill(rolling);
    return s;
}
template <class Law>
GRIST_AVX512 void store_state(const SpilledState<Law>& s, int L, grist::NormalState* normal,
                              Vec3* rolling) {
    if constexpr (Law::state_fields > 0) normal->a = s.a.lane[L];
    if constexpr (Law::state_fields > 1) normal->b = s.b.lane[L];
    if constexpr (Law::state_fields > 2) normal->c = s.c.lane[L];
    if constexpr (Law::has_rolling_state) *rolling = s.rolling[L];
}

// The particle-pair law pass: sphere_pair_geometry and the law over the
// touching pairs touching[m_lo, m_end), m_end = m_lo + 8 floor((m_hi -
// m_lo) / 8); returns m_end, and `ratio` takes the largest delta / R_min.
template <class Law>
std::uint32_t law_pass(const KernelContext& ctx, PairContacts& C, std::uint32_t m_lo,
                       std::uint32_t m_hi, Vec3* force, Vec3* torque, double& ratio) {
    using VLaw = LawAt8<Law>;
    const auto [x, v, w, hk, rad, mass, mat] = pair_kernel_fields(ctx.particles);
    const PairParams* params = ctx.table.data();
    const std::uint32_t nmat = static_cast<std::uint32_t>(ctx.table.material_count());
    const D8 dt = splat(ctx.history_dt);
    const std::uint32_t* touching = C.touching.data();
    Vec3* xi_all = C.xi.data();
    __m512d ratio8 = _mm512_set1_pd(0.0);
    const std::uint32_t m_end = m_lo + (m_hi - m_lo) / 8 * 8;
    for (std::uint32_t m = m_lo; m < m_end; m += 8) {
        const std::uint32_t* lk = touching + m;
        const std::uint32_t* li = C.touching_i.data() + m;
        const std::uint32_t* lj = C.touching_j.data() + m;
        const __m256i k = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(lk));
        const __m256i i = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(li));
        const __m256i j = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(lj));
        const D8 r_i = gather(rad, i), r_j = gather(rad, j);
        const D8 m_i = gather(mass, i), m_j = gather(mass, j);
        const ContactGeometryT<Width8> g = sphere_pair_geometry<Width8, Law>(
            load_lanes(x, li), load_lanes(x, lj), load_lanes(v, li), load_lanes(v, lj),
            load_lanes(w, li), load_lanes(w, lj), load_lanes(hk, li), load_lanes(hk, lj), r_i, r_j,
            m_i, m_j);
        alignas(32) int pair_index[8];
        for (int L = 0; L < 8; ++L)
            pair_index[L] = static_cast<int>(mat[li[L]] * nmat + mat[lj[L]]);
        const ParamLanes param(params, pair_index);
        LawInputs<Law> in = list_inputs<Law>(C, k, lk);
        V8 xi = load_lanes(xi_all, lk);
        const ContactResultT<Width8> r =
            VLaw::apply(param, g, dt, in.lin, xi, in.state, in.rolling);
        ratio8 = _mm512_max_pd((g.overlap / Width8::min(r_i, r_j)).v, ratio8);

        // Into the particles and the history, lane by lane in list order.
        const SpilledVec f = spill(r.force_i), t_i = spill(r.torque_i), t_j = spill(r.torque_j),
                         xi_out = spill(xi);
        const Spilled overlap = spill(g.overlap);
        const SpilledState<Law> state = spill_state<Law>(in.state, in.rolling);
        for (int L = 0; L < 8; ++L) {
            const Vec3 f_L = f[L];
            force[li[L]] += f_L;
            force[lj[L]] -= f_L;
            torque[li[L]] += t_i[L];
            torque[lj[L]] += t_j[L];
            xi_all[lk[L]] = xi_out[L];
            C.overlap[lk[L]] = overlap.lane[L];
            store_state<Law>(
                state, L,
                Law::has_normal_state ? &C.normal_state[lk[L] - C.normal_state_base] : nullptr,
                Law::has_rolling_state ? &C.rolling_spring[lk[L] - C.rolling_base] : nullptr);
        }
    }
    ratio = std::max(ratio, largest_lane(ratio8));
    return m_end;
}

// Contacts with a rigid wall (the wall and mesh passes), one row each: the
// scalar geometry (wall_contact_geometry), the law's inputs (xi, state,
// rolling spring, linear constants), the slot the results go to and the
// material pair. The last block is padded with copies of the last row,
// computed but never stored. Reused from step to step (no allocation once
// grown).
struct WallRows {
    std::vector<ContactGeometry> geometry;
    std::vector<Vec3> xi, rolling;
    std::vector<grist::NormalState> state;
    std::vector<grist::LinearCoefficients> lin;
    std::vector<std::uint32_t> slot;
    std::vector<int> pair_index;

    void clear() {
        geometry.clear(), xi.clear(), rolling.clear(), state.clear(), lin.clear();
        slot.clear(), pair_index.clear();
    }
    void push(const ContactGeometry& g, const Vec3& x, const grist::NormalState& s,
              const Vec3& roll, const grist::LinearCoefficients& l, std::uint32_t at, int pair) {
        geometry.push_back(g), xi.push_back(x), state.push_back(s), rolling.push_back(roll);
        lin.push_back(l), slot.push_back(at), pair_index.push_back(pair);
    }
    // Pads to whole blocks of 8; returns the count of real rows.
    std::size_t pad() {
        const std::size_t count = slot.size();
        while (count > 0 && slot.size() % 8 != 0)
            push(geometry.back(), xi.back(), state.back(), rolling.back(), lin.back(), slot.back(),
                 pair_index.back());
        return count;
    }
};

// A field of eight consecutive structs T as lanes: `field` points at the
// first struct's field (rows[m].field); lane L reads rows[m + L].field.
// (The first argument only names T.)
template <class T>
GRIST_AVX512 D8 row_lanes(const T*, const double* field) {
    constexpr int kStride = static_cast<int>(sizeof(T) / sizeof(double));
    static_assert(sizeof(T) % sizeof(double) == 0);
    const __m256i index =
        _mm256_mullo_epi32(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), _mm256_set1_epi32(kStride));
    return gather(field, index);
}
template <class T>
GRIST_AVX512 V8 row_lanes(const T* rows, const Vec3* field) {
    const double* f = &field->x;
    return {row_lanes(rows, f), row_lanes(rows, f + 1), row_lanes(rows, f + 2)};
}

// Rows [m, m + 8) as the law's geometry and inputs. A wall contact has no
// second body (lever_j, rolling_radius_j and spin_j are zero, as
// wall_contact_geometry sets them), so those lanes are zero, not loaded.
template <class Law>
GRIST_AVX512 ContactGeometryT<Width8> wall_geometry_lanes(const WallRows& rows, std::size_t m) {
    const ContactGeometry* g0 = rows.geometry.data() + m;
    ContactGeometryT<Width8> g;
    g.normal = row_lanes(g0, &g0->normal);
    g.overlap = row_lanes(g0, &g0->overlap);
    g.contact_velocity = row_lanes(g0, &g0->contact_velocity);
    g.r_eff = row_lanes(g0, &g0->r_eff);
    g.m_eff = row_lanes(g0, &g0->m_eff);
    g.lever_i = row_lanes(g0, &g0->lever_i);
    g.lever_j = splat(0.0);
    g.rolling_radius_i = row_lanes(g0, &g0->rolling_radius_i);
    g.rolling_radius_j = splat(0.0);
    g.spin_j = V8{splat(0.0), splat(0.0), splat(0.0)};
    g.size_i = row_lanes(g0, &g0->size_i);
    g.size_j = row_lanes(g0, &g0->size_j);
    g.spin_i = row_lanes(g0, &g0->spin_i);
    g.normal_rate_correction = row_lanes(g0, &g0->normal_rate_correction);
    if constexpr (Law::has_rolling_state) g.rolling_inertia = row_lanes(g0, &g0->rolling_inertia);
    if constexpr (Law::adhesive) g.mass_min = row_lanes(g0, &g0->mass_min);
    return g;
}
template <class Law>
GRIST_AVX512 LawInputs<Law> wall_inputs(const WallRows& rows, std::size_t m) {
    LawInputs<Law> in;
    if constexpr (Law::normal_law == NormalLaw::LinearSpring) {
        const grist::LinearCoefficients* l0 = rows.lin.data() + m;
        in.lin.stiffness = row_lanes(l0, &l0->stiffness);
        in.lin.damping = row_lanes(l0, &l0->damping);
    }
    if constexpr (Law::has_normal_state) {
        const grist::NormalState* s0 = rows.state.data() + m;
        in.state.a = row_lanes(s0, &s0->a);
        if constexpr (Law::state_fields > 1) in.state.b = row_lanes(s0, &s0->b);
        if constexpr (Law::state_fields > 2) in.state.c = row_lanes(s0, &s0->c);
    }
    if constexpr (Law::has_rolling_state) {
        const Vec3* r0 = rows.rolling.data() + m;
        in.rolling = row_lanes(r0, r0);
    }
    return in;
}

// What the law gives each row of a block, spilled for the lane-by-lane stores.
template <class Law>
struct WallBlock {
    SpilledVec force, torque, xi;
    SpilledState<Law> state;
    int valid;  // real rows in the block
};
template <class Law>
GRIST_AVX512 WallBlock<Law> wall_block(const KernelContext& ctx, const WallRows& rows,
                                       std::size_t m, std::size_t count, __m512d& ratio8) {
    const ContactGeometryT<Width8> g = wall_geometry_lanes<Law>(rows, m);
    LawInputs<Law> in = wall_inputs<Law>(rows, m);
    const Vec3* x0 = rows.xi.data() + m;
    V8 xi = row_lanes(x0, x0);
    const ParamLanes param(ctx.table.data(), rows.pair_index.data() + m);
    const ContactResultT<Width8> r =
        LawAt8<Law>::apply(param, g, splat(ctx.history_dt), in.lin, xi, in.state, in.rolling);
    const int valid = static_cast<int>(std::min<std::size_t>(8, count - m));
    // delta / R_i, R_i = R* for a wall.
    ratio8 = _mm512_mask_max_pd(ratio8, static_cast<__mmask8>((1u << valid) - 1u),
                                (g.overlap / g.r_eff).v, ratio8);
    return {spill(r.force_i), spill(r.torque_i), spill(xi), spill_state<Law>(in.state, in.rolling),
            valid};
}

// The particle-wall batch of wall_batch, eight contacts per instruction:
// the geometry of each contact (the wall's feature distance,
// wall_contact_geometry) stays scalar and goes into rows, then the law runs
// over eight rows at a time. Called by every thread of a team, like the
// orphaned loop it replaces; each takes a contiguous share of [begin, end).
template <class Law>
double wall_batch(const KernelContext& ctx, WallContacts& W, std::uint32_t begin,
                  std::uint32_t end) {
    const ParticleStore& P = ctx.particles;
    const PairParams* params = ctx.table.data();
    const std::size_t nmat = ctx.table.material_count();
    const int team = omp_get_num_threads(), tid = omp_get_thread_num();
    const std::uint32_t span = end - begin;
    const std::uint32_t kb = begin + static_cast<std::uint32_t>(std::uint64_t{span} * tid / team);
    const std::uint32_t ke =
        begin + static_cast<std::uint32_t>(std::uint64_t{span} * (tid + 1) / team);
    static thread_local WallRows rows;
    rows.clear();
    for (std::uint32_t k = kb; k < ke; ++k) {
        const std::uint32_t p = W.particle[k];
        const Wall& wall = ctx.walls[W.wall[k]];
        const double r = P.radius[p];
        const geometry::FeatureDistance fd = wall.feature_distance(W.feature[k], P.position[p]);
        const double overlap = r - fd.distance;
        const int pair = static_cast<int>(P.material[p] * nmat + wall.material);
        double reach = 0.0;  // the law's range beyond contact (R* = R_i), as wall_batch
        if constexpr (Law::has_range) reach = Law::range(params[pair], r);
        if (!(overlap > -reach)) {
            reset_state_unless<Law>(W, k - W.normal_state_base, k - W.rolling_base, 0.0);
            W.xi[k] = Vec3{};
            W.force[k] = W.torque[k] = Vec3{};
            W.overlap[k] = 0.0;
            continue;
        }
        grist::NormalState state{};
        if constexpr (Law::has_normal_state) state = W.normal_state[k - W.normal_state_base];
        Vec3 rolling{};
        if constexpr (Law::has_rolling_state) rolling = W.rolling_spring[k - W.rolling_base];
        grist::LinearCoefficients lin{};
        if constexpr (Law::normal_law == NormalLaw::LinearSpring) lin = W.lin[k - W.linear_base];
        rows.push(wall_contact_geometry<Law>(P, p, wall, fd.normal, overlap), W.xi[k], state,
                  rolling, lin, k, pair);
    }
    const std::size_t count = rows.pad();
    if (count == 0) return 0.0;
    __m512d ratio8 = _mm512_set1_pd(0.0);
    for (std::size_t m = 0; m < rows.slot.size(); m += 8) {
        const WallBlock<Law> b = wall_block<Law>(ctx, rows, m, count, ratio8);
        for (int L = 0; L < b.valid; ++L) {
            const std::uint32_t k = rows.slot[m + static_cast<std::size_t>(L)];
            W.force[k] = b.force[L];
            W.torque[k] = b.torque[L];
            W.xi[k] = b.xi[L];
            W.overlap[k] = rows.geometry[m + static_cast<std::size_t>(L)].overlap;
            store_state<Law>(
                b.state, L,
                Law::has_normal_state ? &W.normal_state[k - W.normal_state_base] : nullptr,
                Law::has_rolling_state ? &W.rolling_spring[k - W.rolling_base] : nullptr);
        }
    }
    return largest_lane(ratio8);
}

// The particle-mesh groups of mesh_batch: each group's triangle search and
// spring hand-over stay scalar, in group order (mesh_group_contacts); the
// contacts found go into rows with their handed-over springs and state; the
// law runs over them eight at a time; then each group's slots and its force
// and torque sums are written in the scalar order. Orphaned like the loop
// it replaces: chunks of 64 groups shared by the team.
template <class Law>
double mesh_batch(const KernelContext& ctx, MeshContacts& M, std::uint32_t begin,
                  std::uint32_t end) {
    const ParticleStore& P = ctx.particles;
    const PairParams* params = ctx.table.data();
    const std::size_t nmat = ctx.table.material_count();
    static thread_local WallRows rows;
    constexpr std::uint32_t kChunk = 64;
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
            const int pair = static_cast<int>(P.material[p] * nmat + wall.material);
            double query_radius = r;
            if constexpr (Law::has_range) query_radius = r + Law::range(params[pair], r);
            const MeshGroupContacts<Law> found =
                mesh_group_contacts<Law>(M, grp, wall, x, query_radius);
            const int count = found.count;
            const std::size_t s0 = static_cast<std::size_t>(grp) * kMeshSlots;
            const std::size_t ns0 =
                static_cast<std::size_t>(grp - M.normal_state_base) * kMeshSlots;
            const std::size_t rs0 = static_cast<std::size_t>(grp - M.rolling_base) * kMeshSlots;
            grist::LinearCoefficients lin{};
            if constexpr (Law::normal_law == NormalLaw::LinearSpring)
                lin = M.lin[grp - M.linear_base];
            for (int c = 0; c < count; ++c) {
                const std::size_t slot = s0 + static_cast<std::size_t>(c);
                const Vec3& n = found.normal[c];
                const ContactGeometry g =
                    wall_contact_geometry<Law>(P, p, wall, n, r - found.found[c].distance);
                M.normal[slot] = n;
                M.overlap[slot] = g.overlap;
                M.triangle[slot] = found.found[c].triangle;
                M.slot_point[slot] = x + g.lever_i * n;
                rows.push(g, found.xi[c], found.state[c], found.rolling[c], lin,
                          static_cast<std::uint32_t>(slot), pair);
            }
            for (int s = count; s < kMeshSlots; ++s) {
                M.xi[s0 + s] = Vec3{};
                M.overlap[s0 + s] = 0.0;
                if constexpr (Law::has_normal_state) M.normal_state[ns0 + s] = grist::NormalState{};
                if constexpr (Law::has_rolling_state) M.rolling_spring[rs0 + s] = Vec3{};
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
        __m512d ratio8 = _mm512_set1_pd(0.0);
        for (std::size_t m = 0; m < rows.slot.size(); m += 8) {
            const WallBlock<Law> b = wall_block<Law>(ctx, rows, m, count, ratio8);
            for (int L = 0; L < b.valid; ++L) {
                const std::uint32_t slot = rows.slot[m + static_cast<std::size_t>(L)];
                const std::size_t grp = slot / kMeshSlots;
                const std::size_t s = slot % kMeshSlots;
                M.slot_force[slot] = b.force[L];
                M.slot_torque[slot] = b.torque[L];
                M.xi[slot] = b.xi[L];
                store_state<Law>(b.state, L,
                                 Law::has_normal_state
                                     ? &M.normal_state[(grp - M.normal_state_base) * kMeshSlots + s]
                                     : nullptr,
                                 Law::has_rolling_state
                                     ? &M.rolling_spring[(grp - M.rolling_base) * kMeshSlots + s]
                                     : nullptr);
            }
        }
        ratio = std::max(ratio, largest_lane(ratio8));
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

}  // namespace grist::avx512

#undef GRIST_AVX512
#pragma GCC pop_options

namespace grist {

// The entry points of contact_kernels.hpp.
template <class Law>
std::uint32_t law_pass_avx512(const KernelContext& ctx, PairContacts& C, std::uint32_t m_lo,
                              std::uint32_t m_hi, Vec3* force, Vec3* torque, double& ratio) {
    return avx512::law_pass<Law>(ctx, C, m_lo, m_hi, force, torque, ratio);
}
template <class Law>
double wall_batch_avx512(const KernelContext& ctx, WallContacts& W, std::uint32_t begin,
                         std::uint32_t end) {
    return avx512::wall_batch<Law>(ctx, W, begin, end);
}
template <class Law>
double mesh_batch_avx512(const KernelContext& ctx, MeshContacts& M, std::uint32_t begin,
                         std::uint32_t end) {
    return avx512::mesh_batch<Law>(ctx, M, begin, end);
}

// The three AVX-512 passes of one law, as the dispatch calls them.
struct SimdPasses {
    std::uint32_t (*pair)(const KernelContext&, PairContacts&, std::uint32_t, std::uint32_t, Vec3*,
                          Vec3*, double&);
    double (*wall)(const KernelContext&, WallContacts&, std::uint32_t, std::uint32_t);
    double (*mesh)(const KernelContext&, MeshContacts&, std::uint32_t, std::uint32_t);
};
// The passes of the laws k = Share + Shares j of kLawSpecs. Taking their
// addresses in a table with external linkage makes the translation unit
// that defines the table emit them, so each of the kSimdShares
// simd_kernels_laws_*.cpp files compiles a share of however many laws the
// table has: a new law family or rolling model needs no line here.
template <int Share, int Shares, int... J>
constexpr auto simd_passes(std::integer_sequence<int, J...>) {
    return std::array<SimdPasses, sizeof...(J)>{SimdPasses{
        &law_pass_avx512<LawOf<Share + Shares * J>>, &wall_batch_avx512<LawOf<Share + Shares * J>>,
        &mesh_batch_avx512<LawOf<Share + Shares * J>>}...};
}
inline constexpr int kSimdShares = 6;
template <int Share>
constexpr auto simd_passes_of_share() {
    return simd_passes<Share, kSimdShares>(
        std::make_integer_sequence<int, (kLawCount - Share + kSimdShares - 1) / kSimdShares>{});
}

}  // namespace grist

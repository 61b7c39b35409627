// The contact laws, written once for every lane width. Every normal,
// tangential and rolling slot and their composition (ContactLaw::apply) are
// templates over a lane type L: L::Real is one number per contact of a
// block, L::Mask one truth value per contact, L::Vec one vector per contact.
// Width1 (contact_laws.hpp) makes them the scalar laws; Width8
// (simd_kernels.hpp) eight contacts per AVX-512 instruction. Branches that
// depend on a contact's values are lane masks (L::select), so both widths
// perform the same IEEE operations in the same order on each contact: their
// results are the same bits (tests/test_simd_kernels.cpp), by construction
// rather than by a test catching a second copy.
//
// This file has no include guard on purpose: it is included once inside
// namespace grist by contact_laws.hpp (the scalar, generic-x86-64 build) and
// once inside namespace grist::avx512 by simd_kernels.hpp, under
// `#pragma GCC target("avx512f,avx512vl")`, since GCC gives a template the
// instruction set of the place where it is defined. Nothing else may include
// it. Names from namespace grist (PairParams, Vec3, the enums, the scalar
// helpers of contact_laws.hpp) are visible in both.
//
// Sign convention and formulas: ../shared/docs/force-laws.md, sections 1, 6.1
// (Hertz-Mindlin), 6.1.4 (history), 6.1.3 (CDT rolling), 6.2.3 (RVD), 6.2.4
// (EPSD), 6.7 (JKR), 6.8 (linear cohesion), 6.9 (hysteretic spring), 6.11
// (linear), 6.12 (Rocky linear hysteresis), 6.13 (Rocky adhesion), 6.14
// (Rocky elastic-frictional tangential law).

// Geometry and kinematics of one contact (per lane), seen from body i. The
// geometry stage fills it from the bodies' shapes: spheres from their radii
// (sphere_pair_geometry below, wall_contact_geometry), any other shape from
// its own contact point; no law reads a particle radius.
template <class L>
struct ContactGeometryT {
    using Lanes = L;
    using Real = typename L::Real;
    using Vec = typename L::Vec;
    // No default member initializers: at width 8 the zeroing of this block
    // of lanes costs more than the law's arithmetic. The geometry stages set
    // every field the law reads; value-initialize (`ContactGeometry g{};`)
    // for all zeros.
    Vec normal;            // unit, from body i towards j (or the wall)
    Real overlap;          // delta > 0 in contact (< 0: a gap, for laws with a range)
    Vec contact_velocity;  // v_c: velocity of i relative to j at the contact point
    Real r_eff;            // R*, the curvature radius of the normal law
    Real m_eff;            // m*
    // Each body's arm from its centre of mass to the contact point, along
    // the normal: arm_i = lever_i n, arm_j = -lever_j n (walls: lever_j =
    // 0, the wall reaction is summed separately). The torque is then
    // lever (n x F_t) exactly, with no round-off couple from the normal
    // force. A body whose contact point lies off the normal through its
    // centre adds the rest of its arm in OffsetContactGeometryT.
    Real lever_i;
    Real lever_j;
    Real rolling_radius_i;  // CDT's lever R_i of the rolling torque (sphere: its radius)
    Real rolling_radius_j;  // ... of j (0 for walls)
    Real size_i;            // Rocky's particle size L_i (6.12; sphere: its diameter)
    Real size_j;            // ... of j (a wall: L_i)
    Vec spin_i;             // angular velocity used by the rolling torque on i
    Vec spin_j;             // ... on j
    Real rolling_inertia;   // I_r of EPSD (6.2.4); set only for EPSD laws
    Real mass_min;          // min(m_i, m_j) (wall: m_i); set only for Rocky adhesion (6.13)
    // dot(dv_i - dv_j, n) with dv the bodies' opening half kick: the
    // contact velocity is that of the half step t + dt/2, and this term
    // moves its normal part to t + dt, where the dashpot force acts
    // (ParticleStore::half_kick; docs/accuracy.md).
    Real normal_rate_correction;
};

// The geometry of a contact whose point lies off the normal through a
// body's centre (a non-spherical body): each arm is lever n + offset, and
// the law adds offset x F to the torques (ContactLaw::apply). Spheres use
// ContactGeometryT and pay nothing for it.
template <class L>
struct OffsetContactGeometryT : ContactGeometryT<L> {
    typename L::Vec offset_i;  // arm_i - lever_i n
    typename L::Vec offset_j;  // arm_j + lever_j n
};

// Per-contact state beyond the tangential spring, kept only by the laws that
// need it (force-laws.md section 5), zero at contact creation and reset when
// the contact ends (section 5 rule 3). This is its storage, three numbers
// that the contact lists keep, carry and hand over without knowing them;
// the laws read and write it only through their named state below, which
// is where the numbers get their meaning (and the only place).
template <class L>
struct NormalStateT {
    typename L::Real a{}, b{}, c{};
    bool operator==(const NormalStateT&) const = default;
};

// Walton-Braun's contact state (the hysteretic spring, 6.9), named over its storage.
template <class L>
struct WaltonBraunState {
    typename L::Real& residual_overlap;  // delta0, m: where the unloading line meets F = 0
    explicit WaltonBraunState(NormalStateT<L>& s) : residual_overlap(s.a) {}
};
// Rocky's contact state (6.12; the sliding flag with its tangential law,
// 6.14), named over its storage.
template <class L>
struct RockyState {
    typename L::Real& previous_force;    // F_n_prev, N
    typename L::Real& previous_overlap;  // s_prev, m
    typename L::Real& sliding;           // 1 sliding, 0 sticking (false at contact creation)
    explicit RockyState(NormalStateT<L>& s)
        : previous_force(s.a), previous_overlap(s.b), sliding(s.c) {}
};

// What a law returns for one contact.
template <class L>
struct ContactResultT {
    typename L::Vec force_i{};        // total force on i; j (or the wall) receives -force_i
    typename L::Vec torque_i{};       // torque on i about its centre
    typename L::Vec torque_j{};       // torque on j about its centre
    typename L::Real normal_force{};  // F_n (> 0 repulsive), including damping
};

// Per-contact constants of the linear spring (linear_coefficients).
template <class L>
struct LinearCoefficientsT {
    typename L::Real stiffness{};  // k, N/m
    typename L::Real damping{};    // c, N s/m
};

// Normal slots: elastic force, damping coefficients and the tangential
// stiffness that goes with the normal law.
template <class L>
struct NormalStiffnessT {
    typename L::Real elastic_force{};      // F_n_el
    typename L::Real normal_damping{};     // c_n
    typename L::Real tangent_stiffness{};  // S_t or k_t
    typename L::Real tangent_damping{};    // c_t
    typename L::Real repulsive_force{};    // JKR only: 4 E* a^3 / (3 R*) (6.7)
};

// Rocky loading stiffness, force-laws.md 6.12: K_p = E_p L_p, 1/K_nl =
// 1/K_p1 + 1/K_p2, with L the particle size (a boundary: K_b = E_b L_p).
template <class L, class Par>
inline typename L::Real rocky_stiffness(const Par& p, const ContactGeometryT<L>& g) {
    return 1.0 / (param(p, &PairParams::inv_youngs_i) / g.size_i +
                  param(p, &PairParams::inv_youngs_j) / g.size_j);
}

// JKR contact radius (force-laws.md 6.7): a(delta) solves a^2/R* - 2 sqrt(pi
// gamma a/E*) = delta on the stable branch. Newton on u = sqrt(a):
// F(u) = u^4/R* - 2 sqrt(pge) u - delta, a polynomial convex for u > 0, so
// started right of the root it descends onto it monotonically. Start:
// delta >= 0: a = a_H + a_z (R* f(a_H + a_z) = a_z^2 (2x + 1 - sqrt(1 + x))
// >= 0 with x = a_H/a_z); delta < 0: a = a_z, the root at delta = 0,
// a_z^3 = 4 pi gamma R*^2 / E*, from above (cbrt_from_above). A lane stops
// when its step falls below 1e-9 u (quadratic convergence: the error left
// is beneath round-off); the block iterates until every lane has stopped,
// the stopped lanes unchanged. gamma = 0 recovers Hertz.
template <class L>
inline typename L::Real jkr_radius(typename L::Real gamma, typename L::Real e_star,
                                   typename L::Real r_eff, typename L::Real delta) {
    using Real = typename L::Real;
    const Real hertz = L::sqrt(r_eff * L::max(delta, L::splat(0.0)));
    const auto adhesive = L::greater(gamma, L::splat(0.0));
    if (!L::any(adhesive)) return hertz;
    const Real pge = std::numbers::pi * gamma / e_star;
    const Real a_z = L::lanewise(4.0 * pge * r_eff * r_eff, cbrt_from_above);
    const Real two_sqrt_pge = 2.0 * L::sqrt(pge);
    Real u = L::sqrt(hertz + a_z);
    auto active = adhesive;
    for (int it = 0; it < 100 && L::any(active); ++it) {
        const Real u3 = u * u * u;
        const Real f = u3 * u / r_eff - two_sqrt_pge * u - delta;
        const Real df = 4.0 * u3 / r_eff - two_sqrt_pge;
        const Real step = f / df;
        u = L::select(active, u - step, u);
        active = L::both(active, L::greater(step, 1e-9 * u));
    }
    return L::select(adhesive, u * u, hertz);
}

// F_JKR = -4 sqrt(pi gamma E*) a^(3/2) + (4 E* / (3 R*)) a^3 (force-laws.md 6.7).
template <class L>
inline typename L::Real jkr_force_lanes(typename L::Real gamma, typename L::Real e_star,
                                        typename L::Real r_eff, typename L::Real a) {
    return -4.0 * L::sqrt(std::numbers::pi * gamma * e_star) * a * L::sqrt(a) +
           (4.0 * e_star / (3.0 * r_eff)) * a * a * a;
}

template <NormalLaw N>
struct NormalSlot;

// Hertz-Mindlin (no slip), force-laws.md 6.1.1-6.1.2:
// S_n = 2 E* sqrt(R* delta), F_el = (4/3) E* sqrt(R*) delta^(3/2) = (2/3) S_n delta,
// c_n = -2 sqrt(5/6) beta sqrt(S_n m*), S_t = 8 G* sqrt(R* delta), c_t likewise.
template <>
struct NormalSlot<NormalLaw::HertzMindlin> {
    template <class L, class Par>
    static inline NormalStiffnessT<L> eval(const Par& p, const ContactGeometryT<L>& g,
                                           const LinearCoefficientsT<L>&, NormalStateT<L>&) {
        using Real = typename L::Real;
        const Real overlap = g.overlap;
        const Real a = L::sqrt(g.r_eff * overlap);  // Hertz contact radius
        const Real s_n = 2.0 * param(p, &PairParams::e_star) * a;
        const Real s_t = 8.0 * param(p, &PairParams::g_star) * a;
        // c_t = c_n sqrt(S_t / S_n): one square root fewer per contact.
        const Real c_n = param(p, &PairParams::hm_damping) * L::sqrt(s_n * g.m_eff);
        return {(2.0 / 3.0) * s_n * overlap, c_n, s_t,
                c_n * param(p, &PairParams::hm_stiffness_ratio_sqrt)};
    }
    // The contact duration the time step is chosen from (force-laws.md
    // section 4): Hertz's at the impact speed (the LIGGGHTS form).
    template <class G>
    static double contact_time(const PairParams& p, const G& g, double impact_speed) {
        return hertz_contact_time(g.m_eff, g.r_eff, p.e_star, impact_speed);
    }
};

// Linear spring (Cundall-Strack, EDEM form), force-laws.md 6.11:
// F_n = k delta + c delta_dot, k_t = k, c_t = c.
template <>
struct NormalSlot<NormalLaw::LinearSpring> {
    template <class L, class Par>
    static inline NormalStiffnessT<L> eval(const Par&, const ContactGeometryT<L>& g,
                                           const LinearCoefficientsT<L>& lin, NormalStateT<L>&) {
        return {lin.stiffness * g.overlap, lin.damping, lin.stiffness, lin.damping};
    }
    // The damped oscillator's half period at the pair's k (section 4, 6.11).
    template <class G>
    static double contact_time(const PairParams& p, const G& g, double) {
        const auto lin = linear_coefficients(p, g.r_eff, g.m_eff);
        return linear_contact_time(g.m_eff, lin.stiffness, p.restitution);
    }
};

// Hysteretic spring (EDEM, Walton-Braun), force-laws.md 6.9, with the
// residual overlap delta0 in the contact state:
//   K1 = 5 R* min(Y_1, Y_2), K2 = K1 / e^2 (so e = sqrt(K1/K2)),
//   loading   (K1 delta < K2 (delta - delta0)): F = K1 delta, delta0 = delta (1 - K1/K2)
//   unloading / reloading (delta > delta0):     F = K2 (delta - delta0)
//   unloaded, still overlapping:                F = 0, delta0 = delta
// Damping (6.9): c_n = b_n sqrt(4 m* k / (1 + (pi/ln e)^2)) with k = K1 on the
// loading line, K2 on the unloading line, none while F_el = 0.
// Tangential (6.9): k_t = gamma_t K1, c_t = sqrt(4 m* k_t / (1 + (pi/ln e)^2)),
// not scaled by b_n. The Coulomb limit is the shared rule of 6.1.4;
// UNCONFIRMED (section 9 point 8): whether the damping sits inside the
// limit. Choice: kHystereticLimitIncludesDamping (contact_laws.hpp).
template <>
struct NormalSlot<NormalLaw::HystereticSpring> {
    template <class L, class Par>
    static inline NormalStiffnessT<L> eval(const Par& p, const ContactGeometryT<L>& g,
                                           const LinearCoefficientsT<L>&, NormalStateT<L>& state) {
        using Real = typename L::Real;
        const Real delta = g.overlap;
        const Real k2_ratio = param(p, &PairParams::hyst_k2_ratio);
        const Real k1 = param(p, &PairParams::hyst_k1_per_radius) * g.r_eff;
        const Real k2 = k2_ratio * k1;
        Real& delta0 = WaltonBraunState<L>(state).residual_overlap;
        const auto loading = L::less(k1 * delta, k2 * (delta - delta0));
        const auto unloading = L::both(L::negate(loading), L::greater(delta, delta0));
        const Real zero = L::splat(0.0);
        const Real f_el =
            L::select(loading, k1 * delta, L::select(unloading, k2 * (delta - delta0), zero));
        const Real k = L::select(loading, k1, L::select(unloading, k2, zero));
        delta0 =
            L::select(loading, delta * (1.0 - 1.0 / k2_ratio), L::select(unloading, delta0, delta));
        const Real k_t = param(p, &PairParams::hyst_tangential_factor) * k1;
        return {f_el, param(p, &PairParams::hyst_damping) * L::sqrt(g.m_eff * k), k_t,
                param(p, &PairParams::linear_damping) * L::sqrt(g.m_eff * k_t)};
    }
    // The force-active time of 6.9: (pi/2)(sqrt(m*/K1) + sqrt(m*/K2)).
    template <class G>
    static double contact_time(const PairParams& p, const G& g, double) {
        const double k1 = p.hyst_k1_per_radius * g.r_eff;
        return hysteretic_contact_time(g.m_eff, k1, p.hyst_k2_ratio * k1);
    }
};

// Rocky linear (hysteretic) spring, force-laws.md 6.12, incremental, with
// (F_n_prev, s_prev) in the contact state; ds = s - s_prev:
//   ds >= 0: F = min(F_prev + K_load ds, K_nl s)          loading / reloading
//   ds <  0: F = max(F_prev + K_nu ds, lambda K_nl s)     unloading
// K_nu = K_nl / epsilon^2. UNCONFIRMED (section 9 point 2): lambda's value
// (parameter, default 0 so e = epsilon) and K_load = K_nu (default, RockyReload)
// or K_nl. No viscous damping. Tangential: the shared spring of 6.1.4 with
// K_tau = r_K K_nl (6.14, r_K default 1.0 UNCONFIRMED, section 9 point 4), no
// dashpot. With TangentialLaw::RockySliding the spring follows 6.14's
// static/dynamic state machine (ContactLaw::apply).
template <>
struct NormalSlot<NormalLaw::RockyHysteresis> {
    template <class L, class Par>
    static inline NormalStiffnessT<L> eval(const Par& p, const ContactGeometryT<L>& g,
                                           const LinearCoefficientsT<L>&, NormalStateT<L>& state) {
        using Real = typename L::Real;
        const Real k_nl = rocky_stiffness(p, g);
        const Real s = g.overlap;
        const RockyState<L> kept(state);
        Real& f_prev = kept.previous_force;
        Real& s_prev = kept.previous_overlap;
        const Real ds = s - s_prev;
        const Real f = L::select(
            L::greater_equal(ds, L::splat(0.0)),
            L::min(f_prev + param(p, &PairParams::rocky_reload_ratio) * k_nl * ds, k_nl * s),
            L::max(f_prev + param(p, &PairParams::rocky_unload_ratio) * k_nl * ds,
                   param(p, &PairParams::rocky_floor) * k_nl * s));
        f_prev = f;
        s_prev = s;
        return {f, L::splat(0.0), param(p, &PairParams::rocky_tangential_ratio) * k_nl,
                L::splat(0.0)};
    }
    // t_cycle of section 4 / 6.12 (UNCONFIRMED expression, section 9 point 3).
    template <class G>
    static double contact_time(const PairParams& p, const G& g, double) {
        const double k_nl = rocky_stiffness(p, g);
        return hysteretic_contact_time(g.m_eff, k_nl, p.rocky_unload_ratio * k_nl);
    }
};

// JKR (EDEM form), force-laws.md 6.7, through the contact radius a:
//   F_JKR = -4 sqrt(pi gamma E*) a^(3/2) + (4 E* / (3 R*)) a^3
// on approach and separation alike; the force acts for delta > delta_c (a
// gap down to |delta_c|, ContactLaw::range). Normal damping and the
// tangential spring as in 6.1 with delta_+ = max(delta, 0) (6.7: "S_n is
// undefined for delta < 0"): S_t = 8 G* sqrt(R* delta_+).
template <>
struct NormalSlot<NormalLaw::Jkr> {
    template <class L, class Par>
    static inline NormalStiffnessT<L> eval(const Par& p, const ContactGeometryT<L>& g,
                                           const LinearCoefficientsT<L>&, NormalStateT<L>&) {
        using Real = typename L::Real;
        const Real gamma = param(p, &PairParams::surface_energy);
        const Real e_star = param(p, &PairParams::e_star);
        const Real a = jkr_radius<L>(gamma, e_star, g.r_eff, g.overlap);
        const Real a_h = L::sqrt(g.r_eff * L::max(g.overlap, L::splat(0.0)));
        const Real c_n = param(p, &PairParams::hm_damping) * L::sqrt(2.0 * e_star * a_h * g.m_eff);
        const Real repulsive = (4.0 * e_star / (3.0 * g.r_eff)) * a * a * a;
        return {jkr_force_lanes<L>(gamma, e_star, g.r_eff, a), c_n,
                8.0 * param(p, &PairParams::g_star) * a_h,
                c_n * param(p, &PairParams::hm_stiffness_ratio_sqrt), repulsive};
    }
    // Hertz-Mindlin's contact time (section 4): JKR's attraction only
    // lengthens the contact.
    template <class G>
    static double contact_time(const PairParams& p, const G& g, double impact_speed) {
        return NormalSlot<NormalLaw::HertzMindlin>::contact_time(p, g, impact_speed);
    }
};

// unit(omega) guarded against a resting body (threshold 1e-12 rad/s).
template <class L>
inline typename L::Vec unit_above(const typename L::Vec& w) {
    const typename L::Real w2 = dot(w, w);
    return L::select(L::greater(w2, L::splat(1e-24)), (1.0 / L::sqrt(w2)) * w, typename L::Vec{});
}

// Rotates a stored tangent-plane vector onto the plane of normal n, keeping
// its length (force-laws.md 6.1.4 step 1), for the rolling spring of EPSD
// (6.2.4: "rotate M_k into the tangent plane every step like xi").
template <class L>
inline void rotate_onto_plane(typename L::Vec& v, const typename L::Vec& n) {
    using Real = typename L::Real;
    const Real vn = dot(v, n);
    const auto off = L::not_equal(vn, L::splat(0.0));
    if (!L::any(off)) return;
    const Real old2 = dot(v, v);
    const typename L::Vec in_plane = v - vn * n;
    const Real new2 = dot(in_plane, in_plane);
    const auto rescale = L::both(off, L::greater(new2, L::splat(0.0)));
    v = L::select(off, in_plane, v);
    v = L::select(rescale, L::sqrt(old2 / new2) * v, v);
}

template <NormalLaw N, RollingLaw R, bool Cohesive = false,
          TangentialLaw T = TangentialLaw::Mindlin, bool Adhesive = false>
struct ContactLaw {
    static constexpr NormalLaw normal_law = N;
    static constexpr RollingLaw rolling_law = R;
    static constexpr TangentialLaw tangential_law = T;
    static constexpr bool cohesive = Cohesive;
    static constexpr bool adhesive =
        Adhesive;  // Rocky adhesion (6.13), with the Rocky normal law only
    static_assert(!Adhesive || N == NormalLaw::RockyHysteresis);
    static_assert(T == TangentialLaw::Mindlin || N == NormalLaw::RockyHysteresis);
    static constexpr bool has_normal_state =
        N == NormalLaw::HystereticSpring || N == NormalLaw::RockyHysteresis;
    // How many of the three NormalState numbers the law keeps (its named
    // state: WaltonBraunState 1, RockyState 2, with Rocky's tangential law
    // 3): the kernels load and store only those.
    static constexpr int state_fields = N == NormalLaw::HystereticSpring   ? 1
                                        : N != NormalLaw::RockyHysteresis  ? 0
                                        : T == TangentialLaw::RockySliding ? 3
                                                                           : 2;
    static constexpr bool has_rolling_state = R == RollingLaw::Epsd;
    // Laws that act beyond contact (a gap up to range()): JKR down to
    // delta_c (6.7), Rocky adhesion within delta_adh (6.13). The kernels test
    // `distance < R_i + R_j + range` for these batches only, and the
    // neighbour lists add the largest range to the skin (System::rebuild).
    static constexpr bool has_range = N == NormalLaw::Jkr || Adhesive;
    static inline double range([[maybe_unused]] const PairParams& p,
                               [[maybe_unused]] double r_eff) {
        if constexpr (N == NormalLaw::Jkr)
            return -jkr_cutoff_overlap(p.surface_energy, p.e_star, r_eff);
        else if constexpr (Adhesive)
            return p.adhesion_distance;
        else
            return 0.0;
    }

    // Updates the tangential displacement `xi` (stored from i's side), the
    // law's normal state and the EPSD rolling spring `rolling_spring` (both
    // untouched by laws without them) and returns the contact's force and
    // torques (r x F with the geometry's arms, plus the rolling torques).
    // Audit = true (energy audit only, width 1) also fills *audit with the
    // contact's energy terms of this step (energy_audit.hpp); the force is
    // the same.
    template <bool Audit = false, class G, class Par, class L = typename G::Lanes>
    static inline ContactResultT<L> apply(const Par& p, const G& g, typename L::Real dt,
                                          const LinearCoefficientsT<L>& lin, typename L::Vec& xi,
                                          NormalStateT<L>& state, typename L::Vec& rolling_spring,
                                          [[maybe_unused]] ContactAudit* audit = nullptr) {
        static_assert(!Audit || L::width == 1, "the energy audit runs at width 1");
        using Real = typename L::Real;
        using Vec = typename L::Vec;
        using Mask = typename L::Mask;
        const Real zero = L::splat(0.0);
        const Vec& n = g.normal;
        NormalStiffnessT<L> s;
        if constexpr (Adhesive) {
            // Rocky adhesion acts at a gap (s_n > -delta_adh): there the
            // elastic-plastic force is zero and its state starts afresh.
            const Mask touching = L::greater(g.overlap, zero);
            NormalStateT<L> evaluated = state;
            const NormalStiffnessT<L> in_contact = NormalSlot<N>::eval(p, g, lin, evaluated);
            const RockyState<L> kept(state), fresh(evaluated);
            kept.previous_force = L::select(touching, fresh.previous_force, zero);
            kept.previous_overlap = L::select(touching, fresh.previous_overlap, zero);
            s.elastic_force = L::select(touching, in_contact.elastic_force, zero);
            s.normal_damping = L::select(touching, in_contact.normal_damping, zero);
            s.tangent_stiffness =
                L::select(touching, in_contact.tangent_stiffness,
                          param(p, &PairParams::rocky_tangential_ratio) * rocky_stiffness(p, g));
            s.tangent_damping = L::select(touching, in_contact.tangent_damping, zero);
        } else {
            s = NormalSlot<N>::eval(p, g, lin, state);
        }
        const Real overlap_rate = dot(g.contact_velocity, n);
        // The dashpot acts on the overlap rate at the force's time t + dt
        // (predicted from the half step); the tangential spring advances with
        // the half-step velocity, the midpoint of the step.
        const Real f_n =
            s.elastic_force + s.normal_damping * (overlap_rate + g.normal_rate_correction);
        const Vec v_t = g.contact_velocity - overlap_rate * n;

        // force-laws.md 6.1.4 step 1: rotate the stored spring into the current
        // tangent plane and restore its length (frame indifference, as LAMMPS).
        {
            const Real xi_n = dot(xi, n);
            const Mask off_plane = L::not_equal(xi_n, zero);
            if (L::any(off_plane)) {
                const Vec in_plane = xi - xi_n * n;
                const Real new2 = dot(in_plane, in_plane);
                const Mask rescale = L::both(off_plane, L::greater(new2, zero));
                // |xi_old|/|xi_new| = sqrt(1 + q), q = xi_n^2/|xi_new|^2; the plane
                // turns little per step, so q is tiny and a 3-term series is exact
                // to round-off (error < q^3/16 < 1e-16 for q < 1e-5).
                const Real q = xi_n * xi_n / new2;
                const Mask series = L::less(q, L::splat(1e-5));
                Real factor = 1.0 + q * (0.5 - 0.125 * q);
                if (L::any(L::both(rescale, L::negate(series))))
                    factor = L::select(series, factor, L::sqrt(1.0 + q));
                xi = L::select(off_plane, in_plane, xi);
                xi = L::select(rescale, factor * xi, xi);
            }
        }
        [[maybe_unused]] Vec xi_old;  // the rotated spring before the advance (audit)
        if constexpr (Audit) xi_old = xi;
        // steps 2-4: advance, trial force, Coulomb limit on spring + damping.
        if constexpr (N == NormalLaw::Jkr) {
            // No tangential spring at a gap (S_t = 0 there, 6.7 with delta_+).
            xi = L::select(L::greater(g.overlap, zero), xi + dt * v_t, Vec{});
        } else {
            xi = xi + dt * v_t;
        }
        // Rocky adhesion (6.13): F_a = -(f_a g min(m_i, m_j) + k_a K_nl (s_n + delta_adh));
        // constant model: k_a = 0, linear model: f_a = 0 (pair constants).
        [[maybe_unused]] Real f_adhesion = zero;
        if constexpr (Adhesive)
            f_adhesion = -(param(p, &PairParams::adhesion_force_per_mass) * g.mass_min +
                           param(p, &PairParams::adhesion_linear) * rocky_stiffness(p, g) *
                               (g.overlap + param(p, &PairParams::adhesion_distance)));
        // With cohesion the limit uses the non-cohesive normal force (6.8,
        // section 7); JKR the repulsive part 4 E* a^3/(3 R*) (6.7).
        Real f_ref = f_n;
        if constexpr (N == NormalLaw::Jkr) f_ref = s.repulsive_force;
        if constexpr (Adhesive && !kRockyAdhesionLimitRepulsive) f_ref = f_n + f_adhesion;
        const Real f_limit = param(p, &PairParams::friction) * L::positive_part(f_ref);
        [[maybe_unused]] Vec xi_trial;  // the spring before the Coulomb limit (audit)
        if constexpr (Audit) xi_trial = xi;
        [[maybe_unused]] Mask capped{};  // the limit cut the force (sliding): audit
        Vec f_t;
        if constexpr (T == TangentialLaw::RockySliding) {
            // Rocky elastic-frictional law, force-laws.md 6.14: trial F* = P(F_prev) - K_tau ds
            // (= -K_tau xi after the rotation and advance above, K_tau = r_K K_nl constant);
            //   sticking: |F*| <= mu_s F_n -> F = F*, else sliding, F = mu_d F_n unit(F*);
            //   sliding:  |F*| <  mu_d F_n -> sticking, F = F*, else F = mu_d F_n unit(F*).
            // F_n = the normal force of the limit above (no dashpot in Rocky's law).
            // P(): the shared rotation of step 1 above, which keeps the length
            // (section 7 "History rotation"), not a bare projection; the two
            // differ by O(turn^2) per step. The stored spring is made
            // consistent with the capped force.
            f_t = (-s.tangent_stiffness) * xi;
            const Real f_dyn = param(p, &PairParams::dynamic_friction) * L::positive_part(f_ref);
            Real& sliding = RockyState<L>(state).sliding;
            const Real ft2 = dot(f_t, f_t);
            const Mask cap =
                L::select_mask(L::equal(sliding, zero), L::greater(ft2, f_limit * f_limit),
                               L::negate(L::less(ft2, f_dyn * f_dyn)));
            sliding = L::select(cap, L::splat(1.0), zero);
            capped = cap;
            if (L::any(cap)) {
                const Vec limited =
                    L::select(L::greater(ft2, zero), f_dyn / L::sqrt(ft2), zero) * f_t;
                f_t = L::select(cap, limited, f_t);
                xi = L::select(cap, (-1.0 / s.tangent_stiffness) * f_t, xi);
            }
        } else if constexpr (N == NormalLaw::HystereticSpring && !kHystereticLimitIncludesDamping) {
            // The other reading of 6.9: F_t = min(k_t xi, mu F_n) - c_t v_t.
            Vec f_s = (-s.tangent_stiffness) * xi;
            const Real fs2 = dot(f_s, f_s);
            const Mask cap = L::greater(fs2, f_limit * f_limit);
            capped = cap;
            if (L::any(cap)) {
                f_s = L::select(cap, (f_limit / L::sqrt(fs2)) * f_s, f_s);
                xi = L::select(cap, (-1.0 / s.tangent_stiffness) * f_s, xi);
            }
            f_t = f_s - s.tangent_damping * v_t;
        } else {
            // 6.1.4 steps 3-4, the Coulomb limit on spring + dashpot (section 7:
            // |F_t| <= mu F_n always holds), with this rule for the spring when
            // the limit cuts the force: the spring keeps its direction and is
            // shortened, if longer, to the length mu F_n / S_t that the capped
            // force can hold; it is never lengthened or turned.
            // Why not 6.1.4's printed reset xi = -(F_t + c_t v_t)/S_t (LAMMPS'
            // rule): where the dashpot alone exceeds the limit (a damped
            // contact's first steps, F_n ~ c_n v_n and c_t = c_n sqrt(S_t/S_n):
            // whenever |v_t| / v_n > mu sqrt(S_n/S_t)) it stores the dashpot's
            // excess in the spring pointing along the slip, and
            // S_t ~ sqrt(delta) grows faster than c_t ~ delta^(1/4),
            // so the next steps' force pointed along the slip at mu F_n:
            // friction did positive work on the slip (8.5's sphere, e = 0.5,
            // mu = 0.3, 70 degrees: 18 of 219 contact steps at t_c/200, 37 of
            // 438 at t_c/400; rebound spin 13 % below the Coulomb impulse
            // value at both, so not a step error; tests/test_friction_cap.cpp).
            // Nor xi = -F_t/S_t: it sets the spring to mu F_n / S_t even where
            // the slip so far was shorter, an elastic energy no work put in.
            // This rule stores at most the trial displacement, so the spring
            // gains no energy at the cap (the friction term is >= 0); while
            // the slip keeps its direction the spring, and so the trial and
            // capped force, oppose it; sticking steps (no cap) stay elastic;
            // in steady sliding the spring holds mu F_n, so the force stays
            // continuous when the slip stops. (A spring loaded before a slip
            // reversal can still return its stored energy: the total form's
            // path dependence, 6.1.2.) The hysteretic variant above (dashpot
            // outside the limit) and Rocky's law (no dashpot) shorten the
            // spring along itself too: the same rule.
            // LIGGGHTS (tangential_model_history.h) compares the spring alone,
            // k_t |xi|, with mu |F_n|, then scales the spring by the same rule as
            // here and drops the dashpot while sliding, otherwise adds it (the
            // total may then exceed mu F_n); LAMMPS (granular tangential
            // linear_history and mindlin) limits spring + dashpot and resets
            // the spring to -(F_capped + damp v_t)/k, the printed 6.1.4 rule.
            f_t = (-s.tangent_stiffness) * xi - s.tangent_damping * v_t;
            const Real ft2 = dot(f_t, f_t);
            const Mask cap = L::greater(ft2, f_limit * f_limit);
            capped = cap;
            if (L::any(cap)) {
                f_t = L::select(cap, (f_limit / L::sqrt(ft2)) * f_t, f_t);
                // |xi| > mu F_n / S_t without a division; the spring then
                // scaled by mu F_n / (S_t |xi|).
                const Real xi2 = dot(xi, xi);
                const Real s_t = s.tangent_stiffness;
                const Mask shorten = L::both(cap, L::greater(s_t * s_t * xi2, f_limit * f_limit));
                if (L::any(shorten))
                    xi = L::select(shorten, (f_limit / (s_t * L::sqrt(xi2))) * xi, xi);
            }
        }

        // Linear cohesion, force-laws.md 6.8 (V2 area): F_n = F_n_HM - k A,
        // A = pi R* delta. UNCONFIRMED area definition (section 9 point 7); V2
        // is the recommended, symmetric form.
        Real f_total = f_n;
        if constexpr (Cohesive)
            f_total = f_n - param(p, &PairParams::cohesion_energy_density) * std::numbers::pi *
                                g.r_eff * g.overlap;
        if constexpr (Adhesive) f_total = f_n + f_adhesion;

        ContactResultT<L> r;
        r.force_i = f_t - f_total * n;
        r.normal_force = f_total;
        // Torques about each centre, r x F with the arms to the contact point
        // (j receives -force_i): the normal parts of the arms turn only the
        // tangential force, lever (n x F_t); the offsets the whole force.
        const Vec n_x_ft = cross(n, f_t);
        r.torque_i = g.lever_i * n_x_ft;
        r.torque_j = g.lever_j * n_x_ft;
        if constexpr (requires { g.offset_i; }) {
            r.torque_i = r.torque_i + cross(g.offset_i, r.force_i);
            r.torque_j = r.torque_j + cross(r.force_i, g.offset_j);
        }
        // Every rolling model uses the elastic normal force clipped at zero
        // (section 7, "F_n used by rolling friction"), except EPSD's limit (6.2.4);
        // JKR its repulsive part, as its friction limit (6.7, section 7).
        [[maybe_unused]] Real f_el = s.elastic_force;
        if constexpr (N == NormalLaw::Jkr) f_el = s.repulsive_force;
        if constexpr (R == RollingLaw::Cdt) {
            // CDT, EDEM standard (force-laws.md 6.1.3, 6.2.1): tau = -mu_r F_n R unit(omega),
            // R the geometry's rolling radius.
            const Real f_roll = param(p, &PairParams::rolling_friction) * L::positive_part(f_el);
            const Vec roll_i = (f_roll * g.rolling_radius_i) * unit_above<L>(g.spin_i);
            const Vec roll_j = (f_roll * g.rolling_radius_j) * unit_above<L>(g.spin_j);
            r.torque_i = r.torque_i - roll_i;
            r.torque_j = r.torque_j - roll_j;
            if constexpr (Audit)
                audit->rolling = dt * (dot(roll_i, g.spin_i) + dot(roll_j, g.spin_j));
        } else if constexpr (R == RollingLaw::Rvd) {
            // RVD, force-laws.md 6.2.3: tau_i = -mu_r F_n R* unit_omega_rel with
            // unit_omega_rel = cross(n, v_t)/|v_t|, v_t = (1/2) cross(omega_rel, r_ij)
            // (wall: R_i cross(omega_i, n)); cross(n, cross(w, n)) = w - dot(w, n) n,
            // so it is the unit rolling (non-twisting) part of omega_rel.
            // omega_rel = omega_i - rvd_sign omega_j, tau_j = -rvd_sign tau_i:
            // +1 the recommended relative form, -1 EDEM's printed
            // "omega_i + omega_j, tau_j = tau_i" (UNCONFIRMED, section 9 point 5).
            const Real sign = param(p, &PairParams::rvd_sign);
            const Vec w = g.spin_i - sign * g.spin_j;
            const Vec w_roll = w - dot(w, n) * n;
            const Real f_roll = param(p, &PairParams::rolling_friction) * L::positive_part(f_el);
            const Vec m = (f_roll * g.r_eff) * unit_above<L>(w_roll);
            r.torque_i = r.torque_i - m;
            r.torque_j = r.torque_j + sign * m;
            if constexpr (Audit) audit->rolling = dt * dot(m, w);
        } else if constexpr (R == RollingLaw::LiggghtsCdt) {
            // CDT as LIGGGHTS' `rolling_friction cdt`, force-laws.md 6.2.2:
            //   omega_r = omega_i - omega_j (wall: omega_i relative to the wall)
            //   M = mu_r F_el R* unit(omega_r), then M -= dot(M, n) n (the twisting
            //   part removed, no renormalisation); tau_i -= M, tau_j += M.
            // F_el the elastic normal force clipped at zero (JKR: its repulsive
            // part), as CDT (section 7); a wall's R* is R_i.
            const Vec w = g.spin_i - g.spin_j;
            const Real f_roll = param(p, &PairParams::rolling_friction) * L::positive_part(f_el);
            const Vec m_full = (f_roll * g.r_eff) * unit_above<L>(w);
            const Vec m = m_full - dot(m_full, n) * n;
            r.torque_i = r.torque_i - m;
            r.torque_j = r.torque_j + m;
            if constexpr (Audit) audit->rolling = dt * dot(m, w);
        } else if constexpr (R == RollingLaw::Epsd) {
            // EPSD, force-laws.md 6.2.4 (Ai et al. 2011 type C):
            //   omega_rt = (omega_i - omega_j) - dot(., n) n
            //   k_r = 2.25 k_n mu_r^2 R*^2, k_n = F_el / delta (Hertz: (4/3) E* sqrt(R* delta))
            //   M_k += k_r omega_rt dt (rotated onto the tangent plane first)
            //   |M_k| > mu_r R* |F_n|: M_k scaled back, M_d = 0; else M_d = eta_r 2 sqrt(I_r k_r)
            //   omega_rt tau_i -= M_k + M_d, tau_j += M_k + M_d
            // eta_r default 0.3 UNCONFIRMED (section 9 point 12).
            const Vec w = g.spin_i - g.spin_j;
            const Vec w_rt = w - dot(w, n) * n;
            Real k_n = s.elastic_force / g.overlap;
            const Real mr = param(p, &PairParams::rolling_friction) * g.r_eff;
            Real m_max = mr * L::abs(f_total);
            if constexpr (has_range) {
                // Laws acting at a gap (JKR, Rocky adhesion): the spring and its
                // limit use the repulsive (JKR) or elastic part clipped at zero, as
                // CDT does (section 7), so no rolling spring acts across a gap and
                // the attraction does not weaken the limit.
                const Real f_el_plus = L::positive_part(f_el);
                k_n = L::select(L::greater(g.overlap, zero), f_el_plus / g.overlap, zero);
                m_max = mr * f_el_plus;
            }
            const Real k_r = 2.25 * k_n * mr * mr;
            rotate_onto_plane<L>(rolling_spring, n);
            [[maybe_unused]] const Vec m_old = rolling_spring;  // audit
            rolling_spring = rolling_spring + (k_r * dt) * w_rt;
            const Real mk2 = dot(rolling_spring, rolling_spring);
            const Mask rolling_capped = L::greater(mk2, m_max * m_max);
            rolling_spring =
                L::select(rolling_capped, (m_max / L::sqrt(mk2)) * rolling_spring, rolling_spring);
            const Vec m_d = L::select(
                rolling_capped, Vec{},
                (param(p, &PairParams::rolling_damping) * 2.0 * L::sqrt(g.rolling_inertia * k_r)) *
                    w_rt);
            const Vec m = rolling_spring + m_d;
            r.torque_i = r.torque_i - m;
            r.torque_j = r.torque_j + m;
            if constexpr (Audit) {
                // The spring holds |M_k|^2 / (2 k_r). The dashpot's work, and
                // when the limit caps the spring (as Coulomb's, 6.1.4) the
                // spring's work M_k . w dt beyond its energy change at this k_r.
                const double inv_k = k_r > 0.0 ? 1.0 / k_r : 0.0;
                const double change = 0.5 * inv_k * (norm2(rolling_spring) - norm2(m_old));
                audit->rolling = dt * dot(m_d, w_rt) +
                                 (rolling_capped ? dt * dot(rolling_spring, w_rt) - change : 0.0);
                audit->spring = 0.5 * inv_k * norm2(rolling_spring);
                audit->spring_change = change;
            }
        }
        if constexpr (Audit) {
            // Energy terms of this step (docs/architecture.md, "Energy audit").
            // The force computed now acts around t + dt: its power is taken
            // with the velocities the dashpot uses (normal: predicted to
            // t + dt; tangential: the half step).
            const double rate = overlap_rate + g.normal_rate_correction;
            // Sliding (6.1.4 step 4, 6.14: the limit cut the force): the
            // tangential force's work on the step's displacement xi_trial -
            // xi_old beyond the spring energy's change is friction; with the
            // dashpot inside the limit it has no separate share then. (The
            // spring may keep its trial length when the dashpot made the
            // cut, so the flag, not a changed xi, marks sliding.)
            constexpr bool damping_outside_limit =
                N == NormalLaw::HystereticSpring && !kHystereticLimitIncludesDamping;
            const bool sliding = capped;
            const Vec3 f_slide = damping_outside_limit ? -s.tangent_stiffness * xi : f_t;
            const double tangential_damping =
                sliding && !damping_outside_limit ? 0.0 : s.tangent_damping * norm2(v_t);
            audit->damping = dt * (s.normal_damping * rate * rate + tangential_damping);
            // The spring's energy change at this step's stiffness; what it
            // loses as the stiffness changes or the contact ends is
            // EnergyAudit::spring_loss.
            const double change = 0.5 * s.tangent_stiffness * (norm2(xi) - norm2(xi_old));
            audit->friction = sliding ? -dot(f_slide, xi_trial - xi_old) - change : 0.0;
            audit->spring += 0.5 * s.tangent_stiffness * norm2(xi);
            audit->spring_change += change;
            double recoverable = 0.0;
            audit->stored += audit->spring + normal_stored_energy(p, g, s, recoverable);
            audit->recoverable = recoverable;
            if constexpr (has_normal_state) audit->plastic_work = dt * s.elastic_force * rate;
            if constexpr (Adhesive) {
                // 6.13: the adhesive force's potential from the gap delta_adh where it starts.
                const double reach = g.overlap + p.adhesion_distance;
                const double k_nl = rocky_stiffness(p, g);
                audit->stored -= p.adhesion_force_per_mass * g.mass_min * reach +
                                 0.5 * p.adhesion_linear * k_nl * reach * reach;
            }
        }
        return r;
    }

    // For laws without extra state (and tests): no normal or rolling state.
    template <class G, class Par, class L = typename G::Lanes>
    static inline ContactResultT<L> apply(const Par& p, const G& g, typename L::Real dt,
                                          const LinearCoefficientsT<L>& lin, typename L::Vec& xi) {
        NormalStateT<L> state;
        typename L::Vec rolling_spring{};
        return apply(p, g, dt, lin, xi, state, rolling_spring);
    }

    // Elastic energy held by the normal law now (energy audit, width 1). Hertz 6.1.1:
    // 8/15 E* sqrt(R*) delta^(5/2) = (2/5) F_el delta; linear 6.11: k delta^2 / 2;
    // JKR 6.7: jkr_stored_energy; linear cohesion 6.8: -k pi R* delta^2 / 2;
    // Walton-Braun 6.9 and Rocky 6.12: the recoverable F^2 / (2 K_unload)
    // (K2, K_nu: the unloading line; with Rocky's floor lambda > 0 an
    // approximation, the unloading line ends on the floor), also returned in
    // `recoverable`.
    template <class L>
    static inline double normal_stored_energy(const PairParams& p, const ContactGeometryT<L>& g,
                                              const NormalStiffnessT<L>& s, double& recoverable) {
        double e = 0.0;
        if constexpr (N == NormalLaw::HertzMindlin) {
            e = 0.4 * s.elastic_force * g.overlap;
        } else if constexpr (N == NormalLaw::LinearSpring) {
            e = 0.5 * s.elastic_force * g.overlap;
        } else if constexpr (N == NormalLaw::Jkr) {
            e = jkr_stored_energy(p.surface_energy, p.e_star, g.r_eff, g.overlap);
        } else if constexpr (N == NormalLaw::HystereticSpring) {
            const double k2 = p.hyst_k2_ratio * p.hyst_k1_per_radius * g.r_eff;
            recoverable = k2 > 0.0 ? 0.5 * s.elastic_force * s.elastic_force / k2 : 0.0;
            e = recoverable;
        } else if constexpr (N == NormalLaw::RockyHysteresis) {
            const double k_nu = p.rocky_unload_ratio * rocky_stiffness(p, g);
            recoverable = k_nu > 0.0 ? 0.5 * s.elastic_force * s.elastic_force / k_nu : 0.0;
            e = recoverable;
        }
        if constexpr (Cohesive)
            e -= 0.5 * p.cohesion_energy_density * std::numbers::pi * g.r_eff * g.overlap *
                 g.overlap;
        return e;
    }
};

// A sphere's arm along the normal to the contact point, the middle of the
// overlap: R - delta/2 (the one rule for every contact kind of a sphere).
template <class Real>
inline Real sphere_lever(Real radius, Real overlap) {
    return radius - 0.5 * overlap;
}

// What a pair of spheres of radii r_i, r_j hands the law beside the normal
// and overlap (already set): the arms to the middle of the overlap, the
// rolling radii and Rocky's sizes (the diameters).
template <class L>
inline void sphere_pair_extents(ContactGeometryT<L>& g, typename L::Real r_i,
                                typename L::Real r_j) {
    g.lever_i = sphere_lever(r_i, g.overlap);
    g.lever_j = sphere_lever(r_j, g.overlap);
    g.rolling_radius_i = r_i;
    g.rolling_radius_j = r_j;
    g.size_i = 2.0 * r_i;
    g.size_j = 2.0 * r_j;
}

// The geometry of two spheres in lanes (centres x, velocities v, spins w,
// opening half kicks hk, radii r, masses m): normal from the centre of i
// towards j, overlap r_i + r_j - |x_j - x_i|, each arm from a centre to the
// middle of the overlap (r - delta/2 along the normal), R* and m* harmonic;
// coincident centres take the normal (1, 0, 0). The fields a law does not
// read (Law's flags) are left zero.
template <class L, class Law>
inline ContactGeometryT<L> sphere_pair_geometry(
    const typename L::Vec& x_i, const typename L::Vec& x_j, const typename L::Vec& v_i,
    const typename L::Vec& v_j, const typename L::Vec& w_i, const typename L::Vec& w_j,
    const typename L::Vec& hk_i, const typename L::Vec& hk_j, typename L::Real r_i,
    typename L::Real r_j, typename L::Real m_i, typename L::Real m_j) {
    using Real = typename L::Real;
    using Vec = typename L::Vec;
    ContactGeometryT<L> g;
    const Vec d = x_j - x_i;
    const Real rsum = r_i + r_j;
    const Real dist = L::sqrt(dot(d, d));
    const Vec x_axis{L::splat(1.0), L::splat(0.0), L::splat(0.0)};
    g.normal = L::select(L::greater(dist, L::splat(0.0)), (1.0 / dist) * d, x_axis);
    const Vec& n = g.normal;
    g.overlap = rsum - dist;
    sphere_pair_extents(g, r_i, r_j);
    // v_c = (v_i + w_i x r_ic) - (v_j + w_j x r_jc), r_ic = lever_i n, r_jc = -lever_j n
    g.contact_velocity = (v_i + g.lever_i * cross(w_i, n)) - (v_j - g.lever_j * cross(w_j, n));
    g.normal_rate_correction = dot(hk_i - hk_j, n);
    g.r_eff = r_i * r_j / rsum;
    g.m_eff = m_i * m_j / (m_i + m_j);
    g.spin_i = w_i;
    g.spin_j = w_j;
    if constexpr (Law::has_rolling_state) {
        // EPSD rolling inertia, force-laws.md 6.2.4: I_r = 1.4 (m_i R_i^2)(m_j R_j^2) /
        // (m_i R_i^2 + m_j R_j^2).
        const Real a = m_i * r_i * r_i, b = m_j * r_j * r_j;
        g.rolling_inertia = 1.4 * a * b / (a + b);
    }
    if constexpr (Law::adhesive) g.mass_min = L::min(m_i, m_j);
    return g;
}

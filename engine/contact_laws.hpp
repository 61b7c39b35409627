// The contact laws, composed from slots (normal + its tangential stiffness,
// Coulomb-limited tangential history, rolling) as inline templates. A law is
// chosen per material pair at set-up; the loops in contact_kernels.hpp call
// `ContactLaw<...>::apply` for a whole batch of contacts sharing one law, so
// an unused slot costs nothing. The same law serves particle pairs and
// particle-wall contacts (as LAMMPS' GranularModel does), only the geometry
// stage differs.
//
// Sign convention and every formula: ../shared/docs/force-laws.md, sections 1,
// 6.1 (Hertz-Mindlin), 6.1.4 (history), 6.1.3 (CDT rolling), 6.2.3 (RVD),
// 6.2.4 (EPSD), 6.7 (JKR), 6.8 (linear cohesion), 6.9 (hysteretic spring),
// 6.11 (linear), 6.12 (Rocky linear hysteresis), 6.13 (Rocky adhesion),
// 6.14 (Rocky elastic-frictional tangential law).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>

#include "energy_audit.hpp"
#include "materials.hpp"
#include "vec3.hpp"

namespace grist {

// Geometry and kinematics of one contact, seen from particle i.
struct ContactGeometry {
    Vec3 normal;                   // unit, from the centre of i towards j (or the wall)
    double overlap;                // delta > 0
    Vec3 contact_velocity;         // v_c: velocity of i relative to j at the contact point
    double r_eff;                  // R*
    double m_eff;                  // m*
    double lever_i;                // |r_ic| = R_i - delta/2
    double lever_j;                // |r_jc| (0 for walls: the wall reaction is summed separately)
    double radius_i;               // R_i (CDT lever)
    double radius_j;               // R_j
    Vec3 spin_i;                   // angular velocity used by the CDT torque on i
    Vec3 spin_j;                   // ... on j
    double rolling_inertia = 0.0;  // I_r of EPSD (force-laws.md 6.2.4); set only for EPSD laws
    double mass_min = 0.0;         // min(m_i, m_j) (wall: m_i); set only for Rocky adhesion (6.13)
    // dot(dv_i - dv_j, n) with dv the particles' opening half kick: the
    // contact velocity is that of the half step t + dt/2, and this term
    // moves its normal part to t + dt, where the dashpot force acts
    // (ParticleStore::half_kick; docs/accuracy.md).
    double normal_rate_correction = 0.0;
};

// Per-contact state beyond the tangential spring, kept only by the laws that
// need it (force-laws.md section 5), zero at contact creation and reset when
// the contact ends (section 5 rule 3; 6.9: "once separated the contact is
// deleted"). Walton-Braun (6.9): a = residual overlap delta0. Rocky (6.12):
// a = previous normal force F_n_prev, b = previous overlap s_prev; Rocky
// tangential (6.14): c = the sliding flag (1 sliding, 0 sticking; false at
// contact creation). The previous tangential force F_tau_prev of 6.14 is
// -K_tau xi with the constant K_tau, so it lives in xi.
struct NormalState {
    double a = 0.0;
    double b = 0.0;
    double c = 0.0;
    bool operator==(const NormalState&) const = default;
};

// What a law returns for one contact.
struct ContactResult {
    Vec3 force_i;         // total force on i; j (or the wall) receives -force_i
    Vec3 torque_i;        // torque on i about its centre
    Vec3 torque_j;        // torque on j about its centre
    double normal_force;  // F_n (> 0 repulsive), including damping
};

// Per-contact constants of the linear spring, fixed for a pair of particles
// (they depend on R* and m*), computed once when the contact enters the
// neighbour list instead of every step (one pow() per new pair).
struct LinearCoefficients {
    double stiffness = 0.0;  // k, N/m
    double damping = 0.0;    // c, N s/m
};

// EDEM linear-spring stiffness from a characteristic velocity V:
// k = (16/15) sqrt(R*) E* (15 m* V^2 / (16 sqrt(R*) E*))^(1/5)  (force-laws.md 6.11)
// and damping c = 2 |beta| sqrt(m* k)  (= sqrt(4 m* k / (1 + (pi/ln e)^2))).
inline LinearCoefficients linear_coefficients(const PairParams& p, double r_eff, double m_eff) {
    const double sr = std::sqrt(r_eff);
    const double v = p.characteristic_velocity;
    const double k = (16.0 / 15.0) * sr * p.e_star *
                     std::pow(15.0 * m_eff * v * v / (16.0 * sr * p.e_star), 0.2);
    return {k, -2.0 * p.beta * std::sqrt(m_eff * k)};
}

// Normal slots: elastic force, damping coefficients and the tangential
// stiffness that goes with the normal law.
struct NormalStiffness {
    double elastic_force;      // F_n_el
    double normal_damping;     // c_n
    double tangent_stiffness;  // S_t or k_t
    double tangent_damping;    // c_t
    double repulsive_force =
        0.0;  // JKR only: 4 E* a^3 / (3 R*), the friction and rolling reference (6.7)
};

template <NormalLaw N>
struct NormalSlot;

// Hertz-Mindlin (no slip), force-laws.md 6.1.1-6.1.2:
// S_n = 2 E* sqrt(R* delta), F_el = (4/3) E* sqrt(R*) delta^(3/2) = (2/3) S_n delta,
// c_n = -2 sqrt(5/6) beta sqrt(S_n m*), S_t = 8 G* sqrt(R* delta), c_t likewise.
template <>
struct NormalSlot<NormalLaw::HertzMindlin> {
    static inline NormalStiffness eval(const PairParams& p, const ContactGeometry& g,
                                       const LinearCoefficients&, NormalState&) {
        const double overlap = g.overlap;
        const double a = std::sqrt(g.r_eff * overlap);  // Hertz contact radius
        const double s_n = 2.0 * p.e_star * a;
        const double s_t = 8.0 * p.g_star * a;
        // c_t = c_n sqrt(S_t / S_n): one square root fewer per contact.
        const double c_n = p.hm_damping * std::sqrt(s_n * g.m_eff);
        return {(2.0 / 3.0) * s_n * overlap, c_n, s_t, c_n * p.hm_stiffness_ratio_sqrt};
    }
};

// Linear spring (Cundall-Strack, EDEM form), force-laws.md 6.11:
// F_n = k delta + c delta_dot, k_t = k, c_t = c.
template <>
struct NormalSlot<NormalLaw::LinearSpring> {
    static inline NormalStiffness eval(const PairParams&, const ContactGeometry& g,
                                       const LinearCoefficients& lin, NormalState&) {
        return {lin.stiffness * g.overlap, lin.damping, lin.stiffness, lin.damping};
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
// not scaled by b_n. The Coulomb limit is the shared rule of 6.1.4 (spring +
// damping limited together); UNCONFIRMED (section 9 point 8): S0's garbled
// `min(gamma_t K1 delta_t (+ damping?), mu F_n)` may leave the damping outside
// the min. Choice: kHystereticLimitIncludesDamping below.
inline constexpr bool kHystereticLimitIncludesDamping = true;  // UNCONFIRMED (force-laws.md 9.8)

template <>
struct NormalSlot<NormalLaw::HystereticSpring> {
    static inline NormalStiffness eval(const PairParams& p, const ContactGeometry& g,
                                       const LinearCoefficients&, NormalState& state) {
        const double delta = g.overlap;
        const double k1 = p.hyst_k1_per_radius * g.r_eff;
        const double k2 = p.hyst_k2_ratio * k1;
        double& delta0 = state.a;
        double f_el, k;
        if (k1 * delta < k2 * (delta - delta0)) {
            f_el = k1 * delta;
            delta0 = delta * (1.0 - 1.0 / p.hyst_k2_ratio);
            k = k1;
        } else if (delta > delta0) {
            f_el = k2 * (delta - delta0);
            k = k2;
        } else {
            f_el = 0.0;
            delta0 = delta;
            k = 0.0;
        }
        const double k_t = p.hyst_tangential_factor * k1;
        return {f_el, p.hyst_damping * std::sqrt(g.m_eff * k), k_t,
                p.linear_damping * std::sqrt(g.m_eff * k_t)};
    }
};

// Rocky loading stiffness, force-laws.md 6.12: K_p = E_p L_p with L = 2 R
// (particle size), 1/K_nl = 1/K_p1 + 1/K_p2; a boundary has K_b = E_b L_p
// (radius_j = 0 marks the wall).
inline double rocky_loading_stiffness(const PairParams& p, double radius_i, double radius_j) {
    const double l_i = 2.0 * radius_i;
    const double l_j = radius_j > 0.0 ? 2.0 * radius_j : l_i;
    return 1.0 / (p.inv_youngs_i / l_i + p.inv_youngs_j / l_j);
}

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
    static inline NormalStiffness eval(const PairParams& p, const ContactGeometry& g,
                                       const LinearCoefficients&, NormalState& state) {
        const double k_nl = rocky_loading_stiffness(p, g.radius_i, g.radius_j);
        const double s = g.overlap;
        double& f_prev = state.a;
        double& s_prev = state.b;
        const double ds = s - s_prev;
        const double f = ds >= 0.0 ? std::min(f_prev + p.rocky_reload_ratio * k_nl * ds, k_nl * s)
                                   : std::max(f_prev + p.rocky_unload_ratio * k_nl * ds,
                                              p.rocky_floor * k_nl * s);
        f_prev = f;
        s_prev = s;
        return {f, 0.0, p.rocky_tangential_ratio * k_nl, 0.0};
    }
};

// JKR (EDEM form), force-laws.md 6.7, through the contact radius a:
//   F_JKR = -4 sqrt(pi gamma E*) a^(3/2) + (4 E* / (3 R*)) a^3
//   delta = a^2/R* - sqrt(4 pi gamma a / E*)
// The same curve on approach and separation; the force acts for
// delta > delta_c (a gap down to |delta_c|):
//   a_c = [(9 pi gamma R*^2 / (2 E*)) (3/4 - 1/sqrt(2))]^(1/3),
//   delta_c = a_c^2/R* - sqrt(4 pi gamma a_c / E*).
// a(delta) solves a^2/R* - 2 sqrt(pi gamma a/E*) = delta on the stable branch
// (Newton from the right, below), a_z^3 = 4 pi gamma R*^2/E* its value at delta = 0.
// A cube root of x > 0 from above, cheaper than std::cbrt: a first guess
// from the exponent bits, then one Newton step on y^3 - x, which is convex,
// so the step lands at or right of the root (to round-off) from any
// positive guess, within about 1e-3 of it. Only a starting bound needs it.
inline double cbrt_from_above(double x) {
    std::uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    bits = bits / 3 + 0x2a9f7893782da1ceull;  // divides the biased exponent by 3
    double y;
    std::memcpy(&y, &bits, sizeof y);
    return (2.0 * y + x / (y * y)) * (1.0 / 3.0);
}

inline double jkr_contact_radius(double gamma, double e_star, double r_eff, double delta) {
    const double hertz = std::sqrt(r_eff * std::max(delta, 0.0));
    if (!(gamma > 0.0)) return hertz;  // gamma = 0 recovers Hertz
    const double pge = std::numbers::pi * gamma / e_star;
    // The root at delta = 0 is cbrt(4 pge R*^2); it only starts Newton, so a
    // bound from above serves (cbrt_from_above).
    const double a_z = cbrt_from_above(4.0 * pge * r_eff * r_eff);
    // Newton on u = sqrt(a): F(u) = u^4/R* - 2 sqrt(pge) u - delta, a
    // polynomial (no square root per iteration) and convex for u > 0, so
    // started right of the root it descends onto it monotonically. Start:
    // delta >= 0: a = a_H + a_z (R* f(a_H + a_z) = a_z^2 (2x + 1 - sqrt(1 + x))
    // >= 0 with x = a_H/a_z); delta < 0: a = a_z (F = -delta > 0 and F' =
    // 3 a_z^(3/2)/R* > 0 there, the rising branch).
    const double two_sqrt_pge = 2.0 * std::sqrt(pge);
    double u = std::sqrt(hertz + a_z);
    for (int it = 0; it < 100; ++it) {
        const double u3 = u * u * u;
        const double f = u3 * u / r_eff - two_sqrt_pge * u - delta;
        const double df = 4.0 * u3 / r_eff - two_sqrt_pge;
        const double step = f / df;
        u -= step;
        // Quadratic convergence: after a step below 1e-9 u the error left is
        // of order (1e-9)^2 u, beneath round-off.
        if (!(step > 1e-9 * u)) break;
    }
    return u * u;
}
inline double jkr_force(double gamma, double e_star, double r_eff, double a) {
    return -4.0 * std::sqrt(std::numbers::pi * gamma * e_star) * a * std::sqrt(a) +
           (4.0 * e_star / (3.0 * r_eff)) * a * a * a;
}
inline double jkr_cutoff_radius(double gamma, double e_star, double r_eff) {
    return std::cbrt((9.0 * std::numbers::pi * gamma * r_eff * r_eff / (2.0 * e_star)) *
                     (0.75 - 1.0 / std::numbers::sqrt2));
}
// delta_c (<= 0): the overlap below which the JKR force is zero.
inline double jkr_cutoff_overlap(double gamma, double e_star, double r_eff) {
    const double a_c = jkr_cutoff_radius(gamma, e_star, r_eff);
    return a_c * a_c / r_eff - 2.0 * std::sqrt(std::numbers::pi * gamma * a_c / e_star);
}

// Energy audit: the JKR potential U(delta) = integral of F_JKR d(delta) from
// delta_c (where the force starts, 6.7), through the contact radius with
// d(delta)/da = 2a/R* - sqrt(pi gamma / (E* a)) (6.7):
//   U(a) = 8 E* a^5 / (15 R*^2) - (8/3) sqrt(pi gamma E*) a^(7/2) / R* + 2 pi gamma a^2,
// stored = U(a) - U(a_c); gamma = 0 gives Hertz's 8/15 E* sqrt(R*) delta^(5/2).
inline double jkr_potential(double gamma, double e_star, double r_eff, double a) {
    const double a2 = a * a;
    return 8.0 * e_star * a2 * a2 * a / (15.0 * r_eff * r_eff) -
           (8.0 / 3.0) * std::sqrt(std::numbers::pi * gamma * e_star) * a2 * a * std::sqrt(a) /
               r_eff +
           2.0 * std::numbers::pi * gamma * a2;
}
inline double jkr_stored_energy(double gamma, double e_star, double r_eff, double delta) {
    const double a = jkr_contact_radius(gamma, e_star, r_eff, delta);
    const double a_c = gamma > 0.0 ? jkr_cutoff_radius(gamma, e_star, r_eff) : 0.0;
    return jkr_potential(gamma, e_star, r_eff, a) - jkr_potential(gamma, e_star, r_eff, a_c);
}

// Normal damping and the tangential spring as in 6.1 with delta_+ = max(delta, 0)
// (6.7: "S_n is undefined for delta < 0"); the tangential stiffness
// S_t = 8 G* sqrt(R* delta_+) (6.7: "tangential elastic force as in 6.1").
template <>
struct NormalSlot<NormalLaw::Jkr> {
    static inline NormalStiffness eval(const PairParams& p, const ContactGeometry& g,
                                       const LinearCoefficients&, NormalState&) {
        const double a = jkr_contact_radius(p.surface_energy, p.e_star, g.r_eff, g.overlap);
        const double a_h = std::sqrt(g.r_eff * std::max(g.overlap, 0.0));
        const double c_n = p.hm_damping * std::sqrt(2.0 * p.e_star * a_h * g.m_eff);
        NormalStiffness s{jkr_force(p.surface_energy, p.e_star, g.r_eff, a), c_n,
                          8.0 * p.g_star * a_h, c_n * p.hm_stiffness_ratio_sqrt};
        s.repulsive_force = (4.0 * p.e_star / (3.0 * g.r_eff)) * a * a * a;
        return s;
    }
};

// Rocky adhesion (6.13): the Coulomb limit uses the repulsive elastic part
// only. UNCONFIRMED (section 9 point 4: S2 does not say whether the total
// or the repulsive force sets the limit); false = the total normal force
// (elastic + adhesive, clipped at zero).
inline constexpr bool kRockyAdhesionLimitRepulsive = true;  // UNCONFIRMED (force-laws.md 9.4)

// Rotates a stored tangent-plane vector onto the plane of normal n, keeping
// its length (force-laws.md 6.1.4 step 1), for the rolling spring of EPSD
// (6.2.4: "rotate M_k into the tangent plane every step like xi").
inline void rotate_onto_plane(Vec3& v, const Vec3& n) {
    const double vn = dot(v, n);
    if (vn == 0.0) return;
    const double old2 = norm2(v);
    v -= vn * n;
    const double new2 = norm2(v);
    if (new2 > 0.0) v *= std::sqrt(old2 / new2);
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
    // untouched by laws without them) and returns the contact's force and torques.
    // Audit = true (energy audit only) also fills *audit with the contact's
    // energy terms of this step (energy_audit.hpp); the force is the same.
    template <bool Audit = false>
    static inline ContactResult apply(const PairParams& p, const ContactGeometry& g, double dt,
                                      const LinearCoefficients& lin, Vec3& xi, NormalState& state,
                                      Vec3& rolling_spring,
                                      [[maybe_unused]] ContactAudit* audit = nullptr) {
        const Vec3& n = g.normal;
        NormalStiffness s;
        if constexpr (Adhesive) {
            // Rocky adhesion acts at a gap (s_n > -delta_adh): there the
            // elastic-plastic force is zero and its state starts afresh.
            if (g.overlap > 0.0) {
                s = NormalSlot<N>::eval(p, g, lin, state);
            } else {
                state.a = state.b = 0.0;
                s = {0.0, 0.0,
                     p.rocky_tangential_ratio * rocky_loading_stiffness(p, g.radius_i, g.radius_j),
                     0.0};
            }
        } else {
            s = NormalSlot<N>::eval(p, g, lin, state);
        }
        const double overlap_rate = dot(g.contact_velocity, n);
        // The dashpot acts on the overlap rate at the force's time t + dt
        // (predicted from the half step); the tangential spring advances with
        // the half-step velocity, the midpoint of the step.
        const double f_n =
            s.elastic_force + s.normal_damping * (overlap_rate + g.normal_rate_correction);
        const Vec3 v_t = g.contact_velocity - overlap_rate * n;

        // force-laws.md 6.1.4 step 1: rotate the stored spring into the current
        // tangent plane and restore its length (frame indifference, as LAMMPS).
        const double xi_n = dot(xi, n);
        if (xi_n != 0.0) {
            xi -= xi_n * n;
            const double new2 = norm2(xi);
            if (new2 > 0.0) {
                // |xi_old|/|xi_new| = sqrt(1 + q), q = xi_n^2/|xi_new|^2; the plane turns
                // little per step, so q is tiny and a 3-term series is exact to
                // round-off (error < q^3/16 < 1e-16 for q < 1e-5).
                const double q = xi_n * xi_n / new2;
                xi *= q < 1e-5 ? 1.0 + q * (0.5 - 0.125 * q) : std::sqrt(1.0 + q);
            }
        }
        [[maybe_unused]] Vec3 xi_old;  // the rotated spring before the advance (audit)
        if constexpr (Audit) xi_old = xi;
        // steps 2-4: advance, trial force, Coulomb limit on spring + damping.
        // With cohesion the limit uses the non-cohesive normal force (6.8,
        // section 7); JKR the repulsive part 4 E* a^3/(3 R*) (6.7).
        if constexpr (N == NormalLaw::Jkr) {
            // No tangential spring at a gap (S_t = 0 there, 6.7 with delta_+).
            if (!(g.overlap > 0.0))
                xi = Vec3{};
            else
                xi += dt * v_t;
        } else {
            xi += dt * v_t;
        }
        // Rocky adhesion (6.13): F_a = -(f_a g min(m_i, m_j) + k_a K_nl (s_n + delta_adh));
        // constant model: k_a = 0, linear model: f_a = 0 (pair constants).
        [[maybe_unused]] double f_adhesion = 0.0;
        if constexpr (Adhesive)
            f_adhesion = -(p.adhesion_force_per_mass * g.mass_min +
                           p.adhesion_linear * rocky_loading_stiffness(p, g.radius_i, g.radius_j) *
                               (g.overlap + p.adhesion_distance));
        double f_ref = f_n;
        if constexpr (N == NormalLaw::Jkr) f_ref = s.repulsive_force;
        if constexpr (Adhesive && !kRockyAdhesionLimitRepulsive) f_ref = f_n + f_adhesion;
        const double f_limit = p.friction * (f_ref > 0.0 ? f_ref : 0.0);
        [[maybe_unused]] Vec3 xi_trial;  // the spring before the Coulomb limit (audit)
        if constexpr (Audit) xi_trial = xi;
        [[maybe_unused]] bool capped = false;  // the limit cut the force (sliding): audit
        Vec3 f_t;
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
            f_t = -s.tangent_stiffness * xi;
            const double f_dyn = p.dynamic_friction * (f_ref > 0.0 ? f_ref : 0.0);
            double& sliding = state.c;
            const double ft2 = norm2(f_t);
            const bool cap = sliding == 0.0 ? ft2 > f_limit * f_limit : !(ft2 < f_dyn * f_dyn);
            sliding = cap ? 1.0 : 0.0;
            capped = cap;
            if (cap) {
                f_t *= ft2 > 0.0 ? f_dyn / std::sqrt(ft2) : 0.0;
                xi = (-1.0 / s.tangent_stiffness) * f_t;
            }
        } else if constexpr (N == NormalLaw::HystereticSpring && !kHystereticLimitIncludesDamping) {
            // The other reading of 6.9: F_t = min(k_t xi, mu F_n) - c_t v_t.
            Vec3 f_s = -s.tangent_stiffness * xi;
            const double fs2 = norm2(f_s);
            capped = fs2 > f_limit * f_limit;
            if (capped) {
                f_s *= f_limit / std::sqrt(fs2);
                xi = (-1.0 / s.tangent_stiffness) * f_s;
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
            f_t = -s.tangent_stiffness * xi - s.tangent_damping * v_t;
            const double ft2 = norm2(f_t);
            capped = ft2 > f_limit * f_limit;
            if (capped) {
                f_t *= f_limit / std::sqrt(ft2);
                const double hold = f_limit / s.tangent_stiffness;
                const double xi2 = norm2(xi);
                if (xi2 > hold * hold) xi *= hold / std::sqrt(xi2);
            }
        }

        // Linear cohesion, force-laws.md 6.8 (V2 area): F_n = F_n_HM - k A,
        // A = pi R* delta. UNCONFIRMED area definition (section 9 point 7); V2
        // is the recommended, symmetric form.
        double f_total = f_n;
        if constexpr (Cohesive)
            f_total = f_n - p.cohesion_energy_density * std::numbers::pi * g.r_eff * g.overlap;
        if constexpr (Adhesive) f_total = f_n + f_adhesion;

        ContactResult r;
        r.force_i = f_t - f_total * n;
        r.normal_force = f_total;
        const Vec3 n_x_ft = cross(n, f_t);
        r.torque_i = g.lever_i * n_x_ft;
        r.torque_j = g.lever_j * n_x_ft;
        // Every rolling model uses the elastic normal force clipped at zero
        // (section 7, "F_n used by rolling friction"), except EPSD's limit (6.2.4).
        if constexpr (R == RollingLaw::Cdt) {
            // CDT, EDEM standard (force-laws.md 6.1.3, 6.2.1): tau = -mu_r F_n R unit(omega),
            // with the elastic normal force clipped at zero (section 7); JKR:
            // its repulsive part, as its friction limit (6.7, section 7).
            double f_el = s.elastic_force;
            if constexpr (N == NormalLaw::Jkr) f_el = s.repulsive_force;
            const double f_roll = p.rolling_friction * (f_el > 0.0 ? f_el : 0.0);
            const Vec3 roll_i = (f_roll * g.radius_i) * unit_above(g.spin_i);
            const Vec3 roll_j = (f_roll * g.radius_j) * unit_above(g.spin_j);
            r.torque_i -= roll_i;
            r.torque_j -= roll_j;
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
            const Vec3 w = g.spin_i - p.rvd_sign * g.spin_j;
            const Vec3 w_roll = w - dot(w, n) * n;
            double f_el = s.elastic_force;
            if constexpr (N == NormalLaw::Jkr)
                f_el = s.repulsive_force;  // as CDT and the friction limit (6.7)
            const double f_roll = p.rolling_friction * (f_el > 0.0 ? f_el : 0.0);
            const Vec3 m = (f_roll * g.r_eff) * unit_above(w_roll);
            r.torque_i -= m;
            r.torque_j += p.rvd_sign * m;
            if constexpr (Audit) audit->rolling = dt * dot(m, w);
        } else if constexpr (R == RollingLaw::Epsd) {
            // EPSD, force-laws.md 6.2.4 (Ai et al. 2011 type C):
            //   omega_rt = (omega_i - omega_j) - dot(., n) n
            //   k_r = 2.25 k_n mu_r^2 R*^2, k_n = F_el / delta (Hertz: (4/3) E* sqrt(R* delta))
            //   M_k += k_r omega_rt dt (rotated onto the tangent plane first)
            //   |M_k| > mu_r R* |F_n|: M_k scaled back, M_d = 0; else M_d = eta_r 2 sqrt(I_r k_r)
            //   omega_rt tau_i -= M_k + M_d, tau_j += M_k + M_d
            // eta_r default 0.3 UNCONFIRMED (section 9 point 12).
            const Vec3 w = g.spin_i - g.spin_j;
            const Vec3 w_rt = w - dot(w, n) * n;
            double k_n = s.elastic_force / g.overlap;
            const double mr = p.rolling_friction * g.r_eff;
            double m_max = mr * std::fabs(f_total);
            if constexpr (has_range) {
                // Laws acting at a gap (JKR, Rocky adhesion): the spring and its
                // limit use the repulsive (JKR) or elastic part clipped at zero, as
                // CDT does (section 7), so no rolling spring acts across a gap and
                // the attraction does not weaken the limit.
                double f_el = s.elastic_force;
                if constexpr (N == NormalLaw::Jkr) f_el = s.repulsive_force;
                f_el = f_el > 0.0 ? f_el : 0.0;
                k_n = g.overlap > 0.0 ? f_el / g.overlap : 0.0;
                m_max = mr * f_el;
            }
            const double k_r = 2.25 * k_n * mr * mr;
            rotate_onto_plane(rolling_spring, n);
            [[maybe_unused]] const Vec3 m_old = rolling_spring;  // audit
            rolling_spring += (k_r * dt) * w_rt;
            const double mk2 = norm2(rolling_spring);
            Vec3 m_d{};
            if (mk2 > m_max * m_max)
                rolling_spring *= m_max / std::sqrt(mk2);
            else
                m_d = (p.rolling_damping * 2.0 * std::sqrt(g.rolling_inertia * k_r)) * w_rt;
            const Vec3 m = rolling_spring + m_d;
            r.torque_i -= m;
            r.torque_j += m;
            if constexpr (Audit) {
                // The spring holds |M_k|^2 / (2 k_r). The dashpot's work, and
                // when the limit caps the spring (as Coulomb's, 6.1.4) the
                // spring's work M_k . w dt beyond its energy change at this k_r.
                const double inv_k = k_r > 0.0 ? 1.0 / k_r : 0.0;
                const double change = 0.5 * inv_k * (norm2(rolling_spring) - norm2(m_old));
                const bool rolling_capped = mk2 > m_max * m_max;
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
                audit->stored -= p.adhesion_force_per_mass * g.mass_min * reach +
                                 0.5 * p.adhesion_linear *
                                     rocky_loading_stiffness(p, g.radius_i, g.radius_j) * reach *
                                     reach;
            }
        }
        return r;
    }

    // Elastic energy held by the normal law now (energy audit). Hertz 6.1.1:
    // 8/15 E* sqrt(R*) delta^(5/2) = (2/5) F_el delta; linear 6.11: k delta^2 / 2;
    // JKR 6.7: jkr_stored_energy; linear cohesion 6.8: -k pi R* delta^2 / 2;
    // Walton-Braun 6.9 and Rocky 6.12: the recoverable F^2 / (2 K_unload)
    // (K2, K_nu: the unloading line; with Rocky's floor lambda > 0 an
    // approximation, the unloading line ends on the floor), also returned in
    // `recoverable`.
    static inline double normal_stored_energy(const PairParams& p, const ContactGeometry& g,
                                              const NormalStiffness& s, double& recoverable) {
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
            const double k_nu =
                p.rocky_unload_ratio * rocky_loading_stiffness(p, g.radius_i, g.radius_j);
            recoverable = k_nu > 0.0 ? 0.5 * s.elastic_force * s.elastic_force / k_nu : 0.0;
            e = recoverable;
        }
        if constexpr (Cohesive)
            e -= 0.5 * p.cohesion_energy_density * std::numbers::pi * g.r_eff * g.overlap *
                 g.overlap;
        return e;
    }

    // For laws without extra state (and tests): no normal or rolling state.
    static inline ContactResult apply(const PairParams& p, const ContactGeometry& g, double dt,
                                      const LinearCoefficients& lin, Vec3& xi) {
        NormalState state;
        Vec3 rolling_spring{};
        return apply(p, g, dt, lin, xi, state, rolling_spring);
    }

  private:
    // unit(omega) guarded against a resting particle (threshold 1e-12 rad/s).
    static inline Vec3 unit_above(const Vec3& w) {
        const double w2 = norm2(w);
        return w2 > 1e-24 ? (1.0 / std::sqrt(w2)) * w : Vec3{};
    }
};

}  // namespace grist

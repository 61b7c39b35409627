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
// 6.2.4 (EPSD), 6.8 (linear cohesion), 6.9 (hysteretic spring), 6.11
// (linear), 6.12 (Rocky linear hysteresis).
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

#include "materials.hpp"
#include "vec3.hpp"

namespace grist {

// Geometry and kinematics of one contact, seen from particle i.
struct ContactGeometry {
    Vec3 normal;           // unit, from the centre of i towards j (or the wall)
    double overlap;        // delta > 0
    Vec3 contact_velocity; // v_c: velocity of i relative to j at the contact point
    double r_eff;          // R*
    double m_eff;          // m*
    double lever_i;        // |r_ic| = R_i - delta/2
    double lever_j;        // |r_jc| (0 for walls: the wall reaction is summed separately)
    double radius_i;       // R_i (CDT lever)
    double radius_j;       // R_j
    Vec3 spin_i;           // angular velocity used by the CDT torque on i
    Vec3 spin_j;           // ... on j
    double rolling_inertia = 0.0;  // I_r of EPSD (force-laws.md 6.2.4); set only for EPSD laws
};

// Per-contact state beyond the tangential spring, kept only by the laws that
// need it (force-laws.md section 5), zero at contact creation and reset when
// the contact ends (section 5 rule 3; 6.9: "once separated the contact is
// deleted"). Walton-Braun (6.9): a = residual overlap delta0. Rocky (6.12):
// a = previous normal force F_n_prev, b = previous overlap s_prev.
struct NormalState {
    double a = 0.0;
    double b = 0.0;
    bool operator==(const NormalState&) const = default;
};

// What a law returns for one contact.
struct ContactResult {
    Vec3 force_i;        // total force on i; j (or the wall) receives -force_i
    Vec3 torque_i;       // torque on i about its centre
    Vec3 torque_j;       // torque on j about its centre
    double normal_force; // F_n (> 0 repulsive), including damping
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
// dashpot; 6.14's static/dynamic state machine is not built.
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
                                   : std::max(f_prev + p.rocky_unload_ratio * k_nl * ds, p.rocky_floor * k_nl * s);
        f_prev = f;
        s_prev = s;
        return {f, 0.0, p.rocky_tangential_ratio * k_nl, 0.0};
    }
};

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

template <NormalLaw N, RollingLaw R, bool Cohesive = false>
struct ContactLaw {
    static constexpr NormalLaw normal_law = N;
    static constexpr RollingLaw rolling_law = R;
    static constexpr bool cohesive = Cohesive;
    static constexpr bool has_normal_state =
        N == NormalLaw::HystereticSpring || N == NormalLaw::RockyHysteresis;
    static constexpr bool has_rolling_state = R == RollingLaw::Epsd;

    // Updates the tangential displacement `xi` (stored from i's side), the
    // law's normal state and the EPSD rolling spring `rolling_spring` (both
    // untouched by laws without them) and returns the contact's force and torques.
    static inline ContactResult apply(const PairParams& p, const ContactGeometry& g, double dt,
                                      const LinearCoefficients& lin, Vec3& xi, NormalState& state,
                                      Vec3& rolling_spring) {
        const Vec3& n = g.normal;
        const NormalStiffness s = NormalSlot<N>::eval(p, g, lin, state);
        const double overlap_rate = dot(g.contact_velocity, n);
        const double f_n = s.elastic_force + s.normal_damping * overlap_rate;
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
        // steps 2-4: advance, trial force, Coulomb limit on spring + damping.
        // With cohesion the limit uses the non-cohesive normal force (6.8, section 7).
        xi += dt * v_t;
        const double f_limit = p.friction * (f_n > 0.0 ? f_n : 0.0);
        Vec3 f_t;
        if constexpr (N == NormalLaw::HystereticSpring && !kHystereticLimitIncludesDamping) {
            // The other reading of 6.9: F_t = min(k_t xi, mu F_n) - c_t v_t.
            Vec3 f_s = -s.tangent_stiffness * xi;
            const double fs2 = norm2(f_s);
            if (fs2 > f_limit * f_limit) {
                f_s *= f_limit / std::sqrt(fs2);
                xi = (-1.0 / s.tangent_stiffness) * f_s;
            }
            f_t = f_s - s.tangent_damping * v_t;
        } else {
            f_t = -s.tangent_stiffness * xi - s.tangent_damping * v_t;
            const double ft2 = norm2(f_t);
            if (ft2 > f_limit * f_limit) {
                f_t *= f_limit / std::sqrt(ft2);
                xi = (-1.0 / s.tangent_stiffness) * (f_t + s.tangent_damping * v_t);
            }
        }

        // Linear cohesion, force-laws.md 6.8 (V2 area): F_n = F_n_HM - k A,
        // A = pi R* delta. UNCONFIRMED area definition (section 9 point 7); V2
        // is the recommended, symmetric form.
        double f_total = f_n;
        if constexpr (Cohesive)
            f_total = f_n - p.cohesion_energy_density * std::numbers::pi * g.r_eff * g.overlap;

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
            // with the elastic normal force clipped at zero (section 7).
            const double f_roll = p.rolling_friction * (s.elastic_force > 0.0 ? s.elastic_force : 0.0);
            r.torque_i -= (f_roll * g.radius_i) * unit_above(g.spin_i);
            r.torque_j -= (f_roll * g.radius_j) * unit_above(g.spin_j);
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
            const double f_roll = p.rolling_friction * (s.elastic_force > 0.0 ? s.elastic_force : 0.0);
            const Vec3 m = (f_roll * g.r_eff) * unit_above(w_roll);
            r.torque_i -= m;
            r.torque_j += p.rvd_sign * m;
        } else if constexpr (R == RollingLaw::Epsd) {
            // EPSD, force-laws.md 6.2.4 (Ai et al. 2011 type C):
            //   omega_rt = (omega_i - omega_j) - dot(., n) n
            //   k_r = 2.25 k_n mu_r^2 R*^2, k_n = F_el / delta (Hertz: (4/3) E* sqrt(R* delta))
            //   M_k += k_r omega_rt dt (rotated onto the tangent plane first)
            //   |M_k| > mu_r R* |F_n|: M_k scaled back, M_d = 0; else M_d = eta_r 2 sqrt(I_r k_r) omega_rt
            //   tau_i -= M_k + M_d, tau_j += M_k + M_d
            // eta_r default 0.3 UNCONFIRMED (section 9 point 12).
            const Vec3 w = g.spin_i - g.spin_j;
            const Vec3 w_rt = w - dot(w, n) * n;
            const double k_n = s.elastic_force / g.overlap;
            const double mr = p.rolling_friction * g.r_eff;
            const double k_r = 2.25 * k_n * mr * mr;
            rotate_onto_plane(rolling_spring, n);
            rolling_spring += (k_r * dt) * w_rt;
            const double m_max = mr * std::fabs(f_total);
            const double mk2 = norm2(rolling_spring);
            Vec3 m_d{};
            if (mk2 > m_max * m_max)
                rolling_spring *= m_max / std::sqrt(mk2);
            else
                m_d = (p.rolling_damping * 2.0 * std::sqrt(g.rolling_inertia * k_r)) * w_rt;
            const Vec3 m = rolling_spring + m_d;
            r.torque_i -= m;
            r.torque_j += m;
        }
        return r;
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

// The contact laws, composed from slots (normal + its tangential stiffness,
// Coulomb-limited tangential history, rolling) as inline templates. A law is
// chosen per material pair at set-up; the loops in contact_kernels.hpp call
// `ContactLaw<...>::apply` for a whole batch of contacts sharing one law, so
// an unused slot costs nothing. The same law serves particle pairs and
// particle-wall contacts (as LAMMPS' GranularModel does), only the geometry
// stage differs.
//
// Sign convention and every formula: ../shared/docs/force-laws.md, sections 1,
// 6.1 (Hertz-Mindlin), 6.1.4 (history), 6.1.3 (CDT rolling), 6.11 (linear).
#pragma once

#include <cmath>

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
    static inline NormalStiffness eval(const PairParams& p, double overlap, double r_eff,
                                       double m_eff, const LinearCoefficients&) {
        const double a = std::sqrt(r_eff * overlap);  // Hertz contact radius
        const double s_n = 2.0 * p.e_star * a;
        const double s_t = 8.0 * p.g_star * a;
        // c_t = c_n sqrt(S_t / S_n): one square root fewer per contact.
        const double c_n = p.hm_damping * std::sqrt(s_n * m_eff);
        return {(2.0 / 3.0) * s_n * overlap, c_n, s_t, c_n * p.hm_stiffness_ratio_sqrt};
    }
};

// Linear spring (Cundall-Strack, EDEM form), force-laws.md 6.11:
// F_n = k delta + c delta_dot, k_t = k, c_t = c.
template <>
struct NormalSlot<NormalLaw::LinearSpring> {
    static inline NormalStiffness eval(const PairParams&, double overlap, double, double,
                                       const LinearCoefficients& lin) {
        return {lin.stiffness * overlap, lin.damping, lin.stiffness, lin.damping};
    }
};

template <NormalLaw N, RollingLaw R>
struct ContactLaw {
    static constexpr NormalLaw normal_law = N;
    static constexpr RollingLaw rolling_law = R;

    // Updates the tangential displacement `xi` (stored from i's side) and
    // returns the contact's force and torques.
    static inline ContactResult apply(const PairParams& p, const ContactGeometry& g, double dt,
                                      const LinearCoefficients& lin, Vec3& xi) {
        const Vec3& n = g.normal;
        const NormalStiffness s = NormalSlot<N>::eval(p, g.overlap, g.r_eff, g.m_eff, lin);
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
        xi += dt * v_t;
        Vec3 f_t = -s.tangent_stiffness * xi - s.tangent_damping * v_t;
        const double f_limit = p.friction * (f_n > 0.0 ? f_n : 0.0);
        const double ft2 = norm2(f_t);
        if (ft2 > f_limit * f_limit) {
            f_t *= f_limit / std::sqrt(ft2);
            xi = (-1.0 / s.tangent_stiffness) * (f_t + s.tangent_damping * v_t);
        }

        ContactResult r;
        r.force_i = f_t - f_n * n;
        r.normal_force = f_n;
        const Vec3 n_x_ft = cross(n, f_t);
        r.torque_i = g.lever_i * n_x_ft;
        r.torque_j = g.lever_j * n_x_ft;
        if constexpr (R == RollingLaw::Cdt) {
            // CDT, EDEM standard (force-laws.md 6.1.3, 6.2.1): tau = -mu_r F_n R unit(omega),
            // with the elastic normal force clipped at zero (section 7).
            const double f_roll = p.rolling_friction * (s.elastic_force > 0.0 ? s.elastic_force : 0.0);
            r.torque_i -= (f_roll * g.radius_i) * unit_above(g.spin_i);
            r.torque_j -= (f_roll * g.radius_j) * unit_above(g.spin_j);
        }
        return r;
    }

private:
    // unit(omega) guarded against a resting particle (threshold 1e-12 rad/s).
    static inline Vec3 unit_above(const Vec3& w) {
        const double w2 = norm2(w);
        return w2 > 1e-24 ? (1.0 / std::sqrt(w2)) * w : Vec3{};
    }
};

}  // namespace grist

// The contact laws at width 1 (one contact at a time), and the scalar
// helpers they and the rest of the engine share (the linear spring's
// constants, Rocky's stiffness from radii, JKR's closed forms). The laws
// themselves, each written once for every lane width, are in
// contact_law_body.hpp; this header instantiates them with Width1, so
// `ContactLaw<...>::apply` and `NormalSlot<...>::eval` below are the scalar
// laws that the kernels (contact_kernels.hpp), the heat pass and the tests
// call. A law is chosen per material pair at set-up; the kernels call it for
// a whole batch of contacts sharing one law, so an unused slot costs nothing.
// The same law serves particle pairs and particle-wall contacts (as LAMMPS'
// GranularModel does), only the geometry stage differs.
//
// Sign convention and every formula: ../shared/docs/force-laws.md, sections 1, 6.1
// (Hertz-Mindlin), 6.1.4 (history), 6.1.3 (CDT rolling), 6.2.3 (RVD), 6.2.4
// (EPSD), 6.7 (JKR), 6.8 (linear cohesion), 6.9 (hysteretic spring), 6.11
// (linear), 6.12 (Rocky linear hysteresis), 6.13 (Rocky adhesion), 6.14
// (Rocky elastic-frictional tangential law).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <type_traits>
#include <utility>

#include "energy_audit.hpp"
#include "jkr_range.hpp"
#include "materials.hpp"
#include "timestep.hpp"
#include "vec3.hpp"

namespace grist {

// One contact per lane: the lane type of the scalar laws (contact_law_body.hpp
// states what a lane type provides). Each operation is the scalar one the
// AVX-512 lane type (simd_kernels.hpp) repeats per lane: select is `?:`,
// min and max are std::min and std::max, the comparisons are IEEE ordered
// except not_equal.
struct Width1 {
    static constexpr int width = 1;
    using Real = double;
    using Mask = bool;
    using Vec = Vec3;
    static double splat(double v) { return v; }
    static double sqrt(double x) { return std::sqrt(x); }
    static double abs(double x) { return std::fabs(x); }
    static double min(double a, double b) { return std::min(a, b); }
    static double max(double a, double b) { return std::max(a, b); }
    static double positive_part(double a) { return a > 0.0 ? a : 0.0; }
    static double select(bool m, double a, double b) { return m ? a : b; }
    static Vec3 select(bool m, const Vec3& a, const Vec3& b) { return m ? a : b; }
    static bool select_mask(bool m, bool a, bool b) { return m ? a : b; }
    static bool less(double a, double b) { return a < b; }
    static bool greater(double a, double b) { return a > b; }
    static bool greater_equal(double a, double b) { return a >= b; }
    static bool equal(double a, double b) { return a == b; }
    static bool not_equal(double a, double b) { return a != b; }
    static bool both(bool a, bool b) { return a && b; }
    static bool negate(bool a) { return !a; }
    static bool any(bool m) { return m; }
    template <class F>
    static double lanewise(double x, F&& f) {
        return f(x);
    }
};

// A material-pair constant for the laws: one pair's field (width 1).
inline double param(const PairParams& p, double PairParams::*field) {
    return p.*field;
}

// Walton-Braun's Coulomb limit (force-laws.md 6.9) holds the dashpot inside
// the limit; UNCONFIRMED (section 9 point 8): S0's garbled
// `min(gamma_t K1 delta_t (+ damping?), mu F_n)` may leave it outside.
inline constexpr bool kHystereticLimitIncludesDamping = true;  // UNCONFIRMED (force-laws.md 9.8)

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
inline double jkr_stored_energy(double gamma, double e_star, double r_eff, double delta);

// Rocky adhesion (6.13): the Coulomb limit uses the repulsive elastic part
// only. UNCONFIRMED (section 9 point 4: S2 does not say whether the total
// or the repulsive force sets the limit); false = the total normal force
// (elastic + adhesive, clipped at zero).
inline constexpr bool kRockyAdhesionLimitRepulsive = true;  // UNCONFIRMED (force-laws.md 9.4)

#include "contact_law_body.hpp"

// The scalar (width-1) laws and their types.
using ContactGeometry = ContactGeometryT<Width1>;
using OffsetContactGeometry = OffsetContactGeometryT<Width1>;
using NormalState = NormalStateT<Width1>;
using ContactResult = ContactResultT<Width1>;
using LinearCoefficients = LinearCoefficientsT<Width1>;
using NormalStiffness = NormalStiffnessT<Width1>;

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

inline double jkr_contact_radius(double gamma, double e_star, double r_eff, double delta) {
    return jkr_radius<Width1>(gamma, e_star, r_eff, delta);
}
inline double jkr_force(double gamma, double e_star, double r_eff, double a) {
    return jkr_force_lanes<Width1>(gamma, e_star, r_eff, a);
}
inline double jkr_stored_energy(double gamma, double e_star, double r_eff, double delta) {
    const double a = jkr_contact_radius(gamma, e_star, r_eff, delta);
    const double a_c = gamma > 0.0 ? jkr_cutoff_radius(gamma, e_star, r_eff) : 0.0;
    return jkr_potential(gamma, e_star, r_eff, a) - jkr_potential(gamma, e_star, r_eff, a_c);
}

// The sphere extents of a scalar geometry whose normal and overlap are set:
// the arms to the middle of the overlap, rolling radii and Rocky sizes from
// the radii (r_j = 0: a wall, no arm, L_j = L_i), as sphere_pair_geometry and
// wall_contact_geometry fill them. For tests and single-contact studies.
inline void set_sphere_extents(ContactGeometry& g, double r_i, double r_j) {
    sphere_pair_extents(g, r_i, r_j);
    if (r_j > 0.0) return;
    g.lever_j = 0.0;      // a wall: no arm (its reaction is summed separately)
    g.size_j = g.size_i;  // and Rocky's L_j = L_i (6.12)
}

// Rocky loading stiffness from the particles' radii (force-laws.md 6.12; a
// boundary, radius_j = 0, has K_b = E_b L_i): rocky_stiffness at the
// spheres' sizes.
inline double rocky_loading_stiffness(const PairParams& p, double radius_i, double radius_j) {
    ContactGeometry g{};
    set_sphere_extents(g, radius_i, radius_j);
    return rocky_stiffness(p, g);
}

// The kernel type of law k: its row of kLawSpecs (materials.hpp).
template <int K>
using LawOf = ContactLaw<kLawSpecs[K].normal, kLawSpecs[K].rolling, kLawSpecs[K].cohesive,
                         kLawSpecs[K].tangential, kLawSpecs[K].adhesive>;

template <LawId L>
using LawType = LawOf<static_cast<int>(L)>;
// Names for the laws the tests drive directly.
using HertzMindlinLaw = LawType<law_id(NormalLaw::HertzMindlin, RollingLaw::None)>;
using HertzMindlinCdtLaw = LawType<law_id(NormalLaw::HertzMindlin, RollingLaw::Cdt)>;
using LinearSpringLaw = LawType<law_id(NormalLaw::LinearSpring, RollingLaw::None)>;
using HystereticSpringLaw = LawType<law_id(NormalLaw::HystereticSpring, RollingLaw::None)>;
using RockyHysteresisLaw = LawType<law_id(NormalLaw::RockyHysteresis, RollingLaw::None)>;
using RockySlidingLaw = LawType<law_id(NormalLaw::RockyHysteresis, RollingLaw::None, false,
                                       TangentialLaw::RockySliding)>;
using RockyAdhesionLaw = LawType<law_id(NormalLaw::RockyHysteresis, RollingLaw::None, false,
                                        TangentialLaw::Mindlin, true)>;
using JkrLaw = LawType<law_id(NormalLaw::Jkr, RollingLaw::None)>;

template <class F, int... K>
decltype(auto) with_law_index(int law, F&& f, std::integer_sequence<int, K...>) {
    using Result = decltype(f.template operator()<LawOf<0>>());
    if constexpr (std::is_void_v<Result>) {
        (void)((law == K ? (f.template operator()<LawOf<K>>(), true) : false) || ...);
    } else {
        Result result{};
        (void)((law == K ? (result = f.template operator()<LawOf<K>>(), true) : false) || ...);
        return result;
    }
}

// Runs f.template operator()<Law>() for the law's type: the one switch on
// the law, taken once per batch or range.
template <class F>
decltype(auto) with_law(LawId law, F&& f) {
    return with_law_index(static_cast<int>(law), std::forward<F>(f),
                          std::make_integer_sequence<int, kLawCount>{});
}

}  // namespace grist

// JKR's reach beyond contact (force-laws.md 6.7): the contact radius and
// overlap at which the JKR force ends on separation. The material table
// (materials.cpp) needs them to size each pair's interaction range and the
// laws (contact_laws.hpp) to test it, so they live below both: pure
// functions of the pair constants, with no engine type.
#pragma once

#include <cmath>
#include <numbers>

namespace grist {

// a_c = [(9 pi gamma R*^2 / (2 E*)) (3/4 - 1/sqrt(2))]^(1/3)
inline double jkr_cutoff_radius(double gamma, double e_star, double r_eff) {
    return std::cbrt((9.0 * std::numbers::pi * gamma * r_eff * r_eff / (2.0 * e_star)) *
                     (0.75 - 1.0 / std::numbers::sqrt2));
}
// delta_c (<= 0): the overlap below which the JKR force is zero.
inline double jkr_cutoff_overlap(double gamma, double e_star, double r_eff) {
    const double a_c = jkr_cutoff_radius(gamma, e_star, r_eff);
    return a_c * a_c / r_eff - 2.0 * std::sqrt(std::numbers::pi * gamma * a_c / e_star);
}

}  // namespace grist

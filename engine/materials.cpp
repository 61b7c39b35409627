// Pair-property mixing (force-laws.md section 2) and the law registry.
#include "materials.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "jkr_range.hpp"

namespace grist {

const char* law_name(LawId law) {
    const int k = static_cast<int>(law);
    return k >= 0 && k < kLawCount ? kLawSpecs[k].name : "?";
}

// force-laws.md 6.9, "Default yield strength". UNCONFIRMED (section 9 point 1).
double default_yield_strength(double youngs_modulus, YieldDefault rule) {
    if (rule == YieldDefault::Required)
        throw std::invalid_argument(
            "hysteretic spring: yield_strength is required (no default rule)");
    // K1 = 5 R Y equal to the Hertz secant stiffness (4/3) E sqrt(R delta_ref) at
    // delta_ref = R/70: Y = (4 E / 15) / sqrt(70).
    const double y = (4.0 * youngs_modulus / 15.0) / std::sqrt(70.0);
    return y < 100.0 ? 0.003 * youngs_modulus : y;
}

double restitution_beta(double e) {
    const double l = std::log(e);
    return l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
}

double equivalent_youngs_modulus(const Material& a, const Material& b) {
    const double inv = (1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                       (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus;
    return 1.0 / inv;
}

double equivalent_shear_modulus(const Material& a, const Material& b) {
    const double inv =
        (2.0 - a.poisson_ratio) / a.shear_modulus() + (2.0 - b.poisson_ratio) / b.shear_modulus();
    return 1.0 / inv;
}

InteractionTable::InteractionTable(const std::vector<Material>& materials,
                                   const std::vector<InteractionDef>& defs)
    : count_(materials.size()), params_(materials.size() * materials.size()) {
    if (defs.size() != params_.size())
        throw std::invalid_argument("interaction table needs one definition per material pair");
    for (std::size_t a = 0; a < count_; ++a)
        for (std::size_t b = 0; b < count_; ++b) {
            const InteractionDef& d = defs[a * count_ + b];
            PairParams& p = params_[a * count_ + b];
            p.law = law_id(d.normal, d.rolling_friction > 0.0 ? d.rolling : RollingLaw::None,
                           d.cohesion_energy_density > 0.0, d.tangential,
                           d.adhesion != RockyAdhesion::None);
            p.e_star = equivalent_youngs_modulus(materials[a], materials[b]);
            p.g_star = equivalent_shear_modulus(materials[a], materials[b]);
            p.beta = restitution_beta(d.restitution);
            p.hm_damping = -2.0 * std::sqrt(5.0 / 6.0) * p.beta;
            p.hm_stiffness_ratio_sqrt = std::sqrt(4.0 * p.g_star / p.e_star);
            p.friction = d.friction;
            p.rolling_friction = d.rolling_friction;
            p.characteristic_velocity = d.characteristic_velocity;
            p.restitution = d.restitution;
            p.linear_damping = -2.0 * p.beta;
            // Hysteretic spring, force-laws.md 6.9: K1 = 5 R* min(Y_1, Y_2), K2 = K1 / e^2.
            if (d.normal == NormalLaw::HystereticSpring) {
                const double y =
                    d.yield_strength > 0.0
                        ? d.yield_strength
                        : std::min(
                              default_yield_strength(materials[a].youngs_modulus, d.yield_default),
                              default_yield_strength(materials[b].youngs_modulus, d.yield_default));
                p.hyst_k1_per_radius = 5.0 * y;
            }
            p.hyst_k2_ratio = 1.0 / (d.restitution * d.restitution);
            p.hyst_damping = d.damping_factor * p.linear_damping;
            p.hyst_tangential_factor = d.tangential_stiffness_factor;
            // Rocky linear hysteresis, force-laws.md 6.12: K_p = E L, K_nu = K_nl / epsilon^2.
            p.inv_youngs_i = 1.0 / materials[a].youngs_modulus;
            p.inv_youngs_j = 1.0 / materials[b].youngs_modulus;
            p.rocky_unload_ratio = p.hyst_k2_ratio;
            p.rocky_reload_ratio = d.reload == RockyReload::Unloading ? p.rocky_unload_ratio : 1.0;
            p.rocky_floor = d.unloading_floor;
            p.rocky_tangential_ratio = d.tangential_stiffness_ratio;
            p.rvd_sign = d.rvd_form == RvdForm::Relative ? 1.0 : -1.0;
            p.rolling_damping = d.rolling_damping;
            p.cohesion_energy_density = d.cohesion_energy_density;
            // Rocky tangential (6.14): mu_d <= mu_s; unset = mu_s.
            p.dynamic_friction = d.dynamic_friction < 0.0 ? d.friction : d.dynamic_friction;
            if (p.dynamic_friction > p.friction)
                throw std::invalid_argument(
                    "rocky tangential model: dynamic_friction must not exceed friction (mu_s)");
            // Rocky adhesion (6.13).
            if (d.adhesion != RockyAdhesion::None) {
                if (!(d.adhesion_distance > 0.0))
                    throw std::invalid_argument("rocky adhesion: adhesion_distance must be > 0");
                p.adhesion_distance = d.adhesion_distance;
                if (d.adhesion == RockyAdhesion::Constant)
                    p.adhesion_force_per_mass = d.adhesion_force_fraction * d.adhesion_gravity;
                else
                    p.adhesion_linear = d.adhesion_stiffness_ratio;
            }
            p.surface_energy = d.surface_energy;
            if (d.surface_energy > 0.0) {
                const double c =
                    -jkr_cutoff_overlap(d.surface_energy, p.e_star, 1.0);  // at R* = 1 m
                p.jkr_range_cubed_per_radius = c * c * c;
            }
        }
}

}  // namespace grist

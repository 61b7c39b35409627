// Pair-property mixing (force-laws.md section 2) and the law registry.
#include "materials.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace grist {

const char* law_name(LawId law) {
    switch (law) {
        case LawId::HertzMindlin: return "hertz_mindlin";
        case LawId::HertzMindlinCdt: return "hertz_mindlin+cdt";
        case LawId::LinearSpring: return "linear_spring";
        case LawId::LinearSpringCdt: return "linear_spring+cdt";
    }
    return "?";
}

LawId law_id(NormalLaw normal, RollingLaw rolling) {
    const bool cdt = rolling == RollingLaw::Cdt;
    if (normal == NormalLaw::HertzMindlin) return cdt ? LawId::HertzMindlinCdt : LawId::HertzMindlin;
    return cdt ? LawId::LinearSpringCdt : LawId::LinearSpring;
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
            p.law = law_id(d.normal, d.rolling_friction > 0.0 ? RollingLaw::Cdt : RollingLaw::None);
            p.e_star = equivalent_youngs_modulus(materials[a], materials[b]);
            p.g_star = equivalent_shear_modulus(materials[a], materials[b]);
            p.beta = restitution_beta(d.restitution);
            p.hm_damping = -2.0 * std::sqrt(5.0 / 6.0) * p.beta;
            p.hm_stiffness_ratio_sqrt = std::sqrt(4.0 * p.g_star / p.e_star);
            p.friction = d.friction;
            p.rolling_friction = d.rolling_friction;
            p.characteristic_velocity = d.characteristic_velocity;
            p.restitution = d.restitution;
        }
}

}  // namespace grist

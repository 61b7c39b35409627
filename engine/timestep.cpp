// Time-step estimates of force-laws.md section 4 and Grist's choice of step.
#include "timestep.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "contact_laws.hpp"

namespace grist {

double rayleigh_time(double radius, double density, double shear_modulus, double poisson_ratio) {
    return std::numbers::pi * radius * std::sqrt(density / shear_modulus) /
           (0.1631 * poisson_ratio + 0.8766);
}

double hertz_contact_time(double m_eff, double r_eff, double e_star, double v) {
    return 2.87 * std::pow(m_eff * m_eff / (r_eff * e_star * e_star * v), 0.2);
}

double hertz_peak_overlap(double m_eff, double r_eff, double e_star, double v) {
    return std::pow(15.0 * m_eff * v * v / (16.0 * e_star * std::sqrt(r_eff)), 0.4);
}

double linear_contact_time(double m_eff, double stiffness, double restitution) {
    const double l = std::log(restitution);
    return std::sqrt(m_eff / stiffness) * std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

double hysteretic_contact_time(double m_eff, double k_load, double k_unload) {
    return 0.5 * std::numbers::pi * (std::sqrt(m_eff / k_load) + std::sqrt(m_eff / k_unload));
}

namespace {
double sphere_mass(double r, double density) {
    return density * (4.0 / 3.0) * std::numbers::pi * r * r * r;
}

// r_j = 0 for a wall: the law's own contact time (NormalSlot::contact_time).
double contact_time_of(const PairParams& p, double r_i, double r_j, double r_eff, double m_eff,
                       double v) {
    ContactGeometry g{};
    set_sphere_extents(g, r_i, r_j);
    g.r_eff = r_eff;
    g.m_eff = m_eff;
    return with_law(
        p.law, [&]<class Law>() { return NormalSlot<Law::normal_law>::contact_time(p, g, v); });
}
}  // namespace

TimeStepEstimate estimate_time_step(const std::vector<Material>& materials,
                                    const InteractionTable& table,
                                    const std::vector<SpeciesExtent>& species,
                                    const std::vector<std::uint16_t>& wall_materials, double v) {
    TimeStepEstimate est;
    est.impact_speed = v;
    est.rayleigh = std::numeric_limits<double>::infinity();
    est.contact_time = std::numeric_limits<double>::infinity();
    auto consider = [&](double t, const std::string& what) {
        if (t < est.contact_time) {
            est.contact_time = t;
            est.contact_pair = what;
        }
    };
    for (const SpeciesExtent& a : species) {
        const Material& ma = materials[a.material];
        est.rayleigh = std::min(est.rayleigh, rayleigh_time(a.min_radius, ma.density,
                                                            ma.shear_modulus(), ma.poisson_ratio));
        const double mass_a = sphere_mass(a.min_radius, ma.density);
        for (const SpeciesExtent& b : species) {
            const Material& mb = materials[b.material];
            const double mass_b = sphere_mass(b.min_radius, mb.density);
            const PairParams& p = table.get(a.material, b.material);
            consider(contact_time_of(p, a.min_radius, b.min_radius,
                                     a.min_radius * b.min_radius / (a.min_radius + b.min_radius),
                                     mass_a * mass_b / (mass_a + mass_b), v),
                     ma.name + "-" + mb.name + " (" + law_name(p.law) + ")");
        }
        for (std::uint16_t w : wall_materials) {
            const PairParams& p = table.get(a.material, w);
            consider(contact_time_of(p, a.min_radius, 0.0, a.min_radius, mass_a, v),
                     ma.name + "-" + materials[w].name + " wall (" + law_name(p.law) + ")");
        }
    }
    est.recommended = std::min(kRecommendedRayleighFraction * est.rayleigh,
                               est.contact_time / kRecommendedContactDivisor);
    est.limit =
        std::min(kLimitRayleighFraction * est.rayleigh, est.contact_time / kLimitContactDivisor);
    return est;
}

}  // namespace grist

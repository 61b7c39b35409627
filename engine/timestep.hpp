// Time-step rules: the Rayleigh time, the Hertz and linear-spring contact
// durations (force-laws.md section 4), and the step Grist recommends and the
// largest it accepts for a set of materials, laws and particle sizes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "materials.hpp"

namespace grist {

// dt_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766)
double rayleigh_time(double radius, double density, double shear_modulus, double poisson_ratio);
// t_H = 2.87 (m*^2 / (R* E*^2 v))^(1/5)   (LIGGGHTS form, force-laws.md section 4)
double hertz_contact_time(double m_eff, double r_eff, double e_star, double impact_speed);
// Peak overlap of an elastic Hertz impact: (15 m* v^2 / (16 E* sqrt(R*)))^(2/5)
double hertz_peak_overlap(double m_eff, double r_eff, double e_star, double impact_speed);
// t_c = sqrt(m*/k) sqrt(pi^2 + ln(e)^2)   (damped linear oscillator half period)
double linear_contact_time(double m_eff, double stiffness, double restitution);
// Loading plus unloading quarter periods of a bilinear spring,
// (pi/2)(sqrt(m*/k_load) + sqrt(m*/k_unload)): the force-active time of the
// hysteretic spring (force-laws.md 6.9) and Rocky's t_cycle (4, 6.12).
double hysteretic_contact_time(double m_eff, double k_load, double k_unload);

// One particle species as far as the time step cares: its material and
// smallest radius.
struct SpeciesExtent {
    std::uint16_t material = 0;
    double min_radius = 0.0;
};

struct TimeStepEstimate {
    double rayleigh = 0.0;      // s, smallest over particle species
    double contact_time = 0.0;  // s, shortest contact over the pairs that can meet
    std::string contact_pair;   // which pair sets contact_time, e.g. "glass-steel (hertz_mindlin)"
    double recommended = 0.0;   // s: min(0.2 dt_R, t_c / 40)
    double limit = 0.0;         // s: min(dt_R, t_c / 10); larger steps are refused
    double impact_speed = 0.0;  // m/s used for the Hertz contact time
};

inline constexpr double kRecommendedRayleighFraction = 0.2;
inline constexpr double kRecommendedContactDivisor = 40.0;
inline constexpr double kLimitRayleighFraction = 1.0;
inline constexpr double kLimitContactDivisor = 10.0;

TimeStepEstimate estimate_time_step(const std::vector<Material>& materials,
                                    const InteractionTable& table,
                                    const std::vector<SpeciesExtent>& species,
                                    const std::vector<std::uint16_t>& wall_materials,
                                    double impact_speed);

}  // namespace grist

// Heat conduction through the contacts (force-laws.md 6.6): EDEM's model
// after Chaudhuri et al. (6.6.1), Rocky's linear heat model (6.6.3) and the
// explicit temperature update (6.6.2). It lives beside the force kernels, not
// inside them: System::step calls one conduction pass after the contact
// forces when `System::heat` is set, so a scene without heat runs exactly
// the code (and bits) it ran before. See docs/architecture.md, "Heat".
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "contacts.hpp"
#include "materials.hpp"
#include "particles.hpp"
#include "walls.hpp"

namespace grist {

enum class HeatModel : std::uint8_t {
    Chaudhuri,    // EDEM conduction, force-laws.md 6.6.1
    RockyLinear,  // Rocky linear heat model, 6.6.3 (the same numbers, written Rocky's way)
};

// Which radius enters the contact-radius bracket (3 F_N R / (4 E*))^(1/3)
// of a particle pair. UNCONFIRMED (force-laws.md section 9 point 11): EDEM
// and Rocky write "the geometric mean of the radii (diameters)", but the
// bracket is the Hertz contact radius only with the harmonic R* (section 7).
// Walls always use R_i (6.6.1 "Wall variant").
enum class HeatContactRadius : std::uint8_t {
    Harmonic,       // R* = R_1 R_2 / (R_1 + R_2) (recommended, default)
    GeometricMean,  // sqrt(R_1 R_2), the sources' literal wording: a larger by 2^(1/3) for equal
                    // spheres
};

// Hertz contact radius a = (3 F_N R / (4 E*))^(1/3) (force-laws.md 6.6.1).
inline double heat_contact_radius(double normal_force, double radius, double e_star) {
    return std::cbrt(3.0 * normal_force * radius / (4.0 * e_star));
}

// The conductance for a contact radius a (the bracket below), W/K:
// EDEM (force-laws.md 6.6.1): h_c = [4 k_1 k_2 / (k_1 + k_2)] a;
// Rocky (6.6.3): H_c = k_eff d_c, k_eff = 2 k_i k_j / (k_i + k_j), d_c = 2 a.
template <HeatModel M>
inline double conductance_for_radius(double k_1, double k_2, double a) {
    if constexpr (M == HeatModel::Chaudhuri) {
        return (4.0 * k_1 * k_2 / (k_1 + k_2)) * a;
    } else {
        const double k_eff = 2.0 * k_1 * k_2 / (k_1 + k_2);
        const double d_c = 2.0 * a;
        return k_eff * d_c;
    }
}

// EDEM (force-laws.md 6.6.1): h_c = [4 k_1 k_2 / (k_1 + k_2)] (3 F_N R* / (4 E*))^(1/3), W/K.
inline double chaudhuri_conductance(double k_1, double k_2, double normal_force, double radius,
                                    double e_star) {
    return conductance_for_radius<HeatModel::Chaudhuri>(
        k_1, k_2, heat_contact_radius(normal_force, radius, e_star));
}

// Rocky (force-laws.md 6.6.3): H_c = k_eff d_c, k_eff = 2 k_i k_j / (k_i + k_j),
// d_c = 2 (3 F_n R* / (4 E*))^(1/3), W/K.
inline double rocky_linear_conductance(double k_1, double k_2, double normal_force, double radius,
                                       double e_star) {
    return conductance_for_radius<HeatModel::RockyLinear>(
        k_1, k_2, heat_contact_radius(normal_force, radius, e_star));
}

// The radius of a particle pair's bracket under `rule`.
inline double heat_pair_radius(HeatContactRadius rule, double r_1, double r_2) {
    return rule == HeatContactRadius::Harmonic ? r_1 * r_2 / (r_1 + r_2) : std::sqrt(r_1 * r_2);
}

// What a conduction pass reads and updates: the particles (their
// temperatures and heat flows change) and the contacts of the force
// evaluation just done, as the System that owns the pass hands them over.
struct HeatInputs {
    ParticleStore& particles;
    const InteractionTable& table;
    const std::vector<Wall>& walls;
    const PairContacts& pairs;
    const WallContacts& wall_contacts;
    const MeshContacts& mesh_contacts;
    double dt;  // s
};

// The conduction state of a System: material constants, wall temperatures
// and the per-contact scratch of the pass. Set it up with enable_heat()
// (system.hpp).
class HeatConduction {
  public:
    HeatModel model = HeatModel::Chaudhuri;
    HeatContactRadius radius_rule = HeatContactRadius::Harmonic;
    std::vector<double> conductivity;   // per material index, W/(m K)
    std::vector<double> specific_heat;  // per material index, J/(kg K) (particle materials)
    // Per wall, K; NaN = adiabatic (no heat crosses the wall).
    std::vector<double> wall_temperature;

    static double adiabatic() { return std::numeric_limits<double>::quiet_NaN(); }
    bool wall_fixed(std::size_t wall) const {
        return wall < wall_temperature.size() && !std::isnan(wall_temperature[wall]);
    }

    // One pass over the contacts of the force evaluation just done (pairs,
    // wall and mesh contacts that overlap), then T += dt Q / (m c_p) for
    // every particle (6.6.2). Thread-count independent: every particle
    // sums its terms in an order fixed by the contact lists. Returns false
    // when a temperature is not finite afterwards.
    bool conduct(const HeatInputs& in, bool parallel);

    // Heat flow into each wall at the last pass, W (0 for adiabatic walls):
    // sum of h (T_p - T_w) over its contacts, negative while it heats the bed.
    const std::vector<double>& wall_heat_flow() const { return wall_heat_flow_; }
    // Largest dt sum_contacts(h) / (m c_p) of any particle over the run: the
    // explicit update damps every mode while it stays below 1 (it is unstable
    // above 2), so it tells how close the time step is to the thermal limit.
    double max_step_ratio() const { return max_step_ratio_; }

  private:
    std::vector<double> wall_heat_,
        wall_conductance_;  // per analytic wall contact: W into the particle, W/K
    std::vector<double> mesh_heat_,
        mesh_conductance_;                 // per mesh group, summed over its live slots
    std::vector<double> conductance_sum_;  // per particle, W/K
    std::vector<double> wall_heat_flow_;
    double max_step_ratio_ = 0.0;
};

}  // namespace grist

// Materials and the per-material-pair interaction table. Every pair property
// (E*, G*, damping constant from restitution, friction) is mixed once at set-up
// so the contact loop only indexes a flat array; the contact law of each pair
// is chosen here too, and the loop is dispatched once per batch of contacts
// sharing a law. Formulas: ../shared/docs/force-laws.md section 2.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace grist {

struct Material {
    std::string name;
    double density = 0.0;         // kg/m^3
    double youngs_modulus = 0.0;  // Pa
    double poisson_ratio = 0.0;   // -
    double shear_modulus() const { return youngs_modulus / (2.0 * (1.0 + poisson_ratio)); }
};

enum class NormalLaw : std::uint8_t { HertzMindlin, LinearSpring };
enum class RollingLaw : std::uint8_t { None, Cdt };

// The laws instantiated by the engine: one kernel per entry. Keep in sync
// with dispatch_law() in contact_kernels.hpp.
enum class LawId : std::uint8_t { HertzMindlin, HertzMindlinCdt, LinearSpring, LinearSpringCdt };
inline constexpr int kLawCount = 4;
const char* law_name(LawId law);
LawId law_id(NormalLaw normal, RollingLaw rolling);

// What a scene says about one pair of materials.
struct InteractionDef {
    NormalLaw normal = NormalLaw::HertzMindlin;
    double restitution = 0.5;        // -, in (0, 1]
    double friction = 0.5;           // static Coulomb coefficient mu_s
    double rolling_friction = 0.0;   // dimensionless mu_r (multiplies a radius); 0 = no rolling slot
    double characteristic_velocity = 1.0;  // m/s, linear-spring stiffness rule (force-laws.md 6.11)
};

// Mixed, ready-to-use constants of one ordered material pair.
struct PairParams {
    LawId law = LawId::HertzMindlin;
    double e_star = 0.0;       // Pa, equivalent Young's modulus
    double g_star = 0.0;       // Pa, equivalent shear modulus
    double beta = 0.0;         // ln e / sqrt(ln^2 e + pi^2), <= 0
    double hm_damping = 0.0;   // -2 sqrt(5/6) beta: c = hm_damping sqrt(S m*)
    double hm_stiffness_ratio_sqrt = 0.0;  // sqrt(S_t / S_n) = sqrt(4 G* / E*), so c_t = c_n sqrt(S_t/S_n)
    double friction = 0.0;
    double rolling_friction = 0.0;
    double characteristic_velocity = 1.0;
    double restitution = 1.0;
};

// beta of force-laws.md section 2.
double restitution_beta(double restitution);
// 1/E* = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j
double equivalent_youngs_modulus(const Material& a, const Material& b);
// 1/G* = (2 - nu_i)/G_i + (2 - nu_j)/G_j
double equivalent_shear_modulus(const Material& a, const Material& b);

class InteractionTable {
public:
    InteractionTable() = default;
    // `defs[a * n + b]` must be set for every pair; the table is symmetric.
    InteractionTable(const std::vector<Material>& materials, const std::vector<InteractionDef>& defs);

    std::size_t material_count() const { return count_; }
    const PairParams& get(std::uint16_t a, std::uint16_t b) const { return params_[a * count_ + b]; }
    const PairParams* data() const { return params_.data(); }

private:
    std::size_t count_ = 0;
    std::vector<PairParams> params_;
};

}  // namespace grist

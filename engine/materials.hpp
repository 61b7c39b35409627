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

enum class NormalLaw : std::uint8_t {
    HertzMindlin,      // force-laws.md 6.1
    LinearSpring,      // 6.11
    HystereticSpring,  // EDEM Walton-Braun, 6.9
    RockyHysteresis,   // Rocky linear hysteresis, 6.12
    Jkr,               // Hertz-Mindlin with JKR cohesion (EDEM), 6.7
};
// The tangential slot: the shared Coulomb-limited spring of 6.1.4 (one
// friction coefficient) or Rocky's elastic-frictional law with static and
// dynamic friction and a per-contact sliding flag (6.14).
enum class TangentialLaw : std::uint8_t {
    Mindlin,       // 6.1.4 (each normal law sets the stiffness)
    RockySliding,  // 6.14 static/dynamic state machine
};
enum class RollingLaw : std::uint8_t {
    None,
    Cdt,   // EDEM standard, 6.1.3 / 6.2.1
    Rvd,   // EDEM relative velocity dependent, 6.2.3
    Epsd,  // elastic-plastic spring-dashpot, 6.2.4
};

// The laws instantiated by the engine: one kernel per entry of kLawSpecs,
// the full cross product of the normal laws (with their variants) and the
// rolling models. The order groups the laws that share a per-contact array
// into one contiguous run of batches, so each array covers exactly that run
// (see the *_base offsets in contacts.hpp):
//   linear constants [LinearSpring, LinearSpringEpsd]
//   rolling state    [LinearSpringEpsd, RockySlidingAdhesionEpsd]   (EPSD)
//   normal state     [HystereticSpringEpsd, last]                   (hysteretic laws)
// The runs overlap where a law keeps two arrays; the static_asserts below
// check the grouping against the specs.
enum class LawId : std::uint8_t {
    HertzMindlin,
    HertzMindlinCdt,
    HertzMindlinRvd,
    HertzMindlinCohesion,  // + linear cohesion (6.8)
    HertzMindlinCdtCohesion,
    HertzMindlinRvdCohesion,
    Jkr,  // Hertz-Mindlin + JKR (6.7), interaction range -delta_c
    JkrCdt,
    JkrRvd,
    LinearSpring,  // first of the linear-constants run
    LinearSpringCdt,
    LinearSpringRvd,
    LinearSpringEpsd,  // last linear, first rolling-state law
    HertzMindlinEpsd,
    HertzMindlinEpsdCohesion,
    JkrEpsd,
    HystereticSpringEpsd,  // first of the normal-state run
    RockyHysteresisEpsd,
    RockySlidingEpsd,
    RockyAdhesionEpsd,
    RockySlidingAdhesionEpsd,  // last rolling-state law
    HystereticSpring,
    HystereticSpringCdt,
    HystereticSpringRvd,
    RockyHysteresis,
    RockyHysteresisCdt,
    RockyHysteresisRvd,
    RockySliding,  // Rocky hysteresis + Rocky tangential (6.14)
    RockySlidingCdt,
    RockySlidingRvd,
    RockyAdhesion,  // Rocky hysteresis + Rocky adhesion (6.13), interaction range delta_adh
    RockyAdhesionCdt,
    RockyAdhesionRvd,
    RockySlidingAdhesion,  // ... + Rocky tangential
    RockySlidingAdhesionCdt,
    RockySlidingAdhesionRvd,  // last of the normal-state run
};
inline constexpr int kLawCount = 36;

// What each LawId combines; row k describes LawId k.
struct LawSpec {
    LawId id;
    NormalLaw normal;
    RollingLaw rolling;
    bool cohesive = false;  // linear cohesion (6.8)
    TangentialLaw tangential = TangentialLaw::Mindlin;
    bool adhesive = false;  // Rocky adhesion (6.13)
    const char* name = "";
};
namespace law_spec_detail {
using N = NormalLaw;
using R = RollingLaw;
using T = TangentialLaw;
}  // namespace law_spec_detail
inline constexpr LawSpec kLawSpecs[kLawCount] = {
    {LawId::HertzMindlin, law_spec_detail::N::HertzMindlin, law_spec_detail::R::None, false,
     law_spec_detail::T::Mindlin, false, "hertz_mindlin"},
    {LawId::HertzMindlinCdt, law_spec_detail::N::HertzMindlin, law_spec_detail::R::Cdt, false,
     law_spec_detail::T::Mindlin, false, "hertz_mindlin+cdt"},
    {LawId::HertzMindlinRvd, law_spec_detail::N::HertzMindlin, law_spec_detail::R::Rvd, false,
     law_spec_detail::T::Mindlin, false, "hertz_mindlin+rvd"},
    {LawId::HertzMindlinCohesion, law_spec_detail::N::HertzMindlin, law_spec_detail::R::None, true,
     law_spec_detail::T::Mindlin, false, "hertz_mindlin+cohesion"},
    {LawId::HertzMindlinCdtCohesion, law_spec_detail::N::HertzMindlin, law_spec_detail::R::Cdt,
     true, law_spec_detail::T::Mindlin, false, "hertz_mindlin+cdt+cohesion"},
    {LawId::HertzMindlinRvdCohesion, law_spec_detail::N::HertzMindlin, law_spec_detail::R::Rvd,
     true, law_spec_detail::T::Mindlin, false, "hertz_mindlin+rvd+cohesion"},
    {LawId::Jkr, law_spec_detail::N::Jkr, law_spec_detail::R::None, false,
     law_spec_detail::T::Mindlin, false, "jkr"},
    {LawId::JkrCdt, law_spec_detail::N::Jkr, law_spec_detail::R::Cdt, false,
     law_spec_detail::T::Mindlin, false, "jkr+cdt"},
    {LawId::JkrRvd, law_spec_detail::N::Jkr, law_spec_detail::R::Rvd, false,
     law_spec_detail::T::Mindlin, false, "jkr+rvd"},
    {LawId::LinearSpring, law_spec_detail::N::LinearSpring, law_spec_detail::R::None, false,
     law_spec_detail::T::Mindlin, false, "linear_spring"},
    {LawId::LinearSpringCdt, law_spec_detail::N::LinearSpring, law_spec_detail::R::Cdt, false,
     law_spec_detail::T::Mindlin, false, "linear_spring+cdt"},
    {LawId::LinearSpringRvd, law_spec_detail::N::LinearSpring, law_spec_detail::R::Rvd, false,
     law_spec_detail::T::Mindlin, false, "linear_spring+rvd"},
    {LawId::LinearSpringEpsd, law_spec_detail::N::LinearSpring, law_spec_detail::R::Epsd, false,
     law_spec_detail::T::Mindlin, false, "linear_spring+epsd"},
    {LawId::HertzMindlinEpsd, law_spec_detail::N::HertzMindlin, law_spec_detail::R::Epsd, false,
     law_spec_detail::T::Mindlin, false, "hertz_mindlin+epsd"},
    {LawId::HertzMindlinEpsdCohesion, law_spec_detail::N::HertzMindlin, law_spec_detail::R::Epsd,
     true, law_spec_detail::T::Mindlin, false, "hertz_mindlin+epsd+cohesion"},
    {LawId::JkrEpsd, law_spec_detail::N::Jkr, law_spec_detail::R::Epsd, false,
     law_spec_detail::T::Mindlin, false, "jkr+epsd"},
    {LawId::HystereticSpringEpsd, law_spec_detail::N::HystereticSpring, law_spec_detail::R::Epsd,
     false, law_spec_detail::T::Mindlin, false, "hysteretic_spring+epsd"},
    {LawId::RockyHysteresisEpsd, law_spec_detail::N::RockyHysteresis, law_spec_detail::R::Epsd,
     false, law_spec_detail::T::Mindlin, false, "rocky_linear_hysteresis+epsd"},
    {LawId::RockySlidingEpsd, law_spec_detail::N::RockyHysteresis, law_spec_detail::R::Epsd, false,
     law_spec_detail::T::RockySliding, false, "rocky_linear_hysteresis+rocky_tangential+epsd"},
    {LawId::RockyAdhesionEpsd, law_spec_detail::N::RockyHysteresis, law_spec_detail::R::Epsd, false,
     law_spec_detail::T::Mindlin, true, "rocky_linear_hysteresis+epsd+adhesion"},
    {LawId::RockySlidingAdhesionEpsd, law_spec_detail::N::RockyHysteresis, law_spec_detail::R::Epsd,
     false, law_spec_detail::T::RockySliding, true,
     "rocky_linear_hysteresis+rocky_tangential+epsd+adhesion"},
    {LawId::HystereticSpring, law_spec_detail::N::HystereticSpring, law_spec_detail::R::None, false,
     law_spec_detail::T::Mindlin, false, "hysteretic_spring"},
    {LawId::HystereticSpringCdt, law_spec_detail::N::HystereticSpring, law_spec_detail::R::Cdt,
     false, law_spec_detail::T::Mindlin, false, "hysteretic_spring+cdt"},
    {LawId::HystereticSpringRvd, law_spec_detail::N::HystereticSpring, law_spec_detail::R::Rvd,
     false, law_spec_detail::T::Mindlin, false, "hysteretic_spring+rvd"},
    {LawId::RockyHysteresis, law_spec_detail::N::RockyHysteresis, law_spec_detail::R::None, false,
     law_spec_detail::T::Mindlin, false, "rocky_linear_hysteresis"},
    {LawId::RockyHysteresisCdt, law_spec_detail::N::RockyHysteresis, law_spec_detail::R::Cdt, false,
     law_spec_detail::T::Mindlin, false, "rocky_linear_hysteresis+cdt"},
    {LawId::RockyHysteresisRvd, law_spec_detail::N::RockyHysteresis, law_spec_detail::R::Rvd, false,
     law_spec_detail::T::Mindlin, false, "rocky_linear_hysteresis+rvd"},
    {LawId::RockySliding, law_spec_detail::N::RockyHysteresis, law_spec_detail::R::None, false,
     law_spec_detail::T::RockySliding, false, "rocky_linear_hysteresis+rocky_tangential"},
    {LawId::RockySlidingCdt, law_spec_detail::N::RockyHysteresis, law_spec_detail::R::Cdt, false,
     law_spec_detail::T::RockySliding, false, "rocky_linear_hysteresis+rocky_tangential+cdt"},
    {LawId::RockySlidingRvd, law_spec_detail::N::RockyHysteresis, law_spec_detail::R::Rvd, false,
     law_spec_detail::T::RockySliding, false, "rocky_linear_hysteresis+rocky_tangential+rvd"},
    {LawId::RockyAdhesion, law_spec_detail::N::RockyHysteresis, law_spec_detail::R::None, false,
     law_spec_detail::T::Mindlin, true, "rocky_linear_hysteresis+adhesion"},
    {LawId::RockyAdhesionCdt, law_spec_detail::N::RockyHysteresis, law_spec_detail::R::Cdt, false,
     law_spec_detail::T::Mindlin, true, "rocky_linear_hysteresis+cdt+adhesion"},
    {LawId::RockyAdhesionRvd, law_spec_detail::N::RockyHysteresis, law_spec_detail::R::Rvd, false,
     law_spec_detail::T::Mindlin, true, "rocky_linear_hysteresis+rvd+adhesion"},
    {LawId::RockySlidingAdhesion, law_spec_detail::N::RockyHysteresis, law_spec_detail::R::None,
     false, law_spec_detail::T::RockySliding, true,
     "rocky_linear_hysteresis+rocky_tangential+adhesion"},
    {LawId::RockySlidingAdhesionCdt, law_spec_detail::N::RockyHysteresis, law_spec_detail::R::Cdt,
     false, law_spec_detail::T::RockySliding, true,
     "rocky_linear_hysteresis+rocky_tangential+cdt+adhesion"},
    {LawId::RockySlidingAdhesionRvd, law_spec_detail::N::RockyHysteresis, law_spec_detail::R::Rvd,
     false, law_spec_detail::T::RockySliding, true,
     "rocky_linear_hysteresis+rocky_tangential+rvd+adhesion"},
};
inline constexpr const LawSpec& law_spec(LawId law) {
    return kLawSpecs[static_cast<int>(law)];
}

inline constexpr LawId kFirstLinearLaw = LawId::LinearSpring;
inline constexpr LawId kLastLinearLaw = LawId::LinearSpringEpsd;
inline constexpr LawId kFirstNormalStateLaw = LawId::HystereticSpringEpsd;
inline constexpr LawId kLastNormalStateLaw = LawId::RockySlidingAdhesionRvd;
inline constexpr LawId kFirstRollingStateLaw = LawId::LinearSpringEpsd;
inline constexpr LawId kLastRollingStateLaw = LawId::RockySlidingAdhesionEpsd;

// The table and the runs agree: row k is LawId k, every law that keeps an
// array lies in its run and no other law does.
inline constexpr bool law_specs_consistent() {
    auto in = [](int k, LawId lo, LawId hi) {
        return k >= static_cast<int>(lo) && k <= static_cast<int>(hi);
    };
    for (int k = 0; k < kLawCount; ++k) {
        const LawSpec& s = kLawSpecs[k];
        if (static_cast<int>(s.id) != k) return false;
        if ((s.normal == NormalLaw::LinearSpring) != in(k, kFirstLinearLaw, kLastLinearLaw))
            return false;
        const bool normal_state =
            s.normal == NormalLaw::HystereticSpring || s.normal == NormalLaw::RockyHysteresis;
        if (normal_state != in(k, kFirstNormalStateLaw, kLastNormalStateLaw)) return false;
        if ((s.rolling == RollingLaw::Epsd) != in(k, kFirstRollingStateLaw, kLastRollingStateLaw))
            return false;
        if (s.adhesive && s.normal != NormalLaw::RockyHysteresis) return false;
        if (s.tangential == TangentialLaw::RockySliding && s.normal != NormalLaw::RockyHysteresis)
            return false;
        if (s.cohesive && s.normal != NormalLaw::HertzMindlin) return false;
    }
    return true;
}
static_assert(law_specs_consistent(), "kLawSpecs, LawId and the per-contact array runs disagree");

const char* law_name(LawId law);
// The instantiated law for a combination; throws std::invalid_argument for
// one that is not in LawId (e.g. linear spring with RVD rolling).
LawId law_id(NormalLaw normal, RollingLaw rolling, bool cohesion = false,
             TangentialLaw tangential = TangentialLaw::Mindlin, bool adhesion = false);

// Default yield strength of the hysteretic spring when the scene gives none
// (force-laws.md 6.9, section 9 point 1). UNCONFIRMED: the source shows only
// the symbols "4, E, 15, R, 1, 70" and the "< 100 Pa -> 0.003 E" fallback.
enum class YieldDefault : std::uint8_t {
    HertzSecant,  // Y = (4/15) E / sqrt(70) (= 0.03187 E), then < 100 Pa -> 0.003 E (the "plausible
                  // reading")
    Required,     // no default: a pair without yield_strength is an error
};
double default_yield_strength(double youngs_modulus, YieldDefault rule);

// RVD rolling form (force-laws.md 6.2.3, section 9 point 5).
enum class RvdForm : std::uint8_t {
    Relative,     // omega_i - omega_j, tau_j = -tau_i (the recommended, physical form; default)
    EdemLiteral,  // omega_i + omega_j, tau_j = tau_i, as printed by EDEM (UNCONFIRMED physics)
};

// Which stiffness multiplies the overlap increment on the loading branch of
// the Rocky linear hysteresis (force-laws.md 6.12, section 9 point 2).
// UNCONFIRMED; K_nu reproduces Walton-Braun reloading.
enum class RockyReload : std::uint8_t { Unloading /* K_nu, default */, Loading /* K_nl */ };

// Rocky adhesion model (force-laws.md 6.13).
enum class RockyAdhesion : std::uint8_t {
    None,
    Constant,  // F_a = -f_a g min(m_i, m_j)
    Linear,    // F_a = -k_a K_nl (s_n + delta_adh)
};

// What a scene says about one pair of materials.
struct InteractionDef {
    NormalLaw normal = NormalLaw::HertzMindlin;
    double restitution = 0.5;       // -, in (0, 1]
    double friction = 0.5;          // static Coulomb coefficient mu_s
    double rolling_friction = 0.0;  // dimensionless mu_r (multiplies a radius); 0 = no rolling slot
    RollingLaw rolling = RollingLaw::Cdt;  // the rolling model used when rolling_friction > 0
    double characteristic_velocity = 1.0;  // m/s, linear-spring stiffness rule (force-laws.md 6.11)
    // Hysteretic spring (6.9).
    double yield_strength = 0.0;  // Pa, min(Y_1, Y_2) of the pair; 0 = from `yield_default`
    YieldDefault yield_default = YieldDefault::HertzSecant;
    double damping_factor = 0.0;  // b_n in [0, 1]; 0 keeps e = sqrt(K1/K2) exact (section 7)
    double tangential_stiffness_factor = 1.0;  // gamma_t: k_t = gamma_t K1
    // Rocky linear hysteresis (6.12).
    double unloading_floor = 0.0;  // lambda >= 0 (UNCONFIRMED value; 0 gives e = epsilon exactly)
    RockyReload reload = RockyReload::Unloading;
    double tangential_stiffness_ratio = 1.0;  // r_K: K_tau = r_K K_nl (6.14, UNCONFIRMED default 1)
    // Rolling variants (6.2).
    RvdForm rvd_form = RvdForm::Relative;
    double rolling_damping = 0.3;  // EPSD eta_r (section 9 point 12: 0.3 UNCONFIRMED)
    // Linear cohesion (6.8): J/m^3; > 0 selects a cohesive Hertz-Mindlin law.
    double cohesion_energy_density = 0.0;
    // Rocky elastic-frictional tangential law (6.14), rocky_linear_hysteresis only:
    // `friction` is mu_s, `dynamic_friction` mu_d (<= mu_s; < 0 = equal to mu_s).
    TangentialLaw tangential = TangentialLaw::Mindlin;
    double dynamic_friction = -1.0;
    // Rocky adhesion (6.13), rocky_linear_hysteresis only.
    RockyAdhesion adhesion = RockyAdhesion::None;
    double adhesion_distance = 0.0;         // delta_adh, m (> 0 with adhesion)
    double adhesion_force_fraction = 0.0;   // f_a (constant model)
    double adhesion_stiffness_ratio = 0.0;  // k_a (linear model)
    double adhesion_gravity = 9.81;  // g of the constant model, m/s^2 (the scene's |gravity|)
    // JKR (6.7): surface energy gamma, J/m^2 (EDEM's form: work of adhesion 2 gamma).
    double surface_energy = 0.0;
};

// Mixed, ready-to-use constants of one ordered material pair (a, b): the
// entries that are not symmetric (Rocky's inv_youngs_i/j) belong to a = the
// contact's particle i and b = its partner j or the wall.
struct PairParams {
    LawId law = LawId::HertzMindlin;
    double e_star = 0.0;      // Pa, equivalent Young's modulus
    double g_star = 0.0;      // Pa, equivalent shear modulus
    double beta = 0.0;        // ln e / sqrt(ln^2 e + pi^2), <= 0
    double hm_damping = 0.0;  // -2 sqrt(5/6) beta: c = hm_damping sqrt(S m*)
    double hm_stiffness_ratio_sqrt =
        0.0;  // sqrt(S_t / S_n) = sqrt(4 G* / E*), so c_t = c_n sqrt(S_t/S_n)
    double friction = 0.0;
    double rolling_friction = 0.0;
    double characteristic_velocity = 1.0;
    double restitution = 1.0;
    // Hysteretic spring (6.9): K1 = hyst_k1_per_radius R*, K2 = hyst_k2_ratio K1.
    double hyst_k1_per_radius = 0.0;      // 5 min(Y_1, Y_2), Pa
    double hyst_k2_ratio = 1.0;           // 1 / e^2
    double hyst_damping = 0.0;            // b_n (-2 beta): c_n = hyst_damping sqrt(m* k)
    double hyst_tangential_factor = 1.0;  // gamma_t
    double linear_damping =
        0.0;  // -2 beta = sqrt(4 / (1 + (pi/ln e)^2)): c = linear_damping sqrt(m* k)
    // Rocky linear hysteresis (6.12).
    double inv_youngs_i = 0.0, inv_youngs_j = 0.0;  // 1/E of a and b (K_p = E L, L = 2R)
    double rocky_unload_ratio = 1.0;                // K_nu / K_nl = 1 / epsilon^2
    double rocky_reload_ratio = 1.0;  // stiffness of the loading increment / K_nl (K_nu or K_nl)
    double rocky_floor = 0.0;         // lambda
    double rocky_tangential_ratio = 1.0;  // r_K
    // Rolling variants (6.2).
    double rvd_sign = 1.0;         // +1: omega_i - omega_j, tau_j = -tau_i; -1: EDEM literal
    double rolling_damping = 0.0;  // EPSD eta_r
    // Linear cohesion (6.8): F_coh = cohesion_energy_density pi R* delta (V2 area).
    double cohesion_energy_density = 0.0;
    // Rocky tangential (6.14): friction = mu_s, dynamic_friction = mu_d.
    double dynamic_friction = 0.0;
    // Rocky adhesion (6.13): F_a = -(adhesion_force + adhesion_linear K_nl (s +
    // adhesion_distance)), adhesion_force = f_a g (times min(m_i, m_j) in the kernel); one model's
    // constant is zero, so the kernel has no branch on the model.
    double adhesion_distance = 0.0;
    double adhesion_force_per_mass = 0.0;  // f_a g, m/s^2
    double adhesion_linear = 0.0;          // k_a
    // JKR (6.7).
    double surface_energy = 0.0;
    // JKR range: -delta_c = c cbrt(R*) (a_c grows as R*^(2/3)); this is c^3,
    // so the candidate test compares gap^3 < c^3 R* with no cube root.
    double jkr_range_cubed_per_radius = 0.0;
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
    InteractionTable(const std::vector<Material>& materials,
                     const std::vector<InteractionDef>& defs);

    std::size_t material_count() const { return count_; }
    const PairParams& get(std::uint16_t a, std::uint16_t b) const {
        return params_[a * count_ + b];
    }
    const PairParams* data() const { return params_.data(); }

  private:
    std::size_t count_ = 0;
    std::vector<PairParams> params_;
};

}  // namespace grist

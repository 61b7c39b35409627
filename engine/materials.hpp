// Materials and the per-material-pair interaction table. Every pair property
// (E*, G*, damping constant from restitution, friction) is mixed once at set-up
// so the contact loop only indexes a flat array; the contact law of each pair
// is chosen here too, and the loop is dispatched once per batch of contacts
// sharing a law. Formulas: ../shared/docs/force-laws.md section 2.
#pragma once

#include <array>
#include <cstdint>
#include <iterator>
#include <stdexcept>
#include <string>
#include <string_view>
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
    Cdt,          // EDEM standard, 6.1.3 / 6.2.1
    Rvd,          // EDEM relative velocity dependent, 6.2.3
    Epsd,         // elastic-plastic spring-dashpot, 6.2.4
    LiggghtsCdt,  // LIGGGHTS `rolling_friction cdt`, 6.2.2
};

// The laws instantiated by the engine: one kernel per entry of kLawSpecs,
// the full cross product of the normal-law families (a normal law with its
// variants, kLawFamilies) and the rolling models (kRollingModels), generated
// here at compile time. A new family or rolling model is one row of its
// list (and its slot in contact_law_body.hpp): the table, the law count,
// the names, the per-contact array runs and the AVX-512 instantiations
// (one GRIST_SIMD_KERNELS line per index) follow.
//
// The order groups the laws that share a per-contact array into one
// contiguous run of batches, so each array covers exactly that run (see the
// *_base offsets in contacts.hpp): laws with neither array first, then the
// linear spring's (its constants), the linear spring with EPSD (constants
// and rolling spring), EPSD alone, EPSD with a normal state, the normal
// state alone; within a group by family, then rolling model. The runs
// overlap where a law keeps two arrays; law_specs_consistent checks them.

// A normal law with its variant flags, and the parts of its name around
// the rolling model's ("hertz_mindlin" "+cdt" "+cohesion").
struct LawFamily {
    NormalLaw normal;
    bool cohesive = false;  // linear cohesion (6.8)
    TangentialLaw tangential = TangentialLaw::Mindlin;
    bool adhesive = false;  // Rocky adhesion (6.13)
    const char* name_before = "";
    const char* name_after = "";
};
inline constexpr LawFamily kLawFamilies[] = {
    {NormalLaw::HertzMindlin, false, TangentialLaw::Mindlin, false, "hertz_mindlin", ""},
    {NormalLaw::HertzMindlin, true, TangentialLaw::Mindlin, false, "hertz_mindlin", "+cohesion"},
    {NormalLaw::Jkr, false, TangentialLaw::Mindlin, false, "jkr", ""},
    {NormalLaw::LinearSpring, false, TangentialLaw::Mindlin, false, "linear_spring", ""},
    {NormalLaw::HystereticSpring, false, TangentialLaw::Mindlin, false, "hysteretic_spring", ""},
    {NormalLaw::RockyHysteresis, false, TangentialLaw::Mindlin, false, "rocky_linear_hysteresis",
     ""},
    {NormalLaw::RockyHysteresis, false, TangentialLaw::RockySliding, false,
     "rocky_linear_hysteresis+rocky_tangential", ""},
    {NormalLaw::RockyHysteresis, false, TangentialLaw::Mindlin, true, "rocky_linear_hysteresis",
     "+adhesion"},
    {NormalLaw::RockyHysteresis, false, TangentialLaw::RockySliding, true,
     "rocky_linear_hysteresis+rocky_tangential", "+adhesion"},
};
struct RollingModel {
    RollingLaw law;
    const char* name = "";  // its part of the law's name: "+" and its scene value (rolling_model)
};
inline constexpr RollingModel kRollingModels[] = {{RollingLaw::None, ""},
                                                  {RollingLaw::Cdt, "+cdt"},
                                                  {RollingLaw::Rvd, "+rvd"},
                                                  {RollingLaw::Epsd, "+epsd"},
                                                  {RollingLaw::LiggghtsCdt, "+cdt_liggghts"}};

inline constexpr int kLawCount =
    static_cast<int>(std::size(kLawFamilies) * std::size(kRollingModels));

// A law's index in kLawSpecs (the kernels' dispatch key and the contact
// lists' batch order).
enum class LawId : std::uint8_t {};

// What each LawId combines; row k describes LawId k.
struct LawSpec {
    LawId id{};
    NormalLaw normal{};
    RollingLaw rolling{};
    bool cohesive = false;
    TangentialLaw tangential = TangentialLaw::Mindlin;
    bool adhesive = false;
    const char* name = "";
};

namespace law_table_detail {
inline constexpr bool keeps_normal_state(NormalLaw n) {
    return n == NormalLaw::HystereticSpring || n == NormalLaw::RockyHysteresis;
}
// The run group of family f with rolling model r (the order above).
inline constexpr int group(const LawFamily& f, RollingLaw r) {
    const bool linear = f.normal == NormalLaw::LinearSpring, epsd = r == RollingLaw::Epsd,
               state = keeps_normal_state(f.normal);
    if (linear) return epsd ? 2 : 1;
    if (epsd) return state ? 4 : 3;
    return state ? 5 : 0;
}
struct Combination {
    int family = 0, rolling = 0;
};
inline constexpr std::array<Combination, kLawCount> order() {
    std::array<Combination, kLawCount> out{};
    int k = 0;
    for (int g = 0; g <= 5; ++g)
        for (int f = 0; f < static_cast<int>(std::size(kLawFamilies)); ++f)
            for (int r = 0; r < static_cast<int>(std::size(kRollingModels)); ++r)
                if (group(kLawFamilies[f], kRollingModels[r].law) == g) out[k++] = {f, r};
    return out;
}
inline constexpr std::array<Combination, kLawCount> kOrder = order();
struct Name {
    char text[80]{};
};
inline constexpr std::array<Name, kLawCount> names() {
    std::array<Name, kLawCount> out{};
    for (int k = 0; k < kLawCount; ++k) {
        int n = 0;
        for (const char* part :
             {kLawFamilies[kOrder[k].family].name_before, kRollingModels[kOrder[k].rolling].name,
              kLawFamilies[kOrder[k].family].name_after})
            for (const char* c = part; *c; ++c) out[k].text[n++] = *c;
    }
    return out;
}
inline constexpr std::array<Name, kLawCount> kNames = names();
inline constexpr std::array<LawSpec, kLawCount> specs() {
    std::array<LawSpec, kLawCount> out{};
    for (int k = 0; k < kLawCount; ++k) {
        const LawFamily& f = kLawFamilies[kOrder[k].family];
        out[k] = {static_cast<LawId>(k),
                  f.normal,
                  kRollingModels[kOrder[k].rolling].law,
                  f.cohesive,
                  f.tangential,
                  f.adhesive,
                  kNames[k].text};
    }
    return out;
}
}  // namespace law_table_detail

inline constexpr std::array<LawSpec, kLawCount> kLawSpecs = law_table_detail::specs();
static_assert(kLawCount <= 256, "LawId is one byte");

inline constexpr const LawSpec& law_spec(LawId law) {
    return kLawSpecs[static_cast<int>(law)];
}

const char* law_name(LawId law);
// The instantiated law for a combination (usable in constant expressions);
// throws std::invalid_argument for one that kLawFamilies x kRollingModels
// lacks (e.g. linear cohesion with JKR).
constexpr LawId law_id(NormalLaw normal, RollingLaw rolling, bool cohesion = false,
                       TangentialLaw tangential = TangentialLaw::Mindlin, bool adhesion = false) {
    for (const LawSpec& s : kLawSpecs)
        if (s.normal == normal && s.rolling == rolling && s.cohesive == cohesion &&
            s.tangential == tangential && s.adhesive == adhesion)
            return s.id;
    if (tangential == TangentialLaw::RockySliding && normal != NormalLaw::RockyHysteresis)
        throw std::invalid_argument(
            "contact law not available: the rocky tangential model goes with "
            "rocky_linear_hysteresis only");
    if (adhesion && normal != NormalLaw::RockyHysteresis)
        throw std::invalid_argument(
            "contact law not available: rocky adhesion goes with rocky_linear_hysteresis only");
    if (cohesion && normal != NormalLaw::HertzMindlin)
        throw std::invalid_argument(
            "contact law not available: linear cohesion goes with hertz_mindlin only");
    throw std::invalid_argument(
        "contact law not available: no such combination of normal law, rolling model and "
        "variants");
}

// The runs of the per-contact arrays (contacts.hpp): first and last law of each.
namespace law_table_detail {
template <class Pred>
constexpr LawId first_where(Pred p) {
    for (const LawSpec& s : kLawSpecs)
        if (p(s)) return s.id;
    return LawId{};
}
template <class Pred>
constexpr LawId last_where(Pred p) {
    LawId last{};
    for (const LawSpec& s : kLawSpecs)
        if (p(s)) last = s.id;
    return last;
}
inline constexpr auto is_linear = [](const LawSpec& s) {
    return s.normal == NormalLaw::LinearSpring;
};
inline constexpr auto has_state = [](const LawSpec& s) { return keeps_normal_state(s.normal); };
inline constexpr auto has_rolling = [](const LawSpec& s) { return s.rolling == RollingLaw::Epsd; };
}  // namespace law_table_detail
inline constexpr LawId kFirstLinearLaw = law_table_detail::first_where(law_table_detail::is_linear);
inline constexpr LawId kLastLinearLaw = law_table_detail::last_where(law_table_detail::is_linear);
inline constexpr LawId kFirstNormalStateLaw =
    law_table_detail::first_where(law_table_detail::has_state);
inline constexpr LawId kLastNormalStateLaw =
    law_table_detail::last_where(law_table_detail::has_state);
inline constexpr LawId kFirstRollingStateLaw =
    law_table_detail::first_where(law_table_detail::has_rolling);
inline constexpr LawId kLastRollingStateLaw =
    law_table_detail::last_where(law_table_detail::has_rolling);

// The table and the runs agree: row k is LawId k, every law that keeps an
// array lies in its run and no other law does, the names are distinct.
inline constexpr bool law_specs_consistent() {
    auto in = [](int k, LawId lo, LawId hi) {
        return k >= static_cast<int>(lo) && k <= static_cast<int>(hi);
    };
    for (int k = 0; k < kLawCount; ++k) {
        const LawSpec& s = kLawSpecs[k];
        if (static_cast<int>(s.id) != k) return false;
        if ((s.normal == NormalLaw::LinearSpring) != in(k, kFirstLinearLaw, kLastLinearLaw))
            return false;
        if (law_table_detail::keeps_normal_state(s.normal) !=
            in(k, kFirstNormalStateLaw, kLastNormalStateLaw))
            return false;
        if ((s.rolling == RollingLaw::Epsd) != in(k, kFirstRollingStateLaw, kLastRollingStateLaw))
            return false;
        if (s.adhesive && s.normal != NormalLaw::RockyHysteresis) return false;
        if (s.tangential == TangentialLaw::RockySliding && s.normal != NormalLaw::RockyHysteresis)
            return false;
        if (s.cohesive && s.normal != NormalLaw::HertzMindlin) return false;
        for (int j = 0; j < k; ++j)
            if (std::string_view(kLawSpecs[j].name) == s.name) return false;
    }
    return true;
}
static_assert(law_specs_consistent(), "kLawSpecs and the per-contact array runs disagree");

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
    LawId law{};              // kLawSpecs[0]: hertz_mindlin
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

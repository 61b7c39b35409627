// Single force evaluations against the worked checks of force-laws.md:
// Hertz-Mindlin (6.1.8, validation 8.4), the EDEM linear-spring example
// (6.11, validation 8.6), CDT rolling (6.1.3), pair mixing (section 2) and
// the time-step formulas (section 4, validation 8.15). Tolerance 1e-6
// relative (force-laws.md section 8: "pure-function tests 1e-6 relative").
#include <gtest/gtest.h>

#include <cstring>

#include <cmath>

#include "contact_laws.hpp"
#include "test_support.hpp"
#include "timestep.hpp"

namespace grist {
namespace {

constexpr double kRel = 1e-6;

void expect_rel(double actual, double expected, double rel = kRel) {
    EXPECT_NEAR(actual, expected, std::fabs(expected) * rel) << "expected " << expected;
}

// Chung & Ooi glass, force-laws.md 6.1.8.
struct GlassPair {
    Material glass{"glass", 2800.0, 4.8e10, 0.20};
    InteractionTable table;
    GlassPair() {
        InteractionDef d;
        d.restitution = 0.5;
        d.friction = 0.35;
        table = InteractionTable({glass}, {d});
    }
};

TEST(HertzMindlin, WorkedCheck_6_1_8) {
    GlassPair pair;
    const PairParams& p = pair.table.get(0, 0);
    expect_rel(p.e_star, 2.5e10);
    expect_rel(p.g_star, 5.555556e9);
    expect_rel(p.beta, -0.215454, 5e-6);  // the source gives 6 digits

    const double R = 0.010, delta = 1.0e-5;
    const double m = testing::sphere_mass(R, 2800.0);
    expect_rel(m, 1.172861e-2);
    ContactGeometry g{};
    g.normal = {1, 0, 0};
    g.overlap = delta;
    g.contact_velocity = {0.1, 0.05, 0.0};
    g.r_eff = R / 2;
    g.m_eff = m / 2;
    g.lever_i = g.lever_j = R - delta / 2;
    g.rolling_radius_i = g.rolling_radius_j = R;
    g.size_i = g.size_j = 2.0 * R;
    Vec3 xi{0, 2.0e-6, 0};  // history after the advance step: evaluate with dt = 0
    const ContactResult r =
        ContactLaw<NormalLaw::HertzMindlin, RollingLaw::None>::apply(p, g, 0.0, {}, xi);
    expect_rel(r.normal_force, 84.60791);
    expect_rel(r.force_i.x, -84.60791);
    expect_rel(r.force_i.y, -24.62429);
    EXPECT_EQ(r.force_i.z, 0.0);
    expect_rel(r.torque_i.z, -0.2461198);
    EXPECT_EQ(r.torque_i.x, 0.0);
    // Sticking: below mu_s F_n = 29.61277 N, so the spring is not rescaled.
    EXPECT_EQ(xi.y, 2.0e-6);

    // Mirrored call (swap i and j): F_j = -F_i and the torque on j matches.
    ContactGeometry gj = g;
    gj.normal = {-1, 0, 0};
    gj.contact_velocity = -g.contact_velocity;
    Vec3 xj{0, -2.0e-6, 0};
    const ContactResult rj =
        ContactLaw<NormalLaw::HertzMindlin, RollingLaw::None>::apply(p, gj, 0.0, {}, xj);
    expect_rel(rj.force_i.x, -r.force_i.x);
    expect_rel(rj.force_i.y, -r.force_i.y);
    expect_rel(rj.torque_i.z, r.torque_j.z);
    expect_rel(r.torque_j.z, r.torque_i.z);  // equal spheres: T_j = T_i = cross(r, F_t)
}

// Torques are r x F with each body's whole arm (contact_law_body.hpp): a
// contact point off the normal through the centres (a non-spherical body,
// OffsetContactGeometry) turns the normal force too. Closed form: tau_i =
// arm_i x F_i, tau_j = arm_j x (-F_i), with arm_i = lever_i n + offset_i and
// arm_j = -lever_j n + offset_j; the same law, the same force as without
// the offsets. Tolerance 1e-14 relative (round-off of a few products).
TEST(HertzMindlin, TorqueIsArmCrossForceForOffsetContactPoints) {
    const InteractionTable table({Material{"glass", 2800.0, 4.8e10, 0.20}}, {InteractionDef{}});
    const PairParams& p = table.get(0, 0);
    OffsetContactGeometry g{};
    g.normal = {0, 0, 1};
    g.overlap = 2e-5;
    g.contact_velocity = {0.2, -0.1, -0.3};
    g.r_eff = 2e-3;
    g.m_eff = 1e-4;
    g.lever_i = 3e-3;
    g.lever_j = 1e-3;
    g.offset_i = {1e-3, -2e-3, 0};
    g.offset_j = {-5e-4, 1e-3, 0};
    Vec3 xi{}, xi_sphere{};
    const ContactResult r =
        ContactLaw<NormalLaw::HertzMindlin, RollingLaw::None>::apply(p, g, 1e-6, {}, xi);
    const ContactGeometry& sphere = g;  // the same contact without the offsets
    const ContactResult r0 = ContactLaw<NormalLaw::HertzMindlin, RollingLaw::None>::apply(
        p, sphere, 1e-6, {}, xi_sphere);
    EXPECT_EQ(std::memcmp(&r.force_i, &r0.force_i, sizeof(Vec3)), 0);
    const Vec3 arm_i = g.lever_i * g.normal + g.offset_i;
    const Vec3 arm_j = -g.lever_j * g.normal + g.offset_j;
    const Vec3 t_i = cross(arm_i, r.force_i), t_j = cross(arm_j, -r.force_i);
    const double scale = norm(r.force_i) * 3e-3;
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(r.torque_i[k], t_i[k], 1e-14 * scale) << k;
        EXPECT_NEAR(r.torque_j[k], t_j[k], 1e-14 * scale) << k;
    }
    // The normal force has a lever through the offsets: the torque differs
    // from the sphere's by offset x F.
    EXPECT_GT(norm(r.torque_i - r0.torque_i), 1e-3 * norm(r0.torque_i));
}

// force-laws.md 6.1.4 steps 3-4 with Grist's spring rule at the limit
// (ContactLaw::apply): |F_t| = mu F_n; the spring keeps its direction and is
// shortened, if longer, to mu F_n / S_t. 6.1.8's glass pair at delta = 1e-5 m
// (F_n = F_n_el = 74.5356 N, no normal velocity; S_t = 9.938080e6 N/m,
// c_t = 94.96269 N s/m), slip 0.3 m/s along y, dt = 1e-6 s. Tolerance 1e-6
// relative (section 8, pure functions).
struct CoulombCase {
    GlassPair pair;
    ContactGeometry g{};
    double s_t, c_t;
    CoulombCase() {
        const PairParams& p = pair.table.get(0, 0);
        const double R = 0.010, delta = 1.0e-5, m = testing::sphere_mass(R, 2800.0);
        g.normal = {1, 0, 0};
        g.overlap = delta;
        g.contact_velocity = {0.0, 0.3, 0.0};
        g.r_eff = R / 2;
        g.m_eff = m / 2;
        g.lever_i = g.lever_j = R - delta / 2;
        s_t = 8.0 * p.g_star * std::sqrt(g.r_eff * delta);
        c_t = p.hm_damping * std::sqrt(s_t * g.m_eff);
    }
    ContactResult apply(Vec3& xi) const {
        return ContactLaw<NormalLaw::HertzMindlin, RollingLaw::None>::apply(pair.table.get(0, 0), g,
                                                                            1e-6, {}, xi);
    }
};

// The spring alone exceeds the limit (S_t |xi| = 102.4 N > mu F_n = 26.09 N):
// it is shortened along itself to mu F_n / S_t, so it holds the capped force.
TEST(HertzMindlin, CoulombLimitShortensALongSpringToTheLimit) {
    const CoulombCase c;
    Vec3 xi{0, 1.0e-5, 0};
    const ContactResult r = c.apply(xi);
    expect_rel(std::hypot(r.force_i.y, r.force_i.z), 0.35 * r.normal_force);
    EXPECT_LT(r.force_i.y, 0.0) << "against the slip";
    expect_rel(xi.y, 0.35 * r.normal_force / c.s_t);
    expect_rel(xi.y, -r.force_i.y / c.s_t);
    EXPECT_EQ(xi.x, 0.0);
    EXPECT_EQ(xi.z, 0.0);
}

// The dashpot makes the cut: c_t v_t = 28.49 N > mu F_n = 26.09 N with a
// short spring (S_t v_t dt = 2.98 N). The spring keeps its trial length
// v_t dt (it holds less than the limit) and opposes the slip. 6.1.4's
// printed reset -(F_t + c_t v_t)/S_t would give -2.4e-7 m, a spring
// pointing along the slip (the defect of the damped oblique impact,
// tests/test_friction_cap.cpp).
TEST(HertzMindlin, CoulombLimitCutByTheDashpotKeepsTheTrialSpring) {
    const CoulombCase c;
    ASSERT_GT(c.c_t * 0.3, 0.35 * 74.5356);
    Vec3 xi{};
    const ContactResult r = c.apply(xi);
    expect_rel(std::hypot(r.force_i.y, r.force_i.z), 0.35 * r.normal_force);
    EXPECT_LT(r.force_i.y, 0.0) << "against the slip";
    EXPECT_EQ(xi.y, 1e-6 * 0.3);
    EXPECT_LT(-c.s_t * xi.y, 0.0) << "the spring force opposes the slip";
}

TEST(HertzMindlin, HistoryRotatedOntoNewTangentPlaneKeepsLength) {
    // force-laws.md 6.1.4 step 1 (rotate and rescale, section 7).
    GlassPair pair;
    const PairParams& p = pair.table.get(0, 0);
    ContactGeometry g{};
    g.normal = unit_or_zero(Vec3{1, 0.1, 0});
    g.overlap = 1e-6;
    g.contact_velocity = {};
    g.r_eff = 5e-3;
    g.m_eff = 5e-3;
    g.lever_i = g.lever_j = 0.01;
    Vec3 xi{0, 1e-8, 0};
    ContactLaw<NormalLaw::HertzMindlin, RollingLaw::None>::apply(p, g, 1e-6, {}, xi);
    EXPECT_NEAR(dot(xi, g.normal), 0.0, 1e-22);
    expect_rel(norm(xi), 1e-8, 1e-12);
}

TEST(LinearSpring, EdemExample_6_11) {
    // m = 7.63e-3 kg, R = 9 mm, E = 2.6e8 Pa, V = 3 m/s, e = 0.5.
    const double m_eff = 7.63e-3 / 2, r_eff = 4.5e-3;
    struct Row {
        double nu, e_star, k, c, tc_undamped, tc_damped;
    };
    for (const Row& row : {Row{0.25, 1.386667e8, 2.015733e5, 11.94945, 4.321959e-4, 4.425905e-4},
                           Row{0.30, 1.428571e8, 2.064320e5, 12.09260, 4.270794e-4, 4.373510e-4}}) {
        Material mat{"m", 2000.0, 2.6e8, row.nu};
        InteractionDef d;
        d.normal = NormalLaw::LinearSpring;
        d.restitution = 0.5;
        d.characteristic_velocity = 3.0;
        const InteractionTable table({mat}, {d});
        const PairParams& p = table.get(0, 0);
        expect_rel(p.e_star, row.e_star);
        const LinearCoefficients lin = linear_coefficients(p, r_eff, m_eff);
        expect_rel(lin.stiffness, row.k);
        expect_rel(lin.damping, row.c);
        expect_rel(std::numbers::pi * std::sqrt(m_eff / lin.stiffness), row.tc_undamped);
        expect_rel(linear_contact_time(m_eff, lin.stiffness, 0.5), row.tc_damped);
        if (row.nu == 0.25) {
            // Peak elastic overlap V sqrt(m*/k) equals the Hertz value 4.1272e-4 m.
            expect_rel(3.0 * std::sqrt(m_eff / lin.stiffness), 4.1272e-4, 1e-4);
            expect_rel(hertz_peak_overlap(m_eff, r_eff, p.e_star, 3.0),
                       3.0 * std::sqrt(m_eff / lin.stiffness), 1e-12);
        }
        // The law itself: F_n = k delta + c delta_dot, k_t = k.
        ContactGeometry g{};
        g.normal = {0, 0, 1};
        g.overlap = 1e-4;
        g.contact_velocity = {0.2, 0, 0.5};
        g.r_eff = r_eff;
        g.m_eff = m_eff;
        g.lever_i = g.lever_j = 9e-3;
        Vec3 xi{};
        const ContactResult r =
            ContactLaw<NormalLaw::LinearSpring, RollingLaw::None>::apply(p, g, 1e-6, lin, xi);
        expect_rel(r.normal_force, lin.stiffness * 1e-4 + lin.damping * 0.5);
        expect_rel(r.force_i.x, -lin.stiffness * 0.2e-6 - lin.damping * 0.2);
    }
}

TEST(CdtRolling, EdemStandardTorque) {
    // force-laws.md 6.1.3: tau_i = -mu_r F_n R_i unit(omega_i), elastic F_n.
    Material mat{"m", 2500.0, 1e8, 0.25};
    InteractionDef d;
    d.restitution = 1.0;  // no damping, so F_n is elastic
    d.rolling_friction = 0.01;
    const InteractionTable table({mat}, {d});
    const PairParams& p = table.get(0, 0);
    ContactGeometry g{};
    g.normal = {1, 0, 0};
    g.overlap = 1e-5;
    g.r_eff = 2.5e-3;
    g.m_eff = 1e-3;
    g.lever_i = g.lever_j = 5e-3;
    g.rolling_radius_i = g.rolling_radius_j = 5e-3;
    g.size_i = g.size_j = 1e-2;
    g.spin_i = {0, 0, 10};
    g.spin_j = {0, 3, 0};
    Vec3 xi{};
    const ContactResult r =
        ContactLaw<NormalLaw::HertzMindlin, RollingLaw::Cdt>::apply(p, g, 0.0, {}, xi);
    const double f_el = (4.0 / 3.0) * p.e_star * std::sqrt(g.r_eff) * std::pow(g.overlap, 1.5);
    expect_rel(r.normal_force, f_el);
    expect_rel(r.torque_i.z, -0.01 * f_el * 5e-3);
    expect_rel(r.torque_j.y, -0.01 * f_el * 5e-3);
    EXPECT_EQ(r.torque_i.x, 0.0);
}

TEST(TimeStep, RayleighAndHertz_8_15_and_8_1) {
    // Glass of 8.1: G = 2.0e10 Pa, R = 0.01 m, rho = 2800: dt_R = 1.292840e-5 s.
    expect_rel(rayleigh_time(0.01, 2800.0, 2.0e10, 0.20), 1.292840e-5);
    // 8.1: delta_max = 2.741127e-4 m; t_c (2.87 formula) = 4.036385e-5 s.
    expect_rel(hertz_peak_overlap(5.864306e-3, 5e-3, 2.5e10, 20.0), 2.741127e-4);
    expect_rel(hertz_contact_time(5.864306e-3, 5e-3, 2.5e10, 20.0), 4.036385e-5);
}

}  // namespace
}  // namespace grist

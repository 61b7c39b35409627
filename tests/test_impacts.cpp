// Integrated normal impacts through the full time loop (neighbour list,
// kernels, gather, velocity Verlet) against Hertz theory and the restitution
// the user asked for:
// - force-laws.md 8.1 (Chung & Ooi test 1, two glass spheres, e = 1):
//   delta_max = 2.741127e-4 m, F_max = 1.069689e4 N, t_c = 4.033946e-5 s;
// - 8.2 (Al sphere on a rigid plane): 4.930154e-5 m, 1.146571e4 N, 7.255400e-4 s;
// - 8.3 / 8.6: restitution recovered for e in {0.1, 0.5, 0.9}, Hertz-Mindlin
//   and linear spring, sphere-sphere and sphere-plane; linear contact time
//   sqrt(m*/k) sqrt(pi^2 + ln^2 e) within one step.
// Tolerances: the 1 % on peak overlap, peak force, contact time and
// restitution; measured errors are far smaller (printed by the tests) and
// the tighter source tolerances (0.2 % peaks, 1e-4 restitution for e = 1)
// are asserted where the source states them.
#include <gtest/gtest.h>

#include <cmath>

#include "contact_laws.hpp"
#include "test_support.hpp"
#include "timestep.hpp"

namespace grist {
namespace {

struct ImpactResult {
    double peak_overlap = 0.0;
    double peak_force = 0.0;
    double contact_time = 0.0;
    double restitution = 0.0;
};

// Two equal spheres approaching along x at relative speed `speed`, or (with
// `on_plane`) one sphere falling onto the plane x = 0 at `speed`.
ImpactResult run_impact(const Material& mat, const InteractionDef& def, double radius, double speed,
                        bool on_plane, double steps_per_contact) {
    std::vector<Material> mats{mat, testing::rigid_material()};
    System s = testing::make_system(mats, def, 1.0, 0.05 * radius);
    const double gap = 1e-3 * radius;
    if (on_plane) {
        s.walls.push_back(Wall::plane("plane", Vec3{0, 0, 0}, Vec3{1, 0, 0}));
        s.walls.back().material = 1;
        s.add_sphere(Vec3{radius + gap, 0, 0}, Vec3{-speed, 0, 0}, Vec3{}, radius, 0);
    } else {
        s.add_sphere(Vec3{-radius - gap / 2, 0, 0}, Vec3{speed / 2, 0, 0}, Vec3{}, radius, 0);
        s.add_sphere(Vec3{radius + gap / 2, 0, 0}, Vec3{-speed / 2, 0, 0}, Vec3{}, radius, 0);
    }
    // Contact-time estimate for the step: the elastic Hertz time or the
    // linear-spring period.
    const double m = s.particles.mass[0];
    const double m_eff = on_plane ? m : m / 2;
    const double r_eff = on_plane ? radius : radius / 2;
    const PairParams& p = s.table.get(0, on_plane ? 1 : 0);
    double tc = hertz_contact_time(m_eff, r_eff, p.e_star, speed);
    if (def.normal == NormalLaw::LinearSpring)
        tc = linear_contact_time(m_eff, linear_coefficients(p, r_eff, m_eff).stiffness,
                                 def.restitution);
    s.dt = tc / steps_per_contact;
    s.initialize();
    ImpactResult out;
    bool touched = false;
    int contact_steps = 0;
    for (int k = 0; k < 100 * static_cast<int>(steps_per_contact); ++k) {
        EXPECT_TRUE(s.step());
        const double overlap =
            on_plane ? s.wall_contacts().overlap.empty() ? 0.0 : s.wall_contacts().overlap[0]
            : s.pairs().overlap.empty() ? 0.0
                                        : s.pairs().overlap[0];
        if (overlap > 0.0) {
            touched = true;
            ++contact_steps;
            out.peak_overlap = std::max(out.peak_overlap, overlap);
            out.peak_force = std::max(out.peak_force, std::fabs(s.particles.force[0].x));
        } else if (touched) {
            break;
        }
    }
    EXPECT_TRUE(touched);
    out.contact_time = contact_steps * s.dt;
    // Speeds after separation (no gravity: they stay constant).
    if (on_plane)
        out.restitution = s.particles.velocity[0].x / speed;
    else
        out.restitution = (s.particles.velocity[1].x - s.particles.velocity[0].x) / speed;
    return out;
}

TEST(HertzImpact, TwoGlassSpheres_ChungOoi1) {
    const Material glass{"glass", 2800.0, 4.8e10, 0.20};
    InteractionDef def;
    def.restitution = 1.0;
    def.friction = 0.0;
    const ImpactResult r = run_impact(glass, def, 0.010, 20.0, false, 2000.0);
    std::printf("two spheres: delta_max %.7e F_max %.7e t_c %.7e e %.8f\n", r.peak_overlap,
                r.peak_force, r.contact_time, r.restitution);
    EXPECT_NEAR(r.peak_overlap, 2.741127e-4, 0.002 * 2.741127e-4);
    EXPECT_NEAR(r.peak_force, 1.069689e4, 0.002 * 1.069689e4);
    EXPECT_NEAR(r.contact_time, 4.033946e-5, 0.01 * 4.033946e-5);
    EXPECT_NEAR(r.restitution, 1.0, 1e-4);
}

TEST(HertzImpact, AluminiumSphereOnRigidPlane_8_2) {
    const Material al{"al", 2699.0, 7.0e10, 0.33};
    InteractionDef def;
    def.restitution = 1.0;
    def.friction = 0.0;
    const ImpactResult r = run_impact(al, def, 0.10, 0.2, true, 2000.0);
    std::printf("sphere-plane: delta_max %.7e F_max %.7e t_c %.7e e %.8f\n", r.peak_overlap,
                r.peak_force, r.contact_time, r.restitution);
    EXPECT_NEAR(r.peak_overlap, 4.930154e-5, 0.002 * 4.930154e-5);
    EXPECT_NEAR(r.peak_force, 1.146571e4, 0.002 * 1.146571e4);
    EXPECT_NEAR(r.contact_time, 7.255400e-4, 0.01 * 7.255400e-4);
    EXPECT_NEAR(r.restitution, 1.0, 1e-4);
}

struct RestitutionCase {
    NormalLaw law;
    double e;
    bool on_plane;
};

constexpr double kStepsPerContact = 1000.0;

class Restitution : public ::testing::TestWithParam<RestitutionCase> {};

TEST_P(Restitution, RecoveredWithinOnePercent) {
    const RestitutionCase c = GetParam();
    const Material mat{"beads", 2500.0, 1.0e8, 0.25};
    InteractionDef def;
    def.normal = c.law;
    def.restitution = c.e;
    def.friction = 0.5;
    def.characteristic_velocity = 1.0;
    const ImpactResult r = run_impact(mat, def, 0.005, 1.0, c.on_plane, kStepsPerContact);
    std::printf("%s e_in %.2f %s: e_out %.6f (rel. error %.2e)\n",
                c.law == NormalLaw::LinearSpring ? "linear" : "hertz", c.e,
                c.on_plane ? "plane" : "pair", r.restitution, r.restitution / c.e - 1.0);
    // Exact for the continuous laws (force-laws.md 8.3, 8.6); the discrete
    // end of contact costs O(c dt / m*), largest for e = 0.1. The issue's
    // tolerance: 1 %.
    EXPECT_NEAR(r.restitution, c.e, 0.01 * c.e);
    if (c.law == NormalLaw::LinearSpring) {
        const double m = testing::sphere_mass(0.005, 2500.0);
        const double m_eff = c.on_plane ? m : m / 2, r_eff = c.on_plane ? 0.005 : 0.0025;
        std::vector<Material> mats{mat, testing::rigid_material()};
        const InteractionTable table(mats, std::vector<InteractionDef>(4, def));
        const PairParams& p = table.get(0, c.on_plane ? 1 : 0);
        const double k = linear_coefficients(p, r_eff, m_eff).stiffness;
        const double tc = linear_contact_time(m_eff, k, c.e);
        EXPECT_NEAR(r.contact_time, tc, tc / kStepsPerContact + 1e-15)
            << "contact time within one step";
    }
}

INSTANTIATE_TEST_SUITE_P(BothLaws, Restitution,
                         ::testing::Values(RestitutionCase{NormalLaw::HertzMindlin, 0.1, false},
                                           RestitutionCase{NormalLaw::HertzMindlin, 0.5, false},
                                           RestitutionCase{NormalLaw::HertzMindlin, 0.9, false},
                                           RestitutionCase{NormalLaw::HertzMindlin, 0.1, true},
                                           RestitutionCase{NormalLaw::HertzMindlin, 0.5, true},
                                           RestitutionCase{NormalLaw::HertzMindlin, 0.9, true},
                                           RestitutionCase{NormalLaw::LinearSpring, 0.1, false},
                                           RestitutionCase{NormalLaw::LinearSpring, 0.5, false},
                                           RestitutionCase{NormalLaw::LinearSpring, 0.9, false},
                                           RestitutionCase{NormalLaw::LinearSpring, 0.1, true},
                                           RestitutionCase{NormalLaw::LinearSpring, 0.5, true},
                                           RestitutionCase{NormalLaw::LinearSpring, 0.9, true}));

TEST(LinearSpringImpact, ElasticPeakOverlapEqualsHertz_8_6) {
    // EDEM example material, nu = 0.25, V = 3 m/s: peak 4.1272e-4 m (0.1 %).
    const double R = 9e-3, m = 7.63e-3;
    const double density = m / ((4.0 / 3.0) * std::numbers::pi * R * R * R);
    const Material mat{"edem", density, 2.6e8, 0.25};
    InteractionDef def;
    def.normal = NormalLaw::LinearSpring;
    def.restitution = 1.0;
    def.friction = 0.0;
    def.characteristic_velocity = 3.0;
    const ImpactResult r = run_impact(mat, def, R, 3.0, false, 2000.0);
    EXPECT_NEAR(r.peak_overlap, 4.1272e-4, 0.001 * 4.1272e-4);
    EXPECT_NEAR(r.restitution, 1.0, 1e-4);
}

}  // namespace
}  // namespace grist

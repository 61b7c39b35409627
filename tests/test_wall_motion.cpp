// A sphere on an analytic plane, integrated through the full time loop:
// - resting: settles at the Hertz static overlap (3 m g / (4 E* sqrt(R)))^(2/3)
//   (force-laws.md 6.1.1 with F_n = m g), tolerance 0.1 %;
// - sliding with friction: decelerates at mu g and rolls at 5/7 of its
//   initial speed after t = 2 v0 / (7 mu g) (rigid-body Coulomb friction, as
//   force-laws.md 8.12 with a resting plane), tolerance 0.5 %;
// - CDT rolling friction: a rolling sphere decelerates at (5/7) mu_r g
//   (force-laws.md 8.11: 0.7007143 m/s^2 for mu_r = 0.1), tolerance 1 %;
// - the same sphere against an analytic box and a rotating cylinder: the
//   wall receives the reaction the particle feels (Newton's third law on
//   the reported wall load, to round-off).
#include <gtest/gtest.h>

#include <cmath>

#include "test_support.hpp"

namespace grist {
namespace {

constexpr double kR = 0.005, kRho = 2500.0, kG = 9.81;
const Material kBeads{"beads", kRho, 1.0e8, 0.25};

System sphere_on_floor(const InteractionDef& def, double z0, const Vec3& v0, const Vec3& w0) {
    System s = testing::make_system({kBeads, testing::rigid_material()}, def, 1.0, 0.5 * kR);
    s.gravity = {0, 0, -kG};
    s.walls.push_back(Wall::plane("floor", Vec3{0, 0, 0}, Vec3{0, 0, 1}));
    s.walls.back().material = 1;
    s.add_sphere(Vec3{0, 0, z0}, v0, w0, kR, 0);
    return s;
}

double static_overlap(double e_star) {
    const double m = testing::sphere_mass(kR, kRho);
    return std::pow(3.0 * m * kG / (4.0 * e_star * std::sqrt(kR)), 2.0 / 3.0);
}

TEST(SphereOnPlane, RestsAtHertzStaticOverlap) {
    InteractionDef def;
    def.restitution = 0.3;
    System s = sphere_on_floor(def, kR, {}, {});
    s.dt = 5e-6;
    s.initialize();
    for (int k = 0; k < 8000; ++k) ASSERT_TRUE(s.step());
    const double expected = static_overlap(s.table.get(0, 1).e_star);
    const double overlap = kR - s.particles.position[0].z;
    std::printf("static overlap %.9e expected %.9e\n", overlap, expected);
    EXPECT_NEAR(overlap, expected, 1e-3 * expected);
    EXPECT_NEAR(s.walls[0].force.z, -testing::sphere_mass(kR, kRho) * kG, 1e-6);
}

TEST(SphereOnPlane, SlidingSphereStartsRollingAtFiveSevenths) {
    InteractionDef def;
    def.restitution = 0.3;
    def.friction = 0.3;
    const double v0 = 1.0;
    const double e_star =
        InteractionTable({kBeads, testing::rigid_material()}, std::vector<InteractionDef>(4, def))
            .get(0, 1)
            .e_star;
    System s = sphere_on_floor(def, kR - static_overlap(e_star), {v0, 0, 0}, {});
    s.dt = 5e-6;
    s.initialize();
    const double t_roll = 2.0 * v0 / (7.0 * 0.3 * kG);
    while (s.time < 0.5 * t_roll) ASSERT_TRUE(s.step());
    const double v_half = v0 - 0.3 * kG * s.time;
    EXPECT_NEAR(s.particles.velocity[0].x, v_half, 0.005 * v_half);
    while (s.time < 1.5 * t_roll) ASSERT_TRUE(s.step());
    const double v = s.particles.velocity[0].x;
    const double spin = s.particles.angular_velocity[0].y * kR;
    std::printf("rolling speed %.7f (5/7 = %.7f), omega R = %.7f\n", v, 5.0 / 7.0 * v0, spin);
    EXPECT_NEAR(v, 5.0 / 7.0 * v0, 0.005 * 5.0 / 7.0);
    EXPECT_NEAR(spin, v, 1e-3 * v);  // rolling without slip
}

TEST(SphereOnPlane, CdtRollingFrictionDecelerationMatchesAnalytic) {
    InteractionDef def;
    def.restitution = 0.3;
    def.friction = 0.5;
    def.rolling_friction = 0.1;
    const double v0 = 0.1;
    const double e_star =
        InteractionTable({kBeads, testing::rigid_material()}, std::vector<InteractionDef>(4, def))
            .get(0, 1)
            .e_star;
    System s = sphere_on_floor(def, kR - static_overlap(e_star), {v0, 0, 0}, {0, v0 / kR, 0});
    s.dt = 5e-6;
    s.initialize();
    while (s.time < 0.02) ASSERT_TRUE(s.step());
    const double t1 = s.time, v1 = s.particles.velocity[0].x;
    while (s.time < 0.10) ASSERT_TRUE(s.step());
    const double decel = (v1 - s.particles.velocity[0].x) / (s.time - t1);
    std::printf("CDT deceleration %.7f (expected 0.7007143)\n", decel);
    EXPECT_NEAR(decel, 0.7007143, 0.01 * 0.7007143);
}

TEST(WallLoads, ReactionEqualsMinusParticleForce) {
    InteractionDef def;
    def.restitution = 0.5;
    def.friction = 0.4;
    def.rolling_friction = 0.05;
    for (int kind = 0; kind < 2; ++kind) {
        System s = testing::make_system({kBeads, testing::rigid_material()}, def, 1e-6, 0.5 * kR);
        if (kind == 0) {
            s.walls.push_back(Wall::box("box", Vec3{-0.02, -0.02, -0.02}, Vec3{0.02, 0.02, 0.02}));
        } else {
            s.walls.push_back(Wall::cylinder("drum", Vec3{}, Vec3{0, 1, 0}, 0.02, 0.03, true));
            s.walls.back().motion.angular_velocity = {0, 5.0, 0};
        }
        s.walls.back().material = 1;
        // A sphere pressed into a corner region with spin and sliding.
        s.add_sphere(Vec3{0.0152, 0.0, -0.0151}, Vec3{0.1, 0.2, -0.3}, Vec3{10, -5, 3}, kR, 0);
        s.initialize();
        ASSERT_TRUE(s.step());
        ASSERT_GT(s.active_wall_contacts(), 0u);
        const Vec3 f = s.particles.force[0];
        const Vec3 reaction = s.walls[0].force;
        EXPECT_NEAR(reaction.x, -f.x, 1e-12 * norm(f));
        EXPECT_NEAR(reaction.y, -f.y, 1e-12 * norm(f));
        EXPECT_NEAR(reaction.z, -f.z, 1e-12 * norm(f));
        // Angular momentum: wall torque about its origin = -(r x F + T) of the particle.
        const Vec3 expected =
            -(cross(s.particles.position[0] - s.walls[0].origin, f) + s.particles.torque[0]);
        EXPECT_NEAR(norm(s.walls[0].torque - expected), 0.0, 1e-12 * norm(expected));
    }
}

}  // namespace
}  // namespace grist

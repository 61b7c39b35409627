// Oblique impact of an elastic sphere on a rigid plane in the gross-sliding
// regime (force-laws.md 8.5, Thornton; Chung & Ooi test 4): aluminium oxide
// R = 2.5 mm (E = 3.8e11 Pa, nu = 0.23, rho = 4000), mu = 0.092, 3.9 m/s at
// theta from the normal, e_n = 1. Coulomb impulse result, independent of the
// elastic law: e_t = 1 - mu (1 + e_n) / tan(theta),
// omega' R = (5/2) mu (1 + e_n) v cos(theta). Tolerance 0.5 % (source).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "test_support.hpp"
#include "timestep.hpp"

namespace grist {
namespace {

struct ObliqueCase {
    double theta_deg, e_t, spin;
};

class ObliqueImpact : public ::testing::TestWithParam<ObliqueCase> {};

TEST_P(ObliqueImpact, GrossSlidingMatchesCoulombImpulse) {
    const ObliqueCase c = GetParam();
    const double R = 2.5e-3, v = 3.9, mu = 0.092;
    const Material oxide{"alumina", 4000.0, 3.8e11, 0.23};
    InteractionDef def;
    def.restitution = 1.0;
    def.friction = mu;
    System s = testing::make_system({oxide, testing::rigid_material()}, def, 1.0, 0.1 * R);
    s.walls.push_back(Wall::plane("plane", Vec3{0, 0, 0}, Vec3{0, 0, 1}));
    s.walls.back().material = 1;
    const double th = c.theta_deg * std::numbers::pi / 180.0;
    const double vt = v * std::sin(th), vn = v * std::cos(th);
    s.add_sphere(Vec3{0, 0, R * 1.0001}, Vec3{vt, 0, -vn}, Vec3{}, R, 0);
    const double m = s.particles.mass[0];
    s.dt = hertz_contact_time(m, R, s.table.get(0, 1).e_star, vn) / 2000.0;
    s.initialize();
    bool touched = false;
    for (int k = 0; k < 200000; ++k) {
        ASSERT_TRUE(s.step());
        const bool in_contact =
            !s.wall_contacts().overlap.empty() && s.wall_contacts().overlap[0] > 0.0;
        if (in_contact)
            touched = true;
        else if (touched)
            break;
    }
    ASSERT_TRUE(touched);
    const double e_t = s.particles.velocity[0].x / vt;
    const double spin = std::fabs(s.particles.angular_velocity[0].y);
    std::printf("theta %.0f: e_t %.6f (expected %.6f), |omega| %.3f (expected %.2f), e_n %.6f\n",
                c.theta_deg, e_t, c.e_t, spin, c.spin, s.particles.velocity[0].z / vn);
    EXPECT_NEAR(e_t, c.e_t, 0.005 * c.e_t);
    EXPECT_NEAR(spin, c.spin, 0.005 * c.spin);
    EXPECT_GT(s.particles.angular_velocity[0].y, 0.0) << "spin in the forward-rolling sense";
}

INSTANTIATE_TEST_SUITE_P(ThorntonAngles, ObliqueImpact,
                         ::testing::Values(ObliqueCase{45, 0.816000, 507.42},
                                           ObliqueCase{60, 0.893768, 358.80},
                                           ObliqueCase{80, 0.967556, 124.61}));

}  // namespace
}  // namespace grist

// The Coulomb limit of damped Hertz-Mindlin contacts (force-laws.md 6.1.4
// steps 3-4, the spring rule at the limit in ContactLaw::apply), through the
// whole engine loop:
// - the damped oblique impact on a wall in the gross-sliding regime
//   (force-laws.md 8.5: 8.5's alumina sphere, R = 2.5 mm, E = 3.8e11 Pa,
//   nu = 0.23, rho = 4000, 3.9 m/s at 70 degrees from the normal; mu = 0.3
//   and restitution 0.3, 0.5, 0.8, 0.98 as in the issue), at dt = t_c/200 and
//   t_c/400: at every contact step the tangential force does no positive work
//   on the slip, and the friction impulse is mu times the impulse of the
//   compressive normal force (the limit acts at every step); the rebound
//   tangential velocity and spin match 8.5's Coulomb impulse result within
//   1e-3 (t_c/200) and 5e-4 (t_c/400) relative, a tolerance that halves
//   with dt (damped contacts converge at first order, docs/accuracy.md;
//   measured: at most 1.7e-4 and 9.1e-5, the spin at e = 0.3; with the
//   former spring reset -(F_t + c_t v_t)/S_t the force pointed along the
//   slip on 25, 18, 8, 1 of about 200 steps and the spin was 31 %, 13 %,
//   1.4 %, 0.01 % low at both steps);
// - a damped frictional impact into a concave corner (the sphere meets two
//   perpendicular planes at once): the rebound speed over eight first-touch
//   phases within a step spreads by at most 2.5e-3 (t_c/200) and 1.25e-3
//   (t_c/400) relative and the spread shrinks with dt (measured 1.7e-3 and
//   5.6e-4; with the spring reset -(F_t + c_t v_t)/S_t it was 11 % and 5.5 %).
//
// 8.5's closed form with damping: the Coulomb impulse result holds whatever
// the normal law, v_t' = v_t - mu J / m and omega' = mu J R / I, J the
// impulse of the normal force the limit uses, F_n_lim = max(F_n, 0) (6.1.4).
// 8.5 prints it for e_n = 1, where J = 2 m v_n. The unclipped dashpot pulls
// at the end of a damped contact (6.1.1: F_n < 0 there, the limit is zero),
// so J = integral of max(F_n, 0) dt exceeds (1 + e) m v_n (by 7.5 % at
// e = 0.3, 0.005 % at e = 0.98). J, and its moment with the lever
// R - delta/2 of the torque (6.1.3, 6.1.8), come from an RK4 integration of
// the normal impact (as force-laws.md does where no closed form exists).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "test_support.hpp"
#include "timestep.hpp"

namespace grist {
namespace {

const Material kAlumina{"alumina", 4000.0, 3.8e11, 0.23};  // force-laws.md 8.5
constexpr double kR = 2.5e-3, kSpeed = 3.9, kFriction = 0.3;

System wall_system(double restitution) {
    InteractionDef def;
    def.restitution = restitution;
    def.friction = kFriction;
    def.rolling_friction = 0.0;
    System s = testing::make_system({kAlumina, testing::rigid_material()}, def, 1.0, 0.05 * kR);
    s.min_parallel_particles = static_cast<std::size_t>(-1);
    return s;
}

// The normal impact of 6.1.1 on the rigid wall (m* = m, R* = R), RK4 with
// 4e5 steps over 2.5 elastic contact times: the compressive impulse
// J = integral of max(F_n, 0) dt and its moment integral of max(F_n, 0)
// (R - delta/2) dt, until the overlap closes.
struct CompressiveImpulse {
    double impulse = 0.0, moment = 0.0;
};
CompressiveImpulse compressive_impulse(const PairParams& p, double m, double vn) {
    auto force = [&](double d, double rate) {
        if (!(d > 0.0)) return 0.0;
        const double s_n = 2.0 * p.e_star * std::sqrt(kR * d);
        return (2.0 / 3.0) * s_n * d + p.hm_damping * std::sqrt(s_n * m) * rate;
    };
    constexpr int kSteps = 400000;
    const double h = 2.5 * hertz_contact_time(m, kR, p.e_star, vn) / kSteps;
    using State = std::array<double, 4>;  // delta, delta rate, J, moment
    auto rate_of = [&](const State& y) {
        const double f = force(y[0], y[1]), compressive = std::max(f, 0.0);
        return State{y[1], -f / m, compressive, compressive * (kR - 0.5 * std::max(y[0], 0.0))};
    };
    State y{0.0, vn, 0.0, 0.0};
    for (int k = 0; k < kSteps; ++k) {
        auto at = [&](const State& d, double w) {
            State t;
            for (int i = 0; i < 4; ++i) t[i] = y[i] + w * d[i];
            return t;
        };
        const State k1 = rate_of(y), k2 = rate_of(at(k1, 0.5 * h)), k3 = rate_of(at(k2, 0.5 * h)),
                    k4 = rate_of(at(k3, h));
        for (int i = 0; i < 4; ++i) y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        if (k > 0 && !(y[0] > 0.0)) break;
    }
    return {y[2], y[3]};
}

struct DampedObliqueCase {
    double restitution;
};

class DampedObliqueImpact : public ::testing::TestWithParam<DampedObliqueCase> {};

TEST_P(DampedObliqueImpact, FrictionNeverPushesAlongTheSlipAndMatchesCoulombImpulse) {
    const double e = GetParam().restitution;
    const double th = 70.0 * std::numbers::pi / 180.0;
    const double vt = kSpeed * std::sin(th), vn = kSpeed * std::cos(th);
    for (const double steps_per_contact : {200.0, 400.0}) {
        System s = wall_system(e);
        s.walls.push_back(Wall::plane("plane", Vec3{0, 0, 0}, Vec3{0, 0, 1}));
        s.walls.back().material = 1;
        s.add_sphere(Vec3{0, 0, kR * 1.0001}, Vec3{vt, 0, -vn}, Vec3{}, kR, 0);
        const double m = s.particles.mass[0], inertia = 0.4 * m * kR * kR;
        s.dt = hertz_contact_time(m, kR, s.table.get(0, 1).e_star, vn) / steps_per_contact;
        // The half-step velocities the law sees (System::step's opening kick).
        Vec3 v_half, w_half;
        s.before_step = [&](System& sys) {
            const ParticleStore& P = sys.particles;
            v_half = P.velocity[0] + (0.5 * sys.dt * P.inv_mass[0]) * P.force[0];
            w_half = P.angular_velocity[0] + (0.5 * sys.dt * P.inv_inertia[0]) * P.torque[0];
        };
        s.initialize();
        int contact_steps = 0, along_slip = 0;
        double friction_impulse = 0.0, compressive = 0.0;
        bool touched = false;
        for (int k = 0; k < 200000; ++k) {
            ASSERT_TRUE(s.step());
            const WallContacts& W = s.wall_contacts();
            if (W.overlap.empty() || !(W.overlap[0] > 0.0)) {
                if (touched) break;
                continue;
            }
            touched = true;
            ++contact_steps;
            const Vec3 f = s.particles.force[0];
            // Slip of the contact point (normal -z from the centre, lever R - delta/2).
            const double slip = v_half.x - w_half.y * (kR - 0.5 * W.overlap[0]);
            ASSERT_GT(slip, 0.0) << "gross sliding throughout (8.5's premise)";
            if (f.x * slip > 0.0) ++along_slip;
            friction_impulse += s.dt * f.x;
            compressive += s.dt * std::max(f.z, 0.0);
        }
        ASSERT_TRUE(touched);
        const CompressiveImpulse ref = compressive_impulse(s.table.get(0, 1), m, vn);
        const double e_t = s.particles.velocity[0].x / vt;
        const double spin = s.particles.angular_velocity[0].y;
        const double e_t_ref = 1.0 - kFriction * ref.impulse / (m * vt);
        const double spin_ref = kFriction * ref.moment / inertia;
        // 8.5 as printed, J = (1 + e) m v_n and lever R, for the record.
        const double spin_85 = 2.5 * kFriction * (1.0 + e) * vn / kR;
        std::printf(
            "e %.2f t_c/%.0f: %d contact steps, %d along the slip; friction impulse / "
            "(mu J+) - 1 = %.1e; e_t %.6f (Coulomb %.6f, %.1e), spin %.3f (Coulomb %.3f, %.1e; "
            "8.5 with J = (1+e) m v_n: %.3f); J+ / ((1+e) m v_n) = %.5f\n",
            e, steps_per_contact, contact_steps, along_slip,
            -friction_impulse / (kFriction * compressive) - 1.0, e_t, e_t_ref, e_t / e_t_ref - 1.0,
            spin, spin_ref, spin / spin_ref - 1.0, spin_85, ref.impulse / ((1.0 + e) * m * vn));
        EXPECT_EQ(along_slip, 0) << "the tangential force did positive work on the slip";
        // Every step slid at the limit, against the slip: the impulse is exactly
        // mu times the compressive one (to round-off).
        EXPECT_NEAR(-friction_impulse, kFriction * compressive, 1e-9 * kFriction * compressive);
        const double tol = 1e-3 * 200.0 / steps_per_contact;
        EXPECT_NEAR(e_t, e_t_ref, tol * e_t_ref);
        EXPECT_NEAR(spin, spin_ref, tol * spin_ref);
    }
}

INSTANTIATE_TEST_SUITE_P(Restitutions, DampedObliqueImpact,
                         ::testing::Values(DampedObliqueCase{0.3}, DampedObliqueCase{0.5},
                                           DampedObliqueCase{0.8}, DampedObliqueCase{0.98}));

// The sphere flies into the corner of the floor z = 0 and the wall x = 0 at
// 3.9 m/s, 45 degrees to both, and meets both at once; e = 0.5, mu = 0.3.
// Each contact's slip is the other's normal velocity. `phase` in [0, 1)
// moves the first touch by that fraction of a step.
double corner_rebound_speed(double steps_per_contact, double phase) {
    System s = wall_system(0.5);
    s.walls.push_back(Wall::plane("floor", Vec3{0, 0, 0}, Vec3{0, 0, 1}));
    s.walls.back().material = 1;
    s.walls.push_back(Wall::plane("side", Vec3{0, 0, 0}, Vec3{1, 0, 0}));
    s.walls.back().material = 1;
    const double vn = kSpeed / std::numbers::sqrt2;
    const double m = testing::sphere_mass(kR, kAlumina.density);
    s.dt = hertz_contact_time(m, kR, s.table.get(0, 1).e_star, vn) / steps_per_contact;
    const double gap = 2e-3 * kR + phase * vn * s.dt;
    s.add_sphere(Vec3{kR + gap, 0, kR + gap}, Vec3{-vn, 0, -vn}, Vec3{}, kR, 0);
    s.initialize();
    bool touched = false;
    for (int k = 0; k < 200000; ++k) {
        EXPECT_TRUE(s.step());
        bool touching = false;
        for (double d : s.wall_contacts().overlap) touching |= d > 0.0;
        touched |= touching;
        if (touched && !touching) break;
    }
    EXPECT_TRUE(touched);
    return norm(s.particles.velocity[0]);
}

TEST(ConcaveCornerImpact, ReboundSpreadOverFirstTouchPhasesShrinksWithDt) {
    constexpr int kPhases = 8;
    double spread[2];
    const double steps[2] = {200.0, 400.0};
    for (int i = 0; i < 2; ++i) {
        double lo = 1e300, hi = 0.0;
        for (int k = 0; k < kPhases; ++k) {
            const double v = corner_rebound_speed(steps[i], static_cast<double>(k) / kPhases);
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        spread[i] = (hi - lo) / lo;
        std::printf("corner t_c/%.0f: rebound %.6f .. %.6f m/s, spread %.2e\n", steps[i], lo, hi,
                    spread[i]);
    }
    EXPECT_LT(spread[0], 2.5e-3);
    EXPECT_LT(spread[1], 1.25e-3);
    EXPECT_LT(spread[1], 0.75 * spread[0]) << "the spread shrinks with dt";
}

}  // namespace
}  // namespace grist

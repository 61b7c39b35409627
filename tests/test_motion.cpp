// Prescribed rigid motion (engine/motion.hpp) against closed forms:
// - each profile's pose at several times against its formula, written out
//   independently here (Rodrigues' vector form for rotations), 1e-12;
// - velocity and angular velocity against a central finite difference of
//   the pose, h = 1e-6 s (truncation h^2 |x'''| ~ 1e-11, round-off
//   eps/h ~ 1e-10), relative 1e-6;
// - the tabulated-speed angle at the table nodes equals the trapezoid sum
//   of the table (the integral of a piecewise-linear speed), to 4 ulps;
// - the composition rule of motion.hpp (terms act in order about world-fixed
//   axes): translations sum, a rotation before a translation is carried by
//   it, a rotation after a translation orbits, rotations compose R2 R1;
// - the displacement bound is >= the displacement of random material points
//   of random composite motions, and equals it (1e-12) for the extreme point
//   of a pure rotation;
// - the peak rates (MotionTerm::peak_angular_speed, peak_translation_speed)
//   equal their closed forms (|omega|, 2 pi f A, the largest table value or
//   segment slope inside the window) to 1e-12 relative, and no rate sampled
//   in the window exceeds them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "motion.hpp"
#include "rng.hpp"

namespace grist {
namespace {

constexpr double kPi = std::numbers::pi;

// Rodrigues' rotation of r about unit axis k by angle theta (vector form).
Vec3 rodrigues(const Vec3& k, double theta, const Vec3& r) {
    return std::cos(theta) * r + std::sin(theta) * cross(k, r) +
           (dot(k, r) * (1.0 - std::cos(theta))) * k;
}

// Largest deviation seen by the current test (printed by the fixture).
double g_worst = 0.0;

void expect_vec_near(const Vec3& a, const Vec3& b, double tol, const char* what) {
    EXPECT_NEAR(a.x, b.x, tol) << what;
    EXPECT_NEAR(a.y, b.y, tol) << what;
    EXPECT_NEAR(a.z, b.z, tol) << what;
    g_worst = std::max(g_worst, norm(a - b));
}

class MotionTest : public ::testing::Test {
  protected:
    void SetUp() override { g_worst = 0.0; }
    void TearDown() override {
        std::printf("largest deviation from the closed form: %.3e\n", g_worst);
    }
};

const Vec3 kRef{0.3, -0.2, 0.5};       // reference point of the test body
const Vec3 kMaterial{0.7, 0.1, -0.4};  // a material point of the test body
const std::vector<double> kTimes{0.0, 0.37, 1.1, 2.9, 5.3};

TEST_F(MotionTest, ConstantTranslationIsXPlusVt) {
    const Vec3 v{0.2, -1.5, 0.04};
    Motion m(kRef);
    m.add(MotionTerm::translation(v));
    for (double t : kTimes) {
        const MotionPose p = m.pose_at(t);
        expect_vec_near(p.position_of(kMaterial), kMaterial + t * v, 1e-12, "position");
        expect_vec_near(p.reference_position, kRef + t * v, 1e-12, "reference");
        expect_vec_near(p.velocity, v, 1e-12, "velocity");
        expect_vec_near(p.angular_velocity, Vec3{}, 0.0, "angular velocity");
    }
}

TEST_F(MotionTest, ConstantRotationIsRodriguesAboutThePoint) {
    const Vec3 axis{1, 2, -2};  // length 3
    const Vec3 k = (1.0 / 3.0) * axis;
    const Vec3 point{0.1, 0.4, -0.3};
    const double omega = 2.7;
    Motion m(kRef);
    m.add(MotionTerm::rotation(axis, point, omega));
    for (double t : kTimes) {
        const MotionPose p = m.pose_at(t);
        const Vec3 x = point + rodrigues(k, omega * t, kMaterial - point);
        expect_vec_near(p.position_of(kMaterial), x, 1e-12, "position");
        expect_vec_near(velocity_at(x, p), cross(omega * k, x - point), 1e-12, "velocity");
        expect_vec_near(p.angular_velocity, omega * k, 1e-12, "angular velocity");
    }
}

TEST_F(MotionTest, TabulatedSpeedAngleIsPiecewiseQuadratic) {
    // omega = 1 before 0.5, 1 + 2 (t - 0.5) to 1.5, 3 - 2 (t - 1.5) to 3.5, -1 after:
    // theta = t; 0.5 + s + s^2 (s = t - 0.5); 2.5 + 3 s - s^2 (s = t - 1.5); 4.5 - (t - 3.5).
    const Vec3 k{0, 0, 1};
    Motion m(kRef);
    m.add(MotionTerm::tabulated_rotation(k, Vec3{}, {0.5, 1.5, 3.5}, {1.0, 3.0, -1.0}));
    auto theta = [](double t) {
        if (t <= 0.5) return t;
        if (t <= 1.5) return 0.5 + (t - 0.5) + (t - 0.5) * (t - 0.5);
        if (t <= 3.5) return 2.5 + 3.0 * (t - 1.5) - (t - 1.5) * (t - 1.5);
        return 4.5 - (t - 3.5);
    };
    auto omega = [](double t) {
        if (t <= 0.5) return 1.0;
        if (t <= 1.5) return 1.0 + 2.0 * (t - 0.5);
        if (t <= 3.5) return 3.0 - 2.0 * (t - 1.5);
        return -1.0;
    };
    for (double t : {0.0, 0.2, 0.5, 0.9, 1.5, 2.2, 3.1, 3.5, 4.0, 7.0}) {
        const MotionPose p = m.pose_at(t);
        expect_vec_near(p.position_of(kMaterial), rodrigues(k, theta(t), kMaterial), 1e-12,
                        "position");
        EXPECT_NEAR(p.angular_velocity.z, omega(t), 1e-12) << "t = " << t;
        g_worst = std::max(g_worst, std::fabs(p.angular_velocity.z - omega(t)));
    }
}

TEST_F(MotionTest, TabulatedSpeedAngleAtNodesIsTheTrapezoidSum) {
    const std::vector<double> t{0.0, 0.13, 0.5, 0.51, 1.7, 2.0, 3.25};
    const std::vector<double> w{0.0, 3.1, -2.2, 0.4, 7.9, 7.9, -1.3};
    const MotionTerm term = MotionTerm::tabulated_rotation(Vec3{0, 1, 0}, Vec3{}, t, w);
    double trapezoid = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i) {
        if (i > 0) trapezoid += 0.5 * (w[i - 1] + w[i]) * (t[i] - t[i - 1]);
        EXPECT_DOUBLE_EQ(term.angle_at(t[i]), trapezoid) << "node " << i;
        g_worst = std::max(g_worst, std::fabs(term.angle_at(t[i]) - trapezoid));
    }
}

TEST_F(MotionTest, OscillationIsASine) {
    const Vec3 dir{0, 3, 4};  // length 5
    const Vec3 e = 0.2 * dir;
    const double a = 0.004, f = 12.5, phi = 0.3;
    Motion m(kRef);
    m.add(MotionTerm::oscillation(dir, a, f, phi));
    for (double t : kTimes) {
        const MotionPose p = m.pose_at(t);
        const double arg = 2.0 * kPi * f * t + phi;
        expect_vec_near(p.position_of(kMaterial), kMaterial + (a * std::sin(arg)) * e, 1e-12,
                        "position");
        expect_vec_near(p.velocity, (a * 2.0 * kPi * f * std::cos(arg)) * e, 1e-12, "velocity");
    }
}

TEST_F(MotionTest, AngularOscillationIsASineAngle) {
    const Vec3 k{0, 1, 0};
    const Vec3 point{0.5, 0.0, 0.5};
    const double a = 0.35, f = 1.7, phi = -0.6;
    Motion m(kRef);
    m.add(MotionTerm::angular_oscillation(k, point, a, f, phi));
    for (double t : kTimes) {
        const MotionPose p = m.pose_at(t);
        const double arg = 2.0 * kPi * f * t + phi;
        const Vec3 x = point + rodrigues(k, a * std::sin(arg), kMaterial - point);
        expect_vec_near(p.position_of(kMaterial), x, 1e-12, "position");
        expect_vec_near(p.angular_velocity, (a * 2.0 * kPi * f * std::cos(arg)) * k, 1e-12,
                        "angular velocity");
    }
}

TEST_F(MotionTest, WaypointsInterpolateLinearlyAndHoldTheLastPoint) {
    Motion m(kRef);
    m.add(MotionTerm::waypoints({0.0, 1.0, 3.0}, {Vec3{}, Vec3{1, 0, 0}, Vec3{1, 2, 0}}));
    struct Case {
        double t;
        Vec3 displacement, velocity;
    };
    for (const Case& c : {Case{0.5, {0.5, 0, 0}, {1, 0, 0}}, Case{2.0, {1, 1, 0}, {0, 1, 0}},
                          Case{2.5, {1, 1.5, 0}, {0, 1, 0}}, Case{4.0, {1, 2, 0}, {0, 0, 0}},
                          Case{10.0, {1, 2, 0}, {0, 0, 0}}}) {
        const MotionPose p = m.pose_at(c.t);
        expect_vec_near(p.reference_position, kRef + c.displacement, 1e-12, "position");
        expect_vec_near(p.velocity, c.velocity, 1e-12, "velocity");
    }
}

TEST_F(MotionTest, WindowHoldsBeforeStartAndAfterStop) {
    // Rotation at 2 rad/s active on [1, 2): angle 0 before, 2 (t - 1) inside, 2 after.
    const Vec3 k{0, 0, 1};
    Motion m(kRef);
    m.add(MotionTerm::rotation(k, Vec3{}, 2.0).active_between(1.0, 2.0));
    struct Case {
        double t, angle, rate;
    };
    for (const Case& c : {Case{0.5, 0.0, 0.0}, Case{1.25, 0.5, 2.0}, Case{1.9, 1.8, 2.0},
                          Case{2.0, 2.0, 0.0}, Case{3.0, 2.0, 0.0}}) {
        const MotionPose p = m.pose_at(c.t);
        expect_vec_near(p.position_of(kMaterial), rodrigues(k, c.angle, kMaterial), 1e-12,
                        "position");
        EXPECT_NEAR(p.angular_velocity.z, c.rate, 1e-12) << "t = " << c.t;
    }
}

// Velocity and angular velocity against central differences of the pose.
void expect_velocities_match_finite_difference(const Motion& m, double t) {
    const double h = 1e-6;
    const MotionPose p = m.pose_at(t), ahead = m.pose_at(t + h), behind = m.pose_at(t - h);
    for (const Vec3& x0 : {kRef, kMaterial, Vec3{-1.0, 0.8, 0.2}}) {
        const Vec3 fd = (1.0 / (2.0 * h)) * (ahead.position_of(x0) - behind.position_of(x0));
        const Vec3 v = velocity_at(p.position_of(x0), p);
        EXPECT_LE(norm(v - fd), 1e-6 * std::max(norm(fd), 1e-3)) << "t = " << t;
        g_worst = std::max(g_worst, norm(v - fd) / std::max(norm(fd), 1e-3));
    }
    // dR/dt R^T = [omega]x
    Mat3 w;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double s = 0.0;
            for (int k = 0; k < 3; ++k)
                s += (ahead.rotation.m[i][k] - behind.rotation.m[i][k]) / (2.0 * h) *
                     p.rotation.m[j][k];
            w.m[i][j] = s;
        }
    const Vec3 omega_fd{0.5 * (w.m[2][1] - w.m[1][2]), 0.5 * (w.m[0][2] - w.m[2][0]),
                        0.5 * (w.m[1][0] - w.m[0][1])};
    EXPECT_LE(norm(p.angular_velocity - omega_fd), 1e-6 * std::max(norm(omega_fd), 1e-3))
        << "t = " << t;
    g_worst =
        std::max(g_worst, norm(p.angular_velocity - omega_fd) / std::max(norm(omega_fd), 1e-3));
}

TEST_F(MotionTest, VelocitiesMatchCentralDifferencesForEveryProfile) {
    const Vec3 axis{0.3, -0.4, 0.86};
    const Vec3 point{0.2, 0.1, -0.1};
    std::vector<MotionTerm> terms{
        MotionTerm::translation({0.3, 0.1, -0.2}),
        MotionTerm::rotation(axis, point, 3.3),
        MotionTerm::tabulated_rotation(axis, point, {0.0, 0.8, 2.0, 4.0}, {0.0, 4.0, -1.0, 2.0}),
        MotionTerm::oscillation({1, 1, 0}, 0.01, 3.0, 0.4),
        MotionTerm::angular_oscillation(axis, point, 0.5, 0.9, 1.1),
        MotionTerm::waypoints({0.0, 1.0, 2.0, 4.5},
                              {Vec3{}, {0.1, 0, 0}, {0.1, 0.3, 0}, {0, 0, 1}}),
        MotionTerm::rotation({0, 0, 1}, point, -1.2).active_between(0.5, 3.0),
    };
    for (const MotionTerm& term : terms) {
        Motion m(kRef);
        m.add(term);
        for (double t : {0.21, 0.97, 1.63, 2.41, 3.77, 5.1})
            expect_velocities_match_finite_difference(m, t);
    }
    Motion all(kRef);
    for (const MotionTerm& term : terms) all.add(term);
    for (double t : {0.21, 0.97, 1.63, 2.41, 3.77, 5.1})
        expect_velocities_match_finite_difference(all, t);
}

TEST_F(MotionTest, TranslationTermsSumTheirDisplacementsInAnyOrder) {
    const MotionTerm a = MotionTerm::translation({0.1, 0.2, 0.3});
    const MotionTerm b = MotionTerm::oscillation({0, 0, 1}, 0.02, 5.0, 0.0);
    Motion ab(kRef), ba(kRef);
    ab.add(a).add(b);
    ba.add(b).add(a);
    for (double t : kTimes) {
        const Vec3 expected =
            kRef + t * Vec3{0.1, 0.2, 0.3} + Vec3{0, 0, 0.02 * std::sin(2.0 * kPi * 5.0 * t)};
        expect_vec_near(ab.pose_at(t).reference_position, expected, 1e-12, "a then b");
        expect_vec_near(ba.pose_at(t).reference_position, expected, 1e-12, "b then a");
    }
}

TEST_F(MotionTest, RotationBeforeTranslationIsCarriedByIt) {
    // x = p + v t + R(omega t)(X - p): the axis travels with the translation.
    const Vec3 k{0, 0, 1}, p{1, 0, 0}, v{0, 0.5, 0};
    const double omega = 1.3;
    Motion m(kRef);
    m.add(MotionTerm::rotation(k, p, omega)).add(MotionTerm::translation(v));
    for (double t : kTimes) {
        const MotionPose pose = m.pose_at(t);
        const Vec3 x = p + t * v + rodrigues(k, omega * t, kMaterial - p);
        expect_vec_near(pose.position_of(kMaterial), x, 1e-12, "position");
        expect_vec_near(velocity_at(x, pose), v + cross(omega * k, x - (p + t * v)), 1e-12,
                        "velocity");
    }
}

TEST_F(MotionTest, RotationAfterTranslationOrbitsTheFixedAxis) {
    // x = p + R(omega t)(X + v t - p).
    const Vec3 k{0, 0, 1}, p{1, 0, 0}, v{0, 0.5, 0};
    const double omega = 1.3;
    Motion m(kRef);
    m.add(MotionTerm::translation(v)).add(MotionTerm::rotation(k, p, omega));
    for (double t : kTimes) {
        const MotionPose pose = m.pose_at(t);
        const Vec3 x = p + rodrigues(k, omega * t, kMaterial + t * v - p);
        expect_vec_near(pose.position_of(kMaterial), x, 1e-12, "position");
        expect_vec_near(velocity_at(x, pose), rodrigues(k, omega * t, v) + cross(omega * k, x - p),
                        1e-12, "velocity");
    }
}

TEST_F(MotionTest, RotationsComposeInOrder) {
    // Same axis: angles add. Different axes through p: x = p + R2 R1 (X - p),
    // omega = w2 + R2 w1.
    const Vec3 p{0.2, 0.2, 0.0};
    const Vec3 kx{1, 0, 0}, kz{0, 0, 1};
    Motion same(kRef);
    same.add(MotionTerm::rotation(kz, p, 0.7)).add(MotionTerm::rotation(kz, p, -0.2));
    Motion two(kRef);
    two.add(MotionTerm::rotation(kx, p, 0.7)).add(MotionTerm::rotation(kz, p, 1.9));
    for (double t : kTimes) {
        expect_vec_near(same.pose_at(t).position_of(kMaterial),
                        p + rodrigues(kz, 0.5 * t, kMaterial - p), 1e-12, "same axis");
        const MotionPose pose = two.pose_at(t);
        const Vec3 x = p + rodrigues(kz, 1.9 * t, rodrigues(kx, 0.7 * t, kMaterial - p));
        expect_vec_near(pose.position_of(kMaterial), x, 1e-12, "two axes");
        expect_vec_near(pose.angular_velocity, 1.9 * kz + rodrigues(kz, 1.9 * t, 0.7 * kx), 1e-12,
                        "two axes angular velocity");
    }
}

TEST_F(MotionTest, DisplacementBoundCoversRandomMaterialPoints) {
    Rng rng(20240611);
    auto random_vec = [&](double scale) {
        return Vec3{rng.uniform(-scale, scale), rng.uniform(-scale, scale),
                    rng.uniform(-scale, scale)};
    };
    int checked = 0;
    double tightest = 0.0;  // largest displacement / bound seen
    for (int trial = 0; trial < 200; ++trial) {
        Motion m(random_vec(1.0));
        const int terms = 1 + static_cast<int>(rng.uniform() * 4.0);
        for (int k = 0; k < terms; ++k) {
            const Vec3 axis = random_vec(1.0) + Vec3{0, 0, 1e-3};
            switch (static_cast<int>(rng.uniform() * 6.0)) {
                case 0:
                    m.add(MotionTerm::translation(random_vec(2.0)));
                    break;
                case 1:
                    m.add(MotionTerm::rotation(axis, random_vec(1.0), rng.uniform(-5, 5)));
                    break;
                case 2:
                    m.add(MotionTerm::tabulated_rotation(
                        axis, random_vec(1.0), {0.0, 0.3, 1.0},
                        {rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5)}));
                    break;
                case 3:
                    m.add(MotionTerm::oscillation(axis, 0.1, rng.uniform(0, 10), 0.3));
                    break;
                case 4:
                    m.add(MotionTerm::angular_oscillation(axis, random_vec(1.0), 1.0,
                                                          rng.uniform(0, 5), 0.0));
                    break;
                default:
                    m.add(MotionTerm::waypoints({0.0, 0.5, 1.5},
                                                {Vec3{}, random_vec(1.0), random_vec(1.0)}));
            }
        }
        const double reach = rng.uniform(0.0, 2.0);
        const double t0 = rng.uniform(0.0, 2.0);
        const double t1 = t0 + rng.uniform(0.0, 1.0) * (trial % 2 == 0 ? 1e-4 : 1.0);
        const double bound = m.displacement_bound(t0, t1, reach);
        const MotionPose p0 = m.pose_at(t0), p1 = m.pose_at(t1);
        for (int s = 0; s < 50; ++s) {
            Vec3 offset = random_vec(1.0);
            if (norm(offset) > 1.0) offset = (1.0 / norm(offset)) * offset;
            if (s == 0) offset = unit_or_zero(offset);  // on the sphere of radius reach
            const Vec3 x0 = m.reference_start() + reach * offset;
            const double moved = norm(p1.position_of(x0) - p0.position_of(x0));
            EXPECT_LE(moved, bound) << "trial " << trial;
            if (bound > 0.0) tightest = std::max(tightest, moved / bound);
            ++checked;
        }
    }
    std::printf("displacement bound: %d samples, largest displacement/bound %.15f\n", checked,
                tightest);
}

TEST_F(MotionTest, DisplacementBoundIsExactForTheFarthestPointOfARotation) {
    // A point at distance `reach` from the axis moves the chord 2 reach sin(theta/2).
    const double reach = 0.8, omega = 2.0;
    Motion m(Vec3{0, 0, 0});
    m.add(MotionTerm::rotation({0, 0, 1}, Vec3{}, omega));
    for (double t1 : {1e-6, 0.1, 1.0, 2.5}) {
        const double chord = 2.0 * reach * std::sin(0.5 * omega * t1);
        EXPECT_NEAR(m.displacement_bound(0.0, t1, reach), chord, 1e-13 + 1e-12 * chord);
        EXPECT_GE(m.displacement_bound(0.0, t1, reach), chord);
        g_worst = std::max(g_worst, m.displacement_bound(0.0, t1, reach) - chord);
    }
    EXPECT_EQ(Motion(Vec3{}).displacement_bound(0.0, 1.0, 1.0), 0.0);
}

// The largest |rate| sampled on [0, stop - start) of a term, by its own
// evaluation functions: no sample may exceed the term's peak.
double sampled_peak(const MotionTerm& term, double horizon) {
    const double duration = std::min(term.stop() - term.start(), horizon);
    double peak = 0.0;
    for (int i = 0; i < 4000; ++i) {
        const double tau = duration * i / 4000.0;
        peak = std::max(
            {peak, std::fabs(term.angular_speed_at(tau)), norm(term.displacement_rate_at(tau))});
    }
    return peak;
}

TEST_F(MotionTest, PeakRatesAreTheClosedFormsOverTheWindow) {
    struct Case {
        const char* what;
        MotionTerm term;
        double angular, translation;  // closed forms
    };
    const Vec3 axis{0, 1, 0}, point{0.1, 0, 0};
    const double amp = 0.3, f = 7.0;
    const std::vector<Case> cases{
        {"rotation", MotionTerm::rotation(axis, point, -4.0), 4.0, 0.0},
        {"rotation, window", MotionTerm::rotation(axis, point, 4.0).active_between(1.0, 1.5), 4.0,
         0.0},
        // Held at the last value (-5) after the table.
        {"speed table",
         MotionTerm::tabulated_rotation(axis, point, {0.0, 1.0, 2.0}, {1.0, 3.0, -5.0}), 5.0, 0.0},
        // Window [0, 1.5): the node at 1 (3 rad/s) and the end, 3 + (-8)(0.5) = -1.
        {"speed table, window",
         MotionTerm::tabulated_rotation(axis, point, {0.0, 1.0, 2.0}, {1.0, 3.0, -5.0})
             .active_between(2.0, 3.5),
         3.0, 0.0},
        // Window [0, 0.5): 1 + 2 (0.5) = 2 at its end, the node at 1 outside.
        {"speed table, short window",
         MotionTerm::tabulated_rotation(axis, point, {0.0, 1.0, 2.0}, {1.0, 3.0, -5.0})
             .active_between(0.0, 0.5),
         2.0, 0.0},
        {"angular oscillation", MotionTerm::angular_oscillation(axis, point, amp, f, 0.4),
         2.0 * kPi * f * amp, 0.0},
        {"translation", MotionTerm::translation({3.0, 0.0, 4.0}), 0.0, 5.0},
        {"oscillation", MotionTerm::oscillation({0, 0, 2}, amp, f, 1.1), 0.0, 2.0 * kPi * f * amp},
        // Segment slopes 2, 6, 0.5: the steepest inside [0, stop - start) counts.
        {"waypoints",
         MotionTerm::waypoints({0.0, 0.125, 0.25, 0.75},
                               {{0, 0, 0}, {0.25, 0, 0}, {0.25, 0, 0.75}, {0.25, 0, 1.0}}),
         0.0, 6.0},
        {"waypoints, window before the steep segment",
         MotionTerm::waypoints({0.0, 0.125, 0.25, 0.75},
                               {{0, 0, 0}, {0.25, 0, 0}, {0.25, 0, 0.75}, {0.25, 0, 1.0}})
             .active_between(0.0, 0.125),
         0.0, 2.0},
        {"empty window", MotionTerm::rotation(axis, point, 4.0).active_between(1.0, 1.0), 0.0, 0.0},
    };
    for (const Case& c : cases) {
        EXPECT_NEAR(c.term.peak_angular_speed(), c.angular, 1e-12 * c.angular) << c.what;
        EXPECT_NEAR(c.term.peak_translation_speed(), c.translation, 1e-12 * c.translation)
            << c.what;
        const double peak = c.term.peak_angular_speed() + c.term.peak_translation_speed();
        if (c.term.stop() > c.term.start()) {
            EXPECT_LE(sampled_peak(c.term, 3.0), peak * (1.0 + 1e-12)) << c.what;
        }
        g_worst = std::max(g_worst, std::fabs(peak - c.angular - c.translation));
    }
}

}  // namespace
}  // namespace grist

// The Bullet bridge (coupling/rigid_world.hpp) against closed forms:
// - Bullet is the double-precision build;
// - momentum exchange: a free body given a wrench through add_wrench over K
//   DEM steps gains exactly the impulse sum(F_k dt) (and sum(T_k dt) of
//   angular momentum about a principal axis), relative 1e-12, stepping
//   Bullet every step and every 5 steps (multi-rate);
// - a hinged thin plate swings with the compound-pendulum period
//   T = 2 pi sqrt(I_pivot / (m g d)) (small angle, 0.5 %) and, released
//   from 2 rad, with T = 4 sqrt(I_pivot / (m g d)) K(sin(theta0 / 2))
//   (complete elliptic integral of the first kind, 0.5 %);
// - a slider with a spring oscillates at omega = sqrt(k/m) (0.5 %) and a
//   damped one decays by exp(-c T_d / (2 m)) per period (0.5 %);
// - a kinematic body is where it was put, bitwise, and awake, over 5 s of
//   slow motion, and a body fixed to it follows it (1e-6 m); welded to a
//   turntable it lags by Bullet's Baumgarte estimate r (omega h)^2 / (2 ERP);
// - a dynamic body with no load stays put bitwise;
// - free fall matches Bullet's symplectic Euler z = z0 - g h^2 n (n+1)/2
//   (1e-12), which is g t h / 2 below g t^2 / 2 (the tolerance of the
//   exact-solution check is that bound);
// - a hinge reaction holds the weight of a hanging plate; a spring between
//   two free bodies conserves their momentum;
// - Bullet limits guarded: a fast spin turns by omega T (the rigid step is
//   split), and torque-free precession keeps L only to first order in h.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "motion.hpp"
#include "rigid_world.hpp"

namespace grist::coupling {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.81;

Mat3 diagonal(double a, double b, double c) {
    Mat3 m;
    m.m[0][0] = a;
    m.m[1][1] = b;
    m.m[2][2] = c;
    return m;
}

double relative_error(const Vec3& got, const Vec3& expected) {
    return norm(got - expected) / norm(expected);
}

// World angular momentum of a body: R I R^T omega.
Vec3 angular_momentum(const BodyState& s, const Mat3& inertia) {
    return s.rotation * (inertia * s.rotation.transpose_times(s.angular_velocity));
}

BodySpec free_body(double mass, const Mat3& inertia) {
    BodySpec b;
    b.name = "free";
    b.kind = BodyKind::Dynamic;
    b.mass = mass;
    b.inertia = inertia;
    b.gravity = false;
    return b;
}

TEST(RigidWorld, IsDoublePrecision) {
    EXPECT_TRUE(RigidWorld::double_precision());
}

// Linear momentum m v after K steps of a varying force F_k: sum F_k dt.
void check_impulse(int every) {
    RigidWorld world;
    world.set_rigid_every(every);
    const double m = 2.5, dt = 1e-4;
    const BodyId id = world.add_body(free_body(m, diagonal(0.1, 0.2, 0.3)));
    const Vec3 f0{0.3, -1.2, 0.7};
    Vec3 impulse{};
    const int steps = 1000;
    for (int k = 0; k < steps; ++k) {
        const Vec3 f = (1.0 + 0.5 * std::sin(0.37 * k)) * f0;
        world.add_wrench(id, f, Vec3{});
        impulse += dt * f;
        world.step(dt);
    }
    const double error = relative_error(m * world.state(id).velocity, impulse);
    std::printf("every %d: momentum relative error %.3e\n", every, error);
    EXPECT_LT(error, 1e-12);
    EXPECT_DOUBLE_EQ(world.state_time(), world.time());
}

TEST(RigidWorld, WrenchImpulseGivesExactMomentumEveryStep) {
    check_impulse(1);
}
TEST(RigidWorld, WrenchImpulseGivesExactMomentumEveryFifthStep) {
    check_impulse(5);
}

// Angular momentum about a principal axis (y) after K steps of torque T: K T dt.
void check_angular_impulse(int every) {
    RigidWorld world;
    world.set_rigid_every(every);
    const double dt = 1e-4;
    const Mat3 inertia = diagonal(0.1, 0.2, 0.3);
    const BodyId id = world.add_body(free_body(2.0, inertia));
    const Vec3 torque{0, 0.05, 0};
    const int steps = 2000;
    for (int k = 0; k < steps; ++k) {
        world.add_wrench(id, Vec3{}, torque);
        world.step(dt);
    }
    const Vec3 expected = (steps * dt) * torque;
    const double error = relative_error(angular_momentum(world.state(id), inertia), expected);
    std::printf("every %d: angular momentum relative error %.3e\n", every, error);
    EXPECT_LT(error, 1e-12);
}

TEST(RigidWorld, TorqueImpulseGivesExactAngularMomentumEveryStep) {
    check_angular_impulse(1);
}
TEST(RigidWorld, TorqueImpulseGivesExactAngularMomentumEveryFifthStep) {
    check_angular_impulse(5);
}

TEST(RigidWorld, NonDiagonalInertiaIsDiagonalisedAndPosesStayInTheBodyFrame) {
    // Body-frame inertia Q diag(0.1, 0.2, 0.4) Q^T; torque about the world
    // image of Q's second column (a principal axis): L = K T dt exactly, and
    // the pose read back at t = 0 is the one given (1e-14).
    const Mat3 q = rotation_about_axis(unit_or_zero(Vec3{1, 2, 3}), 0.7);
    const Mat3 inertia = q * diagonal(0.1, 0.2, 0.4) * q.transposed();
    BodySpec spec = free_body(1.5, inertia);
    spec.rotation = rotation_about_axis(unit_or_zero(Vec3{-1, 0, 1}), 0.4);
    spec.com_position = {0.1, 0.2, 0.3};
    RigidWorld world;
    const BodyId id = world.add_body(spec);
    double pose_error = 0.0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            pose_error = std::max(
                pose_error, std::fabs(world.state(id).rotation.m[i][j] - spec.rotation.m[i][j]));
    EXPECT_LT(pose_error, 1e-14);
    const Vec3 axis = spec.rotation * Vec3{q.m[0][1], q.m[1][1], q.m[2][1]};
    const Vec3 torque = 0.03 * axis;
    const double dt = 1e-4;
    const int steps = 1000;
    for (int k = 0; k < steps; ++k) {
        world.add_wrench(id, Vec3{}, torque);
        world.step(dt);
    }
    const double error =
        relative_error(angular_momentum(world.state(id), inertia), (steps * dt) * torque);
    std::printf("pose error %.3e, angular momentum relative error %.3e\n", pose_error, error);
    EXPECT_LT(error, 1e-12);
}

TEST(RigidWorld, MultiRateHoldsTheStateAndExtrapolatesBetweenRigidSteps) {
    // With rigid_every 5, Bullet's state changes only every 5th step, and
    // state_at(t) = x_b + v (t - t_b), R = Rot(omega (t - t_b)) R_b (1e-15).
    RigidWorld world;
    world.set_rigid_every(5);
    BodySpec spec = free_body(1.0, diagonal(0.1, 0.1, 0.1));
    spec.velocity = {0.2, 0.0, -0.1};
    spec.angular_velocity = {0.0, 0.0, 3.0};
    const BodyId id = world.add_body(spec);
    const double dt = 1e-3;
    for (int k = 0; k < 5; ++k) {
        world.add_wrench(id, Vec3{1.0, 0, 0}, Vec3{});
        world.step(dt);
    }
    const BodyState held = world.state(id);
    for (int k = 1; k <= 4; ++k) {
        world.add_wrench(id, Vec3{1.0, 0, 0}, Vec3{});
        world.step(dt);
        const BodyState now = world.state(id);
        EXPECT_EQ(now.com_position.x, held.com_position.x);
        EXPECT_EQ(now.velocity.x, held.velocity.x);
        const double ahead = world.time() - world.state_time();
        EXPECT_NEAR(ahead, k * dt, 1e-15);
        const BodyState guess = world.state_at(id, world.time());
        const Vec3 x = held.com_position + ahead * held.velocity;
        EXPECT_LT(norm(guess.com_position - x), 1e-15);
        const Mat3 r = rotation_about_axis({0, 0, 1}, 3.0 * ahead) * held.rotation;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) EXPECT_NEAR(guess.rotation.m[i][j], r.m[i][j], 1e-15);
    }
}

// A thin plate (height h along -z, width w along x, thickness t along y)
// hinged about x at its top edge, which passes through the origin.
struct Flap {
    double mass = 1.2, height = 0.3, width = 0.2, thickness = 0.005;
    double d() const { return 0.5 * height; }
    Mat3 inertia() const {  // about the centre of mass, body frame
        return diagonal(mass * (height * height + thickness * thickness) / 12.0,
                        mass * (width * width + height * height) / 12.0,
                        mass * (width * width + thickness * thickness) / 12.0);
    }
    double pivot_inertia() const { return inertia().m[0][0] + mass * d() * d(); }
    double small_angle_period() const {
        return 2.0 * kPi * std::sqrt(pivot_inertia() / (mass * kG * d()));
    }
};

struct HingedFlap {
    RigidWorld world;
    BodyId body;
    JointId hinge;
};

void build_flap(HingedFlap& f, const Flap& flap, double theta0, bool limited = false,
                double lower = 0.0, double upper = 0.0) {
    f.world.set_gravity({0, 0, -kG});
    BodySpec spec;
    spec.name = "flap";
    spec.kind = BodyKind::Dynamic;
    spec.mass = flap.mass;
    spec.inertia = flap.inertia();
    spec.rotation = rotation_about_axis({1, 0, 0}, theta0);
    spec.com_position = spec.rotation * Vec3{0, 0, -flap.d()};
    f.body = f.world.add_body(spec);
    JointSpec hinge;
    hinge.name = "top edge";
    hinge.kind = JointKind::Hinge;
    hinge.body = f.body;
    hinge.pivot = {0, 0, 0};
    hinge.axis = {1, 0, 0};
    hinge.limited = limited;
    hinge.lower = lower;
    hinge.upper = upper;
    f.hinge = f.world.add_joint(hinge);
}

// Angle of the flap about +x from the position of its centre of mass.
double flap_angle(const BodyState& s) {
    return std::atan2(s.com_position.y, -s.com_position.z);
}

// Mean period from the upward zero crossings of a sampled signal.
double mean_period(const std::vector<double>& t, const std::vector<double>& y) {
    std::vector<double> crossings;
    for (std::size_t i = 1; i < y.size(); ++i)
        if (y[i - 1] < 0.0 && y[i] >= 0.0)
            crossings.push_back(t[i - 1] + (t[i] - t[i - 1]) * (-y[i - 1]) / (y[i] - y[i - 1]));
    if (crossings.size() < 2) return 0.0;
    return (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
}

double swing_period(double theta0, double dt, double duration, double* hinge_sign_error) {
    const Flap flap;
    HingedFlap f;
    build_flap(f, flap, theta0);
    std::vector<double> t, angle;
    double sign_error = 0.0;
    const int steps = static_cast<int>(duration / dt);
    for (int k = 0; k < steps; ++k) {
        f.world.step(dt);
        t.push_back(f.world.time());
        angle.push_back(flap_angle(f.world.state(f.body)));
        sign_error = std::max(sign_error,
                              std::fabs(f.world.joint_position(f.hinge) - (angle.back() - theta0)));
    }
    if (hinge_sign_error) *hinge_sign_error = sign_error;
    return mean_period(t, angle);
}

TEST(RigidWorld, HingedFlapSwingsWithTheCompoundPendulumPeriod) {
    const Flap flap;
    double sign_error = 0.0;
    const double period = swing_period(0.02, 1e-4, 6.0, &sign_error);
    const double expected = flap.small_angle_period();
    const double error = std::fabs(period - expected) / expected;
    std::printf(
        "small-angle period %.6f s, expected %.6f s, relative error %.3e; "
        "hinge angle vs geometry %.3e rad\n",
        period, expected, error, sign_error);
    EXPECT_LT(error, 5e-3);
    EXPECT_LT(sign_error, 1e-3 * 0.02);  // joint_position is the right-handed angle
}

// Complete elliptic integral of the first kind K(k) = pi / (2 AGM(1, sqrt(1 - k^2))).
double elliptic_k(double k) {
    double a = 1.0, b = std::sqrt(1.0 - k * k);
    for (int i = 0; i < 30; ++i) {
        const double an = 0.5 * (a + b);
        b = std::sqrt(a * b);
        a = an;
    }
    return kPi / (2.0 * a);
}

TEST(RigidWorld, HingedFlapLargeSwingMatchesTheEllipticIntegralPeriod) {
    const Flap flap;
    const double theta0 = 2.0;
    const double period = swing_period(theta0, 1e-4, 8.0, nullptr);
    const double expected = 4.0 * std::sqrt(flap.pivot_inertia() / (flap.mass * kG * flap.d())) *
                            elliptic_k(std::sin(0.5 * theta0));
    const double error = std::fabs(period - expected) / expected;
    std::printf("2 rad period %.6f s, expected %.6f s, relative error %.3e\n", period, expected,
                error);
    EXPECT_LT(error, 5e-3);
}

TEST(RigidWorld, HingeLimitStopsTheFlap) {
    // Released at 0.6 rad with stops at 0.3 and 1.0 rad (limits are joint
    // coordinates, 0 at the release pose: [-0.3, 0.4]): gravity swings it
    // down onto the lower stop, where it stays (Bullet's soft limit, 0.01 rad).
    const Flap flap;
    HingedFlap f;
    build_flap(f, flap, 0.6, true, 0.3 - 0.6, 1.0 - 0.6);
    double lowest = 1.0;
    for (int k = 0; k < 20000; ++k) {
        f.world.step(1e-4);
        lowest = std::min(lowest, flap_angle(f.world.state(f.body)));
    }
    const double final_angle = flap_angle(f.world.state(f.body));
    std::printf("lowest angle %.5f rad, final %.5f rad (stop at 0.3)\n", lowest, final_angle);
    EXPECT_GT(lowest, 0.29);
    EXPECT_NEAR(final_angle, 0.3, 0.01);
}

TEST(RigidWorld, HingeReactionCarriesTheWeightOfAHangingFlap) {
    // At rest the hinge pushes up with m g (relative 1e-6) and no torque.
    const Flap flap;
    HingedFlap f;
    build_flap(f, flap, 0.0);
    for (int k = 0; k < 100; ++k) f.world.step(1e-4);
    const Wrench w = f.world.joint_reaction(f.hinge);
    const Vec3 weight{0, 0, flap.mass * kG};
    std::printf("hinge reaction (%.9f, %.9f, %.9f) N, expected (0, 0, %.9f)\n", w.force.x,
                w.force.y, w.force.z, weight.z);
    EXPECT_LT(relative_error(w.force, weight), 1e-6);
    EXPECT_LT(norm(w.torque), 1e-6 * flap.mass * kG * flap.d());
}

// A body on a slider along x with a spring from the world origin along x.
struct SpringSlider {
    RigidWorld world;
    BodyId body;
};

void build_spring_slider(SpringSlider& s, double mass, double k, double c, double rest, double x0) {
    BodySpec spec;
    spec.name = "slider";
    spec.mass = mass;
    spec.inertia = diagonal(0.01, 0.01, 0.01);
    spec.com_position = {x0, 0, 0};
    spec.gravity = false;
    s.body = s.world.add_body(spec);
    JointSpec slider;
    slider.name = "rail";
    slider.kind = JointKind::Slider;
    slider.body = s.body;
    slider.pivot = {x0, 0, 0};
    slider.axis = {1, 0, 0};
    s.world.add_joint(slider);
    SpringSpec spring;
    spring.name = "spring";
    spring.body = s.body;
    spring.body_anchor = {x0, 0, 0};
    spring.base_anchor = {0, 0, 0};
    spring.axis = {1, 0, 0};
    spring.stiffness = k;
    spring.damping = c;
    spring.rest_length = rest;
    s.world.add_spring(spring);
}

TEST(RigidWorld, SliderSpringOscillatesAtSqrtKOverM) {
    const double m = 0.8, k = 500.0, rest = 0.1, dt = 1e-4;
    SpringSlider s;
    build_spring_slider(s, m, k, 0.0, rest, 0.15);
    std::vector<double> t, x;
    double off_axis = 0.0;
    for (int i = 0; i < 20000; ++i) {
        s.world.step(dt);
        const BodyState b = s.world.state(s.body);
        t.push_back(s.world.time());
        x.push_back(b.com_position.x - rest);
        off_axis = std::max(off_axis, std::hypot(b.com_position.y, b.com_position.z));
    }
    const double expected = 2.0 * kPi * std::sqrt(m / k);
    const double period = mean_period(t, x);
    const double error = std::fabs(period - expected) / expected;
    std::printf("spring period %.6f s, expected %.6f s, relative error %.3e, off-axis %.3e m\n",
                period, expected, error, off_axis);
    EXPECT_LT(error, 5e-3);
    EXPECT_LT(off_axis, 1e-9);
}

TEST(RigidWorld, DampedSliderSpringDecaysAtCOverTwoM) {
    // Successive maxima of x - L0 shrink by exp(-c T_d / (2 m)), T_d = 2 pi / omega_d,
    // omega_d = sqrt(k/m - (c/2m)^2).
    const double m = 0.8, k = 500.0, c = 1.2, rest = 0.1, dt = 1e-4;
    SpringSlider s;
    build_spring_slider(s, m, k, c, rest, 0.15);
    std::vector<double> peaks;
    double prev2 = 0.0, prev1 = 0.05;
    for (int i = 0; i < 20000; ++i) {
        s.world.step(dt);
        const double x = s.world.state(s.body).com_position.x - rest;
        if (i >= 1 && prev1 > prev2 && prev1 >= x && prev1 > 0.0) peaks.push_back(prev1);
        prev2 = prev1;
        prev1 = x;
    }
    ASSERT_GE(peaks.size(), 4u);
    const double omega_d = std::sqrt(k / m - (c / (2 * m)) * (c / (2 * m)));
    const double expected = std::exp(-c / (2 * m) * 2 * kPi / omega_d);
    const double ratio =
        std::pow(peaks.back() / peaks.front(), 1.0 / static_cast<double>(peaks.size() - 1));
    const double error = std::fabs(ratio - expected) / expected;
    std::printf("decay per period %.6f, expected %.6f, relative error %.3e\n", ratio, expected,
                error);
    EXPECT_LT(error, 5e-3);
}

TEST(RigidWorld, KinematicBodyFollowsItsPosesExactlyAndNeverSleeps) {
    // 5 s of slow motion (1 cm/s, 0.05 rad/s: below Bullet's sleep thresholds
    // of 0.8 m/s and 1 rad/s): the pose Bullet holds after each step is the
    // one set, bitwise, the velocities reported are the analytic ones, the
    // body stays awake, and a dynamic body fixed to it follows (1e-6 m;
    // Bullet's own ordering, with the kinematic body already at its end pose
    // during the solve, put it one step ahead: 2e-5 m).
    const Vec3 com0{0.3, 0.0, 0.1};
    Motion motion(com0);
    motion.add(MotionTerm::rotation({0, 0, 1}, {0, 0, 0.1}, 0.05))
        .add(MotionTerm::translation({0.01, 0, 0}));
    RigidWorld world;
    BodySpec carriage;
    carriage.name = "carriage";
    carriage.kind = BodyKind::Kinematic;
    carriage.com_position = com0;
    const BodyId kin = world.add_body(carriage);
    BodySpec rider = free_body(0.5, diagonal(1e-3, 1e-3, 1e-3));
    const Vec3 rider0{0.4, 0.05, 0.1};
    rider.com_position = rider0;
    const BodyId dyn = world.add_body(rider);
    JointSpec weld;
    weld.name = "weld";
    weld.kind = JointKind::Fixed;
    weld.body = dyn;
    weld.base = kin;
    weld.pivot = rider0;
    world.add_joint(weld);
    const double dt = 1e-3;
    double rider_error = 0.0;
    bool exact = true;
    for (int k = 1; k <= 5000; ++k) {
        const MotionPose p = motion.pose_at(k * dt);
        world.set_kinematic_state(kin, p.rotation, p.reference_position, p.velocity,
                                  p.angular_velocity);
        world.step(dt);
        const BodyState s = world.state(kin);
        for (int i = 0; i < 3; ++i) {
            exact = exact && s.com_position[i] == p.reference_position[i] &&
                    s.velocity[i] == p.velocity[i] &&
                    s.angular_velocity[i] == p.angular_velocity[i];
            for (int j = 0; j < 3; ++j) exact = exact && s.rotation.m[i][j] == p.rotation.m[i][j];
        }
        rider_error =
            std::max(rider_error, norm(world.state(dyn).com_position - p.position_of(rider0)));
    }
    std::printf("rider off its attachment point by at most %.3e m\n", rider_error);
    EXPECT_TRUE(exact);
    EXPECT_TRUE(world.awake(kin));
    EXPECT_TRUE(world.awake(dyn));
    EXPECT_LT(rider_error, 1e-6);
}

TEST(RigidWorld, BodyWeldedToATurntableLagsByTheBaumgarteBound) {
    // A velocity-level weld to a kinematic turntable (omega = 20 rad/s, weld
    // at r = 0.1 m, h = 1 ms): in each step the body moves along the tangent
    // and leaves the circle by r (omega h)^2 / 2, which Baumgarte correction
    // (ERP 0.2) removes at the rate ERP per step, so it settles off its
    // attachment point by about r (omega h)^2 / (2 ERP) = 1e-4 m. Checked to
    // 20 % of that bound (measured 9.96e-5 m).
    const double omega = 20.0, r = 0.1, dt = 1e-3;
    Motion motion(Vec3{});
    motion.add(MotionTerm::rotation({0, 0, 1}, {0, 0, 0}, omega));
    RigidWorld world;
    BodySpec table;
    table.name = "table";
    table.kind = BodyKind::Kinematic;
    const BodyId kin = world.add_body(table);
    BodySpec rider = free_body(0.5, diagonal(1e-3, 1e-3, 1e-3));
    const Vec3 rider0{r, 0.0, 0.0};
    rider.com_position = rider0;
    rider.velocity = {0, omega * r, 0};
    rider.angular_velocity = {0, 0, omega};
    const BodyId dyn = world.add_body(rider);
    JointSpec weld;
    weld.name = "weld";
    weld.kind = JointKind::Fixed;
    weld.body = dyn;
    weld.base = kin;
    weld.pivot = rider0;
    world.add_joint(weld);
    double lag = 0.0;
    for (int k = 1; k <= 2000; ++k) {
        const MotionPose p = motion.pose_at(k * dt);
        world.set_kinematic_state(kin, p.rotation, p.reference_position, p.velocity,
                                  p.angular_velocity);
        world.step(dt);
        lag = std::max(lag, norm(world.state(dyn).com_position - p.position_of(rider0)));
    }
    const double bound = r * (omega * dt) * (omega * dt) / (2.0 * 0.2);
    std::printf("turntable weld lag %.3e m, Baumgarte estimate %.3e m\n", lag, bound);
    EXPECT_LT(lag, 1.2 * bound);
}

TEST(RigidWorld, UnloadedDynamicBodyStaysPut) {
    // World gravity on but the body's gravity off, no wrench, rotated pose:
    // after 10^4 steps position and velocities are bitwise unchanged and the
    // rotation within 1e-15.
    RigidWorld world;
    world.set_gravity({0, 0, -kG});
    BodySpec spec = free_body(3.0, diagonal(0.2, 0.3, 0.5));
    spec.rotation = rotation_about_axis(unit_or_zero(Vec3{1, 1, 1}), 0.9);
    spec.com_position = {0.25, -0.5, 1.0};
    const BodyId id = world.add_body(spec);
    for (int k = 0; k < 10000; ++k) world.step(1e-4);
    const BodyState s = world.state(id);
    double rotation_drift = 0.0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            rotation_drift =
                std::max(rotation_drift, std::fabs(s.rotation.m[i][j] - spec.rotation.m[i][j]));
    std::printf("rotation drift %.3e\n", rotation_drift);
    EXPECT_EQ(s.com_position.x, spec.com_position.x);
    EXPECT_EQ(s.com_position.y, spec.com_position.y);
    EXPECT_EQ(s.com_position.z, spec.com_position.z);
    EXPECT_EQ(norm(s.velocity), 0.0);
    EXPECT_EQ(norm(s.angular_velocity), 0.0);
    EXPECT_LE(rotation_drift, 1e-15);
    EXPECT_TRUE(world.awake(id));
}

void check_free_fall(int every) {
    // Symplectic Euler with step h = every * dt: v_n = -g h n, z_n = z0 - g h^2 n (n+1) / 2.
    RigidWorld world;
    world.set_rigid_every(every);
    world.set_gravity({0, 0, -kG});
    BodySpec spec = free_body(1.0, diagonal(0.1, 0.1, 0.1));
    spec.gravity = true;
    spec.com_position = {0, 0, 10.0};
    const BodyId id = world.add_body(spec);
    const double dt = 1e-3;
    const int steps = 1000;
    for (int k = 0; k < steps; ++k) world.step(dt);
    const double h = every * dt;
    const double n = steps / every;
    const double t = steps * dt;
    const double drop = 10.0 - world.state(id).com_position.z;
    const double scheme = kG * h * h * n * (n + 1) / 2;
    const double exact = 0.5 * kG * t * t;
    std::printf(
        "every %d: drop %.12f m, scheme %.12f m (rel %.3e), exact %.12f m, "
        "difference %.3e m <= g t h / 2 = %.3e m\n",
        every, drop, scheme, std::fabs(drop - scheme) / scheme, exact, drop - exact,
        0.5 * kG * t * h);
    EXPECT_NEAR(drop, scheme, 1e-12 * scheme);
    EXPECT_LE(std::fabs(drop - exact), 0.5 * kG * t * h * (1 + 1e-9));
    EXPECT_NEAR(world.state(id).velocity.z, -kG * t, 1e-12 * kG * t);
}

TEST(RigidWorld, FreeFallIsSymplecticEulerEveryStep) {
    check_free_fall(1);
}
TEST(RigidWorld, FreeFallIsSymplecticEulerEveryFourthStep) {
    check_free_fall(4);
}

TEST(RigidWorld, SpringBetweenTwoFreeBodiesConservesMomentum) {
    // Equal and opposite spring forces: total momentum stays at its initial
    // value (1e-12 of the momentum scale), and the pair oscillates.
    RigidWorld world;
    BodySpec a = free_body(1.0, diagonal(0.01, 0.01, 0.01));
    a.com_position = {0, 0, 0};
    a.velocity = {0.1, 0.05, 0};
    BodySpec b = free_body(3.0, diagonal(0.02, 0.02, 0.02));
    b.com_position = {0.2, 0.1, 0};
    const BodyId ia = world.add_body(a), ib = world.add_body(b);
    SpringSpec spring;
    spring.name = "link";
    spring.body = ib;
    spring.base = ia;
    spring.body_anchor = {0.2, 0.12, 0};
    spring.base_anchor = {0, 0.01, 0};
    spring.stiffness = 50.0;
    spring.damping = 0.1;
    spring.rest_length = 0.15;
    world.add_spring(spring);
    const Vec3 p0 = 1.0 * a.velocity;
    double drift = 0.0;
    for (int k = 0; k < 5000; ++k) {
        world.step(1e-4);
        const Vec3 p = 1.0 * world.state(ia).velocity + 3.0 * world.state(ib).velocity;
        drift = std::max(drift, norm(p - p0));
    }
    std::printf("momentum drift %.3e kg m/s\n", drift);
    EXPECT_LT(drift, 1e-12 * norm(p0) + 1e-15);
    EXPECT_GT(norm(world.state(ib).velocity), 1e-3);
}

TEST(RigidWorld, FastSpinTurnsByOmegaTInOneRigidStep) {
    // Bullet turns a body by a wrong angle once |omega| h > pi/4 (measured:
    // 1.62 rad instead of 2 at 100 rad/s over 0.02 s); the rigid step is then
    // split. An isotropic body spinning at omega about z turns by omega T
    // (1e-12), and a torque impulse still gives exactly L = T_z T (1e-12).
    const double omega = 100.0, rigid_dt = 0.02;
    RigidWorld world;
    BodySpec spec = free_body(1.0, diagonal(0.1, 0.1, 0.1));
    spec.angular_velocity = {0, 0, omega};
    const BodyId spinning = world.add_body(spec);
    const BodyId spun_up = world.add_body(free_body(1.0, diagonal(0.1, 0.1, 0.1)));
    world.add_wrench(spun_up, Vec3{}, Vec3{0, 0, 0.1 * omega / rigid_dt});
    world.step(rigid_dt);
    const BodyState s = world.state(spinning);
    const double turned = std::atan2(s.rotation.m[1][0], s.rotation.m[0][0]);  // in (-pi, pi]
    const double lz = 0.1 * world.state(spun_up).angular_velocity.z;
    std::printf("turned %.15f rad, expected %.15f; angular momentum %.15f, expected %.15f\n",
                turned, omega * rigid_dt, lz, 0.1 * omega);
    EXPECT_NEAR(turned, omega * rigid_dt, 1e-12);
    EXPECT_NEAR(lz, 0.1 * omega, 1e-12 * 0.1 * omega);
}

TEST(RigidWorld, FreePrecessionKeepsAngularMomentumToFirstOrderInTheStep) {
    // Torque-free asymmetric body (I = 0.1, 0.2, 0.3 kg m^2, omega0 = (1, 2, 3)
    // rad/s): L is constant in the exact motion. Bullet's implicit gyroscopic
    // step (its default, and the best of its three options here) conserves
    // it only to first order in h: measured max |L - L0| / |L0| over 1 s of
    // 9.1e-5 at h = 1e-4 s and 9.0e-4 at 1e-3 s. Guard: below 1.5e-4 and
    // 1.5e-3, and a ratio between 8 and 12 (first order).
    const Mat3 inertia = diagonal(0.1, 0.2, 0.3);
    double drift[2] = {0.0, 0.0};
    const double steps[2] = {1e-4, 1e-3};
    for (int run = 0; run < 2; ++run) {
        RigidWorld world;
        BodySpec spec = free_body(1.0, inertia);
        spec.angular_velocity = {1, 2, 3};
        const BodyId id = world.add_body(spec);
        const Vec3 l0 = angular_momentum(world.state(id), inertia);
        for (int k = 0; k < static_cast<int>(std::lround(1.0 / steps[run])); ++k) {
            world.step(steps[run]);
            drift[run] = std::max(drift[run],
                                  relative_error(angular_momentum(world.state(id), inertia), l0));
        }
    }
    std::printf("angular momentum drift over 1 s: %.3e (h = 1e-4), %.3e (h = 1e-3)\n", drift[0],
                drift[1]);
    EXPECT_LT(drift[0], 1.5e-4);
    EXPECT_LT(drift[1], 1.5e-3);
    EXPECT_GT(drift[1] / drift[0], 8.0);
    EXPECT_LT(drift[1] / drift[0], 12.0);
}

TEST(RigidWorld, RejectsInvalidSpecs) {
    RigidWorld world;
    BodySpec massless = free_body(0.0, diagonal(1, 1, 1));
    EXPECT_THROW(world.add_body(massless), std::invalid_argument);
    BodySpec asymmetric = free_body(1.0, diagonal(1, 1, 1));
    asymmetric.inertia.m[0][1] = 0.1;
    EXPECT_THROW(world.add_body(asymmetric), std::invalid_argument);
    BodySpec skewed = free_body(1.0, diagonal(1, 1, 1));
    skewed.rotation.m[0][0] = 2.0;
    EXPECT_THROW(world.add_body(skewed), std::invalid_argument);
    const BodyId id = world.add_body(free_body(1.0, diagonal(1, 1, 1)));
    EXPECT_THROW(world.set_kinematic_state(id, Mat3{}, Vec3{}, Vec3{}, Vec3{}),
                 std::invalid_argument);
    EXPECT_THROW(world.add_wrench(BodyId{7}, Vec3{}, Vec3{}), std::out_of_range);
    EXPECT_THROW(world.set_rigid_every(0), std::invalid_argument);
    EXPECT_EQ(world.body_count(), 1u);
    EXPECT_EQ(world.find_body("free")->index, id.index);
}

}  // namespace
}  // namespace grist::coupling

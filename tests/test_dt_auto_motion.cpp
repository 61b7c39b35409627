// dt: auto must count every kind of wall motion (the issue: a speed table
// was ignored, so the drum's step came out 1.66 times too large). Each
// test builds the drum of scenes/catalogue/rotating_drum.yaml with one
// motion and with the equivalent constant motion and compares the impact
// speed the estimate uses (build_system.cpp estimate_impact_speed) and the
// automatic dt. The equivalences are the closed-form peaks of
// engine/motion.hpp (MotionTerm::peak_angular_speed, peak_translation_speed):
//   speed table: its largest |omega| in the window; angular oscillation and
//   oscillation: 2 pi f A; path: the largest segment slope |dd| / dt;
//   composed terms: the sum of the terms' peak surface speeds.
// Tolerance: exact equality where both sides evaluate the same floating
// expression (tables, slopes with binary-exact times), otherwise 1e-12
// relative (2 pi f A written into the YAML with 17 digits, or a sum of
// products against the product of a sum).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "build_system.hpp"
#include "scene_loader.hpp"

namespace grist::scene {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// The catalogue drum (radius 0.07 m, length 0.05 m, axis y through the
// origin) with a few beads; MOTION is the wall's motion key (none for a
// dynamic body, which takes no motion), EXTRA more wall keys.
const char* kDrum = R"(grist: 1
gravity: [0, 0, -9.81]
domain: {min: [-0.08, -0.04, -0.08], max: [0.08, 0.04, 0.08]}
time: {duration: 0.1, dt: auto}
materials:
  - {name: glass, density: 2500, youngs_modulus: 1.0e7, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.30}
interactions:
  - {materials: [glass, glass], law: hertz_mindlin, restitution: 0.5, friction: 0.4}
  - {materials: [glass, steel], law: hertz_mindlin, restitution: 0.5, friction: 0.5}
walls:
  - name: drum
    type: cylinder
    material: steel
    center: [0, 0, 0]
    axis: [0, 1, 0]
    radius: 0.07
    length: 0.05
    caps: true
    EXTRA
    MOTION
particles:
  - name: beads
    material: glass
    radius: 2.5e-3
    fill:
      region: {type: cylinder, center: [0, 0, 0], axis: [0, 1, 0], radius: 0.06, length: 0.04}
      count: 20
)";

struct Step {
    double impact_speed;  // m/s
    double dt;            // s
};

Step build(const std::string& motion, const std::string& extra = "") {
    std::string text = kDrum;
    text.replace(text.find("MOTION"), 6, motion.empty() ? "" : "motion: " + motion);
    text.replace(text.find("EXTRA"), 5, extra.empty() ? "conveyor_velocity: [0, 0, 0]" : extra);
    const Scene scene = parse_scene(text, "/tmp/drum.yaml");
    coupling::Simulation sim;
    const BuiltScene built = build_simulation(scene, sim);
    EXPECT_TRUE(built.dt_auto);
    return {built.estimate.impact_speed, sim.dem.dt};
}

std::string number(double x) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", x);
    return text;
}

// Free fall over the domain height, the floor under every wall speed.
const double kFreeFall = std::sqrt(2.0 * 9.81 * 0.16);
// The drum's reach from a point on its axis at x: its bounding sphere plus the offset.
double reach(double x) {
    return std::hypot(0.07, 0.025) + std::fabs(x);
}

void expect_same(const Step& a, const Step& b, double relative) {
    EXPECT_NEAR(a.impact_speed, b.impact_speed, relative * b.impact_speed);
    EXPECT_NEAR(a.dt, b.dt, relative * b.dt);
}

TEST(DtAutoMotion, ConstantRotationIsItsSurfaceSpeed) {
    // The issue's figure: 300 rad/s times the reach, 22.3 m/s.
    const Step s = build("{rotation: {axis: [0, 1, 0], point: [0, 0, 0], speed: 300}}");
    EXPECT_DOUBLE_EQ(s.impact_speed, 300.0 * reach(0.0));
    EXPECT_NEAR(s.impact_speed, 22.3, 0.005);
}

TEST(DtAutoMotion, SpeedTableCountsLikeTheConstantRotation) {
    const Step constant = build("{rotation: {axis: [0, 1, 0], point: [0, 0, 0], speed: 300}}");
    // The issue's case: a flat table.
    const Step flat =
        build("{rotation: {axis: [0, 1, 0], point: [0, 0, 0], speed_table: [[0, 300], [2, 300]]}}");
    EXPECT_EQ(flat.impact_speed, constant.impact_speed);
    EXPECT_EQ(flat.dt, constant.dt);
    // A spin-up to 300 held after the table, and a reversal whose largest
    // magnitude (-300) is a node.
    const Step ramp =
        build("{rotation: {axis: [0, 1, 0], point: [0, 0, 0], speed_table: [[0, 0], [1, 300]]}}");
    EXPECT_EQ(ramp.impact_speed, constant.impact_speed);
    EXPECT_EQ(ramp.dt, constant.dt);
    const Step reversal = build(
        "{rotation: {axis: [0, 1, 0], point: [0, 0, 0], "
        "speed_table: [[0, 100], [1, -300], [2, 50]]}}");
    EXPECT_EQ(reversal.impact_speed, constant.impact_speed);
    EXPECT_EQ(reversal.dt, constant.dt);
    EXPECT_GT(constant.impact_speed, 10.0 * kFreeFall);  // the wall sets the step
}

TEST(DtAutoMotion, AngularOscillationCountsLikeRotationAtItsPeakAboutItsOwnPoint) {
    // Peak angular speed 2 pi f A = 2 pi 40 0.5 = 125.7 rad/s about the
    // oscillation's own point (x = 0.01 m), not the rotation point.
    const double amplitude = 0.5, frequency = 40.0;
    const double peak = amplitude * kTwoPi * frequency;
    const Step oscillating = build(
        "{angular_oscillation: {axis: [0, 1, 0], point: [0.01, 0, 0], amplitude: 0.5, "
        "frequency: 40, phase: 0.3}}");
    const Step constant =
        build("{rotation: {axis: [0, 1, 0], point: [0.01, 0, 0], speed: " + number(peak) + "}}");
    expect_same(oscillating, constant, 1e-12);
    EXPECT_NEAR(oscillating.impact_speed, peak * reach(0.01), 1e-12 * peak * reach(0.01));
    EXPECT_GT(oscillating.impact_speed, 2.0 * kFreeFall);
}

TEST(DtAutoMotion, OscillationCountsLikeTranslationAtItsPeak) {
    // Peak speed 2 pi f A = 2 pi 500 0.002 = 6.28 m/s, in any direction.
    const double peak = 0.002 * kTwoPi * 500.0;
    const Step oscillating =
        build("{oscillation: {direction: [1, 0, 1], amplitude: 0.002, frequency: 500}}");
    const Step constant = build("{velocity: [0, 0, " + number(peak) + "]}");
    expect_same(oscillating, constant, 1e-12);
    EXPECT_NEAR(oscillating.impact_speed, peak, 1e-12 * peak);
    EXPECT_GT(oscillating.impact_speed, 2.0 * kFreeFall);
}

TEST(DtAutoMotion, PathCountsLikeTranslationAtItsSteepestSlope) {
    // Segment slopes 0.25/0.125 = 2, 0.75/0.125 = 6 and 0.25/0.5 = 0.5 m/s
    // (binary-exact times): the steepest, 6 m/s, counts.
    const std::string path =
        "path: [[0, 0, 0, 0], [0.125, 0.25, 0, 0], [0.25, 0.25, 0, 0.75], [0.75, 0.25, 0, 1]]";
    const Step moving = build("{" + path + "}");
    const Step constant = build("{velocity: [6, 0, 0]}");
    EXPECT_EQ(moving.impact_speed, constant.impact_speed);
    EXPECT_EQ(moving.dt, constant.dt);
    EXPECT_EQ(moving.impact_speed, 6.0);
    // Stopped at 0.125 s only the first segment runs: 2 m/s.
    const Step stopped = build("{" + path + ", stop: 0.125}");
    EXPECT_EQ(stopped.impact_speed, build("{velocity: [2, 0, 0]}").impact_speed);
    EXPECT_EQ(stopped.impact_speed, 2.0);
}

TEST(DtAutoMotion, StartAndStopWindowsKeepThePeakInsideThem) {
    const Step constant = build("{rotation: {axis: [0, 1, 0], point: [0, 0, 0], speed: 300}}");
    const Step windowed =
        build("{rotation: {axis: [0, 1, 0], point: [0, 0, 0], speed: 300}, start: 0.5, stop: 1.0}");
    EXPECT_EQ(windowed.impact_speed, constant.impact_speed);
    EXPECT_EQ(windowed.dt, constant.dt);
    // A table that would reach 300 rad/s at 2 s, stopped after 1 s of local
    // time: 100 + 200 (1/2) = 200 rad/s is its peak.
    const Step cut = build(
        "{rotation: {axis: [0, 1, 0], point: [0, 0, 0], speed_table: [[0, 100], [2, 300]]}, "
        "start: 0.25, stop: 1.25}");
    const Step at_200 = build("{rotation: {axis: [0, 1, 0], point: [0, 0, 0], speed: 200}}");
    EXPECT_EQ(cut.impact_speed, at_200.impact_speed);
    EXPECT_EQ(cut.dt, at_200.dt);
}

TEST(DtAutoMotion, ComposedTermsSumTheirPeakSurfaceSpeeds) {
    // A drum spinning at 300 rad/s on a table shaking at 6.28 m/s peak: the
    // same as the constant rotation plus a constant velocity of that peak.
    const double shake = 0.002 * kTwoPi * 500.0;
    const Step shaken = build(
        "{rotation: {axis: [0, 1, 0], point: [0, 0, 0], speed: 300}, "
        "oscillation: {direction: [0, 0, 1], amplitude: 0.002, frequency: 500}}");
    const Step constant = build("{rotation: {axis: [0, 1, 0], point: [0, 0, 0], speed: 300}, " +
                                std::string("velocity: [") + number(shake) + ", 0, 0]}");
    expect_same(shaken, constant, 1e-12);
    EXPECT_NEAR(shaken.impact_speed, 300.0 * reach(0.0) + shake, 1e-12 * shaken.impact_speed);
    // A speed table and an angular oscillation about the same point: their
    // peaks add, as one constant rotation at 300 + 2 pi f A.
    const double rocking = 0.5 * kTwoPi * 40.0;
    const Step rocked = build(
        "{rotation: {axis: [0, 1, 0], point: [0, 0, 0], speed_table: [[0, 0], [1, 300]]}, "
        "angular_oscillation: {axis: [1, 0, 0], point: [0, 0, 0], amplitude: 0.5, frequency: "
        "40}, path: [[0, 0, 0, 0], [0.125, 0.25, 0, 0], [0.25, 0.25, 0, 0.75]]}");
    const Step summed =
        build("{rotation: {axis: [0, 1, 0], point: [0, 0, 0], speed: " + number(300.0 + rocking) +
              "}, velocity: [6, 0, 0]}");
    expect_same(rocked, summed, 1e-12);
}

TEST(DtAutoMotion, ConveyorAndDynamicBodySpeedsCount) {
    // The surface velocity of a conveyor is a wall surface speed too.
    const Step constant = build("{velocity: [5, 0, 0]}");
    const Step conveyor = build("", "conveyor_velocity: [0, 3, 4]");
    EXPECT_EQ(conveyor.impact_speed, constant.impact_speed);
    // A dynamic body's initial velocity and spin (about its centre, the
    // drum's centre) count like the constant motion of the same speeds.
    const Step thrown = build("",
                              "body: {kind: dynamic, mass: 2, inertia: [0.01, 0.01, 0.01], "
                              "gravity: false, velocity: [5, 0, 0], angular_velocity: [0, 30, 0]}");
    const Step driven =
        build("{rotation: {axis: [0, 1, 0], point: [0, 0, 0], speed: 30}, velocity: [5, 0, 0]}");
    EXPECT_EQ(thrown.impact_speed, driven.impact_speed);
    EXPECT_EQ(thrown.dt, driven.dt);
}

}  // namespace
}  // namespace grist::scene

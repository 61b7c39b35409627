// Heat conduction (engine/heat.hpp): the conductance formulas against the
// worked check of force-laws.md 6.6, the engine pass and explicit update
// against the closed-form two-sphere decay of 8.10 and a sphere relaxing on
// a fixed-temperature wall (analytic plane and triangle mesh), energy
// conservation, the Rocky model giving the same numbers, 1 vs 2 threads,
// the thermal particle store, and the scene keys (valid and refused).
#include <gtest/gtest.h>
#include <omp.h>

#include <unistd.h>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "build_system.hpp"
#include "contact_laws.hpp"
#include "heat.hpp"
#include "mesh.hpp"
#include "output.hpp"
#include "rng.hpp"
#include "runner.hpp"
#include "scene_loader.hpp"
#include "system.hpp"
#include "test_support.hpp"

namespace grist {
namespace {

// force-laws.md 6.6 worked check: identical spheres R = 5 mm, E = 1e8 Pa,
// nu = 0.25, rho = 2500, c_p = 840, k = 1, F_N = 10 N, 100 K difference.
constexpr double kR = 5e-3, kE = 1e8, kNu = 0.25, kRho = 2500.0, kCp = 840.0, kForce = 10.0;
const Material kBall{"ball", kRho, kE, kNu};

double rel(double got, double expected) {
    return std::fabs(got - expected) / std::fabs(expected);
}

// A number for RecordProperty (the figures land in --gtest_output=xml).
std::string text(double v) {
    std::ostringstream out;
    out.precision(10);
    out << v;
    return out.str();
}

// Source: force-laws.md 6.6 worked check; tolerance 1e-6 relative (section 8:
// pure-function tests).
TEST(HeatFormulas, WorkedCheckOfSection66) {
    const double e_star = equivalent_youngs_modulus(kBall, kBall);
    EXPECT_LT(rel(e_star, 5.333333e7), 1e-6);
    const double r_star = heat_pair_radius(HeatContactRadius::Harmonic, kR, kR);
    EXPECT_LT(rel(heat_contact_radius(kForce, r_star, e_star), 7.057770e-4), 1e-6);
    const double h = chaudhuri_conductance(1.0, 1.0, kForce, r_star, e_star);
    EXPECT_LT(rel(h, 1.411554e-3), 1e-6);
    const double q = h * 100.0;  // Q_12 for T_2 - T_1 = 100 K
    EXPECT_LT(rel(q, 0.1411554), 1e-6);
    const double m = testing::sphere_mass(kR, kRho);
    EXPECT_LT(rel(m, 1.308997e-3), 1e-6);
    EXPECT_LT(rel(m * kCp, 1.099557), 1e-6);
    // The hotter sphere 1 (T_1 - T_2 = 100 K) cools at Q_12 / (m c_p).
    EXPECT_LT(rel(h * (-100.0) / (m * kCp), -0.1283747), 1e-6);
    EXPECT_LT(rel(m * kCp / (2.0 * h), 389.4847), 1e-6);  // tau
    EXPECT_LT(rel(chaudhuri_conductance(1.0, 50.0, kForce, r_star, e_star), 2.767753e-3), 1e-6);
    // Rocky (6.6.3) is the same expression: equal to the last bit (its factors
    // 2 and 2 against EDEM's 4 are powers of two, which round identically).
    for (double k2 : {1.0, 50.0, 0.37})
        EXPECT_EQ(rocky_linear_conductance(1.0, k2, kForce, r_star, e_star),
                  chaudhuri_conductance(1.0, k2, kForce, r_star, e_star));
    // Section 9 point 11, the literal "geometric mean" reading: a grows by 2^(1/3).
    const double r_geo = heat_pair_radius(HeatContactRadius::GeometricMean, kR, kR);
    EXPECT_LT(
        rel(chaudhuri_conductance(1.0, 1.0, kForce, r_geo, e_star), 1.411554e-3 * std::cbrt(2.0)),
        1e-6);
}

HeatConduction heat_for(std::size_t materials, HeatModel model, double k, double c_p) {
    HeatConduction h;
    h.model = model;
    h.conductivity.assign(materials, k);
    h.specific_heat.assign(materials, c_p);
    return h;
}

// Two spheres of the worked check pressed with F_N = 10 N and held there
// (inverse mass and inertia 0: the integrator cannot move them, so the
// contact force stays 10 N), T_1 - T_2 = 100 K at t = 0.
struct TwoSpheres {
    System s;
    double tau = 389.4847;  // s, force-laws.md 6.6 worked check
};

std::unique_ptr<TwoSpheres> two_held_spheres(HeatModel model, double dt, InteractionDef def = {},
                                             HeatContactRadius rule = HeatContactRadius::Harmonic) {
    auto rig = std::make_unique<TwoSpheres>();
    System& s = rig->s;
    s = testing::make_system({kBall}, def, dt, 1e-4);
    const double e_star = equivalent_youngs_modulus(kBall, kBall);
    const double r_star = 0.5 * kR;
    // Hertz (6.1.1): F = (4/3) E* sqrt(R*) delta^(3/2) = 10 N.
    const double delta = std::pow(3.0 * kForce / (4.0 * e_star * std::sqrt(r_star)), 2.0 / 3.0);
    s.add_sphere(Vec3{0, 0, 0}, Vec3{}, Vec3{}, kR, 0);
    s.add_sphere(Vec3{2.0 * kR - delta, 0, 0}, Vec3{}, Vec3{}, kR, 0);
    HeatConduction heat = heat_for(1, model, 1.0, kCp);
    heat.radius_rule = rule;
    enable_heat(s, heat, 300.0);
    s.particles.temperature = {400.0, 300.0};
    for (std::size_t p = 0; p < 2; ++p) s.particles.inv_mass[p] = s.particles.inv_inertia[p] = 0.0;
    s.initialize();
    return rig;
}

double temperature_of(const System& s, ParticleId id) {
    for (std::size_t p = 0; p < s.particles.size(); ++p)
        if (s.particles.id[p] == id) return s.particles.temperature[p];
    return NAN;
}

// Source: force-laws.md 8.10: initial flux 0.1411554 W for 100 K (1e-6, the
// engine recovers F_N = 10 N from the overlap); T_1 - T_2 at t = tau equals
// 100 exp(-1) = 36.78794 K within 0.1 % (explicit Euler with dt = tau/7790:
// its own error is ~ 1/(2 N) = 6e-5 relative); m c_p (T_1 + T_2) constant to
// round-off (1e-13 relative over the run); Rocky: identical numbers (bitwise).
TEST(HeatEngine, TwoHeldSpheresDecayAsExpMinusTOverTau) {
    std::vector<double> final_temperatures;
    for (HeatModel model : {HeatModel::Chaudhuri, HeatModel::RockyLinear}) {
        SCOPED_TRACE(model == HeatModel::Chaudhuri ? "chaudhuri" : "rocky_linear");
        const int steps = 7790;
        auto rig = two_held_spheres(model, 389.4847 / steps);
        System& s = rig->s;
        const double capacity = testing::sphere_mass(kR, kRho) * kCp;
        const double energy0 = capacity * (400.0 + 300.0);
        ASSERT_TRUE(s.step());
        // First pass: heat into sphere 0 (the hotter) is -0.1411554 W.
        const std::size_t hot = s.particles.id[0] == 0 ? 0 : 1;
        EXPECT_LT(rel(s.particles.heat_flow[hot], -0.1411554), 1e-6);
        EXPECT_EQ(s.particles.heat_flow[hot], -s.particles.heat_flow[1 - hot]);
        for (int k = 1; k < steps; ++k) ASSERT_TRUE(s.step());
        EXPECT_NEAR(s.time, rig->tau, 1e-7);
        const double t1 = temperature_of(s, 0), t2 = temperature_of(s, 1);
        EXPECT_LT(rel(t1 - t2, 100.0 * std::exp(-1.0)), 1e-3) << t1 - t2;
        EXPECT_LT(rel(t1 - t2, 36.78794), 1e-3);
        const double energy = capacity * (t1 + t2);
        EXPECT_LT(rel(energy, energy0), 1e-13);
        RecordProperty("difference_at_tau_K", text(t1 - t2));
        RecordProperty("energy_drift_relative", text(rel(energy, energy0)));
        final_temperatures.insert(final_temperatures.end(), {t1, t2});
        EXPECT_LT(s.heat->max_step_ratio(), 1e-3);  // dt h / (m c_p) = dt / (2 tau)
    }
    EXPECT_EQ(final_temperatures[0], final_temperatures[2]);
    EXPECT_EQ(final_temperatures[1], final_temperatures[3]);
}

// F_N per normal law (heat.cpp, docs/scene-format.md): the first pass's flux
// for the two held spheres is h(F_N) 100 K with F_N = the law's elastic force
// at their overlap: Hertz 10 N, also with the literal "geometric mean" radius
// (flux x 2^(1/3), section 9 point 11); linear spring k delta with k of
// force-laws.md 6.11; JKR's repulsive part 4 E* a^3/(3 R*) with a its
// contact radius (6.7). Tolerance 1e-9 relative (the same formulas).
TEST(HeatEngine, NormalForceOfEachLawSetsTheConductance) {
    const double e_star = equivalent_youngs_modulus(kBall, kBall);
    const double r_star = 0.5 * kR, m_star = 0.5 * testing::sphere_mass(kR, kRho);
    auto first_flux = [](std::unique_ptr<TwoSpheres> rig) {
        EXPECT_TRUE(rig->s.step());
        const std::size_t hot = rig->s.particles.id[0] == 0 ? 0 : 1;
        return -rig->s.particles.heat_flow[hot];
    };
    const double delta = std::pow(3.0 * kForce / (4.0 * e_star * std::sqrt(r_star)), 2.0 / 3.0);
    EXPECT_LT(rel(first_flux(two_held_spheres(HeatModel::Chaudhuri, 1e-3, {},
                                              HeatContactRadius::GeometricMean)),
                  0.1411554 * std::cbrt(2.0)),
              1e-6);
    InteractionDef linear;
    linear.normal = NormalLaw::LinearSpring;
    const InteractionTable table({kBall}, {linear});
    const double k_lin = linear_coefficients(table.get(0, 0), r_star, m_star).stiffness;
    EXPECT_LT(rel(first_flux(two_held_spheres(HeatModel::Chaudhuri, 1e-3, linear)),
                  100.0 * chaudhuri_conductance(1.0, 1.0, k_lin * delta, r_star, e_star)),
              1e-9);
    InteractionDef jkr;
    jkr.normal = NormalLaw::Jkr;
    jkr.surface_energy = 0.5;
    const double a = jkr_contact_radius(0.5, e_star, r_star, delta);
    const double f_rep = 4.0 * e_star * a * a * a / (3.0 * r_star);
    EXPECT_GT(a, 1.01 * std::sqrt(r_star * delta));  // adhesion widens the contact
    EXPECT_LT(rel(first_flux(two_held_spheres(HeatModel::Chaudhuri, 1e-3, jkr)),
                  100.0 * chaudhuri_conductance(1.0, 1.0, f_rep, r_star, e_star)),
              1e-9);
}

// A thermal time step far beyond the explicit limit (dt h/(m c_p) ~ 1e9):
// the temperatures diverge, and the step that makes one non-finite stops
// the run naming the field "temperature" (no NaN reaches an output).
TEST(HeatEngine, DivergingTemperatureIsReported) {
    auto rig = two_held_spheres(HeatModel::Chaudhuri, 1.0);
    rig->s.heat->specific_heat[0] = 1e-12;
    bool ok = true;
    for (int k = 0; k < 1000 && ok; ++k) ok = rig->s.step();
    ASSERT_FALSE(ok);
    ASSERT_TRUE(rig->s.nonfinite().has_value());
    EXPECT_EQ(rig->s.nonfinite()->field, "temperature");
    EXPECT_GT(rig->s.heat->max_step_ratio(), 2.0);
}

// A sphere resting on a floor held at T_w, gravity on: the contact force is
// the weight m g, h = [4 k_p k_w / (k_p + k_w)] (3 m g R / (4 E*))^(1/3) with
// E* of particle and wall materials (6.6.1 wall variant), and
// T(t) = T_w + (T_0 - T_w) exp(-h t / (m c_p)). Checked at t = 1.5 time
// constants within 0.5 % of the initial difference (the sphere settles from
// its static overlap, so F_N wobbles a little around m g at first).
struct RestingSphere {
    System s;
    double h = 0.0, capacity = 0.0;
};

const Material kPlate{"plate", 7800.0, 2.0e11, 0.3};
constexpr double kWallT = 373.15, kStartT = 293.15, kBallK = 2.0, kPlateK = 50.0, kBallCp = 0.01;

std::unique_ptr<RestingSphere> resting_sphere(Wall floor) {
    auto rig = std::make_unique<RestingSphere>();
    System& s = rig->s;
    InteractionDef def;
    def.restitution = 0.05;
    def.friction = 0.5;
    s = testing::make_system({kBall, kPlate}, def, 2e-6, 5e-4);
    s.gravity = Vec3{0, 0, -9.81};
    const double m = testing::sphere_mass(kR, kRho);
    const double e_star = equivalent_youngs_modulus(kBall, kPlate);
    const double weight = m * 9.81;
    const double delta = std::pow(3.0 * weight / (4.0 * e_star * std::sqrt(kR)), 2.0 / 3.0);
    floor.material = 1;
    s.walls.push_back(floor);
    s.add_sphere(Vec3{0.001, 0.002, kR - delta}, Vec3{}, Vec3{}, kR, 0);
    HeatConduction heat = heat_for(2, HeatModel::Chaudhuri, kBallK, kBallCp);
    heat.conductivity[1] = kPlateK;
    heat.wall_temperature = {kWallT};
    enable_heat(s, heat, kStartT);
    s.initialize();
    rig->h = chaudhuri_conductance(kBallK, kPlateK, weight, kR, e_star);
    rig->capacity = m * kBallCp;
    return rig;
}

double run_resting(RestingSphere& rig, double t_end) {
    System& s = rig.s;
    while (s.time < t_end - 1e-12) EXPECT_TRUE(s.step());
    return s.particles.temperature[0];
}

TEST(HeatEngine, SphereOnFixedTemperatureWallRelaxesTowardsIt) {
    auto rig = resting_sphere(Wall::plane("floor", Vec3{}, Vec3{0, 0, 1}));
    const double time_constant = rig->capacity / rig->h;
    ASSERT_LT(time_constant, 0.05);  // the rig is meant to be quick
    const double t_end = 1.5 * time_constant;
    const double got = run_resting(*rig, t_end);
    const double expected = kWallT + (kStartT - kWallT) * std::exp(-rig->s.time / time_constant);
    EXPECT_LT(std::fabs(got - expected), 5e-3 * (kWallT - kStartT)) << got << " vs " << expected;
    RecordProperty("got_K", text(got));
    RecordProperty("expected_K", text(expected));
    EXPECT_GT(got, kStartT);
    EXPECT_LT(got, kWallT);
    // The wall's heat flow is what the particle received, with the other sign.
    const System& s = rig->s;
    EXPECT_EQ(s.heat->wall_heat_flow()[0], -s.particles.heat_flow[0]);
    EXPECT_LT(s.heat->wall_heat_flow()[0], 0.0);
}

// The same sphere on a floor of triangles: the mesh contact conducts like the
// plane (same F_N, R* = R_i, E* with the wall material), so the temperature
// history matches the analytic wall's to 1e-9 relative of the difference.
TEST(HeatEngine, MeshFloorConductsLikeAnAnalyticPlane) {
    const double half = 0.02;
    std::vector<Vec3> v{{-half, -half, 0}, {half, -half, 0}, {half, half, 0}, {-half, half, 0}};
    std::vector<std::array<std::uint32_t, 3>> t{{0, 1, 2}, {0, 2, 3}};
    auto mesh = std::make_shared<const geometry::TriangleMesh>(
        geometry::TriangleMesh::from_triangles(v, t, 0.0));
    auto on_mesh = resting_sphere(Wall::triangle_mesh("floor", mesh, Mat3::identity(), Vec3{}));
    auto on_plane = resting_sphere(Wall::plane("floor", Vec3{}, Vec3{0, 0, 1}));
    const double a = run_resting(*on_mesh, 0.02), b = run_resting(*on_plane, 0.02);
    EXPECT_GT(a, kStartT + 1.0);
    EXPECT_LT(std::fabs(a - b), 1e-9 * (kWallT - kStartT)) << a << " vs " << b;
    RecordProperty("mesh_minus_plane_K", text(a - b));
    EXPECT_EQ(on_mesh->s.heat->wall_heat_flow()[0], -on_mesh->s.particles.heat_flow[0]);
}

// An adiabatic wall (no temperature) passes no heat: the sphere keeps T_0 exactly.
TEST(HeatEngine, AdiabaticWallPassesNoHeat) {
    auto rig = resting_sphere(Wall::plane("floor", Vec3{}, Vec3{0, 0, 1}));
    rig->s.heat->wall_temperature[0] = HeatConduction::adiabatic();
    EXPECT_EQ(run_resting(*rig, 0.01), kStartT);
    EXPECT_EQ(rig->s.heat->wall_heat_flow()[0], 0.0);
}

// The thermal store carries temperatures through re-sorting and removal, and
// a non-thermal store allocates nothing for them.
TEST(HeatStore, TemperatureFollowsPermutationAndRemoval) {
    ParticleStore cold;
    cold.add_sphere(0, Vec3{}, Vec3{}, Vec3{}, 1e-3, 0, 1000.0, 500.0);
    EXPECT_TRUE(cold.temperature.empty() && cold.heat_flow.empty());
    ParticleStore p;
    p.enable_temperature(300.0);
    for (int k = 0; k < 4; ++k)
        p.add_sphere(static_cast<ParticleId>(k), Vec3{}, Vec3{}, Vec3{}, 1e-3, 0, 1000.0,
                     300.0 + k);
    p.permute({3, 1, 0, 2});
    EXPECT_EQ(p.id, (std::vector<ParticleId>{3, 1, 0, 2}));
    EXPECT_EQ(p.temperature, (std::vector<double>{303.0, 301.0, 300.0, 302.0}));
    p.remove_flagged({0, 1, 0, 0});
    EXPECT_EQ(p.temperature, (std::vector<double>{303.0, 300.0, 302.0}));
    EXPECT_EQ(p.heat_flow.size(), 3u);
}

// A heated drum of 1200 tumbling particles at random temperatures, threads
// forced on (min_parallel_particles = 0), a re-sort every rebuild.
std::vector<double> heated_drum(int threads, bool heat_on, HeatModel model = HeatModel::Chaudhuri) {
    omp_set_num_threads(threads);
    const Material beads{"beads", 2500.0, 5e6, 0.25};
    InteractionDef def;
    def.restitution = 0.3;
    def.rolling_friction = 0.05;
    System s = testing::make_system({beads, testing::rigid_material()}, def, 2e-6, 2e-4);
    s.gravity = {0, 0, -9.81};
    s.neighbor.sort_every = 1;
    s.min_parallel_particles = 0;
    s.adaptive_threads = false;  // the team on every step
    s.walls.push_back(
        Wall::cylinder("drum", Vec3{0.01, 0.01, 0.01}, Vec3{0, 1, 0}, 0.011, 0.022, true));
    s.walls.back().material = 1;
    s.walls.back().motion.angular_velocity = {0, 20.0, 0};
    s.walls.back().motion.rotation_point = {0.01, 0.01, 0.01};
    Rng rng(11);
    for (int k = 0; k < 1200; ++k) {
        const double r = rng.uniform(2e-4, 6e-4);
        s.add_sphere(
            Vec3{rng.uniform(0.003, 0.017), rng.uniform(0.003, 0.017), rng.uniform(0.003, 0.017)},
            Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)}, Vec3{}, r, 0);
    }
    if (heat_on) {
        HeatConduction heat = heat_for(2, model, 1.0, 1.0);
        heat.wall_temperature = {400.0};
        enable_heat(s, heat, 300.0);
        for (std::size_t p = 0; p < s.particles.size(); ++p)
            s.particles.temperature[p] = rng.uniform(280.0, 320.0);
    }
    s.initialize();
    for (int k = 0; k < 400; ++k) EXPECT_TRUE(s.step());
    EXPECT_GT(s.rebuild_count(), 3u);
    std::vector<std::size_t> by_id(s.particles.size());
    for (std::size_t p = 0; p < s.particles.size(); ++p) by_id[s.particles.id[p]] = p;
    std::vector<double> state;
    for (std::size_t q : by_id) {
        for (const Vec3* v :
             {&s.particles.position[q], &s.particles.velocity[q], &s.particles.angular_velocity[q]})
            state.insert(state.end(), {v->x, v->y, v->z});
        if (heat_on) state.push_back(s.particles.temperature[q]);
    }
    if (heat_on) state.push_back(s.heat->wall_heat_flow()[0]);
    return state;
}

// Energy bookkeeping of a whole bed (force-laws.md 6.6.1: Q_21 = -Q_12, and
// the wall contacts): the heat the particles stored, sum m c_p (T - T_0),
// equals the heat that left the hot floor, -sum over steps of dt x its heat
// flow, to round-off (1e-9 relative), while 400 beads fall onto it and
// bounce (contacts open and close, the list is rebuilt and re-sorted).
TEST(HeatEngine, BedStoresWhatTheFloorGives) {
    const Material beads{"beads", 2500.0, 5e6, 0.25};
    InteractionDef def;
    def.restitution = 0.3;
    System s = testing::make_system({beads, testing::rigid_material()}, def, 5e-6, 2e-4);
    s.gravity = {0, 0, -9.81};
    s.neighbor.sort_every = 1;
    s.walls.push_back(Wall::box("bin", Vec3{0, 0, 0}, Vec3{0.01, 0.01, 0.05}));
    s.walls.push_back(Wall::plane("floor", Vec3{0, 0, 0.001}, Vec3{0, 0, 1}));
    s.walls[0].material = s.walls[1].material = 1;
    Rng rng(3);
    for (int k = 0; k < 400; ++k)
        s.add_sphere(
            Vec3{rng.uniform(0.001, 0.009), rng.uniform(0.001, 0.009), rng.uniform(0.0015, 0.012)},
            Vec3{0, 0, -0.5}, Vec3{}, rng.uniform(3e-4, 5e-4), 0);
    HeatConduction heat = heat_for(2, HeatModel::RockyLinear, 5.0, 2.0);
    heat.wall_temperature = {HeatConduction::adiabatic(), 400.0};
    enable_heat(s, heat, 300.0);
    s.initialize();
    double from_floor = 0.0;
    for (int k = 0; k < 3000; ++k) {
        ASSERT_TRUE(s.step());
        from_floor -= s.dt * s.heat->wall_heat_flow()[1];
        EXPECT_EQ(s.heat->wall_heat_flow()[0], 0.0);
    }
    double stored = 0.0;
    for (std::size_t p = 0; p < s.particles.size(); ++p)
        stored += s.particles.mass[p] * 2.0 * (s.particles.temperature[p] - 300.0);
    EXPECT_GT(stored, 0.0);
    EXPECT_LT(rel(stored, from_floor), 1e-9) << stored << " vs " << from_floor;
    RecordProperty("stored_J", text(stored));
    RecordProperty("from_floor_J", text(from_floor));
}

// Source: docs/architecture.md (determinism): bitwise-identical state on 1
// and 2 threads with heat on; and heat changes no mechanical bit (the
// positions and velocities of the heat-off run, exactly).
TEST(HeatDeterminism, OneAndTwoThreadsBitwiseIdenticalAndMechanicsUnchanged) {
    const std::vector<double> one = heated_drum(1, true);
    const std::vector<double> two = heated_drum(2, true);
    ASSERT_EQ(one.size(), two.size());
    EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(double)), 0);
    const std::vector<double> cold = heated_drum(2, false);
    ASSERT_EQ(cold.size() / 9, (one.size() - 1) / 10);
    std::size_t differing = 0;
    for (std::size_t p = 0; p < cold.size() / 9; ++p)
        for (int c = 0; c < 9; ++c)
            differing += std::memcmp(&cold[9 * p + c], &one[10 * p + c], sizeof(double)) != 0;
    EXPECT_EQ(differing, 0u);
    // Something conducted: the drum wall took heat out (it is hotter: negative flow).
    EXPECT_LT(one.back(), 0.0);
    omp_set_num_threads(omp_get_num_procs());
}

}  // namespace
}  // namespace grist

namespace grist::scene {
namespace {

namespace fs = std::filesystem;

const std::string kHeatScene = R"(grist: 1
domain: {min: [-0.1, -0.1, -0.1], max: [0.1, 0.1, 0.1]}
time: {duration: 0.1}
heat: {model: rocky_linear, initial_temperature: 300, contact_radius: geometric_mean}
materials:
  - {name: glass, density: 2500, youngs_modulus: 1.0e7, poisson_ratio: 0.25, thermal_conductivity: 1.1, specific_heat: 840}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3, thermal_conductivity: 45}
interactions:
  - {materials: [glass, glass]}
  - {materials: [glass, steel]}
walls:
  - {name: floor, type: plane, material: steel, point: [0, 0, -0.05], normal: [0, 0, 1], temperature: 373.15}
  - {name: side, type: plane, material: steel, point: [-0.05, 0, 0], normal: [1, 0, 0]}
particles:
  - name: beads
    material: glass
    radius: 2.0e-3
    temperature: 280
    fill: {region: {type: box, min: [-0.04, -0.04, -0.04], max: [0.04, 0.04, 0.0]}, count: 50}
  - name: more
    material: glass
    radius: 2.0e-3
    fill: {region: {type: box, min: [-0.04, -0.04, 0.01], max: [0.04, 0.04, 0.04]}, count: 50}
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
}

// Every key is read into the definitions.
TEST(HeatScene, KeysAreRead) {
    const Scene s = parse_scene(kHeatScene, "heat.yaml");
    ASSERT_TRUE(s.heat.has_value());
    EXPECT_EQ(s.heat->model, HeatModelKind::RockyLinear);
    EXPECT_EQ(s.heat->contact_radius, HeatRadiusKind::GeometricMean);
    EXPECT_EQ(s.heat->initial_temperature, 300.0);
    EXPECT_EQ(s.materials[0].thermal_conductivity, 1.1);
    EXPECT_EQ(s.materials[0].specific_heat, 840.0);
    EXPECT_FALSE(s.materials[1].specific_heat.has_value());  // a wall material needs none
    EXPECT_EQ(s.walls[0].temperature, 373.15);
    EXPECT_FALSE(s.walls[1].temperature.has_value());
    EXPECT_EQ(s.particles[0].temperature, 280.0);
    EXPECT_FALSE(s.particles[1].temperature.has_value());
    const Scene defaults = parse_scene(
        replaced(kHeatScene, ", initial_temperature: 300, contact_radius: geometric_mean", ""),
        "heat.yaml");
    EXPECT_EQ(defaults.heat->model, HeatModelKind::RockyLinear);
    EXPECT_EQ(defaults.heat->contact_radius, HeatRadiusKind::Harmonic);
    EXPECT_EQ(defaults.heat->initial_temperature, 293.15);
}

// One class of bad input per case: the diagnostic names the key path (and
// the material) and says what is wrong.
struct BadHeat {
    const char* from;
    const char* to;
    const char* key_path;
    const char* message;
};

class HeatSceneRefused : public ::testing::TestWithParam<BadHeat> {};

TEST_P(HeatSceneRefused, WithALocatedDiagnostic) {
    const BadHeat& c = GetParam();
    try {
        parse_scene(replaced(kHeatScene, c.from, c.to), "heat.yaml");
        ADD_FAILURE() << "accepted: " << c.to;
    } catch (const SceneError& e) {
        bool found = false;
        for (const Diagnostic& d : e.diagnostics)
            found |= d.where.key_path == c.key_path &&
                     d.message.find(c.message) != std::string::npos && d.where.line > 0;
        EXPECT_TRUE(found) << e.what();
    }
}

INSTANTIATE_TEST_SUITE_P(
    Heat, HeatSceneRefused,
    ::testing::Values(
        BadHeat{"model: rocky_linear", "model: edem", "heat.model",
                "'edem' is not one of chaudhuri, rocky_linear"},
        BadHeat{"heat: {model: rocky_linear, ", "heat: {", "heat.model",
                "missing required key 'model'"},
        BadHeat{"initial_temperature: 300", "initial_temprature: 300", "heat.initial_temprature",
                "did you mean 'initial_temperature'"},
        BadHeat{"initial_temperature: 300", "initial_temperature: -5", "heat.initial_temperature",
                "must be > 0 (K)"},
        BadHeat{"contact_radius: geometric_mean", "contact_radius: arithmetic",
                "heat.contact_radius", "is not one of harmonic, geometric_mean"},
        BadHeat{
            "heat: {model: rocky_linear, initial_temperature: 300, contact_radius: geometric_mean}",
            "heat: 5", "heat", "expected a map"},
        BadHeat{"thermal_conductivity: 1.1, ", "thermal_conductivity: 0, ",
                "materials[0].thermal_conductivity", "must be > 0 (W/(m K))"},
        BadHeat{"specific_heat: 840", "specific_heat: nan", "materials[0].specific_heat",
                "not a finite number"},
        BadHeat{
            "thermal_conductivity: 1.1, ", "", "materials[0]",
            "material 'glass' has no thermal_conductivity (W/(m K)), needed by heat conduction"},
        BadHeat{", specific_heat: 840", "", "materials[0]",
                "material 'glass' has no specific_heat"},
        BadHeat{", thermal_conductivity: 45", "", "materials[1]",
                "material 'steel' has no thermal_conductivity (W/(m K)), needed by heat conduction "
                "for wall 'floor'"},
        BadHeat{"temperature: 373.15", "temperature: 0", "walls[0].temperature", "must be > 0 (K)"},
        BadHeat{"temperature: 280", "temperature: hot", "particles[0].temperature",
                "expected a number > 0 (K)"},
        BadHeat{"heat: {model: rocky_linear, initial_temperature: 300, contact_radius: "
                "geometric_mean}\n",
                "", "walls[0].temperature", "needs heat conduction: add a top-level 'heat' block"},
        BadHeat{"heat: {model: rocky_linear, initial_temperature: 300, contact_radius: "
                "geometric_mean}\n",
                "", "particles[0].temperature", "needs heat conduction"}));

// The scene builds into an engine System with heat on: the model and radius
// rule chosen, one temperature per wall (NaN = adiabatic), each source's
// particles at its own temperature or the scene's initial one.
TEST(HeatScene, BuildsWithTheSourcesTemperatures) {
    const Scene scene = parse_scene(kHeatScene, "heat.yaml");
    coupling::Simulation sim;
    build_simulation(scene, sim);
    const System& s = sim.dem;
    ASSERT_TRUE(s.heat.has_value());
    EXPECT_EQ(s.heat->model, HeatModel::RockyLinear);
    EXPECT_EQ(s.heat->radius_rule, HeatContactRadius::GeometricMean);
    ASSERT_EQ(s.heat->wall_temperature.size(), 2u);
    EXPECT_EQ(s.heat->wall_temperature[0], 373.15);
    EXPECT_TRUE(std::isnan(s.heat->wall_temperature[1]));
    EXPECT_EQ(s.heat->conductivity, (std::vector<double>{1.1, 45.0}));
    ASSERT_TRUE(s.particles.thermal);
    ASSERT_EQ(s.particles.size(), 100u);
    for (std::size_t p = 0; p < s.particles.size(); ++p)
        EXPECT_EQ(s.particles.temperature[p], s.particles.id[p] < 50 ? 280.0 : 300.0)
            << s.particles.id[p];
    // Without the block: no thermal store, no heat.
    const Scene cold = parse_scene(
        R"(grist: 1
domain: {min: [-0.1, -0.1, -0.1], max: [0.1, 0.1, 0.1]}
time: {duration: 0.1}
materials: [{name: glass, density: 2500, youngs_modulus: 1.0e7, poisson_ratio: 0.25, thermal_conductivity: 1}]
interactions: [{materials: [glass, glass]}]
particles: [{material: glass, radius: 2.0e-3, fill: {region: {type: box, min: [-0.04, -0.04, -0.04], max: [0.04, 0.04, 0.0]}, count: 5}}]
)",
        "cold.yaml");
    coupling::Simulation cold_sim;
    build_simulation(cold, cold_sim);
    EXPECT_FALSE(cold_sim.dem.heat.has_value());
    EXPECT_FALSE(cold_sim.dem.particles.thermal);
    EXPECT_TRUE(cold_sim.dem.particles.temperature.empty());
}

// final_particles.csv of a heat run carries the temperature column, and a
// particle file source reads it back exactly (rows of a file without it get
// the source's temperature); the .vtp frames carry a temperature array.
TEST(HeatScene, TemperatureRoundTripsThroughParticleFiles) {
    const fs::path dir = fs::temp_directory_path() / ("grist_heat_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    ParticleStore p;
    p.enable_temperature(0.0);
    for (int k = 0; k < 3; ++k)
        p.add_sphere(static_cast<ParticleId>(k), Vec3{0.01 * k, 0, 0}, Vec3{}, Vec3{}, 2e-3, 0,
                     2500.0, 300.0 + 1.0 / 3.0 + k);
    output::write_particles_csv(dir / "hot.csv", p, {"glass"});
    std::ifstream in(dir / "hot.csv");
    std::string header;
    std::getline(in, header);
    EXPECT_EQ(header, "x,y,z,radius,material,vx,vy,vz,temperature");
    output::write_particles_vtp(dir / "hot.vtp", p, 0.0);
    std::stringstream vtp;
    vtp << std::ifstream(dir / "hot.vtp").rdbuf();
    EXPECT_NE(vtp.str().find("Name=\"temperature\""), std::string::npos);

    System s;
    s.materials = {Material{"glass", 2500.0, 1e7, 0.25}};
    enable_heat(s, heat_for(1, HeatModel::Chaudhuri, 1.0, 1.0), 250.0);
    SourceLocation where{"scene.yaml", 1, 1, "particles[0]"};
    EXPECT_EQ(read_particle_csv((dir / "hot.csv").string(), s, {"glass"}, 0, where, 250.0), 3u);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(s.particles.temperature[k], p.temperature[k]);
    std::ofstream(dir / "plain.csv") << "x,y,z,radius\n0,0,0.05,0.002\n";
    read_particle_csv((dir / "plain.csv").string(), s, {"glass"}, 0, where, 275.0);
    EXPECT_EQ(s.particles.temperature.back(), 275.0);
    std::ofstream(dir / "bad.csv") << "x,y,z,radius,temperature\n0,0,0.05,0.002,-3\n";
    EXPECT_THROW(read_particle_csv((dir / "bad.csv").string(), s, {"glass"}, 0, where, 275.0),
                 BuildError);
    fs::remove_all(dir);
}

// `grist run` end to end (run_scene, in process) on the heat scene, with a
// --set override of the model: every heat output is there (docs/outputs.md),
// and the plot of a temperature column passes the column check.
TEST(HeatScene, RunWritesEveryHeatOutput) {
    const fs::path dir =
        fs::temp_directory_path() / ("grist_heat_run_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::string text = replaced(kHeatScene, "time: {duration: 0.1}", "time: {duration: 0.004}");
    text +=
        "output: {plot: true, plots: [{file: temperature.png, y: [mean_temperature, "
        "max_temperature]}]}\n";
    std::ofstream(dir / "heat.yaml") << text;
    RunOptions options;
    options.out_dir = (dir / "out").string();
    options.threads = 1;
    options.quiet = true;
    options.overrides = {"heat.model=chaudhuri"};
    ASSERT_EQ(run_scene((dir / "heat.yaml").string(), options), kExitOk);
    auto first_line = [&](const char* file) {
        std::ifstream in(dir / "out" / file);
        std::string line;
        std::getline(in, line);
        return line;
    };
    EXPECT_EQ(first_line("series.csv"),
              "time,particles,kinetic_energy,contacts,max_overlap_over_radius,mean_temperature,min_"
              "temperature,"
              "max_temperature");
    EXPECT_NE(first_line("walls.csv").find(",floor_tz,floor_heat_flow,side_fx"), std::string::npos);
    EXPECT_EQ(first_line("walls.csv").find("side_heat_flow"),
              std::string::npos);  // adiabatic: no column
    EXPECT_EQ(first_line("final_particles.csv"), "x,y,z,radius,material,vx,vy,vz,temperature");
    std::stringstream summary;
    summary << std::ifstream(dir / "out" / "summary.json").rdbuf();
    for (const char* key :
         {"\"heat\"", "\"model\": \"chaudhuri\"", "\"contact_radius\": \"geometric_mean\"",
          "\"thermal_step_ratio_max\"", "\"wall_heat_flow_final\"", "\"floor\""})
        EXPECT_NE(summary.str().find(key), std::string::npos) << key << "\n" << summary.str();
    std::stringstream frame;
    frame << std::ifstream(dir / "out" / "particles" / "particles_000000.vtp").rdbuf();
    EXPECT_NE(frame.str().find("Name=\"temperature\""), std::string::npos);
    fs::remove_all(dir);
}

// A stream inserts its particles at its own temperature, next to a fill at
// the scene's initial temperature (exact values).
TEST(HeatScene, StreamParticlesStartAtTheStreamTemperature) {
    std::string text = kHeatScene;
    text += R"(  - name: hot
    material: glass
    radius: 1.5e-3
    temperature: 350
    stream: {region: {type: box, min: [-0.04, -0.04, 0.05], max: [0.04, 0.04, 0.08]}, mass_rate: 0.5}
)";
    const Scene scene = parse_scene(text, "heat.yaml");
    coupling::Simulation sim;
    build_simulation(scene, sim);
    for (int k = 0; k < 200 && sim.dem.particles.size() <= 100; ++k) ASSERT_TRUE(sim.step());
    const ParticleStore& p = sim.dem.particles;
    ASSERT_GT(p.size(), 100u);
    for (std::size_t i = 0; i < p.size(); ++i)
        EXPECT_EQ(p.temperature[i] == 350.0, p.id[i] >= 100) << p.id[i] << " " << p.temperature[i];
}

// A particle file naming a material without specific_heat is refused when
// the scene is built (the loader cannot see the file's materials), naming
// the material and the missing key.
TEST(HeatScene, ParticleFileMaterialWithoutSpecificHeatIsRefused) {
    const fs::path dir =
        fs::temp_directory_path() / ("grist_heat_file_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::ofstream(dir / "mix.csv") << "x,y,z,radius,material\n0,0,0.05,0.002,steel\n";
    std::string text = replaced(kHeatScene, "  - {materials: [glass, steel]}",
                                "  - {materials: [glass, steel]}\n  - {materials: [steel, steel]}");
    text += "  - {name: mix, material: glass, file: " + (dir / "mix.csv").string() + "}\n";
    const Scene scene = parse_scene(text, (dir / "heat.yaml").string());
    coupling::Simulation sim;
    try {
        build_simulation(scene, sim);
        ADD_FAILURE() << "accepted";
    } catch (const BuildError& e) {
        EXPECT_NE(std::string(e.what()).find(
                      "uses material 'steel', which has no specific_heat, needed by heat"),
                  std::string::npos)
            << e.what();
    }
    fs::remove_all(dir);
}

}  // namespace
}  // namespace grist::scene

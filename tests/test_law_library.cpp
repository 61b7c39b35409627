// The contact-law library beyond Hertz-Mindlin and the linear spring, each
// test against the worked check or validation case of force-laws.md that it
// names, with the tolerance that section gives:
// - hysteretic spring (EDEM Walton-Braun, 6.9; validation 8.7): the cyclic
//   load / unload / reload path, and impacts (sphere-sphere, sphere-plane,
//   sphere-mesh) whose restitution is sqrt(K1/K2) = 0.5 +- 1e-4, peaks and
//   residual overlap as listed, force-active time 0.5 %;
// - Rocky linear hysteresis (6.12; validation 8.14): restitution 0.3 +- 1e-4,
//   s_max, F_max, residual; lambda = 1e-3 gives 0.30138;
// - RVD rolling (6.2.3 worked check, 1e-6) and rolling on a flat wall
//   (8.11: deceleration (5/7) mu_r g = 0.7007143 m/s^2, stopping time and
//   distance, 1 %) for CDT, RVD and EPSD; EPSD on a 10 degree slope (8.11);
// - linear cohesion (6.8 worked check, 1e-6; closed-form equilibrium overlap
//   and pull-off force);
// - the laws' per-contact state carried across rebuilds by stable ids.
// Pure-function tolerance: 1e-6 relative (force-laws.md section 8).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <numbers>

#include "contact_laws.hpp"
#include "test_support.hpp"
#include "timestep.hpp"

namespace grist {
namespace {

constexpr double kRel = 1e-6;

void expect_rel(double actual, double expected, double rel = kRel) {
    EXPECT_NEAR(actual, expected, std::fabs(expected) * rel) << "expected " << expected;
}

// ------------------------------------------------------------ hysteretic spring

// force-laws.md 6.9 worked check: R = 5 mm, rho = 2500, Y = 1e6 Pa, e = 0.5, b_n = 0.
const Material kBeads{"beads", 2500.0, 1.0e8, 0.25};

InteractionDef hysteretic_def() {
    InteractionDef d;
    d.normal = NormalLaw::HystereticSpring;
    d.restitution = 0.5;
    d.friction = 0.5;
    d.yield_strength = 1.0e6;
    return d;
}

TEST(HystereticSpring, StiffnessesAndCyclicPath_6_9_and_8_7) {
    const InteractionTable table({kBeads}, {hysteretic_def()});
    const PairParams& p = table.get(0, 0);
    ContactGeometry g{};
    g.normal = {0, 0, 1};
    g.r_eff = 2.5e-3;
    g.m_eff = 6.544985e-4;
    const double k1 = p.hyst_k1_per_radius * g.r_eff, k2 = p.hyst_k2_ratio * k1;
    expect_rel(k1, 1.25e4);
    expect_rel(k2, 5.0e4);
    NormalState st;
    auto force_at = [&](double delta) {
        g.overlap = delta;
        return NormalSlot<NormalLaw::HystereticSpring>::eval(p, g, {}, st).elastic_force;
    };
    // Loading on the K1 line to delta_a.
    const double da = 1.0e-4;
    for (double d : {2.0e-5, 5.0e-5, da}) expect_rel(force_at(d), k1 * d, 1e-12);
    expect_rel(WaltonBraunState<Width1>(st).residual_overlap, da * (1.0 - 0.25),
               1e-12);  // delta0 = delta (1 - K1/K2)
    // Unload part-way, then reload: slope K2, back on the K1 line exactly at delta_a.
    const double fb = force_at(0.9e-4);
    expect_rel(fb, k2 * (0.9e-4 - 0.75e-4), 1e-12);
    const double fc = force_at(0.95e-4);
    expect_rel((fc - fb) / 0.05e-4, k2, 1e-9);
    expect_rel(force_at(da), k1 * da, 1e-12);
    expect_rel(force_at(1.1e-4), k1 * 1.1e-4, 1e-12);  // loading again past delta_a
    // Unloaded while still overlapping: no force, delta0 follows delta down.
    EXPECT_EQ(force_at(0.5e-4), 0.0);
    EXPECT_EQ(WaltonBraunState<Width1>(st).residual_overlap, 0.5e-4);
    // Reloading from there follows K2 until it meets the K1 line.
    expect_rel(force_at(0.6e-4), k2 * 0.1e-4, 1e-9);
    // Evaluating twice at one overlap changes nothing (the dt = 0 evaluation
    // of System::initialize must not move the state).
    const NormalState before = st;
    force_at(0.6e-4);
    EXPECT_EQ(st, before);
}

TEST(HystereticSpring, DefaultYieldRule_Unconfirmed) {
    // force-laws.md 6.9 "plausible reading" (UNCONFIRMED): Y = (4/15) E / sqrt(70) = 0.03187 E.
    expect_rel(default_yield_strength(1.0e8, YieldDefault::HertzSecant),
               1.0e8 * 4.0 / 15.0 / std::sqrt(70.0));
    expect_rel(default_yield_strength(1.0e8, YieldDefault::HertzSecant) / 1.0e8, 0.03187, 2e-4);
    // Below 100 Pa: 0.003 E.
    expect_rel(default_yield_strength(1000.0, YieldDefault::HertzSecant), 3.0);
    EXPECT_THROW(default_yield_strength(1.0e8, YieldDefault::Required), std::invalid_argument);
    // The pair takes the smaller of its materials' defaults.
    InteractionDef d = hysteretic_def();
    d.yield_strength = 0.0;
    const Material soft{"soft", 2500.0, 1.0e7, 0.25};
    const InteractionTable table({kBeads, soft}, std::vector<InteractionDef>(4, d));
    expect_rel(table.get(0, 1).hyst_k1_per_radius,
               5.0 * default_yield_strength(1.0e7, YieldDefault::HertzSecant));
}

enum class Target { Pair, Plane, Mesh };

struct Impact {
    double peak_overlap = 0.0;
    double peak_force = 0.0;
    double residual = 0.0;     // overlap where the unloading line returns to zero force
    double active_time = 0.0;  // time with a repulsive force
    double restitution = 0.0;
    std::size_t steps = 0;
};

std::shared_ptr<const geometry::TriangleMesh> floor_mesh(double half) {
    const std::vector<Vec3> v{
        {-half, -half, 0}, {half, -half, 0}, {half, half, 0}, {-half, half, 0}};
    const std::vector<std::array<std::uint32_t, 3>> t{{0, 1, 2}, {0, 2, 3}};
    return std::make_shared<const geometry::TriangleMesh>(
        geometry::TriangleMesh::from_triangles(v, t, 0.0));
}

// Normal impact along z at approach speed `speed`: two equal spheres, or one
// sphere onto the plane z = 0 (analytic or a two-triangle mesh). No gravity.
// `unload_stiffness` extrapolates the last loaded step along the unloading
// line to the residual overlap.
Impact run_impact(const InteractionDef& def, double radius, double speed, Target target, double dt,
                  double unload_stiffness) {
    System s = testing::make_system({kBeads, testing::rigid_material()}, def, dt, 0.05 * radius);
    const double gap = 1e-3 * radius;
    if (target == Target::Pair) {
        s.add_sphere(Vec3{0, 0, -radius - gap / 2}, Vec3{0, 0, speed / 2}, Vec3{}, radius, 0);
        s.add_sphere(Vec3{0, 0, radius + gap / 2}, Vec3{0, 0, -speed / 2}, Vec3{}, radius, 0);
    } else {
        s.walls.push_back(target == Target::Plane ? Wall::plane("plane", Vec3{}, Vec3{0, 0, 1})
                                                  : Wall::triangle_mesh("floor", floor_mesh(0.1),
                                                                        Mat3::identity(), Vec3{}));
        s.walls.back().material = 1;
        s.add_sphere(Vec3{0, 0, radius + gap}, Vec3{0, 0, -speed}, Vec3{}, radius, 0);
    }
    s.initialize();
    Impact out;
    bool touched = false;
    int active = 0;
    double last_overlap = 0.0, last_force = 0.0;
    for (int k = 0; k < 100000; ++k) {
        EXPECT_TRUE(s.step());
        double overlap = 0.0;
        if (target == Target::Pair && !s.pairs().overlap.empty()) overlap = s.pairs().overlap[0];
        if (target == Target::Plane && !s.wall_contacts().overlap.empty())
            overlap = s.wall_contacts().overlap[0];
        if (target == Target::Mesh && !s.mesh_contacts().overlap.empty())
            overlap = s.mesh_contacts().overlap[0];
        // Particle 0 moves towards +z in the pair case, -z onto a wall.
        const double force =
            target == Target::Pair ? -s.particles.force[0].z : s.particles.force[0].z;
        if (overlap > 0.0) {
            touched = true;
            out.peak_overlap = std::max(out.peak_overlap, overlap);
            out.peak_force = std::max(out.peak_force, force);
            if (force > 0.0) {
                ++active;
                last_overlap = overlap;
                last_force = force;
            }
        } else if (touched) {
            out.steps = static_cast<std::size_t>(k);
            break;
        }
    }
    EXPECT_TRUE(touched);
    out.active_time = active * dt;
    out.residual = last_overlap - last_force / unload_stiffness;
    out.restitution = target == Target::Pair
                          ? (s.particles.velocity[1].z - s.particles.velocity[0].z) / speed
                          : s.particles.velocity[0].z / speed;
    return out;
}

TEST(HystereticSpring, ImpactRestitutionIsSqrtK1OverK2_8_7) {
    const double R = 5e-3, v = 1.0;
    const double m = testing::sphere_mass(R, 2500.0);
    const InteractionDef def = hysteretic_def();
    for (Target target : {Target::Pair, Target::Plane, Target::Mesh}) {
        const bool pair = target == Target::Pair;
        const double m_eff = pair ? m / 2 : m, r_eff = pair ? R / 2 : R;
        const double k1 = 5.0 * r_eff * 1.0e6, k2 = 4.0 * k1;
        const double t_active = hysteretic_contact_time(m_eff, k1, k2);
        const Impact r = run_impact(def, R, v, target, t_active / 2000.0, k2);
        const char* name = pair ? "pair" : target == Target::Plane ? "plane" : "mesh";
        std::printf("hysteretic %s: e %.10f delta_max %.7e F_max %.7e delta0 %.7e t %.7e\n", name,
                    r.restitution, r.peak_overlap, r.peak_force, r.residual, r.active_time);
        // 8.7: e = sqrt(K1/K2) = 0.5 +- 1e-4 (b_n = 0).
        EXPECT_NEAR(r.restitution, 0.5, 1e-4) << name;
        const double d_max = v * std::sqrt(m_eff / k1);
        if (pair) {
            // The numbers of 6.9 / 8.7 (sphere-sphere).
            expect_rel(d_max, 2.288228e-4);
            expect_rel(k1 * d_max, 2.860285);
            expect_rel(t_active, 5.391510e-4);
        }
        // Peaks and residual: time-stepped, to 1e-3 (dt = t/2000); time 0.5 % (8.7).
        EXPECT_NEAR(r.peak_overlap, d_max, 1e-3 * d_max) << name;
        EXPECT_NEAR(r.peak_force, k1 * d_max, 1e-3 * k1 * d_max) << name;
        EXPECT_NEAR(r.residual, 0.75 * d_max, 1e-3 * 0.75 * d_max) << name;
        EXPECT_NEAR(r.active_time, t_active, 0.005 * t_active) << name;
    }
}

TEST(HystereticSpring, DampingFactorLowersRestitution) {
    // force-laws.md 6.9: the b_n dashpot dissipates on top of the hysteresis
    // (section 7: b_n = 0 is the default so e = sqrt(K1/K2) holds).
    InteractionDef def = hysteretic_def();
    def.damping_factor = 0.5;
    const double R = 5e-3, m = testing::sphere_mass(R, 2500.0);
    const double k1 = 5.0 * R * 1.0e6;
    const Impact r = run_impact(def, R, 1.0, Target::Plane,
                                hysteretic_contact_time(m, k1, 4 * k1) / 2000.0, 4 * k1);
    std::printf("hysteretic b_n 0.5 plane: e %.6f\n", r.restitution);
    EXPECT_LT(r.restitution, 0.49);
    EXPECT_GT(r.restitution, 0.2);
}

TEST(HystereticSpring, StateCarriedAcrossRebuildByStableIds) {
    // The residual overlap lives in the contact history (force-laws.md 5) and
    // survives a rebuild with a re-sort, bitwise; it is reset when the contact ends.
    const double R = 5e-3;
    System s =
        testing::make_system({kBeads, testing::rigid_material()}, hysteretic_def(), 2e-7, 0.05 * R);
    // A pair colliding far above the floor, and a third sphere falling onto it.
    s.add_sphere(Vec3{0.05, 0, R + 2.5e-6}, Vec3{0, 0, -0.5}, Vec3{}, R, 0);
    s.add_sphere(Vec3{0, 0, 0.05 + R + 2.5e-6}, Vec3{0, 0, -0.5}, Vec3{}, R, 0);
    s.add_sphere(Vec3{0, 0, 0.05 - R - 2.5e-6}, Vec3{0, 0, 0.5}, Vec3{}, R, 0);
    s.walls.push_back(Wall::plane("floor", Vec3{}, Vec3{0, 0, 1}));
    s.walls.back().material = 1;
    s.initialize();
    for (int k = 0; k < 600; ++k) ASSERT_TRUE(s.step());  // both contacts loading
    ASSERT_EQ(s.pairs().normal_state.size(), 1u);
    ASSERT_EQ(s.wall_contacts().normal_state.size(), 1u);
    const NormalState pair_before = s.pairs().normal_state[0];
    const NormalState wall_before = s.wall_contacts().normal_state[0];
    EXPECT_GT(pair_before.a, 0.0);
    EXPECT_GT(wall_before.a, 0.0);
    // The rebuild refills every list from zero and finds the state by ids.
    s.force_rebuild(true);
    ASSERT_EQ(s.pairs().normal_state.size(), 1u);
    ASSERT_EQ(s.wall_contacts().normal_state.size(), 1u);
    EXPECT_EQ(std::memcmp(&s.pairs().normal_state[0], &pair_before, sizeof(NormalState)), 0);
    EXPECT_EQ(std::memcmp(&s.wall_contacts().normal_state[0], &wall_before, sizeof(NormalState)),
              0);
    // Run until the pair separates: its state is forgotten.
    ASSERT_TRUE(s.step());  // (a rebuild clears the overlaps until the next force pass)
    ASSERT_GT(s.pairs().overlap[0], 0.0);
    for (int k = 0; k < 20000 && s.pairs().overlap[0] > 0.0; ++k) ASSERT_TRUE(s.step());
    ASSERT_EQ(s.pairs().overlap[0], 0.0);
    ASSERT_TRUE(s.step());
    ASSERT_EQ(s.pairs().normal_state.size(), 1u);
    EXPECT_EQ(s.pairs().normal_state[0], NormalState{});
}

// ------------------------------------------------------------ Rocky linear hysteresis

InteractionDef rocky_def(double lambda) {
    InteractionDef d;
    d.normal = NormalLaw::RockyHysteresis;
    d.restitution = 0.3;
    d.friction = 0.5;
    d.unloading_floor = lambda;
    return d;
}

TEST(RockyHysteresis, Stiffnesses_6_12) {
    const Material steel{"steel", 7800.0, 2.0e11, 0.3};
    const InteractionTable table({kBeads, steel}, std::vector<InteractionDef>(4, rocky_def(0.0)));
    const PairParams& pp = table.get(0, 0);
    expect_rel(rocky_loading_stiffness(pp, 5e-3, 5e-3), 5.0e5);  // K_p = E L = 1e6, two in series
    expect_rel(pp.rocky_unload_ratio * rocky_loading_stiffness(pp, 5e-3, 5e-3), 5.555556e6);
    expect_rel(rocky_loading_stiffness(table.get(0, 1), 5e-3, 0.0),
               9.995002e5);  // on a steel boundary
}

TEST(RockyHysteresis, ImpactRestitution_8_14) {
    // 6.12 worked check: E = 1e8, L = 0.01 m (R = 5 mm), rho = 2500, epsilon = 0.3, v = 1 m/s.
    const double R = 5e-3, m_eff = testing::sphere_mass(R, 2500.0) / 2;
    expect_rel(m_eff, 6.544985e-4);
    const double k_nl = 5.0e5, k_nu = k_nl / 0.09;
    const double t_cycle = hysteretic_contact_time(m_eff, k_nl, k_nu);
    expect_rel(t_cycle, 7.388096e-5);
    struct Case {
        double lambda, e;
    };
    for (const Case c : {Case{0.0, 0.3}, Case{1e-3, 0.30138}}) {
        const Impact r =
            run_impact(rocky_def(c.lambda), R, 1.0, Target::Pair, t_cycle / 4000.0, k_nu);
        std::printf("rocky lambda %.0e: e %.8f s_max %.7e F_max %.7e residual %.7e t %.7e\n",
                    c.lambda, r.restitution, r.peak_overlap, r.peak_force, r.residual,
                    r.active_time);
        EXPECT_NEAR(r.restitution, c.e, 1e-4);  // 8.14: 0.3 +- 1e-4; 0.30138 (5 digits)
        if (c.lambda == 0.0) {
            EXPECT_NEAR(r.peak_overlap, 3.618006e-5, 1e-3 * 3.618006e-5);
            EXPECT_NEAR(r.peak_force, 18.09003, 1e-3 * 18.09003);
            EXPECT_NEAR(r.residual, 3.292386e-5, 1e-3 * 3.292386e-5);
            EXPECT_NEAR(r.active_time, t_cycle, 0.005 * t_cycle);
        }
    }
}

// ------------------------------------------------------------ rolling variants

TEST(RvdRolling, WorkedCheck_6_2_3) {
    // Equal spheres R = 5 mm (R* = 2.5e-3), n = x, omega_i = (0, 0, 10), omega_j = 0,
    // F_n = 10 N, mu_r = 0.01: tau_i = (0, 0, -2.5e-4), tau_j = +2.5e-4 (relative
    // form) or -2.5e-4 (EDEM literal). Wall (R* = R_i): -5e-4, twist ignored.
    Material mat{"m", 2500.0, 1e8, 0.25};
    for (RvdForm form : {RvdForm::Relative, RvdForm::EdemLiteral}) {
        InteractionDef d;
        d.restitution = 1.0;
        d.friction = 0.0;
        d.rolling_friction = 0.01;
        d.rolling = RollingLaw::Rvd;
        d.rvd_form = form;
        const InteractionTable table({mat}, {d});
        const PairParams& p = table.get(0, 0);
        EXPECT_EQ(p.law, law_id(NormalLaw::HertzMindlin, RollingLaw::Rvd));
        ContactGeometry g{};
        g.normal = {1, 0, 0};
        g.r_eff = 2.5e-3;
        g.m_eff = 1e-3;
        // F_el = (4/3) E* sqrt(R*) delta^(3/2) = 10 N.
        g.overlap = std::pow(10.0 / ((4.0 / 3.0) * p.e_star * std::sqrt(g.r_eff)), 2.0 / 3.0);
        g.lever_i = g.lever_j = 5e-3;
        g.rolling_radius_i = g.rolling_radius_j = 5e-3;
        g.size_i = g.size_j = 1e-2;
        g.spin_i = {0, 0, 10};
        Vec3 xi{};
        ContactResult r =
            ContactLaw<NormalLaw::HertzMindlin, RollingLaw::Rvd>::apply(p, g, 0.0, {}, xi);
        expect_rel(r.normal_force, 10.0);
        expect_rel(r.torque_i.z, -2.5e-4);
        expect_rel(r.torque_j.z, form == RvdForm::Relative ? 2.5e-4 : -2.5e-4);
        // Wall: R* = R_i, spin about n added.
        g.r_eff = 5e-3;
        g.overlap = std::pow(10.0 / ((4.0 / 3.0) * p.e_star * std::sqrt(g.r_eff)), 2.0 / 3.0);
        g.lever_j = g.rolling_radius_j = 0.0;
        g.size_j = g.size_i;
        g.spin_i = {3, 0, 10};
        xi = {};
        r = ContactLaw<NormalLaw::HertzMindlin, RollingLaw::Rvd>::apply(p, g, 0.0, {}, xi);
        expect_rel(r.torque_i.z, -5.0e-4);
        EXPECT_NEAR(r.torque_i.x, 0.0, 1e-18);
    }
}

struct RollResult {
    double deceleration = 0.0;
    double stop_time = 0.0;
    double stop_distance = 0.0;
    double final_speed = 0.0;
    double final_spin = 0.0;
    double final_rolling_speed = 0.0;  // |v_x|, the rolling direction
};

// A sphere R = 5 mm resting on the plane z = 0 at its static Hertz overlap,
// rolling without slip at v0 along x (force-laws.md 8.11); gravity tilted by
// `slope` about y so it pulls along +x.
RollResult run_roll(RollingLaw model, double mu_r, double v0, double slope, double duration,
                    NormalLaw normal = NormalLaw::HertzMindlin,
                    TangentialLaw tangential = TangentialLaw::Mindlin,
                    double adhesion_fraction = 0.0) {
    constexpr double R = 5e-3, g = 9.81;
    InteractionDef def;
    def.normal = normal;
    def.tangential = tangential;
    if (adhesion_fraction > 0.0) {  // Rocky constant adhesion (6.13): F_a = f_a g m
        def.adhesion = RockyAdhesion::Constant;
        def.adhesion_force_fraction = adhesion_fraction;
        def.adhesion_distance = 1e-5;
        def.adhesion_gravity = g;
    }
    def.restitution = 0.5;
    def.friction = 0.8;
    def.rolling_friction = mu_r;
    def.rolling = model;
    const double dt = 1e-5;
    System s = testing::make_system({kBeads, testing::rigid_material()}, def, dt, 0.05 * R);
    s.gravity = {g * std::sin(slope), 0, -g * std::cos(slope)};
    s.walls.push_back(Wall::plane("floor", Vec3{}, Vec3{0, 0, 1}));
    s.walls.back().material = 1;
    const double m = testing::sphere_mass(R, kBeads.density);
    const double e_star = s.table.get(0, 1).e_star;
    double delta =
        std::pow(3.0 * m * g * std::cos(slope) / (4.0 * e_star * std::sqrt(R)), 2.0 / 3.0);
    if (normal == NormalLaw::RockyHysteresis) {
        // Rocky's first loading line F = K_nl s (6.12) carries m g (1 + f_a) at
        // s = m g (1 + f_a) / K_nl: start there, since the undamped law would
        // otherwise keep the start's mismatch as a normal vibration.
        const double k_nl = rocky_loading_stiffness(s.table.get(0, 1), R, 0.0);
        delta = m * g * std::cos(slope) * (1.0 + adhesion_fraction) / k_nl;
    }
    s.add_sphere(Vec3{0, 0, R - delta}, Vec3{v0, 0, 0}, Vec3{0, v0 / R, 0}, R, 0);
    s.initialize();
    RollResult out;
    const int steps = static_cast<int>(std::lround(duration / dt));
    const int k1 = static_cast<int>(std::lround(0.02 / dt)),
              k2 = static_cast<int>(std::lround(0.1 / dt));
    double v1 = 0.0, v2 = 0.0;
    for (int k = 1; k <= steps; ++k) {
        EXPECT_TRUE(s.step());
        const double vx = s.particles.velocity[0].x;
        if (k == k1) v1 = vx;
        if (k == k2) v2 = vx;
        if (v0 > 0.0 && out.stop_time == 0.0 && vx <= 0.0) {
            out.stop_time = s.time;
            out.stop_distance = s.particles.position[0].x;
        }
    }
    out.deceleration = (v1 - v2) / (static_cast<double>(k2 - k1) * dt);
    out.final_speed = norm(s.particles.velocity[0]);
    out.final_rolling_speed = std::fabs(s.particles.velocity[0].x);
    out.final_spin = norm(s.particles.angular_velocity[0]);
    return out;
}

// LIGGGHTS' CDT, force-laws.md 6.2.2, one evaluation: M = mu_r F_el R*
// unit(omega_i - omega_j) without its part along n; tau_i = -M, tau_j = +M.
// Pair of equal spheres R = 5 mm along x with F_el = 10 N (Hertz), spins
// (3, 0, 10) and (-1, 0, 0) rad/s: omega_r = (4, 0, 10), unit (0.3714, 0,
// 0.9285), its twisting part (along n = x) removed: M = 0.02 x 10 x 2.5e-3 x
// (0, 0, 0.9285) = (0, 0, 4.642e-4) N m (closed form; 1e-12 relative). The
// twist is not resisted; R* not R_i is the lever (unlike EDEM's CDT, 6.2.1).
TEST(RollingFriction, LiggghtsCdtSingleEvaluation_6_2_2) {
    InteractionDef d;
    d.rolling_friction = 0.02;
    d.rolling = RollingLaw::LiggghtsCdt;
    const InteractionTable table({Material{"glass", 2500.0, 5e7, 0.25}}, {d});
    const PairParams& p = table.get(0, 0);
    ContactGeometry g{};
    g.normal = {1, 0, 0};
    g.r_eff = 2.5e-3;
    g.m_eff = 1e-4;
    g.overlap = std::pow(10.0 / ((4.0 / 3.0) * p.e_star * std::sqrt(g.r_eff)), 2.0 / 3.0);
    set_sphere_extents(g, 5e-3, 5e-3);
    g.spin_i = {3, 0, 10};
    g.spin_j = {-1, 0, 0};
    Vec3 xi{};
    const ContactResult r =
        ContactLaw<NormalLaw::HertzMindlin, RollingLaw::LiggghtsCdt>::apply(p, g, 0.0, {}, xi);
    expect_rel(r.normal_force, 10.0);
    const double m_z = 0.02 * 10.0 * 2.5e-3 * 10.0 / std::sqrt(116.0);
    EXPECT_NEAR(r.torque_i.z, -m_z, 1e-12 * m_z);
    EXPECT_NEAR(r.torque_j.z, m_z, 1e-12 * m_z);
    EXPECT_NEAR(r.torque_i.x, 0.0, 1e-15);  // no twisting resistance
    EXPECT_NEAR(r.torque_i.y, 0.0, 1e-15);
}

TEST(RollingFriction, FlatWallDeceleration_8_11) {
    // (5/7) mu_r g = 0.7007143 m/s^2; stop after 0.1427115 s over 7.135576e-3 m (1 %).
    for (const RollingModel& m : kRollingModels) {
        if (m.law == RollingLaw::None) continue;
        const RollingLaw model = m.law;
        const RollResult r = run_roll(model, 0.1, 0.1, 0.0, 0.3);
        const char* name = m.name + 1;
        std::printf("%s: a %.7f stop %.7f s at %.7e m, final |v| %.3e |w| %.3e\n", name,
                    r.deceleration, r.stop_time, r.stop_distance, r.final_speed, r.final_spin);
        EXPECT_NEAR(r.deceleration, 0.7007143, 0.01 * 0.7007143) << name;
        // 8.11 states the stop for the constant-torque models. EPSD starts
        // with an empty rolling spring whose dashpot (eta_r 2 sqrt(I_r k_r) omega,
        // ~30 times the saturated torque at 20 rad/s) brakes hard until the
        // spring saturates (~50 us): it stops ~1 % earlier (measured 0.14104 s).
        if (model != RollingLaw::Epsd) {
            EXPECT_NEAR(r.stop_time, 0.1427115, 0.01 * 0.1427115) << name;
            EXPECT_NEAR(r.stop_distance, 7.135576e-3, 0.01 * 7.135576e-3) << name;
        } else {
            // 8.11: EPSD must come to rest (CDT may chatter).
            EXPECT_LT(r.final_speed, 1e-4);
            EXPECT_LT(r.final_spin * 5e-3, 1e-4);
        }
    }
}

// Every normal law with every rolling model (the full cross product of
// kLawSpecs): a sphere rolling on a flat wall decelerates at (5/7) mu_r g =
// 0.7007143 m/s^2 (force-laws.md 8.11, 1 %), since each law's elastic force
// carries the weight m g at rest. The hysteretic laws start from the Hertz
// overlap and settle within the first 0.02 s, before the measured window.
// JKR with gamma = 0 is Hertz (6.7). Each combination is also checked to be
// the LawId its spec names.
TEST(RollingFriction, EveryNormalLawWithEveryRollingModel_8_11) {
    struct Case {
        NormalLaw normal;
        TangentialLaw tangential;
        const char* name;
    };
    const Case cases[] = {
        {NormalLaw::LinearSpring, TangentialLaw::Mindlin, "linear_spring"},
        {NormalLaw::HystereticSpring, TangentialLaw::Mindlin, "hysteretic_spring"},
        {NormalLaw::RockyHysteresis, TangentialLaw::Mindlin, "rocky_linear_hysteresis"},
        {NormalLaw::RockyHysteresis, TangentialLaw::RockySliding, "rocky_linear_hysteresis+rocky"},
        {NormalLaw::Jkr, TangentialLaw::Mindlin, "jkr (gamma 0)"}};
    for (const Case& c : cases)
        for (const RollingModel& m : kRollingModels) {
            if (m.law == RollingLaw::None) continue;
            const RollingLaw model = m.law;
            const LawId id = law_id(c.normal, model, false, c.tangential);
            EXPECT_EQ(law_spec(id).normal, c.normal);
            EXPECT_EQ(law_spec(id).rolling, model);
            // EPSD runs past the stop (0.1427 s): it must come to rest in the rolling
            // direction (8.11), which tells its elastic-plastic spring from the
            // constant torques. (The undamped hysteretic laws, b_n = 0, keep a
            // small normal vibration on their unloading line, so |v_x| is checked.)
            const bool epsd = model == RollingLaw::Epsd;
            const RollResult r =
                run_roll(model, 0.1, 0.1, 0.0, epsd ? 0.3 : 0.12, c.normal, c.tangential);
            std::printf("%s + %s: a %.7f final |v_x| %.2e\n", c.name, law_name(id), r.deceleration,
                        r.final_rolling_speed);
            EXPECT_NEAR(r.deceleration, 0.7007143, 0.01 * 0.7007143)
                << c.name << " " << law_name(id);
            if (epsd) {
                EXPECT_LT(r.final_rolling_speed, 1e-4) << c.name;
            }
        }
}

// Rocky constant adhesion (6.13) with each rolling model: the elastic force
// carries the weight plus the adhesion, m g (1 + f_a), and every rolling
// model uses that elastic part (section 7), so the deceleration is
// (5/7) mu_r g (1 + f_a) = 1.0510714 m/s^2 for f_a = 0.5 (1 %).
TEST(RollingFriction, RockyAdhesionWithEveryRollingModel_6_13_8_11) {
    for (TangentialLaw t : {TangentialLaw::Mindlin, TangentialLaw::RockySliding})
        for (const RollingModel& m : kRollingModels) {
            if (m.law == RollingLaw::None) continue;
            const RollingLaw model = m.law;
            const LawId id = law_id(NormalLaw::RockyHysteresis, model, false, t, true);
            EXPECT_TRUE(law_spec(id).adhesive);
            // v0 = 0.2 m/s: still rolling at the end of the window (t = 0.1 s).
            const RollResult r =
                run_roll(model, 0.1, 0.2, 0.0, 0.12, NormalLaw::RockyHysteresis, t, 0.5);
            std::printf("%s: a %.7f\n", law_name(id), r.deceleration);
            EXPECT_NEAR(r.deceleration, 1.0510714, 0.01 * 1.0510714) << law_name(id);
        }
}

TEST(RollingFriction, EpsdOnASlope_8_11) {
    const double slope = 10.0 * std::numbers::pi / 180.0;
    // mu_r = 0.1 < tan(10 deg): rolls with g (sin - mu_r cos) / 1.4 = 0.5267087 m/s^2.
    const RollResult rolls = run_roll(RollingLaw::Epsd, 0.1, 0.0, slope, 0.1);
    std::printf("epsd slope mu_r 0.1: a %.7f\n", -rolls.deceleration);
    EXPECT_NEAR(-rolls.deceleration, 0.5267087, 0.01 * 0.5267087);
    // mu_r = 0.2 > tan(10 deg): stays at rest (creep -> 0).
    const RollResult holds = run_roll(RollingLaw::Epsd, 0.2, 0.0, slope, 0.3);
    std::printf("epsd slope mu_r 0.2: final |v| %.3e |w| %.3e\n", holds.final_speed,
                holds.final_spin);
    EXPECT_LT(holds.final_speed, 1e-6);
    EXPECT_LT(holds.final_spin * 5e-3, 1e-6);
}

// ------------------------------------------------------------ linear cohesion

TEST(LinearCohesion, WorkedCheckAndPullOff_6_8) {
    // R* = 2.5e-3, delta = 1e-5, k = 1e5 J/m^3: A = 7.853982e-8 m^2, F_coh = 7.853982e-3 N.
    Material mat{"m", 2500.0, 1e8, 0.25};
    InteractionDef d;
    d.restitution = 0.5;
    d.friction = 0.5;
    d.cohesion_energy_density = 1e5;
    const InteractionTable table({mat}, {d});
    const PairParams& p = table.get(0, 0);
    EXPECT_EQ(p.law, law_id(NormalLaw::HertzMindlin, RollingLaw::None, true));
    ContactGeometry g{};
    g.normal = {1, 0, 0};
    g.overlap = 1e-5;
    g.r_eff = 2.5e-3;
    g.m_eff = 1e-3;
    g.lever_i = g.lever_j = 5e-3;
    g.contact_velocity = {0.02, 0.5, 0};  // loading and sliding
    Vec3 xi{};
    const ContactResult r =
        ContactLaw<NormalLaw::HertzMindlin, RollingLaw::None, true>::apply(p, g, 1e-6, {}, xi);
    Vec3 xi_hm{};
    const ContactResult hm =
        ContactLaw<NormalLaw::HertzMindlin, RollingLaw::None>::apply(p, g, 1e-6, {}, xi_hm);
    expect_rel(hm.normal_force - r.normal_force, 7.853982e-3);
    // Coulomb limit from the non-cohesive Hertz-Mindlin force (6.8, section 7).
    expect_rel(std::hypot(r.force_i.y, r.force_i.z), 0.5 * hm.normal_force);
    // Pull-off: F(delta) = (4/3) E* sqrt(R*) delta^1.5 - k pi R* delta is most
    // negative at delta* = (k pi R* / (2 E*))^2 / R*, where F = -(1/3) k pi R* delta*.
    g.contact_velocity = {};
    g.overlap = std::pow(1e5 * std::numbers::pi * g.r_eff / (2.0 * p.e_star), 2.0) / g.r_eff;
    xi = {};
    const ContactResult pull =
        ContactLaw<NormalLaw::HertzMindlin, RollingLaw::None, true>::apply(p, g, 0.0, {}, xi);
    expect_rel(pull.normal_force, -(1.0 / 3.0) * 1e5 * std::numbers::pi * g.r_eff * g.overlap);
}

TEST(LinearCohesion, SphereSettlesAtTheClosedFormOverlap) {
    // No gravity: a sphere touching a rigid plane is pulled in until
    // (4/3) E* sqrt(R) delta^1.5 = k pi R delta, i.e. delta = (3 pi k sqrt(R) / (4 E*))^2.
    const double R = 5e-3, k = 1e5;
    const Material soft{"soft", 2500.0, 1e7, 0.25};
    InteractionDef def;
    def.restitution = 0.3;
    def.friction = 0.5;
    def.cohesion_energy_density = k;
    System s = testing::make_system({soft, testing::rigid_material()}, def, 1e-5, 0.05 * R);
    s.walls.push_back(Wall::plane("floor", Vec3{}, Vec3{0, 0, 1}));
    s.walls.back().material = 1;
    const double e_star = s.table.get(0, 1).e_star;
    const double expected =
        std::pow(3.0 * std::numbers::pi * k * std::sqrt(R) / (4.0 * e_star), 2.0);
    s.add_sphere(Vec3{0, 0, R - 0.5 * expected}, Vec3{}, Vec3{}, R, 0);
    s.initialize();
    for (int n = 0; n < 10000; ++n) ASSERT_TRUE(s.step());
    const double overlap = R - s.particles.position[0].z;
    std::printf("cohesion: overlap %.9e expected %.9e\n", overlap, expected);
    expect_rel(overlap, expected);
}

}  // namespace
}  // namespace grist

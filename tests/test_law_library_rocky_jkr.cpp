// Contact-law library, part 2, each test against the worked check or
// validation case of force-laws.md that it names, with that section's
// tolerance (pure functions 1e-6 relative, section 8):
// - Rocky elastic-frictional tangential law with static and dynamic friction
//   (6.14; validation 8.14 "exact sequence of 6.14"), a sliding sphere
//   decelerating at mu_d g until it rolls at 5/7 of its speed, and the
//   sliding flag carried across a rebuild by stable ids;
// - JKR cohesion, EDEM form (6.7; validation 8.8): the characteristic values
//   of 6.7, the kinematic pull-off (most negative force -3 pi gamma R*, force
//   zero below delta_c), gamma = 0 equals Hertz, the friction limit from the
//   repulsive part, and the attraction across a gap for particle pairs,
//   planes and meshes (the interaction range beyond contact);
// - Rocky constant and linear adhesion (6.13; validation 8.14 "force balance
//   values of 6.13"), and its range delta_adh.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <numbers>

#include "contact_kernels.hpp"
#include "test_support.hpp"

namespace grist {
namespace {

// The Rocky elastic force of the first analytic-wall contact (its named state).
double wall_elastic_force(const System& s) {
    NormalState stored = s.wall_contacts().normal_state[0];
    return RockyState<Width1>(stored).previous_force;
}

constexpr double kRel = 1e-6;
constexpr double kPi = std::numbers::pi;

void expect_rel(double actual, double expected, double rel = kRel) {
    EXPECT_NEAR(actual, expected, std::fabs(expected) * rel) << "expected " << expected;
}

std::size_t index_of(const System& s, ParticleId id) {
    for (std::size_t p = 0; p < s.particles.size(); ++p)
        if (s.particles.id[p] == id) return p;
    ADD_FAILURE() << "no particle " << id;
    return 0;
}

// ------------------------------------------------------------ Rocky tangential (6.14)

InteractionDef rocky_sliding_def(double mu_s, double mu_d) {
    InteractionDef d;
    d.normal = NormalLaw::RockyHysteresis;
    d.tangential = TangentialLaw::RockySliding;
    d.restitution = 0.5;
    d.friction = mu_s;
    d.dynamic_friction = mu_d;
    return d;
}

TEST(RockyTangential, LawIdsAndValidation) {
    EXPECT_EQ(
        law_id(NormalLaw::RockyHysteresis, RollingLaw::None, false, TangentialLaw::RockySliding),
        law_id(NormalLaw::RockyHysteresis, RollingLaw::None, false, TangentialLaw::RockySliding));
    EXPECT_EQ(
        law_id(NormalLaw::RockyHysteresis, RollingLaw::Cdt, false, TangentialLaw::RockySliding),
        law_id(NormalLaw::RockyHysteresis, RollingLaw::Cdt, false, TangentialLaw::RockySliding));
    EXPECT_THROW(
        law_id(NormalLaw::HertzMindlin, RollingLaw::None, false, TangentialLaw::RockySliding),
        std::invalid_argument);
    const Material m{"m", 2500.0, 1e8, 0.25};
    EXPECT_THROW(InteractionTable({m}, {rocky_sliding_def(0.3, 0.5)}),
                 std::invalid_argument);  // mu_d > mu_s
    InteractionDef unset = rocky_sliding_def(0.4, 0.0);
    unset.dynamic_friction = -1.0;  // unset: mu_d = mu_s
    EXPECT_EQ(InteractionTable({m}, {unset}).get(0, 0).dynamic_friction, 0.4);
}

TEST(RockyTangential, StaticToDynamicSequence_6_14_and_8_14) {
    // 6.14 worked check (1-D): K_tau = 1000 N/m, F_n = 1 N, mu_s = 0.5, mu_d = 0.3,
    // ds = +1.2e-4 m for six steps, then -1.2e-4 m.
    // K_p = E L with L = 2 R = 1 m, E = 2000 Pa: K_nl = 1000 N/m (two in series
    // with E = 2000 each... one particle pair: 1/K_nl = 1/2000 + 1/2000), r_K = 1.
    const Material m{"m", 1000.0, 2000.0, 0.25};
    const InteractionTable table({m}, {rocky_sliding_def(0.5, 0.3)});
    const PairParams& p = table.get(0, 0);
    EXPECT_EQ(p.law, law_id(NormalLaw::RockyHysteresis, RollingLaw::None, false,
                            TangentialLaw::RockySliding));
    expect_rel(rocky_loading_stiffness(p, 0.5, 0.5), 1000.0, 1e-14);
    ContactGeometry g{};
    g.normal = {0, 0, 1};
    g.overlap = 1e-3;  // F_n = K_nl s = 1 N on the loading line
    g.r_eff = 0.25;
    g.m_eff = 1.0;
    g.lever_i = g.lever_j = 0.5;
    g.rolling_radius_i = g.rolling_radius_j = 0.5;
    g.size_i = g.size_j = 1.0;
    Vec3 xi{}, rolling{};
    NormalState st;
    const double dt = 1.0;
    struct Step {
        double ds, force;
        bool sliding;
    };
    const Step expected[] = {
        {1.2e-4, -0.12, false},
        {1.2e-4, -0.24, false},
        {1.2e-4, -0.36, false},
        {1.2e-4, -0.48, false},
        {1.2e-4, -0.30, true},    // trial -0.60 > mu_s F_n: slides at mu_d
                                  // F_n
        {1.2e-4, -0.30, true},    // trial -0.42 >= mu_d F_n: still sliding
        {-1.2e-4, -0.18, false},  // trial -0.18 < mu_d F_n: sticks
        {-1.2e-4, -0.06, false},
        {-1.2e-4, 0.06, false},
    };
    double worst = 0.0;
    int k = 0;
    for (const Step& e : expected) {
        g.contact_velocity = {e.ds / dt, 0, 0};
        const ContactResult r = RockySlidingLaw::apply(p, g, dt, {}, xi, st, rolling);
        ++k;
        expect_rel(r.normal_force, 1.0, 1e-12);
        EXPECT_NEAR(r.force_i.x, e.force, 1e-12) << "step " << k;
        EXPECT_EQ(RockyState<Width1>(st).sliding != 0.0, e.sliding) << "step " << k;
        EXPECT_EQ(r.force_i.y, 0.0);
        worst = std::max(worst, std::fabs(r.force_i.x - e.force));
    }
    std::printf("rocky tangential 6.14 sequence: largest error %.3e N\n", worst);
    // Re-evaluating with no increment (the dt = 0 pass of System::initialize)
    // changes nothing.
    const NormalState before = st;
    const Vec3 xi_before = xi;
    g.contact_velocity = {};
    RockySlidingLaw::apply(p, g, 0.0, {}, xi, st, rolling);
    EXPECT_EQ(st, before);
    EXPECT_EQ(xi.x, xi_before.x);
}

// A sphere (R = 5 mm, rho = 2500, E = 1e8) resting on a rigid plane under
// gravity, thrown along x without spin: it slides with friction mu_d m g,
// so v decreases at mu_d g and the spin grows at (5/2) mu_d g / R until
// v = R omega at t = 2 v0 / (7 mu_d g), then it rolls at 5 v0 / 7 (the
// Coulomb impulse result of force-laws.md 8.5/8.12 with mu = mu_d).
TEST(RockyTangential, SlidingSphereDeceleratesAtDynamicFriction) {
    constexpr double R = 5e-3, g = 9.81, v0 = 0.1, mu_s = 0.5, mu_d = 0.3;
    const Material beads{"beads", 2500.0, 1.0e8, 0.25};
    const double dt = 1e-6;
    System s = testing::make_system({beads, testing::rigid_material()},
                                    rocky_sliding_def(mu_s, mu_d), dt, 0.05 * R);
    s.gravity = {0, 0, -g};
    s.walls.push_back(Wall::plane("floor", Vec3{}, Vec3{0, 0, 1}));
    s.walls.back().material = 1;
    const double m = testing::sphere_mass(R, beads.density);
    const double k_nl = rocky_loading_stiffness(s.table.get(0, 1), R, 0.0);
    s.add_sphere(Vec3{0, 0, R - m * g / k_nl}, Vec3{v0, 0, 0}, Vec3{}, R, 0);
    s.initialize();
    const double t_stick = 2.0 * v0 / (7.0 * mu_d * g);
    const int k1 = static_cast<int>(0.2 * t_stick / dt), k2 = static_cast<int>(0.8 * t_stick / dt);
    double v1 = 0, v2 = 0, t_flag = 0;
    bool was_sliding = false;
    for (int k = 1; k <= static_cast<int>(1.5 * t_stick / dt); ++k) {
        ASSERT_TRUE(s.step());
        if (k == k1) v1 = s.particles.velocity[0].x;
        if (k == k2) v2 = s.particles.velocity[0].x;
        ASSERT_EQ(s.wall_contacts().normal_state.size(), 1u);
        NormalState wall_state = s.wall_contacts().normal_state[0];
        const bool sliding = RockyState<Width1>(wall_state).sliding != 0.0;
        if (was_sliding && !sliding && t_flag == 0.0) t_flag = s.time;
        was_sliding = was_sliding || sliding;
    }
    const double decel = (v1 - v2) / ((k2 - k1) * dt);
    const double v_end = s.particles.velocity[0].x;
    std::printf(
        "rocky sliding: decel %.7f (mu_d g %.7f), stick at %.6e s (%.6e), v_end %.7f (5/7 v0 "
        "%.7f)\n",
        decel, mu_d * g, t_flag, t_stick, v_end, 5.0 * v0 / 7.0);
    EXPECT_TRUE(was_sliding);
    EXPECT_NEAR(decel, mu_d * g, 0.01 * mu_d * g);  // not mu_s g
    EXPECT_NEAR(t_flag, t_stick, 0.02 * t_stick);
    // The undamped tangential spring keeps a small oscillation after sticking.
    EXPECT_NEAR(v_end, 5.0 * v0 / 7.0, 0.01 * 5.0 * v0 / 7.0);
}

TEST(RockyTangential, SlidingFlagCarriedAcrossRebuildByStableIds) {
    // force-laws.md 5: F_tau_prev (here the spring xi) and the sliding flag
    // persist; the rebuild (with a re-sort) finds them again by stable ids.
    constexpr double R = 5e-3;
    const Material beads{"beads", 2500.0, 1.0e8, 0.25};
    System s = testing::make_system({beads, testing::rigid_material()}, rocky_sliding_def(0.5, 0.3),
                                    1e-6, 0.05 * R);
    s.gravity = {0, 0, -9.81};
    s.walls.push_back(Wall::plane("floor", Vec3{}, Vec3{0, 0, 1}));
    s.walls.back().material = 1;
    const double m = testing::sphere_mass(R, beads.density);
    const double k_nl = rocky_loading_stiffness(s.table.get(0, 1), R, 0.0);
    s.add_sphere(Vec3{0.05, 0, R - m * 9.81 / k_nl}, Vec3{0.1, 0, 0}, Vec3{}, R, 0);
    // A pair meeting head-on (normal z) while shearing along y: in the middle
    // of its ~85 us contact it slides (|F*| = F_n > mu_s F_n from the start).
    s.add_sphere(Vec3{0, 0, 0.05}, Vec3{0, 0.05, 0.05}, Vec3{}, R, 0);
    s.add_sphere(Vec3{0, 0, 0.05 + 2 * R}, Vec3{0, -0.05, -0.05}, Vec3{}, R, 0);
    s.initialize();
    for (int k = 0; k < 30; ++k) ASSERT_TRUE(s.step());
    ASSERT_EQ(s.wall_contacts().normal_state.size(), 1u);
    ASSERT_EQ(s.pairs().normal_state.size(), 1u);
    const NormalState wall_before = s.wall_contacts().normal_state[0];
    const NormalState pair_before = s.pairs().normal_state[0];
    EXPECT_EQ(wall_before.c, 1.0);
    EXPECT_EQ(pair_before.c, 1.0);
    s.force_rebuild(true);
    ASSERT_EQ(s.wall_contacts().normal_state.size(), 1u);
    ASSERT_EQ(s.pairs().normal_state.size(), 1u);
    EXPECT_EQ(std::memcmp(&s.wall_contacts().normal_state[0], &wall_before, sizeof(NormalState)),
              0);
    EXPECT_EQ(std::memcmp(&s.pairs().normal_state[0], &pair_before, sizeof(NormalState)), 0);
}

// ------------------------------------------------------------ JKR (6.7)

// 6.7 worked check: identical spheres R = 1 mm, E = 1e7 Pa, nu = 0.25, gamma = 0.05 J/m^2.
const Material kJkrBeads{"jkr", 2500.0, 1.0e7, 0.25};

InteractionDef jkr_def(double gamma) {
    InteractionDef d;
    d.normal = NormalLaw::Jkr;
    d.restitution = 1.0;  // no dashpot: the kinematic test sees the elastic curve
    d.friction = 0.0;
    d.surface_energy = gamma;
    return d;
}

double jkr_overlap(double gamma, double e_star, double r_eff, double a) {
    return a * a / r_eff - 2.0 * std::sqrt(kPi * gamma * a / e_star);
}

TEST(Jkr, CharacteristicValues_6_7) {
    const InteractionTable table({kJkrBeads}, {jkr_def(0.05)});
    const PairParams& p = table.get(0, 0);
    EXPECT_EQ(p.law, law_id(NormalLaw::Jkr, RollingLaw::None));
    const double r = 5e-4, e = p.e_star, gm = 0.05;
    expect_rel(e, 5.333333e6);
    const double a_c = jkr_cutoff_radius(gm, e, r);
    expect_rel(a_c, 1.124314e-5);
    expect_rel(jkr_cutoff_overlap(gm, e, r), -8.980751e-7);
    expect_rel(jkr_force(gm, e, r, a_c), -1.178097e-4);
    expect_rel(jkr_force(gm, e, r, a_c), -1.5 * kPi * gm * r);
    // Minimum force (load-controlled pull-off) -3 pi gamma R* at a^3 = (9/4) pi gamma R*^2 / E*.
    const double a_min = std::cbrt(2.25 * kPi * gm * r * r / e);
    expect_rel(a_min, 2.549263e-5);
    expect_rel(jkr_force(gm, e, r, a_min), -2.356194e-4);
    expect_rel(jkr_overlap(gm, e, r, a_min), -4.332493e-7);
    // Minimum delta (displacement-controlled separation).
    const double a_d = std::cbrt(kPi * gm * r * r / (4.0 * e));
    expect_rel(a_d, 1.225558e-5);
    expect_rel(jkr_overlap(gm, e, r, a_d), -9.011948e-7);
    expect_rel(jkr_force(gm, e, r, a_d), -1.308997e-4);
    // a(delta) by Newton, on the stable branch.
    struct Point {
        double delta, a, force;
    };
    for (const Point& q :
         {Point{0.0, 3.088212e-5, -2.094395e-4}, Point{1.091720e-6, 4.046702e-5, 0.0},
          Point{1e-6, 3.977946e-5, -2.331058e-5},
          Point{jkr_cutoff_overlap(gm, e, r), 1.328218e-5, -1.438989e-4}}) {
        const double a = jkr_contact_radius(gm, e, r, q.delta);
        expect_rel(a, q.a);
        if (q.force != 0.0)
            expect_rel(jkr_force(gm, e, r, a), q.force);
        else
            EXPECT_NEAR(jkr_force(gm, e, r, a), 0.0, 1e-6 * 2.356194e-4);
    }
    // gamma = 0 recovers Hertz: 1.590093e-4 N at delta = 1e-6.
    expect_rel(jkr_force(0.0, e, r, jkr_contact_radius(0.0, e, r, 1e-6)), 1.590093e-4);
    EXPECT_EQ(jkr_cutoff_overlap(0.0, e, r), 0.0);
}

TEST(Jkr, FrictionLimitFromTheRepulsivePart_6_7) {
    // |F_t| <= mu_s (4 E* a^3 / (3 R*)), larger than mu_s F_JKR.
    InteractionDef d = jkr_def(0.05);
    d.friction = 0.5;
    const InteractionTable table({kJkrBeads}, {d});
    const PairParams& p = table.get(0, 0);
    ContactGeometry g{};
    g.normal = {1, 0, 0};
    g.overlap = 1e-6;
    g.r_eff = 5e-4;
    g.m_eff = 1e-6;
    g.lever_i = g.lever_j = 1e-3;
    g.contact_velocity = {0, 1.0, 0};  // sliding hard
    Vec3 xi{};
    const ContactResult r = JkrLaw::apply(p, g, 1e-5, {}, xi);
    const double a = 3.977946e-5;
    expect_rel(std::hypot(r.force_i.y, r.force_i.z),
               0.5 * (4.0 * p.e_star / (3.0 * g.r_eff)) * a * a * a);
    expect_rel(r.normal_force, -2.331058e-5);
}

// 8.8 kinematic test: two spheres so heavy that the force does not change
// their motion, no dashpot; approach at 1e-4 m/s to delta = 1e-6 m, then
// separate at the same speed. The pair is found and kept across the gap by
// the neighbour list's range margin.
TEST(Jkr, KinematicPullOff_8_8) {
    const double R = 1e-3, v = 1e-4, dt = 1e-6, gm = 0.05;
    Material heavy = kJkrBeads;
    heavy.density = 1e15;
    System s = testing::make_system({heavy}, jkr_def(gm), dt, 0.05 * R);
    const double gap0 = 1.2e-6;
    s.add_sphere(Vec3{0, 0, 0}, Vec3{}, Vec3{}, R, 0);
    s.add_sphere(Vec3{2 * R + gap0, 0, 0}, Vec3{-v, 0, 0}, Vec3{}, R, 0);
    s.initialize();
    const double e_star = s.table.get(0, 0).e_star, r_eff = R / 2;
    const double delta_c = jkr_cutoff_overlap(gm, e_star, r_eff);
    double f_min = 0.0, delta_at_min = 0.0, last_nonzero = 0.0, first_zero = 1.0, worst_curve = 0.0;
    bool separating = false, on_approach_attracted = false;
    for (int k = 0; k < 200000; ++k) {
        ASSERT_TRUE(s.step());
        const std::size_t a = index_of(s, 0), b = index_of(s, 1);
        const double delta = 2 * R - norm(s.particles.position[b] - s.particles.position[a]);
        const double f_n = -s.particles.force[a].x;  // force on particle 0 is -F_n n, n = +x
        if (f_n != 0.0) {
            // On the curve at every step (approach and separation alike).
            const double expected =
                jkr_force(gm, e_star, r_eff, jkr_contact_radius(gm, e_star, r_eff, delta));
            worst_curve = std::max(worst_curve, std::fabs(f_n - expected) / 2.356194e-4);
            if (delta < 0.0 && !separating) on_approach_attracted = true;
        }
        if (f_n < f_min) f_min = f_n, delta_at_min = delta;
        if (!separating && delta >= 1e-6) {
            separating = true;
            s.particles.velocity[b].x = v;
        }
        if (separating) {
            if (f_n != 0.0)
                last_nonzero = delta;
            else if (first_zero == 1.0)
                first_zero = delta;
            if (delta < -1.2e-6) break;
        }
    }
    std::printf(
        "jkr kinematic: F_min %.7e N at delta %.7e (expected %.7e at %.7e); force ends between "
        "delta %.7e and %.7e (delta_c %.7e); curve error %.2e of F_min\n",
        f_min, delta_at_min, -3 * kPi * gm * r_eff, -4.332493e-7, last_nonzero, first_zero, delta_c,
        worst_curve);
    EXPECT_TRUE(on_approach_attracted);  // the same curve on approach (6.7)
    EXPECT_NEAR(f_min, -3 * kPi * gm * r_eff, 0.01 * 3 * kPi * gm * r_eff);  // 8.8: 1 %
    expect_rel(-3 * kPi * gm * r_eff, -2.356194e-4);
    EXPECT_GT(last_nonzero, delta_c);
    EXPECT_LE(first_zero, delta_c);
    EXPECT_LT(last_nonzero - first_zero, 2.0 * v * dt);  // within a step of delta_c
    EXPECT_LT(worst_curve, 1e-9);
    // With gamma = 0 the curve equals Hertz (6.7): checked in CharacteristicValues_6_7.
}

// A heavy sphere held at a gap of half the pull-off separation from a plane
// or a two-triangle mesh: attracted with F_JKR(delta, R* = R), and the wall
// receives the opposite load.
TEST(Jkr, AttractionAcrossAGapForPlanesAndMeshes) {
    const double R = 1e-3, gm = 0.05;
    Material heavy = kJkrBeads;
    heavy.density = 1e15;
    for (int mesh = 0; mesh < 2; ++mesh) {
        System s =
            testing::make_system({heavy, testing::rigid_material()}, jkr_def(gm), 1e-7, 0.05 * R);
        if (mesh) {
            const std::vector<Vec3> v{
                {-0.01, -0.01, 0}, {0.01, -0.01, 0}, {0.01, 0.01, 0}, {-0.01, 0.01, 0}};
            const std::vector<std::array<std::uint32_t, 3>> t{{0, 1, 2}, {0, 2, 3}};
            s.walls.push_back(
                Wall::triangle_mesh("floor",
                                    std::make_shared<const geometry::TriangleMesh>(
                                        geometry::TriangleMesh::from_triangles(v, t, 0.0)),
                                    Mat3::identity(), Vec3{}));
        } else {
            s.walls.push_back(Wall::plane("floor", Vec3{}, Vec3{0, 0, 1}));
        }
        s.walls.back().material = 1;
        const double e_star = s.table.get(0, 1).e_star;
        const double delta = 0.5 * jkr_cutoff_overlap(gm, e_star, R);
        s.add_sphere(Vec3{0.001, 0.002, R - delta}, Vec3{}, Vec3{}, R, 0);
        s.initialize();
        ASSERT_TRUE(s.step());
        const double expected = jkr_force(gm, e_star, R, jkr_contact_radius(gm, e_star, R, delta));
        std::printf("jkr %s gap %.4e: F_z %.9e expected %.9e, wall %.9e\n", mesh ? "mesh" : "plane",
                    -delta, s.particles.force[0].z, expected, s.walls[0].force.z);
        EXPECT_LT(expected, 0.0);
        expect_rel(s.particles.force[0].z, expected, 1e-9);  // F_z = F_n (> 0 pushes off the wall)
        expect_rel(s.walls[0].force.z, -expected, 1e-9);
        // Beyond the range: nothing.
        s.particles.position[0].z = R - 1.01 * jkr_cutoff_overlap(gm, e_star, R);
        ASSERT_TRUE(s.step());
        EXPECT_EQ(s.particles.force[0].z, 0.0);
    }
}

// ------------------------------------------------------------ Rocky adhesion (6.13)

// 6.13 worked check: the particle of 6.12 (R = 5 mm, rho = 2500, E = 1e8)
// resting on a steel boundary (E_b = 2e11), g = 9.81, K_nl = 9.995002e5 N/m.
const Material kRockyBeads{"beads", 2500.0, 1.0e8, 0.25};
const Material kSteel{"steel", 7800.0, 2.0e11, 0.3};

InteractionDef adhesion_def(RockyAdhesion model) {
    InteractionDef d;
    d.normal = NormalLaw::RockyHysteresis;
    d.restitution = 0.3;
    d.friction = 0.5;
    d.adhesion = model;
    d.adhesion_distance = 1e-6;
    if (model == RockyAdhesion::Constant) d.adhesion_force_fraction = 0.5;
    if (model == RockyAdhesion::Linear) d.adhesion_stiffness_ratio = 0.1;
    return d;
}

System resting_on_steel(RockyAdhesion model, double overlap, double dt) {
    System s = testing::make_system({kRockyBeads, kSteel}, adhesion_def(model), dt, 0.05 * 5e-3);
    s.gravity = {0, 0, -9.81};
    s.walls.push_back(Wall::plane("floor", Vec3{}, Vec3{0, 0, 1}));
    s.walls.back().material = 1;
    s.add_sphere(Vec3{0, 0, 5e-3 - overlap}, Vec3{}, Vec3{}, 5e-3, 0);
    return s;
}

TEST(RockyAdhesion, LinearForceBalance_6_13) {
    const double R = 5e-3, m = testing::sphere_mass(R, 2500.0), g = 9.81;
    const double k_nl = 1.0 / (1.0 / (1e8 * 2 * R) + 1.0 / (2e11 * 2 * R));
    expect_rel(k_nl, 9.995002e5);
    // On the loading branch: s = (m g / K_nl + k_a delta_adh) / (1 - k_a).
    const double s_eq = (m * g / k_nl + 0.1 * 1e-6) / (1.0 - 0.1);
    expect_rel(s_eq, 1.253863e-7);
    System s = resting_on_steel(RockyAdhesion::Linear, s_eq, 1e-6);
    const PairParams& p = s.table.get(0, 1);
    EXPECT_EQ(p.law, law_id(NormalLaw::RockyHysteresis, RollingLaw::None, false,
                            TangentialLaw::Mindlin, true));
    expect_rel(rocky_loading_stiffness(p, R, 0.0), k_nl, 1e-12);
    // Pure function at the loading-branch equilibrium.
    ContactGeometry geo{};
    geo.normal = {0, 0, -1};
    geo.overlap = s_eq;
    geo.r_eff = R;
    geo.m_eff = m;
    geo.mass_min = m;
    geo.lever_i = R;
    geo.rolling_radius_i = R;
    geo.size_i = geo.size_j = 2.0 * R;  // a wall: L_j = L_i
    Vec3 xi{}, rolling{};
    NormalState st;
    const ContactResult r = RockyAdhesionLaw::apply(p, geo, 0.0, {}, xi, st, rolling);
    const double elastic = RockyState<Width1>(st).previous_force;
    expect_rel(elastic, 0.1253236);                    // elastic force
    expect_rel(r.normal_force - elastic, -0.1124824);  // adhesive force
    expect_rel(r.normal_force, 1.284126e-2);           // net = m g
    // Integrated: placed at that overlap at rest, it stays (the force balance holds).
    s.initialize();
    for (int k = 0; k < 2000; ++k) ASSERT_TRUE(s.step());
    const double overlap = R - s.particles.position[0].z;
    std::printf("rocky linear adhesion: overlap %.9e (%.9e), elastic %.9e N\n", overlap, s_eq,
                wall_elastic_force(s));
    expect_rel(overlap, s_eq);
    expect_rel(wall_elastic_force(s), 0.1253236);
}

TEST(RockyAdhesion, ConstantForceBalance_6_13) {
    // f_a = 0.5: elastic force at rest m g (1 + f_a) = 1.926189e-2 N, on any branch.
    const double R = 5e-3, m = testing::sphere_mass(R, 2500.0), g = 9.81;
    const double k_nl = 1.0 / (1.0 / (1e8 * 2 * R) + 1.0 / (2e11 * 2 * R));
    expect_rel(m * g * 1.5, 1.926189e-2);
    {
        // Placed at the loading-branch equilibrium s = m g (1 + f_a) / K_nl, it stays.
        System s = resting_on_steel(RockyAdhesion::Constant, 1.5 * m * g / k_nl, 1e-6);
        EXPECT_EQ(s.table.get(0, 1).law, law_id(NormalLaw::RockyHysteresis, RollingLaw::None, false,
                                                TangentialLaw::Mindlin, true));
        s.initialize();
        for (int k = 0; k < 2000; ++k) ASSERT_TRUE(s.step());
        expect_rel(wall_elastic_force(s), 1.926189e-2);
        expect_rel(R - s.particles.position[0].z, 1.5 * m * g / k_nl);
    }
    {
        // Released at a gap of 0.2 delta_adh: pulled in, it bounces
        // (hysteresis, e = 0.3) and ends oscillating elastically on the
        // unloading line (Rocky's law has no dashpot) about the same
        // balance: the mean elastic force over the last 50 periods
        // 2 pi sqrt(m / K_nu) of that oscillation.
        const double dt = 2e-7;
        System s = resting_on_steel(RockyAdhesion::Constant, -2e-7, dt);
        s.initialize();
        double sum = 0.0;
        const int window =
            static_cast<int>(std::lround(50 * 2 * kPi * std::sqrt(m * 0.09 / k_nl) / dt));
        const int steps = 40000 + window;
        for (int k = 0; k < steps; ++k) {
            ASSERT_TRUE(s.step());
            if (k >= steps - window) sum += wall_elastic_force(s);
        }
        std::printf("rocky constant adhesion after a drop: mean elastic %.9e N (expected %.9e)\n",
                    sum / window, 1.5 * m * g);
        EXPECT_NEAR(sum / window, 1.926189e-2, 2e-3 * 1.926189e-2);
    }
}

TEST(RockyAdhesion, ActsWithinTheAdhesiveDistanceOnly) {
    // Linear model across a gap: F_a = -k_a K_nl (s + delta_adh), s < 0, for
    // s > -delta_adh; nothing beyond. Two heavy spheres (pair kernel) and a
    // sphere over a plane (wall kernel).
    const double R = 5e-3;
    Material heavy = kRockyBeads;
    heavy.density = 1e15;
    for (double gap : {0.5e-6, 1.5e-6}) {
        System s = testing::make_system({heavy, kSteel}, adhesion_def(RockyAdhesion::Linear), 1e-7,
                                        0.05 * R);
        s.add_sphere(Vec3{0, 0, 0}, Vec3{}, Vec3{}, R, 0);
        s.add_sphere(Vec3{2 * R + gap, 0, 0}, Vec3{}, Vec3{}, R, 0);
        s.walls.push_back(Wall::plane("floor", Vec3{0, 0, -0.02}, Vec3{0, 0, 1}));
        s.walls.back().material = 1;
        s.add_sphere(Vec3{0, 0, -0.02 + R + gap}, Vec3{}, Vec3{}, R, 0);
        s.initialize();
        ASSERT_TRUE(s.step());
        const double k_pair = rocky_loading_stiffness(s.table.get(0, 0), R, R);
        const double k_wall = rocky_loading_stiffness(s.table.get(0, 1), R, 0.0);
        const double f_pair = -s.particles.force[index_of(s, 0)].x;  // F_n
        const double f_wall = s.particles.force[index_of(s, 2)].z;
        std::printf("rocky adhesion gap %.1e: pair %.9e wall %.9e\n", gap, f_pair, f_wall);
        if (gap < 1e-6) {
            expect_rel(f_pair, -0.1 * k_pair * (1e-6 - gap), 1e-9);
            expect_rel(f_wall, -0.1 * k_wall * (1e-6 - gap), 1e-9);
            expect_rel(s.walls[0].force.z, -f_wall, 1e-9);
        } else {
            EXPECT_EQ(f_pair, 0.0);
            EXPECT_EQ(f_wall, 0.0);
        }
    }
}

}  // namespace
}  // namespace grist

// The energy audit (engine/energy_audit.hpp) against closed forms:
// - elastic Hertz drop (force-laws.md 8.2 style, e = 1, mu = 0): no
//   dissipation at all, residual = the integration error, which shrinks as
//   dt^2 (velocity Verlet is second order);
// - Hertz-Mindlin damping (8.3, e = 0.5, unclipped): damping dissipation =
//   (1 - e^2) m v^2 / 2;
// - hysteretic laws (8.7 Walton-Braun, 8.14 Rocky, e = sqrt(K1/K2)): plastic
//   loss = (1 - e^2) m v^2 / 2;
// - sliding to rolling on a fixed plane (rigid-sphere Coulomb impulse, the
//   case of 8.5/8.12): friction = m v0^2 / 2 - (m + I/R^2) v_f^2 / 2 with
//   v_f = 5/7 v0, i.e. m v0^2 / 7;
// - conveyor (8.12, V = 2 m/s): the belt's work 2 m V^2 / 7 and the friction
//   loss m V^2 / 7; a translating plane hitting a resting sphere (e = 1): the
//   wall's work 2 m U^2 (the sphere leaves at 2U);
// - audit on vs off: the mechanical state bitwise identical; 1 vs 2
//   threads: state and energy terms bitwise identical.
// Tolerances are stated at each test with their reason.
#include <gtest/gtest.h>
#include <omp.h>

#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "contact_laws.hpp"
#include "rng.hpp"
#include "test_support.hpp"
#include "timestep.hpp"

namespace grist {
namespace {

constexpr double kR = 0.005, kRho = 2500.0, kG = 9.81;
const Material kBeads{"beads", kRho, 1.0e8, 0.25};

double sphere_mass() {
    return testing::sphere_mass(kR, kRho);
}

// The square [-0.1, 0.1]^2 at z = 0 as 2 n^2 triangles, normals +z.
Wall mesh_floor(int n) {
    return Wall::triangle_mesh("floor", testing::tiled_square(0.1, n), Mat3::identity(), Vec3{});
}

// One sphere of kBeads above the floor z = 0 (rigid; the plane unless
// `floor` is given), audit on.
System sphere_on_plane(const InteractionDef& def, const Vec3& x0, const Vec3& v0, double dt,
                       bool gravity, const Wall* floor = nullptr) {
    System s = testing::make_system({kBeads, testing::rigid_material()}, def, dt, 0.2 * kR);
    if (gravity) s.gravity = {0, 0, -kG};
    s.walls.push_back(floor ? *floor : Wall::plane("floor", Vec3{0, 0, 0}, Vec3{0, 0, 1}));
    s.walls.back().material = 1;
    s.add_sphere(x0, v0, Vec3{}, kR, 0);
    s.energy_audit = true;
    return s;
}

double hertz_time(const System& s, double speed) {
    return hertz_contact_time(s.particles.mass[0], kR, s.table.get(0, 1).e_star, speed);
}

// A normal impact at `speed` on the plane without gravity, `steps` per
// Hertz contact time, run until well after the rebound; returns the system
// and the largest |residual| seen.
struct Impact {
    System s;
    double max_residual = 0.0;
};
Impact normal_impact(const InteractionDef& def, double speed, double steps, bool gravity = false) {
    System probe = sphere_on_plane(def, {0, 0, kR + 1e-5}, {0, 0, -speed}, 1.0, gravity);
    const double tc = hertz_time(probe, speed);
    Impact out{sphere_on_plane(def, {0, 0, kR + 1e-5}, {0, 0, -speed}, tc / steps, gravity)};
    System& s = out.s;
    s.initialize();
    // Until the contact is over (plus a few steps): the hysteretic laws'
    // contacts last longer than the Hertz time.
    bool touched = false;
    int after = 0;
    for (int k = 0; k < 100 * static_cast<int>(steps) && after < 10; ++k) {
        EXPECT_TRUE(s.step());
        out.max_residual = std::max(out.max_residual, std::fabs(s.energy().residual()));
        const bool touching = s.active_wall_contacts() > 0;
        touched |= touching;
        after += touched && !touching;
    }
    EXPECT_TRUE(touched);
    EXPECT_EQ(s.active_wall_contacts(), 0u);  // the contact is over
    EXPECT_GT(s.particles.velocity[0].z, 0.0);
    return out;
}

// force-laws.md 8.2 style elastic drop with gravity: e = 1 (no dashpot), mu = 0.
TEST(EnergyAudit, ElasticHertzDropDissipatesNothing) {
    InteractionDef def;
    def.restitution = 1.0;
    def.friction = 0.0;
    const double v = 1.0;
    const Impact r = normal_impact(def, v, 200.0, /*gravity=*/true);
    const EnergyAudit& a = r.s.energy();
    const double ke = 0.5 * sphere_mass() * v * v;
    std::printf(
        "elastic drop: damping %.3e friction %.3e residual %.3e max %.3e (KE %.4e) gravity %.4e\n",
        a.damping, a.friction, a.residual(), r.max_residual, ke, a.gravity_work);
    // No dissipating term exists in this contact: exactly zero.
    EXPECT_EQ(a.dissipated(), 0.0);
    EXPECT_NE(a.gravity_work, 0.0);  // gravity acted (the sphere ends above its start: negative)
    // Residual: velocity Verlet's energy error at 200 steps per contact is
    // of order (pi/200)^2 ~ 2.5e-4 of the contact energy during the contact
    // (measured ~1e-5); bound it by 1e-3 of the impact energy.
    EXPECT_LT(r.max_residual, 1e-3 * ke);
    EXPECT_LT(std::fabs(a.relative_residual()), 1e-3);
}

// The residual of the elastic impact is the integration error: second order
// in dt for velocity Verlet. Measured: the largest |residual| over the run at
// 50, 100 and 200 steps per contact; each halving must divide it by > 3
// (second order gives 4, first order 2).
TEST(EnergyAudit, ResidualShrinksAsDtSquared) {
    InteractionDef def;
    def.restitution = 1.0;
    def.friction = 0.0;
    double prev = 0.0;
    for (double steps : {50.0, 100.0, 200.0}) {
        const double res = normal_impact(def, 1.0, steps).max_residual;
        std::printf("steps per contact %.0f: max |residual| %.4e\n", steps, res);
        if (prev > 0.0) {
            EXPECT_GT(prev / res, 3.0);
        }
        prev = res;
    }
}

// force-laws.md 8.3: Hertz-Mindlin damping, e = 0.5 recovered (unclipped).
TEST(EnergyAudit, DampedImpactDampingEqualsKineticLoss) {
    InteractionDef def;
    def.restitution = 0.5;
    def.friction = 0.0;
    const double v = 1.0;
    const Impact r = normal_impact(def, v, 1000.0);
    const EnergyAudit& a = r.s.energy();
    const double m = sphere_mass();
    const double expected = (1.0 - 0.25) * 0.5 * m * v * v;
    const double lost = -a.delta_kinetic();
    std::printf("damped impact: damping %.6e expected %.6e kinetic lost %.6e residual %.3e\n",
                a.damping, expected, lost, a.residual());
    // 8.3 recovers e within 0.2 %, so (1 - e^2) within 0.2 % x 2 e^2/(1 - e^2)
    // ~ 0.14 %; allow 0.5 %.
    EXPECT_NEAR(a.damping, expected, 5e-3 * expected);
    // Against the loss actually integrated: the residual, bounded by 0.2 %.
    EXPECT_NEAR(a.damping, lost, 2e-3 * lost);
    EXPECT_EQ(a.friction, 0.0);
    EXPECT_EQ(a.plastic, 0.0);
}

// force-laws.md 8.7 (Walton-Braun, b_n = 0) and 8.14 (Rocky, lambda = 0):
// e = sqrt(K1/K2) = 0.5 exactly, no dashpot: the plastic loss is
// (1 - e^2) m v^2 / 2. 8.7's restitution tolerance 1e-4 gives 1e-4 x 2e^2/(1-e^2)
// ~ 7e-5 on the loss; allow 1e-3 (the plastic term also carries the
// integration error of these laws, docs/architecture.md).
TEST(EnergyAudit, HystereticImpactPlasticLoss) {
    for (NormalLaw law : {NormalLaw::HystereticSpring, NormalLaw::RockyHysteresis}) {
        InteractionDef def;
        def.normal = law;
        def.restitution = 0.5;
        def.friction = 0.0;
        def.yield_strength = 2.0e5;
        const double v = 1.0;
        const Impact r = normal_impact(def, v, 1000.0);
        const EnergyAudit& a = r.s.energy();
        const double expected = (1.0 - 0.25) * 0.5 * sphere_mass() * v * v;
        std::printf(
            "law %d: plastic %.6e expected %.6e kinetic lost %.6e damping %.3e residual %.3e\n",
            static_cast<int>(law), a.plastic, expected, -a.delta_kinetic(), a.damping,
            a.residual());
        EXPECT_NEAR(a.plastic, expected, 1e-3 * expected);
        EXPECT_EQ(a.damping, 0.0);
        EXPECT_NEAR(a.stored, 0.0, 1e-12 * expected);  // separated: nothing stored
        EXPECT_LT(std::fabs(a.residual()), 1e-4 * expected);
    }
}

// A sphere resting on a fixed plane (at its Hertz equilibrium overlap)
// launched at v0 without spin, mu = 0.3: it slides until v = 5/7 v0, then
// rolls. Friction dissipation (rigid sphere, Coulomb impulse) =
// m v0^2 / 2 - (m + I/R^2) v_f^2 / 2 = m v0^2 / 7. e = 1 (no dashpot), so the
// limit caps the spring alone (see ConveyorWorkAndFriction for the dashpot
// inside the limit). Tolerance 1 % (8.12's, the same physics); the residual
// within 0.1 % of the loss.
TEST(EnergyAudit, SlidingToRollingFrictionLoss) {
    InteractionDef def;
    def.restitution = 1.0;
    def.friction = 0.3;
    const double v0 = 1.0;
    const double m = sphere_mass();
    const double e_star =
        InteractionTable({kBeads, testing::rigid_material()}, std::vector<InteractionDef>(4, def))
            .get(0, 1)
            .e_star;
    const double overlap = std::pow(3.0 * m * kG / (4.0 * e_star * std::sqrt(kR)), 2.0 / 3.0);
    System s = sphere_on_plane(def, {0, 0, kR - overlap}, {v0, 0, 0}, 5e-6, true);
    s.initialize();
    const double t_roll = 2.0 * v0 / (7.0 * 0.3 * kG);
    while (s.time < 1.5 * t_roll) ASSERT_TRUE(s.step());
    const EnergyAudit& a = s.energy();
    const double expected = m * v0 * v0 / 7.0;
    std::printf(
        "sliding to rolling: friction %.6e damping %.3e expected %.6e v %.6f (5/7 v0 %.6f) "
        "residual %.3e\n",
        a.friction, a.damping, expected, s.particles.velocity[0].x, 5.0 / 7.0 * v0, a.residual());
    EXPECT_NEAR(a.friction, expected, 0.01 * expected);
    EXPECT_EQ(a.damping, 0.0);
    EXPECT_LT(std::fabs(a.residual()), 1e-3 * expected);
}

// force-laws.md 8.12: sphere at rest on a belt moving at V = 2 m/s, mu = 0.5:
// it ends at 2V/7 with spin 5V/(7R), kinetic energy m V^2 / 7; the belt
// pushes with mu m g over the distance V t, t = 2V/(7 mu g): work 2 m V^2 / 7,
// and friction loses the other m V^2 / 7. Tolerance 1 % (8.12's).
// e = 1: pure Coulomb. e = 0.5: the dashpot sits inside the Coulomb limit
// (6.1.4) and at the limit the spring is only shortened (ContactLaw::apply),
// so it holds no energy the particle never put in and friction is the same
// m V^2 / 7 (1 %); friction + damping = m V^2 / 7 - delta_stored (1 %) in
// both. (The former reset -(F_t + c_t v_t)/k_t preloaded the spring at the
// first force pass with more than 0.1 m V^2 / 7, which this test asserted;
// that energy came from nowhere and was the cap defect of
// tests/test_friction_cap.cpp.)
// `floor`: a mesh belt instead of the plane (the mesh slots' audit).
void expect_conveyor(double restitution, const Wall* floor = nullptr) {
    InteractionDef def;
    def.restitution = restitution;
    def.friction = 0.5;
    const double belt = 2.0, m = sphere_mass();
    const double e_star =
        InteractionTable({kBeads, testing::rigid_material()}, std::vector<InteractionDef>(4, def))
            .get(0, 1)
            .e_star;
    const double overlap = std::pow(3.0 * m * kG / (4.0 * e_star * std::sqrt(kR)), 2.0 / 3.0);
    System s = sphere_on_plane(def, {0, 0.0011, kR - overlap}, {}, 5e-6, true, floor);
    s.walls[0].set_conveyor_velocity(Vec3{belt, 0, 0});
    s.initialize();
    EXPECT_EQ(s.mesh_contacts().size(), floor ? 1u : 0u);  // the mesh path when asked for
    const double t_end = 2.0 * belt / (7.0 * 0.5 * kG);
    while (s.time < 1.3 * t_end) ASSERT_TRUE(s.step());
    const EnergyAudit& a = s.energy();
    std::printf(
        "conveyor e=%.1f: wall work %.6e (2mV^2/7 %.6e) friction %.6e damping %.3e dstored %.3e "
        "(mV^2/7 %.6e) "
        "residual %.3e\n",
        restitution, a.wall_work, 2.0 * m * belt * belt / 7.0, a.friction, a.damping,
        a.delta_stored(), m * belt * belt / 7.0, a.residual());
    EXPECT_NEAR(a.wall_work, 2.0 * m * belt * belt / 7.0, 0.01 * 2.0 * m * belt * belt / 7.0);
    EXPECT_NEAR(a.friction + a.damping + a.delta_stored(), m * belt * belt / 7.0,
                0.01 * m * belt * belt / 7.0);
    EXPECT_NEAR(a.friction, m * belt * belt / 7.0, 0.01 * m * belt * belt / 7.0);
    EXPECT_LT(std::fabs(a.residual()), 1e-3 * m * belt * belt / 7.0);
}

TEST(EnergyAudit, ConveyorWorkAndFriction) {
    expect_conveyor(1.0);
    expect_conveyor(0.5);
}

TEST(EnergyAudit, ConveyorOnMeshBeltWorkAndFriction) {
    const Wall belt = mesh_floor(7);
    expect_conveyor(1.0, &belt);
    expect_conveyor(0.5, &belt);
}

// A plane translating at U = 0.5 m/s along its normal hits a resting sphere
// (e = 1, mu = 0, no gravity): in the plane's frame the sphere bounces back
// at U, so it leaves at 2U and the wall did 2 m U^2 of work. Tolerance 1e-3
// (8.1's 1e-4 restitution gives 2e-4 on the energy; the residual bound is
// the elastic drop's).
TEST(EnergyAudit, TranslatingWallDoesTheWork) {
    InteractionDef def;
    def.restitution = 1.0;
    def.friction = 0.0;
    const double u = 0.5, m = sphere_mass();
    System probe = sphere_on_plane(def, {0, 0, kR + 1e-5}, {}, 1.0, false);
    const double tc = hertz_time(probe, u);
    System s = sphere_on_plane(def, {0, 0, kR + 1e-5}, {}, tc / 500.0, false);
    s.walls[0].motion.velocity = {0, 0, u};
    s.initialize();
    while (s.time < 4.0 * tc + 2e-5 / u) ASSERT_TRUE(s.step());
    const EnergyAudit& a = s.energy();
    std::printf("translating wall: work %.6e (2 m U^2 %.6e) kinetic %.6e v %.6f residual %.3e\n",
                a.wall_work, 2.0 * m * u * u, a.kinetic, s.particles.velocity[0].z, a.residual());
    EXPECT_EQ(s.active_wall_contacts(), 0u);
    EXPECT_NEAR(a.wall_work, 2.0 * m * u * u, 1e-3 * 2.0 * m * u * u);
    EXPECT_NEAR(a.wall_work, a.delta_kinetic(), 1e-3 * 2.0 * m * u * u);
}

// A falling heap in a box with three materials, so that the pair and wall
// lists hold Hertz-Mindlin + CDT, Walton-Braun and Rocky sliding batches
// (friction, rolling, damping and plastic terms all non-zero). Returns the
// state by id plus, with the audit, its terms.
std::vector<double> heap_state(int threads, bool audit) {
    omp_set_num_threads(threads);
    const Material soft{"soft", kRho, 1.0e8, 0.25};
    std::vector<Material> mats{kBeads, soft, testing::rigid_material()};
    InteractionDef hm;
    hm.restitution = 0.4;
    hm.friction = 0.5;
    hm.rolling_friction = 0.05;
    InteractionDef hyst = hm;
    hyst.normal = NormalLaw::HystereticSpring;
    hyst.rolling_friction = 0.0;
    hyst.yield_strength = 2.0e5;
    InteractionDef rocky = hm;
    rocky.normal = NormalLaw::RockyHysteresis;
    rocky.tangential = TangentialLaw::RockySliding;
    rocky.dynamic_friction = 0.3;
    std::vector<InteractionDef> defs(9, hm);
    defs[0 * 3 + 1] = defs[1 * 3 + 0] = hyst;
    defs[1 * 3 + 1] = defs[1 * 3 + 2] = defs[2 * 3 + 1] = rocky;
    System s;
    s.materials = mats;
    s.table = InteractionTable(s.materials, defs);
    s.gravity = {0, 0, -kG};
    s.dt = 2e-6;
    s.neighbor.skin = 2e-4;
    s.neighbor.sort_every = 1;
    s.min_parallel_particles = 0;
    s.adaptive_threads = false;  // the team on every step
    s.energy_audit = audit;
    s.walls.push_back(Wall::box("box", Vec3{0, 0, 0}, Vec3{0.02, 0.02, 0.04}));
    s.walls.back().material = 2;
    // A lattice of spacing 1.8 mm with jitter, radii below 0.8 mm: no
    // initial overlap.
    Rng rng(5);
    for (int k = 0; k < 600; ++k) {
        const int ix = k % 9, iy = (k / 9) % 9, iz = k / 81;
        s.add_sphere(Vec3{0.0028 + 0.0018 * ix + rng.uniform(-1e-4, 1e-4),
                          0.0028 + 0.0018 * iy + rng.uniform(-1e-4, 1e-4), 0.002 + 0.0018 * iz},
                     Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)}, Vec3{},
                     rng.uniform(4e-4, 8e-4), static_cast<std::uint16_t>(k % 2));
    }
    s.initialize();
    for (int k = 0; k < 1500; ++k) EXPECT_TRUE(s.step());
    std::vector<double> state;
    std::vector<std::size_t> by_id(s.particles.size());
    for (std::size_t p = 0; p < s.particles.size(); ++p) by_id[s.particles.id[p]] = p;
    for (std::size_t q : by_id)
        for (const Vec3* v :
             {&s.particles.position[q], &s.particles.velocity[q], &s.particles.angular_velocity[q]})
            state.insert(state.end(), {v->x, v->y, v->z});
    state.insert(state.end(), {s.walls[0].force.x, s.walls[0].force.z, s.walls[0].torque.y});
    if (audit) {
        const EnergyAudit& a = s.energy();
        std::printf(
            "heap (%d threads): gravity %.4e damping %.4e friction %.4e plastic %.4e rolling %.4e "
            "stored %.4e dKE %.4e residual %.3e (relative %.3e)\n",
            threads, a.gravity_work, a.damping, a.friction, a.plastic, a.rolling, a.stored,
            a.delta_kinetic(), a.residual(), a.relative_residual());
        EXPECT_GT(a.damping, 0.0);
        EXPECT_GT(a.friction, 0.0);
        EXPECT_GT(a.plastic, 0.0);
        EXPECT_GT(a.rolling, 0.0);
        // Many overlapping impacts at ~dt = t_c/100: the residual is the
        // integration error, a few percent at most (measured 9e-3 at about
        // 25 steps per contact time).
        EXPECT_LT(std::fabs(a.relative_residual()), 0.02);
        state.insert(state.end(), {a.gravity_work, a.wall_work, a.damping, a.friction, a.plastic,
                                   a.rolling, a.stored, a.kinetic, a.residual()});
    }
    return state;
}

// The audit must not change a bit of the mechanics, and its own sums are
// thread-count independent (docs/architecture.md, Determinism).
TEST(EnergyAudit, OffAndOnSameMechanicsOneAndTwoThreadsBitwise) {
    const std::vector<double> off = heap_state(1, false);
    const std::vector<double> on1 = heap_state(1, true);
    const std::vector<double> on2 = heap_state(2, true);
    omp_set_num_threads(omp_get_num_procs());
    ASSERT_EQ(on1.size(), on2.size());
    ASSERT_GT(on1.size(), off.size());
    EXPECT_EQ(std::memcmp(off.data(), on1.data(), off.size() * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(on1.data(), on2.data(), on1.size() * sizeof(double)), 0);
}

// Every other law family through the same heap (one material, a box):
// linear spring, JKR, linear cohesion, Rocky adhesion, EPSD and RVD rolling.
// The audit changes no bit of the state, and the balance closes: relative
// residual below 2 % (the integration error; the mixed heap above measures
// 1.2 %). dt = 2 us is about 25 steps per Hertz contact; Rocky's linear
// unloading stiffness K_nl / e^2 (6.12, with L = 2R) is far stiffer at
// this size, about 5 steps per period at 2 us (the audit shows a 5.6 %
// residual there), so the Rocky cases run at 0.2 us.
struct LawHeap {
    std::vector<double> state;
    EnergyAudit audit;
};
LawHeap law_heap(const InteractionDef& def, bool audit, double dt) {
    System s = testing::make_system({kBeads, testing::rigid_material()}, def, dt, 2e-4);
    s.gravity = {0, 0, -kG};
    s.energy_audit = audit;
    s.walls.push_back(Wall::box("box", Vec3{0, 0, 0}, Vec3{0.012, 0.012, 0.03}));
    s.walls.back().material = 1;
    Rng rng(9);
    for (int k = 0; k < 150; ++k) {
        const int ix = k % 5, iy = (k / 5) % 5, iz = k / 25;
        s.add_sphere(Vec3{0.0024 + 0.0018 * ix, 0.0024 + 0.0018 * iy, 0.002 + 0.0018 * iz},
                     Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)}, Vec3{},
                     rng.uniform(4e-4, 8e-4), 0);
    }
    s.initialize();
    for (int k = 0; k < 1500; ++k) EXPECT_TRUE(s.step());
    LawHeap out;
    for (std::size_t p = 0; p < s.particles.size(); ++p)
        for (const Vec3* v :
             {&s.particles.position[p], &s.particles.velocity[p], &s.particles.angular_velocity[p]})
            out.state.insert(out.state.end(), {v->x, v->y, v->z});
    out.audit = s.energy();
    return out;
}

TEST(EnergyAudit, EveryLawFamilyBalancesAndChangesNoBit) {
    InteractionDef base;
    base.restitution = 0.4;
    base.friction = 0.5;
    struct Case {
        const char* name;
        InteractionDef def;
        double dt = 2e-6;
    };
    std::vector<Case> cases;
    InteractionDef d = base;
    d.normal = NormalLaw::LinearSpring;
    cases.push_back({"linear", d, 2e-6});
    d = base;
    d.normal = NormalLaw::Jkr;
    d.surface_energy = 0.05;
    cases.push_back({"jkr", d, 2e-6});
    d = base;
    d.cohesion_energy_density = 2e4;
    cases.push_back({"cohesion", d, 2e-6});
    d = base;
    d.normal = NormalLaw::RockyHysteresis;
    cases.push_back({"rocky", d, 2e-7});
    d.adhesion = RockyAdhesion::Constant;
    d.adhesion_distance = 2e-6;
    d.adhesion_force_fraction = 0.5;
    cases.push_back({"rocky constant adhesion", d, 2e-7});
    d = base;
    d.normal = NormalLaw::RockyHysteresis;
    d.adhesion = RockyAdhesion::Linear;
    d.adhesion_distance = 2e-6;
    d.adhesion_stiffness_ratio = 0.1;
    cases.push_back({"rocky adhesion", d, 2e-7});
    d = base;
    d.rolling_friction = 0.1;
    d.rolling = RollingLaw::Epsd;
    cases.push_back({"epsd", d, 2e-6});
    d.rolling = RollingLaw::Rvd;
    cases.push_back({"rvd", d, 2e-6});
    for (const auto& [name, def, dt] : cases) {
        const LawHeap off = law_heap(def, false, dt);
        const LawHeap on = law_heap(def, true, dt);
        ASSERT_EQ(off.state.size(), on.state.size());
        EXPECT_EQ(std::memcmp(off.state.data(), on.state.data(), off.state.size() * sizeof(double)),
                  0)
            << name;
        const EnergyAudit& a = on.audit;
        std::printf(
            "%s: gravity %.4e wall %.4e dKE %.4e dstored %.4e damping %.4e friction %.4e plastic "
            "%.4e "
            "rolling %.4e spring %.4e residual %.3e (relative %.3e)\n",
            name, a.gravity_work, a.wall_work, a.delta_kinetic(), a.delta_stored(), a.damping,
            a.friction, a.plastic, a.rolling, a.spring_loss, a.residual(), a.relative_residual());
        EXPECT_GT(a.dissipated(), 0.0) << name;
        EXPECT_LT(std::fabs(a.relative_residual()), 0.02) << name;
    }
}

// Pure functions: the JKR potential is the integral of the JKR force
// (force-laws.md 6.7), checked by finite differences dU/ddelta = F at
// 1e-6 relative, zero at the cutoff, and Hertz's 8/15 E* sqrt(R*) delta^(5/2)
// for gamma = 0 (1e-12).
TEST(EnergyAudit, JkrPotentialIsTheForceIntegral) {
    const double gamma = 0.05, e_star = 1e8, r_eff = 0.0025;
    const double d_c = jkr_cutoff_overlap(gamma, e_star, r_eff);
    // Zero at the cutoff, within 1e-6 of the energy at delta = 1e-5: the
    // contact radius's Newton stops at a step of 1e-9 sqrt(a) (contact_laws.hpp).
    EXPECT_NEAR(jkr_stored_energy(gamma, e_star, r_eff, d_c), 0.0,
                1e-6 * std::fabs(jkr_stored_energy(gamma, e_star, r_eff, 1e-5)));
    for (double delta : {0.5 * d_c, 1e-7, 2e-6, 1e-5}) {
        const double h = 1e-4 * std::fabs(delta);
        const double du = (jkr_stored_energy(gamma, e_star, r_eff, delta + h) -
                           jkr_stored_energy(gamma, e_star, r_eff, delta - h)) /
                          (2.0 * h);
        const double f =
            jkr_force(gamma, e_star, r_eff, jkr_contact_radius(gamma, e_star, r_eff, delta));
        EXPECT_NEAR(du, f, 1e-6 * std::fabs(f)) << delta;
    }
    const double delta = 1e-5;
    EXPECT_NEAR(jkr_stored_energy(0.0, e_star, r_eff, delta),
                8.0 / 15.0 * e_star * std::sqrt(r_eff) * std::pow(delta, 2.5),
                1e-12 * 8.0 / 15.0 * e_star * std::sqrt(r_eff) * std::pow(delta, 2.5));
}

// force-laws.md 6.5: a bond's stored energy is the sum of force^2/(2k) of its
// four springs; a bond pulled until it breaks hands that energy to
// bond_breakage. Two touching spheres held at fixed velocities (zero inverse
// mass, as test_bonds.cpp) separating at 0.02 m/s: f_n grows by S_n A 0.02 dt
// a step and the bond breaks at the first step with -f_n/A >= sigma_max, so
// the energy handed over is f^2 / (2 S_n A) with f within one increment above
// sigma_max A (the tolerance: 2 increments / f, relative).
TEST(EnergyAudit, BrokenBondEnergy) {
    InteractionDef def;
    def.friction = 0.0;
    System s = testing::make_system({kBeads}, def, 1e-6, 1e-4);
    BondParams bp;
    bp.enabled = true;
    bp.contact_radius_ratio = 1.01;
    bp.normal_stiffness = 1e10;
    bp.shear_stiffness = 4e9;
    bp.normal_strength = 1e5;
    bp.shear_strength = 1e9;
    s.bonds.configure(1, {bp});
    s.add_sphere({0, 0, 0}, {-0.01, 0, 0}, {}, kR, 0);
    s.add_sphere({2 * kR, 0, 0}, {0.01, 0, 0}, {}, kR, 0);
    for (std::size_t p = 0; p < 2; ++p) s.particles.inv_mass[p] = s.particles.inv_inertia[p] = 0.0;
    s.energy_audit = true;
    s.initialize();
    double last_energy = 0.0;
    for (int k = 0; k < 100000 && s.bonds.broken_count() == 0; ++k) {
        if (!s.bonds.empty()) last_energy = s.bonds.stored_energy();
        ASSERT_TRUE(s.step());
    }
    ASSERT_EQ(s.bonds.broken_count(), 1u);
    // The break step's force is the last intact one plus one increment:
    // f_last = sqrt(2 S_n A E_last), f_break = f_last + S_n A 0.02 dt, below and
    // at/above the strength sigma_max A; the energy handed over is
    // f_break^2 / (2 S_n A) to 1e-9 (round-off of the square roots).
    const double k_n = bp.normal_stiffness * bond_area(kR);
    const double f_last = std::sqrt(2.0 * k_n * last_energy);
    const double f_break = f_last + k_n * 0.02 * s.dt;
    const double expected = 0.5 * f_break * f_break / k_n;
    std::printf(
        "bond: broken energy %.9e expected %.9e; f_last %.6f < strength force %.6f <= f_break "
        "%.6f\n",
        s.energy().bond_breakage, expected, f_last, bp.normal_strength * bond_area(kR), f_break);
    EXPECT_LT(f_last, bp.normal_strength * bond_area(kR) * (1.0 + 1e-9));
    EXPECT_GE(f_break, bp.normal_strength * bond_area(kR) * (1.0 - 1e-9));
    EXPECT_NEAR(s.energy().bond_breakage, expected, 1e-9 * expected);
}

}  // namespace
}  // namespace grist

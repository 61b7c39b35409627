// Tests of the bonded particle model (engine/bonds.hpp, force-laws.md 6.5)
// against the worked checks of force-laws.md 8.9: the tension break, the
// cantilever's tip deflection, the pure bending and twist break moments;
// plus bonds that follow their particles through a re-sort and a removal,
// the bitwise 1 vs 2 thread result, and the refusal of bad bond keys.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "build_system.hpp"
#include "rng.hpp"
#include "runner.hpp"
#include "scene_loader.hpp"
#include "system.hpp"
#include "test_support.hpp"

namespace grist {
namespace {

constexpr double kR = 1e-3;  // particle radius and R_B of 8.9, m
const Material kBeads{"beads", 2500.0, 1.0e7, 0.25};

// 6.5 worked check values: R_B = 1 mm, S_n = 5e11, S_t = 2e11, strengths 1e7 Pa.
BondParams check_bond() {
    BondParams b;
    b.enabled = true;
    b.radius_ratio = 1.0;
    b.contact_radius_ratio = 1.01;
    b.normal_stiffness = 5e11;
    b.shear_stiffness = 2e11;
    b.normal_strength = 1e7;
    b.shear_strength = 1e7;
    b.formation_time = 0.0;
    return b;
}

// Two spheres touching (|d| = 2 R, no Hertz overlap) along x, held by zero
// inverse mass and inertia so the velocities given here are kept exactly.
System held_pair(const Vec3& v_i, const Vec3& v_j, const Vec3& w_i, const Vec3& w_j, double dt) {
    System s = testing::make_system({kBeads}, InteractionDef{}, dt, 1e-4);
    s.bonds.configure(1, {check_bond()});
    s.add_sphere(Vec3{0, 0, 0}, v_i, w_i, kR, 0);
    s.add_sphere(Vec3{2 * kR, 0, 0}, v_j, w_j, kR, 0);
    for (std::size_t p = 0; p < 2; ++p) s.particles.inv_mass[p] = s.particles.inv_inertia[p] = 0.0;
    s.initialize();
    return s;
}

struct BreakRecord {
    double formed_at = -1.0;    // s, time the bond appeared
    double broken_at = -1.0;    // s, time it disappeared
    double last_fn = 0.0;       // f_n of the last intact step, N
    double last_twist = 0.0;    // m_n, N m
    double last_bending = 0.0;  // |M_t|, N m
};

BreakRecord run_until_break(System& s, int max_steps) {
    BreakRecord r;
    for (int k = 0; k < max_steps; ++k) {
        EXPECT_TRUE(s.step());
        if (r.formed_at < 0.0 && s.bonds.size() == 1) r.formed_at = s.time;
        if (r.formed_at >= 0.0 && s.bonds.empty()) {
            r.broken_at = s.time;
            break;
        }
        if (s.bonds.size() == 1) {
            r.last_fn = s.bonds.normal_force[0];
            r.last_twist = s.bonds.twist_moment[0];
            r.last_bending = norm(s.bonds.bending_moment[0]);
        }
    }
    return r;
}

// force-laws.md 6.5 / 8.9 tension: pulled apart at 0.01 m/s, the bond breaks
// at f_n = -sigma_max A = -31.41593 N after 2.0e-3 s (+- one step; dt is
// chosen so the break falls inside a step, 2857.14 steps). The reference
// numbers carry 7 digits: 1e-5 N of slack on the force.
TEST(Bonds, TensionBreaksAtSigmaMaxTimesArea) {
    const double dt = 0.7e-6;
    System s = held_pair(Vec3{-0.005, 0, 0}, Vec3{0.005, 0, 0}, Vec3{}, Vec3{}, dt);
    const BreakRecord r = run_until_break(s, 4000);
    ASSERT_GT(r.formed_at, 0.0);
    ASSERT_GT(r.broken_at, 0.0);
    EXPECT_NEAR(r.broken_at - r.formed_at, 2.0e-3, 1.0001 * dt);
    // The last intact force lies within one increment S_n A v dt below the break force.
    const double increment = 5e11 * bond_area(kR) * 0.01 * dt;
    EXPECT_LT(-r.last_fn, 31.41593 + 1e-5);
    EXPECT_GT(-r.last_fn, 31.41593 - increment - 1e-5);
    EXPECT_NEAR(bond_area(kR), 3.141593e-6, 1e-12);
    EXPECT_NEAR(bond_polar_moment(kR), 1.570796e-12, 1e-18);
    EXPECT_EQ(s.bonds.broken_count(), 1u);
    EXPECT_EQ(s.bonds.formed_count(), 1u);
}

// 6.5 / 8.9 pure bending: opposite spins about y (no shear at the contact
// point) break the bond at |M_t| = sigma_max J / (2 R_B) = 7.853982e-3 N m,
// reached at t = M / (S_n (J/2) omega_rel) (+- one step; 2857.14 steps).
// 7-digit reference: 1e-9 N m of slack on the moment.
TEST(Bonds, PureBendingBreaksAtItsMoment) {
    const double dt = 1e-6, omega = 7.0;  // relative spin, rad/s
    System s = held_pair(Vec3{}, Vec3{}, Vec3{0, -0.5 * omega, 0}, Vec3{0, 0.5 * omega, 0}, dt);
    const BreakRecord r = run_until_break(s, 5000);
    ASSERT_GT(r.broken_at, 0.0);
    const double rate = 5e11 * 0.5 * bond_polar_moment(kR) * omega;  // N m/s
    EXPECT_NEAR(r.broken_at - r.formed_at, 7.853982e-3 / rate, 1.0001 * dt);
    EXPECT_LT(r.last_bending, 7.853982e-3 + 1e-9);
    EXPECT_GT(r.last_bending, 7.853982e-3 - rate * dt - 1e-9);
    EXPECT_EQ(r.last_twist, 0.0);
    EXPECT_EQ(r.last_fn, 0.0);
}

// 6.5 / 8.9 pure twist: opposite spins about n break the bond at
// |m_n| = tau_max J / R_B = 1.570796e-2 N m (+- one step; 7142.86 steps;
// 1e-8 N m of slack for the 7-digit reference).
TEST(Bonds, PureTwistBreaksAtItsMoment) {
    const double dt = 1e-6, omega = 7.0;
    System s = held_pair(Vec3{}, Vec3{}, Vec3{-0.5 * omega, 0, 0}, Vec3{0.5 * omega, 0, 0}, dt);
    const BreakRecord r = run_until_break(s, 9000);
    ASSERT_GT(r.broken_at, 0.0);
    const double rate = 2e11 * bond_polar_moment(kR) * omega;
    EXPECT_NEAR(r.broken_at - r.formed_at, 1.570796e-2 / rate, 1.0001 * dt);
    EXPECT_LT(std::fabs(r.last_twist), 1.570796e-2 + 1e-8);
    EXPECT_GT(std::fabs(r.last_twist), 1.570796e-2 - rate * dt - 1e-8);
    EXPECT_EQ(r.last_bending, 0.0);
}

// 6.5: the bond acts in addition to the pair's contact law. A bonded pair
// pushed together (Hertz overlap growing) receives Hertz-Mindlin plus the
// bond's compressive f_n = S_n A |v_n| t: the force on j of the bonded run
// minus that of an unbonded twin is f_n n, to rounding (1e-9 relative).
TEST(Bonds, ActInAdditionToTheContactLaw) {
    const double dt = 1e-6;
    System bonded = held_pair(Vec3{0.01, 0, 0}, Vec3{}, Vec3{}, Vec3{}, dt);
    System plain = testing::make_system({kBeads}, InteractionDef{}, dt, 1e-4);
    plain.add_sphere(Vec3{0, 0, 0}, Vec3{0.01, 0, 0}, Vec3{}, kR, 0);
    plain.add_sphere(Vec3{2 * kR, 0, 0}, Vec3{}, Vec3{}, kR, 0);
    for (std::size_t p = 0; p < 2; ++p)
        plain.particles.inv_mass[p] = plain.particles.inv_inertia[p] = 0.0;
    plain.initialize();
    for (int k = 0; k < 200; ++k) {
        ASSERT_TRUE(bonded.step());
        ASSERT_TRUE(plain.step());
    }
    ASSERT_EQ(bonded.bonds.size(), 1u);
    const double fn = bonded.bonds.normal_force[0];
    EXPECT_NEAR(fn, 5e11 * bond_area(kR) * 0.01 * 199 * dt,
                1e-9 * fn);  // 199 increments after formation
    const std::size_t j = bonded.particles.id[0] == 1 ? 0 : 1;
    const Vec3 plain_j = plain.particles.force[plain.particles.id[0] == 1 ? 0 : 1];
    EXPECT_GT(plain_j.x, 1e-4);  // Hertz-Mindlin pushes j away from i (+x)
    const Vec3 extra = bonded.particles.force[j] - plain_j;
    EXPECT_NEAR(extra.x, fn, 1e-9 * fn);
    EXPECT_EQ(extra.y, 0.0);
    EXPECT_EQ(extra.z, 0.0);
}

// 8.9 cantilever: n = 5 bonds, R = R_B = 1 mm, L = 2 mm, sphere 0 clamped,
// tip load P = 1e-3 N normal to the chain. Closed form (small deflection):
//   w = sum_k P (n L - x_k)^2 / (S_n J/2) + n P / (S_t A),  x_k = (k - 1/2) L
// = 4.281268e-7 m; tolerance 1 %. Dynamic relaxation: the bond law of the
// engine (BondStore::apply) with a damped leapfrog written here, so the tip
// load can be applied on its own.
TEST(Bonds, CantileverTipDeflection) {
    const int n = 5;
    const double L = 2 * kR, P_load = 1e-3;
    double closed = 0.0;
    for (int k = 1; k <= n; ++k) {
        const double arm = n * L - (k - 0.5) * L;
        closed += P_load * arm * arm / (5e11 * 0.5 * bond_polar_moment(kR));
    }
    closed += n * P_load / (2e11 * bond_area(kR));
    EXPECT_NEAR(closed, 4.281268e-7, 1e-12);  // the document's number

    ParticleStore P;
    for (int k = 0; k <= n; ++k)
        P.add_sphere(k, Vec3{k * L, 0, 0}, Vec3{}, Vec3{}, kR, 0, kBeads.density);
    BondStore bonds;
    BondParams b = check_bond();
    b.normal_strength = b.shear_strength = 1e12;  // never breaks here
    bonds.configure(1, {b});
    ASSERT_EQ(bonds.form_due(P, 0.0), static_cast<std::size_t>(n));
    // dt far below the bond periods (~1e-5 s); the damping rate
    // damping / dt = 2e4 1/s is about twice the slowest (bending) mode's
    // angular frequency, ~1e4 rad/s: near-critical, relaxed in 0.01 s.
    const double dt = 1e-7, damping = 2e-3;  // velocity kept per step: 1 - damping
    for (int step = 0; step < 100000; ++step) {
        for (int k = 0; k <= n; ++k) P.force[k] = P.torque[k] = Vec3{};
        P.force[n].z += P_load;
        bonds.apply(P, dt, false);
        for (int k = 1; k <= n; ++k) {  // sphere 0 stays clamped
            P.velocity[k] = (1.0 - damping) * (P.velocity[k] + (dt * P.inv_mass[k]) * P.force[k]);
            P.angular_velocity[k] =
                (1.0 - damping) * (P.angular_velocity[k] + (dt * P.inv_inertia[k]) * P.torque[k]);
            P.position[k] += dt * P.velocity[k];
        }
    }
    EXPECT_NEAR(P.position[n].z, closed, 0.01 * closed);
    EXPECT_LT(norm(P.velocity[n]), 1e-9);  // relaxed
}

// A bonded block of spheres on a plane under gravity, bonds weak enough that
// some break while it settles.
System bonded_block(int threads_state_seed, double strength) {
    InteractionDef def;
    def.restitution = 0.5;
    def.friction = 0.5;
    System s = testing::make_system({kBeads, testing::rigid_material()}, def, 1e-6, 2e-4);
    BondParams b = check_bond();
    b.normal_stiffness = 1e10;
    b.shear_stiffness = 4e9;
    b.contact_radius_ratio = 1.3;
    b.radius_ratio = 0.8;
    b.normal_strength = b.shear_strength = strength;
    b.formation_time = 2e-6;
    BondParams none;
    s.bonds.configure(2, {b, none, none, none});
    s.gravity = {0, 0, -9.81};
    s.min_parallel_particles = 0;  // thread even this small system
    s.adaptive_threads = false;    // the team on every step
    s.neighbor.sort_every = 1;
    s.walls.push_back(Wall::plane("floor", Vec3{0, 0, 0}, Vec3{0, 0, 1}));
    s.walls.back().material = 1;
    Rng rng(static_cast<std::uint64_t>(threads_state_seed));
    for (int x = 0; x < 8; ++x)
        for (int y = 0; y < 8; ++y)
            for (int z = 0; z < 6; ++z)
                s.add_sphere(Vec3{x * 2.2e-3 + rng.uniform(-1e-4, 1e-4),
                                  y * 2.2e-3 + rng.uniform(-1e-4, 1e-4), 1.05e-3 + z * 2.2e-3},
                             Vec3{0, 0, -2.0}, Vec3{}, kR * rng.uniform(0.9, 1.0), 0);
    s.initialize();
    return s;
}

// Bonds keep their state through a forced rebuild with re-sort of a
// shuffled store: the same bonds, the same stored values, indices that point
// at the right ids, and the same next step as an untouched twin (bond
// results depend only on the two particles). A particle removed at a
// rebuild breaks its bonds.
TEST(Bonds, SurviveRebuildWithResortAndBreakWithRemovedParticles) {
    System s = bonded_block(3, 1e9);
    System twin = bonded_block(3, 1e9);
    for (int k = 0; k < 50; ++k) {
        ASSERT_TRUE(s.step());
        ASSERT_TRUE(twin.step());
    }
    ASSERT_GT(s.bonds.size(), 500u);
    const BondStore before = s.bonds;
    std::vector<std::uint32_t> reversed(s.particles.size());
    for (std::size_t p = 0; p < reversed.size(); ++p)
        reversed[p] = static_cast<std::uint32_t>(reversed.size() - 1 - p);
    // Reversed behind the System's back (its contact lists go stale; the
    // rebuild renews them; the bond results checked below do not depend on
    // the contact springs carried over).
    s.particles.permute(reversed);
    std::size_t moved = 0;  // bonds whose stored indices no longer point at their ids
    for (std::size_t k = 0; k < s.bonds.size(); ++k)
        moved += s.particles.id[s.bonds.i[k]] != s.bonds.id_i[k];
    s.force_rebuild(true);
    ASSERT_EQ(s.bonds.size(), before.size());
    for (std::size_t k = 0; k < s.bonds.size(); ++k) {
        EXPECT_EQ(s.bonds.id_i[k], before.id_i[k]);
        EXPECT_EQ(s.bonds.id_j[k], before.id_j[k]);
        EXPECT_EQ(s.particles.id[s.bonds.i[k]], s.bonds.id_i[k]);
        EXPECT_EQ(s.particles.id[s.bonds.j[k]], s.bonds.id_j[k]);
        EXPECT_EQ(s.bonds.normal_force[k], before.normal_force[k]);
        EXPECT_EQ(std::memcmp(&s.bonds.shear_force[k], &before.shear_force[k], sizeof(Vec3)), 0);
        EXPECT_EQ(std::memcmp(&s.bonds.bending_moment[k], &before.bending_moment[k], sizeof(Vec3)),
                  0);
        EXPECT_EQ(s.bonds.twist_moment[k], before.twist_moment[k]);
    }
    EXPECT_GT(moved, s.bonds.size() / 2);  // the store really moved under them
    ASSERT_TRUE(s.step());
    ASSERT_TRUE(twin.step());
    ASSERT_EQ(s.bonds.size(), twin.bonds.size());
    for (std::size_t k = 0; k < s.bonds.size(); ++k) {
        EXPECT_EQ(s.bonds.id_i[k], twin.bonds.id_i[k]);
        EXPECT_EQ(s.bonds.normal_force[k], twin.bonds.normal_force[k]);
        EXPECT_EQ(std::memcmp(&s.bonds.shear_force[k], &twin.bonds.shear_force[k], sizeof(Vec3)),
                  0);
    }
    // Removing particle id 0 at a rebuild breaks exactly its bonds.
    std::size_t with_zero = 0;
    for (std::size_t k = 0; k < s.bonds.size(); ++k) with_zero += s.bonds.id_i[k] == 0;
    ASSERT_GT(with_zero, 0u);
    const std::size_t intact = s.bonds.size();
    const std::uint64_t broken = s.bonds.broken_count();
    for (std::size_t p = 0; p < s.particles.size(); ++p)
        if (s.particles.id[p] == 0) s.particles.position[p] = Vec3{1e301, 0, 0};
    s.force_rebuild(false);
    EXPECT_EQ(s.bonds.size(), intact - with_zero);
    EXPECT_EQ(s.bonds.broken_count(), broken + with_zero);
}

std::vector<double> block_state(int threads) {
    omp_set_num_threads(threads);
    System s = bonded_block(5, 3e4);
    for (int k = 0; k < 400; ++k) EXPECT_TRUE(s.step());
    EXPECT_GT(s.bonds.broken_count(), 0u);  // the break path runs too
    EXPECT_GT(s.bonds.size(), 0u);
    std::vector<double> state;
    std::vector<std::size_t> by_id(s.particles.size());
    for (std::size_t p = 0; p < s.particles.size(); ++p) by_id[s.particles.id[p]] = p;
    for (std::size_t q : by_id)
        for (const Vec3* v :
             {&s.particles.position[q], &s.particles.velocity[q], &s.particles.angular_velocity[q]})
            state.insert(state.end(), {v->x, v->y, v->z});
    for (std::size_t k = 0; k < s.bonds.size(); ++k)
        state.insert(state.end(), {s.bonds.normal_force[k], s.bonds.shear_force[k].x,
                                   s.bonds.bending_moment[k].y, s.bonds.twist_moment[k]});
    state.push_back(static_cast<double>(s.bonds.broken_count()));
    return state;
}

// docs/architecture.md determinism: bitwise the same on 1 and 2 threads.
TEST(Bonds, OneAndTwoThreadsBitwiseIdentical) {
    const std::vector<double> one = block_state(1);
    const std::vector<double> two = block_state(2);
    ASSERT_EQ(one.size(), two.size());
    EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(double)), 0);
    omp_set_num_threads(omp_get_num_procs());
}

// ------------------------------------------------------------ scene keys

const std::string kBondScene = R"(grist: 1
name: bonds
domain: {min: [-0.1, -0.1, -0.1], max: [0.1, 0.1, 0.1]}
time: {duration: 0.1}
materials:
  - {name: rock, density: 2500, youngs_modulus: 1.0e7, poisson_ratio: 0.25}
interactions:
  - materials: [rock, rock]
    bond:
      radius_ratio: 0.8
      contact_radius_ratio: 1.2
      normal_stiffness: 1.0e10
      shear_stiffness: 4.0e9
      normal_strength: 2.0e5
      shear_strength: 3.0e5
      formation_time: 0.01
particles:
  - name: grains
    material: rock
    radius: {distribution: constant, value: 1.0e-3}
    fill:
      region: {type: box, min: [-0.01, -0.01, -0.01], max: [0.01, 0.01, 0.01]}
      count: 10
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

std::string file_text(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

std::size_t count_of(const std::string& text, const std::string& needle) {
    std::size_t n = 0;
    for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
    return n;
}

// docs/outputs.md: a scene with bonds writes bonds.pvd with one frame per
// particle frame (lines = the intact bonds), series.csv's bond columns and
// summary.json's counts; the same scene without its bond block writes none
// of them.
TEST(BondOutputs, WrittenOnlyForScenesWithBonds) {
    namespace fs = std::filesystem;
    const fs::path dir =
        fs::temp_directory_path() / ("grist_bondtest_" + std::to_string(std::random_device{}()));
    fs::create_directories(dir);
    const std::string scene_path =
        std::string(GRIST_SOURCE_DIR) + "/scenes/catalogue/bonded_agglomerate.yaml";
    scene::RunOptions options;
    options.threads = 1;
    options.quiet = true;
    options.overrides = {"time.duration=0.004", "output.every=0.002", "output.plot=false",
                         "particles.grains.fill.count=200"};
    options.out_dir = (dir / "bonded").string();
    ASSERT_EQ(scene::run_scene(scene_path, options), scene::kExitOk);
    const fs::path out = dir / "bonded";
    const std::string pvd = file_text(out / "bonds.pvd");
    EXPECT_EQ(count_of(pvd, "<DataSet "), 3u);  // t = 0, 2 ms, 4 ms, as particles.pvd
    EXPECT_EQ(count_of(file_text(out / "particles.pvd"), "<DataSet "), 3u);
    EXPECT_NE(file_text(out / "bonds" / "bonds_000000.vtp").find("NumberOfLines=\"0\""),
              std::string::npos);
    const std::string summary = file_text(out / "summary.json");
    const auto number_after = [&](const std::string& key) {
        const auto at = summary.find("\"" + key + "\": ");
        return at == std::string::npos ? -1.0 : std::stod(summary.substr(at + key.size() + 4));
    };
    const double formed = number_after("bonds_formed"), intact = number_after("bonds_intact");
    EXPECT_GT(formed, 20.0);
    EXPECT_EQ(formed, intact + number_after("bonds_broken"));
    const std::string last = file_text(out / "bonds" / "bonds_000002.vtp");
    EXPECT_NE(last.find("NumberOfLines=\"" + std::to_string(static_cast<long>(intact)) + "\""),
              std::string::npos);
    for (const char* array :
         {"normal_force", "shear_force", "normal_stress", "shear_stress", "utilisation"})
        EXPECT_NE(last.find(std::string("Name=\"") + array + "\""), std::string::npos) << array;
    const std::string series = file_text(out / "series.csv");
    EXPECT_EQ(
        series.substr(0, series.find('\n')),
        "time,particles,kinetic_energy,contacts,max_overlap_over_radius,bonds_intact,bonds_broken");
    for (const auto& entry : fs::recursive_directory_iterator(out))
        EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();

    // Without the bond block (and its plot): no bond outputs at all.
    std::string text = file_text(scene_path);
    text.erase(text.find("    bond:\n"),
               text.find("  - {materials: [rock, steel]") - text.find("    bond:\n"));
    const auto plot = text.find("    - {file: broken_bonds.png");
    text.erase(plot, text.find('\n', plot) + 1 - plot);
    std::ofstream(dir / "plain.yaml") << text;
    options.out_dir = (dir / "plain").string();
    ASSERT_EQ(scene::run_scene((dir / "plain.yaml").string(), options), scene::kExitOk);
    EXPECT_FALSE(fs::exists(dir / "plain" / "bonds.pvd"));
    EXPECT_FALSE(fs::exists(dir / "plain" / "bonds"));
    EXPECT_EQ(file_text(dir / "plain" / "summary.json").find("bonds_"), std::string::npos);
    const std::string plain_series = file_text(dir / "plain" / "series.csv");
    EXPECT_EQ(plain_series.substr(0, plain_series.find('\n')),
              "time,particles,kinetic_energy,contacts,max_overlap_over_radius");
    fs::remove_all(dir);
}

TEST(BondKeys, GoodBlockLoads) {
    const scene::Scene s = scene::parse_scene(kBondScene, "bonds.yaml");
    ASSERT_TRUE(s.interactions.at(0).bond.has_value());
    const scene::BondDefScene& b = *s.interactions[0].bond;
    EXPECT_EQ(b.radius_ratio, 0.8);
    EXPECT_EQ(b.contact_radius_ratio, 1.2);
    EXPECT_EQ(b.normal_stiffness, 1.0e10);
    EXPECT_EQ(b.shear_stiffness, 4.0e9);
    EXPECT_EQ(b.normal_strength, 2.0e5);
    EXPECT_EQ(b.shear_strength, 3.0e5);
    EXPECT_EQ(b.formation_time, 0.01);
}

struct BadBond {
    const char* from;
    const char* to;
    const char* key_path;
    const char* message;
    int line;  // line of the diagnostic in the changed text
};

// One class of bad input each: range of each value, a missing required
// key, an unknown key, a non-map block, a formation time after the run.
// bonds.hpp bond_period: with dt auto, the bond's half period pi / omega,
// omega^2 = max(2 S_n, 7 S_t) A / m (force-laws.md section 4 mass factors),
// counts like a contact time: dt = min(0.2 dt_R, t / 40), limit t / 10.
TEST(BondKeys, BondPeriodSetsTheTimeStep) {
    const scene::Scene s = scene::parse_scene(kBondScene, "bonds.yaml");
    coupling::Simulation sim;
    const scene::BuiltScene built = scene::build_simulation(s, sim);
    const double m = 2500.0 * (4.0 / 3.0) * std::numbers::pi * 1e-9;                 // r = 1 mm
    const double area = std::numbers::pi * 0.8e-3 * 0.8e-3;                          // R_B = 0.8 r
    const double omega = std::sqrt(std::max(2.0 * 1.0e10, 7.0 * 4.0e9) * area / m);  // 7 S_t wins
    const double period = std::numbers::pi / omega;
    EXPECT_NEAR(built.estimate.contact_time, period, 1e-12 * period);
    EXPECT_EQ(built.estimate.contact_pair, "rock-rock (bond)");
    EXPECT_NEAR(sim.dem.dt, std::min(0.2 * built.estimate.rayleigh, period / 40.0), 1e-12 * period);
    EXPECT_NEAR(built.estimate.limit, std::min(built.estimate.rayleigh, period / 10.0),
                1e-12 * period);
}

// Bonds join particles only (force-laws.md 6.5): a bond block on a pair with
// a material no particle has (a wall's) would never act, so building the
// scene refuses it, located at the interaction entry.
TEST(BondKeys, BondWithAWallMaterialIsRefused) {
    std::string text =
        replaced(kBondScene, "interactions:\n  - materials: [rock, rock]\n",
                 "  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}\n"
                 "interactions:\n  - materials: [rock, steel]\n");
    text = replaced(text, "particles:\n", "  - materials: [rock, rock]\nparticles:\n");
    const scene::Scene s = scene::parse_scene(text, "bonds.yaml");
    coupling::Simulation sim;
    try {
        (void)scene::build_simulation(s, sim);
        FAIL() << "a bond with a wall material was accepted";
    } catch (const scene::BuildError& e) {
        EXPECT_EQ(e.where.key_path, "interactions[0]");
        EXPECT_GT(e.where.line, 0);
        EXPECT_NE(std::string(e.what()).find("no particle has material 'steel'"), std::string::npos)
            << e.what();
    }
}

TEST(BondKeys, BadValuesAreRefusedAtTheirLine) {
    const BadBond cases[] = {
        {"radius_ratio: 0.8", "radius_ratio: 1.5", "interactions[0].bond.radius_ratio",
         "is outside (0, 1]", 10},
        {"radius_ratio: 0.8", "radius_ratio: 0", "interactions[0].bond.radius_ratio",
         "is outside (0, 1]", 10},
        {"contact_radius_ratio: 1.2", "contact_radius_ratio: 0.9",
         "interactions[0].bond.contact_radius_ratio", "must be >= 1", 11},
        {"normal_stiffness: 1.0e10", "normal_stiffness: -1",
         "interactions[0].bond.normal_stiffness", "must be > 0 (N/m^3)", 12},
        {"shear_stiffness: 4.0e9", "shear_stiffness: 0", "interactions[0].bond.shear_stiffness",
         "must be > 0 (N/m^3)", 13},
        {"normal_strength: 2.0e5", "normal_strength: .nan", "interactions[0].bond.normal_strength",
         "is not a finite number", 14},
        {"shear_strength: 3.0e5", "shear_strength: -3", "interactions[0].bond.shear_strength",
         "must be > 0 (Pa)", 15},
        {"formation_time: 0.01", "formation_time: -0.01", "interactions[0].bond.formation_time",
         "must be >= 0 (s)", 16},
        {"formation_time: 0.01", "formation_time: 0.2", "interactions[0].bond.formation_time",
         "is not before the end of the run", 16},
        {"      shear_strength: 3.0e5\n", "", "interactions[0].bond.shear_strength",
         "missing required key 'shear_strength'", 9},
        {"normal_strength: 2.0e5", "normal_strenght: 2.0e5", "interactions[0].bond.normal_strenght",
         "did you mean 'normal_strength'?", 14},
    };
    for (const BadBond& c : cases) {
        SCOPED_TRACE(c.to);
        try {
            scene::parse_scene(replaced(kBondScene, c.from, c.to), "bonds.yaml");
            ADD_FAILURE() << "accepted";
        } catch (const scene::SceneError& e) {
            bool found = false;
            for (const scene::Diagnostic& d : e.diagnostics)
                if (d.where.key_path == c.key_path &&
                    d.message.find(c.message) != std::string::npos) {
                    found = true;
                    EXPECT_EQ(d.where.line, c.line) << d.message;
                    EXPECT_EQ(d.where.file, "bonds.yaml");
                }
            EXPECT_TRUE(found) << e.what();
        }
    }
    // A bond block that is not a map.
    try {
        const std::string text = replaced(
            replaced(replaced(replaced(replaced(replaced(replaced(kBondScene,
                                                                  "      radius_ratio: 0.8\n", ""),
                                                         "      contact_radius_ratio: 1.2\n", ""),
                                                "      normal_stiffness: 1.0e10\n", ""),
                                       "      shear_stiffness: 4.0e9\n", ""),
                              "      normal_strength: 2.0e5\n", ""),
                     "      shear_strength: 3.0e5\n", ""),
            "    bond:\n      formation_time: 0.01\n", "    bond: 5\n");
        scene::parse_scene(text, "bonds.yaml");
        ADD_FAILURE() << "accepted";
    } catch (const scene::SceneError& e) {
        ASSERT_EQ(e.diagnostics.size(), 1u) << e.what();
        EXPECT_EQ(e.diagnostics[0].where.key_path, "interactions[0].bond");
        EXPECT_NE(e.diagnostics[0].message.find("expected a bond map"), std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace grist

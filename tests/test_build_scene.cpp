// Scene -> simulation checks that need the built system (build_system.cpp):
// a fill or stream region outside the domain is refused with its location,
// and a valid scene builds with the time step the report promises
// (dt: auto = min(0.2 dt_R, t_c / 40), docs/architecture.md).
#include <gtest/gtest.h>

#include "build_system.hpp"
#include "scene_loader.hpp"

namespace grist::scene {
namespace {

const char* kScene = R"(grist: 1
domain: {min: [0, 0, 0], max: [0.05, 0.05, 0.05]}
time: {duration: 0.01}
materials:
  - {name: glass, density: 2500, youngs_modulus: 1.0e7, poisson_ratio: 0.25}
interactions:
  - {materials: [glass, glass], restitution: 0.5, friction: 0.5}
particles:
  - name: beads
    material: glass
    radius: 1.0e-3
    fill:
      region: {type: box, min: [0.01, 0.01, 0.01], max: [0.04, 0.04, REGION_TOP]}
      count: 50
)";

std::string scene_with_top(const std::string& top) {
    std::string s = kScene;
    s.replace(s.find("REGION_TOP"), 10, top);
    return s;
}

TEST(BuildScene, RegionOutsideDomainIsRefusedAtItsKey) {
    const Scene scene = parse_scene(scene_with_top("0.08"), "/tmp/outside.yaml");
    coupling::Simulation sim;
    try {
        build_simulation(scene, sim);
        FAIL() << "a region outside the domain must be refused";
    } catch (const BuildError& e) {
        EXPECT_EQ(e.where.file, "/tmp/outside.yaml");
        EXPECT_GT(e.where.line, 0);
        EXPECT_EQ(e.where.key_path, "particles[0].fill.region");
        EXPECT_NE(e.detail.find("outside the domain"), std::string::npos) << e.detail;
    }
}

TEST(BuildScene, AutoTimeStepFollowsTheRule) {
    const Scene scene = parse_scene(scene_with_top("0.04"), "/tmp/inside.yaml");
    coupling::Simulation sim;
    const BuiltScene built = build_simulation(scene, sim);
    EXPECT_EQ(sim.dem.particles.size(), 50u);
    EXPECT_TRUE(built.dt_auto);
    const double expected =
        std::min(0.2 * built.estimate.rayleigh, built.estimate.contact_time / 40.0);
    EXPECT_DOUBLE_EQ(sim.dem.dt, expected);
    EXPECT_DOUBLE_EQ(sim.dem.neighbor.skin, 0.5e-3);  // default: half the smallest radius
}

// The contact-law library part 2 keys reach the engine's pair constants
// (force-laws.md 6.7, 6.13, 6.14), and the scenes run.
TEST(BuildScene, RockyTangentialAdhesionAndJkrKeysReachTheEngine) {
    std::string rocky = scene_with_top("0.04");
    rocky.replace(
        rocky.find("{materials: [glass, glass], restitution: 0.5, friction: 0.5}"),
        std::string("{materials: [glass, glass], restitution: 0.5, friction: 0.5}").size(),
        "{materials: [glass, glass], law: rocky_linear_hysteresis, restitution: 0.5, friction: "
        "0.6, "
        "tangential_model: rocky, dynamic_friction: 0.4, adhesion: constant, adhesion_distance: "
        "2.0e-6, "
        "adhesion_force_fraction: 0.5}");
    rocky.replace(rocky.find("time: {duration: 0.01}"), 22,
                  "gravity: [0, 0, -9.81]\ntime: {duration: 0.01}");
    {
        const Scene scene = parse_scene(rocky, "/tmp/rocky.yaml");
        coupling::Simulation sim;
        build_simulation(scene, sim);
        const PairParams& p = sim.dem.table.get(0, 0);
        EXPECT_EQ(p.law, law_id(NormalLaw::RockyHysteresis, RollingLaw::None, false,
                                TangentialLaw::RockySliding, true));
        EXPECT_DOUBLE_EQ(p.friction, 0.6);
        EXPECT_DOUBLE_EQ(p.dynamic_friction, 0.4);
        EXPECT_DOUBLE_EQ(p.adhesion_distance, 2.0e-6);
        EXPECT_DOUBLE_EQ(p.adhesion_force_per_mass, 0.5 * 9.81);  // f_a |g|
        EXPECT_EQ(p.adhesion_linear, 0.0);
        sim.dem.initialize();
        for (int k = 0; k < 20; ++k) ASSERT_TRUE(sim.dem.step());
    }
    std::string jkr = scene_with_top("0.04");
    jkr.replace(
        jkr.find("restitution: 0.5, friction: 0.5}"), 32,
        "law: jkr, surface_energy: 0.05, rolling_friction: 0.02, restitution: 0.5, friction: 0.5}");
    {
        const Scene scene = parse_scene(jkr, "/tmp/jkr.yaml");
        coupling::Simulation sim;
        build_simulation(scene, sim);
        const PairParams& p = sim.dem.table.get(0, 0);
        EXPECT_EQ(p.law, law_id(NormalLaw::Jkr, RollingLaw::Cdt));
        EXPECT_DOUBLE_EQ(p.surface_energy, 0.05);
        sim.dem.initialize();
        for (int k = 0; k < 20; ++k) ASSERT_TRUE(sim.dem.step());
    }
}

}  // namespace
}  // namespace grist::scene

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
    const double expected = std::min(0.2 * built.estimate.rayleigh, built.estimate.contact_time / 40.0);
    EXPECT_DOUBLE_EQ(sim.dem.dt, expected);
    EXPECT_DOUBLE_EQ(sim.dem.neighbor.skin, 0.5e-3);  // default: half the smallest radius
}

}  // namespace
}  // namespace grist::scene

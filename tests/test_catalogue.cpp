// Every scene shipped in scenes/catalogue/ must load and validate, so a
// format change that breaks a shipped scene fails here and not in a user's
// hands (running them is the demo's and the benches' job).
#include <gtest/gtest.h>

#include <filesystem>

#include "build_system.hpp"
#include "scene_loader.hpp"

namespace grist::scene {
namespace {

TEST(Catalogue, EveryShippedSceneValidates) {
    int count = 0;
    for (const auto& entry :
         std::filesystem::directory_iterator(std::string(GRIST_SOURCE_DIR) + "/scenes/catalogue")) {
        if (entry.path().extension() != ".yaml") continue;
        ++count;
        try {
            const Scene s = load_scene(entry.path().string());
            EXPECT_GT(s.duration, 0.0) << entry.path();
            EXPECT_FALSE(s.particles.empty()) << entry.path();
        } catch (const SceneError& e) {
            ADD_FAILURE() << entry.path() << ":\n" << e.what();
        }
    }
    EXPECT_GE(count, 6);
}

// ... and must build (meshes read, bodies made, particles placed) and take
// its first steps with finite state and every body where it should be.
TEST(Catalogue, EveryShippedSceneBuildsAndSteps) {
    for (const auto& entry :
         std::filesystem::directory_iterator(std::string(GRIST_SOURCE_DIR) + "/scenes/catalogue")) {
        if (entry.path().extension() != ".yaml") continue;
        SCOPED_TRACE(entry.path().string());
        const Scene scene = load_scene(entry.path().string());
        coupling::Simulation sim;
        try {
            build_simulation(scene, sim);
        } catch (const BuildError& e) {
            ADD_FAILURE() << e.what();
            continue;
        }
        for (int k = 0; k < 20; ++k) ASSERT_TRUE(sim.step()) << "step " << k;
        for (const Wall& w : sim.dem.walls)
            EXPECT_TRUE(all_finite(w.origin) && all_finite(w.force)) << w.name;
    }
}

}  // namespace
}  // namespace grist::scene

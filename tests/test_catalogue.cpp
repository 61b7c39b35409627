// Every scene shipped in scenes/catalogue/ must load and validate, so a
// format change that breaks a shipped scene fails here and not in a user's
// hands (running them is the demo's and the benches' job).
#include <gtest/gtest.h>

#include <filesystem>

#include "scene_loader.hpp"

namespace grist::scene {
namespace {

TEST(Catalogue, EveryShippedSceneValidates) {
    int count = 0;
    for (const auto& entry : std::filesystem::directory_iterator(std::string(GRIST_SOURCE_DIR) + "/scenes/catalogue")) {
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
    EXPECT_GE(count, 2);
}

}  // namespace
}  // namespace grist::scene

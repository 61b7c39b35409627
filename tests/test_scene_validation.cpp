// Tests for the scene loader and validator (scenes/scene_loader.cpp): a full
// scene loads into the right struct values, and each class of bad input is
// refused with a diagnostic at the right line, column and key path, all
// problems of a scene reported together. Scenes are written to a temporary
// folder per test so relative file paths resolve as they would for a user.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "scene_loader.hpp"

namespace fs = std::filesystem;
using grist::scene::Diagnostic;
using grist::scene::Scene;
using grist::scene::SceneError;

namespace {

// A valid scene that uses every key of the format. The parametrised cases
// below each change one line of it.
const std::string kFullScene = R"(grist: 1
name: drum test
seed: 7
gravity: [0, 0, -9.81]
domain: {min: [-0.1, -0.1, -0.1], max: [0.1, 0.1, 0.1]}
time:
  duration: 2.5
  dt: 1.0e-6
  characteristic_velocity: 1.5
neighbor:
  skin: 0.4e-3
  sort_every: 10
materials:
  - name: glass
    density: 2500
    youngs_modulus: 5.0e6
    poisson_ratio: 0.45
  - name: steel
    density: 7800
    youngs_modulus: 2.0e11
    poisson_ratio: 0.3
interactions:
  - materials: [glass, glass]
    law: hertz_mindlin
    restitution: 0.3
    friction: 0.5
    rolling_friction: 0.01
  - materials: [steel, glass]
    law: linear_spring
    restitution: 0.8
    friction: 0.2
    characteristic_velocity: 2.0
walls:
  - name: drum
    type: cylinder
    material: steel
    center: [0, 0, 0]
    axis: [0, 2, 0]
    radius: 0.05
    length: 0.04
    caps: false
    motion:
      velocity: [0.1, 0, 0]
      rotation: {axis: [0, 1, 0], point: [0, 0.01, 0], speed: 3.14}
  - type: plane
    material: steel
    point: [0, 0, -0.05]
    normal: [0, 0, 3]
  - name: bin
    type: box
    material: steel
    min: [-0.09, -0.09, -0.09]
    max: [0.09, 0.09, 0.09]
particles:
  - name: beads
    material: glass
    radius: {distribution: normal, mean: 1.5e-3, std: 0.2e-3, min: 1.0e-3, max: 2.0e-3}
    velocity: [0, 0, -0.5]
    fill:
      region: {type: box, min: [-0.02, -0.01, -0.02], max: [0.02, 0.01, 0.02]}
      count: 3000
  - name: pour
    material: glass
    radius: {distribution: discrete, values: [1.0e-3, 2.0e-3], mass_fractions: [0.25, 0.75]}
    stream:
      region: {type: cylinder, center: [0, 0, 0.03], axis: [0, 0, 1], radius: 0.01, length: 0.005}
      mass_rate: 0.5
      start: 0.1
      stop: 1.0
  - material: glass
    file: packing.csv
  - name: dust
    material: glass
    radius: {distribution: lognormal, median: 1.2e-3, sigma: 0.3, min: 0.5e-3, max: 3.0e-3}
    fill:
      region: {type: box, min: [-0.01, -0.01, -0.01], max: [0.01, 0.01, 0.01]}
      solid_fraction: 0.3
output:
  every: 0.05
  log_every: 0.005
  plot: false
)";

// The smallest valid scene: only the required keys.
const std::string kMinimalScene = R"(grist: 1
domain: {min: [0, 0, 0], max: [1, 1, 1]}
time: {duration: 1}
materials:
  - {name: sand, density: 2650, youngs_modulus: 1.0e7, poisson_ratio: 0.25}
interactions:
  - materials: [sand, sand]
particles:
  - material: sand
    radius: 1.0e-3
    fill: {region: {type: box, min: [0, 0, 0], max: [1, 1, 1]}, count: 10}
)";

// Moving equipment: mesh walls with placement, every motion profile, rigid
// bodies of each kind and joints. Its meshes are copied into the test folder
// (see SetUp) from tests/data/meshes/.
const std::string kEquipmentScene = R"(grist: 1
domain: {min: [-1, -1, -1], max: [1, 1, 1]}
time: {duration: 2}
materials:
  - {name: sand, density: 2650, youngs_modulus: 1.0e7, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}
interactions:
  - materials: [sand, sand]
  - materials: [sand, steel]
walls:
  - name: paddle
    type: mesh
    file: meshes/paddle.stl
    scale: 0.001
    rotate: {axis: [0, 0, 2], angle: 0.5}
    translate: [0.1, 0.2, 0.3]
    material: steel
    conveyor_velocity: [0.5, 0, 0]
    body: {kind: kinematic, rigid_every: 2}
    motion:
      rotation: {axis: [0, 0, 1], point: [0.1, 0.2, 0], speed_table: [[0, 0], [0.5, 6.0], [2, 6.0]]}
      angular_oscillation: {axis: [2, 0, 0], point: [0, 0, 0.3], amplitude: 0.1, frequency: 2, phase: 0.5}
      velocity: [0, 0, 0.01]
      oscillation: {direction: [0, 3, 0], amplitude: 0.002, frequency: 25}
      path: [[0, 0, 0, 0], [1, 0.1, 0, 0], [2, 0.1, 0.1, 0]]
      start: 0.25
      stop: 1.5
  - name: lid
    type: mesh
    file: meshes/lid.obj
    material: steel
    body:
      mass: 1.5
      joint: {type: slider, axis: [0, 0, 1], limits: [-0.05, 0.02], stiffness: 200, damping: 2, rest: 0.01}
  - name: door
    type: box
    min: [0, 0, 0]
    max: [0.1, 0.01, 0.2]
    material: steel
    body:
      kind: dynamic
      mass: 2
      inertia: [0.007, 0.008, 0.002]
      center_of_mass: [0.05, 0.005, 0.1]
      gravity: false
      force: [1, 0, 0]
      torque: [0, 0, 0.1]
      velocity: [0, 0.1, 0]
      angular_velocity: [0, 0, 1]
      rigid_every: 5
      joint: {type: hinge, axis: [0, 0, 1], point: [0, 0, 0], limits: [-1.5, 0]}
  - name: belt
    type: plane
    point: [0, 0, -0.5]
    normal: [0, 0, 1]
    material: steel
    conveyor_velocity: [0.2, 0, 0]
particles:
  - material: sand
    radius: 1.0e-3
    fill: {region: {type: box, min: [-0.5, -0.5, -0.5], max: [0.5, 0.5, 0.5]}, count: 10}
)";

const std::string kMeshData = std::string(GRIST_SOURCE_DIR) + "/tests/data/meshes/";

// 1-based line of the first occurrence of `needle` in `text` (0 if absent).
int line_of(const std::string& text, const std::string& needle) {
    const auto pos = text.find(needle);
    if (pos == std::string::npos) return 0;
    return 1 +
           static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const auto pos = text.find(from);
    EXPECT_NE(pos, std::string::npos) << "test bug: '" << from << "' is not in the scene";
    if (pos != std::string::npos) text.replace(pos, from.size(), to);
    return text;
}

std::string dump(const std::vector<Diagnostic>& diags) {
    std::string out;
    for (const Diagnostic& d : diags) out += "  " + grist::scene::format_diagnostic(d) + "\n";
    return out;
}

struct BadCase {
    const char* name;
    const char* from;          // text of the base scene to change
    const char* to;            // what it becomes
    const char* key_path;      // expected diagnostic key path
    const char* message;       // expected to be contained in the message
    const char* at = nullptr;  // text whose line the diagnostic names (default: `to`)
    std::size_t count = 1;     // diagnostics expected in all
};

class SceneValidation : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string id = std::string(info->test_suite_name()) + "_" + info->name();
        for (char& c : id)
            if (c == '/') c = '_';
        dir_ = fs::temp_directory_path() /
               ("grist_scene_" + id + "_" + std::to_string(std::random_device{}()));
        fs::create_directories(dir_);
        write("packing.csv", "x,y,z,radius\n0,0,0,0.001\n0.003,0,0,0.001\n");
        fs::create_directories(dir_ / "meshes" / "folder.stl");
        fs::copy_file(kMeshData + "cube_ascii.stl", dir_ / "meshes" / "paddle.stl");
        fs::copy_file(kMeshData + "cube_quads.obj", dir_ / "meshes" / "lid.obj");
        write("part.step", "ISO-10303-21;\n");
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }

    std::string write(const std::string& name, const std::string& text) {
        const fs::path p = dir_ / name;
        std::ofstream(p) << text;
        return p.string();
    }

    Scene load(const std::string& text, const std::vector<std::string>& overrides = {}) {
        return grist::scene::load_scene(write("scene.yaml", text), overrides);
    }

    // The diagnostics of a scene that must fail to load.
    std::vector<Diagnostic> errors(const std::string& text,
                                   const std::vector<std::string>& overrides = {}) {
        try {
            load(text, overrides);
        } catch (const SceneError& e) {
            return e.diagnostics;
        }
        ADD_FAILURE() << "the scene loaded, but it should have been refused";
        return {};
    }

    std::string scene_file() const { return (dir_ / "scene.yaml").string(); }

    // `base` with one change must give `c.count` diagnostics, one of them at
    // c.key_path on the line of `c.at` (default: the new text) saying c.message.
    void expect_bad_case(const std::string& base, const BadCase& c);

    fs::path dir_;
};

// ------------------------------------------------------------ valid scenes

TEST_F(SceneValidation, ContactLawLibraryPart2KeysLoad) {
    using grist::scene::AdhesionKind;
    using grist::scene::LawKind;
    const std::string one = "  - materials: [sand, sand]\n";
    {
        const Scene s = load(
            replaced(kMinimalScene, one,
                     "  - materials: [sand, sand]\n    law: rocky_linear_hysteresis\n"
                     "    friction: 0.6\n    tangential_model: rocky\n    dynamic_friction: 0.4\n"
                     "    adhesion: linear\n    adhesion_distance: 2.0e-6\n"
                     "    adhesion_stiffness_ratio: 0.1\n"));
        const auto& i = s.interactions.at(0);
        EXPECT_EQ(i.law, LawKind::RockyLinearHysteresis);
        EXPECT_TRUE(i.rocky_tangential);
        ASSERT_TRUE(i.dynamic_friction.has_value());
        EXPECT_DOUBLE_EQ(*i.dynamic_friction, 0.4);
        EXPECT_EQ(i.adhesion, AdhesionKind::Linear);
        EXPECT_DOUBLE_EQ(i.adhesion_distance, 2.0e-6);
        EXPECT_DOUBLE_EQ(i.adhesion_stiffness_ratio, 0.1);
    }
    {
        const Scene s =
            load(replaced(kMinimalScene, one,
                          "  - materials: [sand, sand]\n    law: rocky_linear_hysteresis\n"
                          "    adhesion: constant\n    adhesion_distance: 1.0e-5\n"
                          "    adhesion_force_fraction: 0.5\n"));
        EXPECT_EQ(s.interactions.at(0).adhesion, AdhesionKind::Constant);
        EXPECT_DOUBLE_EQ(s.interactions.at(0).adhesion_force_fraction, 0.5);
        EXPECT_FALSE(s.interactions.at(0).rocky_tangential);
    }
    {
        const Scene s =
            load(replaced(kMinimalScene, one,
                          "  - materials: [sand, sand]\n    law: jkr\n    surface_energy: 0.05\n"
                          "    rolling_friction: 0.05\n"));
        EXPECT_EQ(s.interactions.at(0).law, LawKind::Jkr);
        EXPECT_DOUBLE_EQ(s.interactions.at(0).surface_energy, 0.05);
    }
}

TEST_F(SceneValidation, ContactLawLibraryKeysLoad) {
    using grist::scene::LawKind;
    using RollingKind = grist::RollingLaw;
    const std::string one = "  - materials: [sand, sand]\n";
    {
        const Scene s = load(
            replaced(kMinimalScene, one,
                     "  - materials: [sand, sand]\n    law: hysteretic_spring\n"
                     "    restitution: 0.5\n    yield_strength: 1.0e6\n    damping_factor: 0.2\n"
                     "    tangential_stiffness_factor: 0.8\n    rolling_friction: 0.05\n"
                     "    rolling_model: cdt\n"));
        const auto& i = s.interactions.at(0);
        EXPECT_EQ(i.law, LawKind::HystereticSpring);
        ASSERT_TRUE(i.yield_strength && i.damping_factor && i.tangential_stiffness_factor);
        EXPECT_DOUBLE_EQ(*i.yield_strength, 1.0e6);
        EXPECT_DOUBLE_EQ(*i.damping_factor, 0.2);
        EXPECT_DOUBLE_EQ(*i.tangential_stiffness_factor, 0.8);
        EXPECT_EQ(i.rolling_model, RollingKind::Cdt);
    }
    {
        const Scene s =
            load(replaced(kMinimalScene, one,
                          "  - materials: [sand, sand]\n    law: rocky_linear_hysteresis\n"
                          "    restitution: 0.3\n    unloading_floor: 1.0e-3\n"
                          "    reload_stiffness: loading\n    tangential_stiffness_ratio: 0.5\n"));
        const auto& i = s.interactions.at(0);
        EXPECT_EQ(i.law, LawKind::RockyLinearHysteresis);
        ASSERT_TRUE(i.unloading_floor && i.reload_with_loading_stiffness &&
                    i.tangential_stiffness_ratio);
        EXPECT_DOUBLE_EQ(*i.unloading_floor, 1.0e-3);
        EXPECT_TRUE(*i.reload_with_loading_stiffness);
        EXPECT_DOUBLE_EQ(*i.tangential_stiffness_ratio, 0.5);
        EXPECT_FALSE(i.yield_strength.has_value());
    }
    {
        const Scene s = load(replaced(kMinimalScene, one,
                                      "  - materials: [sand, sand]\n    rolling_friction: 0.1\n"
                                      "    rolling_model: epsd\n    rolling_damping: 0.25\n"));
        const auto& i = s.interactions.at(0);
        EXPECT_EQ(i.law, LawKind::HertzMindlin);
        EXPECT_EQ(i.rolling_model, RollingKind::Epsd);
        ASSERT_TRUE(i.rolling_damping.has_value());
        EXPECT_DOUBLE_EQ(*i.rolling_damping, 0.25);
    }
    {
        const Scene s = load(replaced(kMinimalScene, one,
                                      "  - materials: [sand, sand]\n    rolling_friction: 0.1\n"
                                      "    rolling_model: rvd\n"));
        EXPECT_EQ(s.interactions.at(0).rolling_model, RollingKind::Rvd);
        EXPECT_DOUBLE_EQ(s.interactions.at(0).cohesion_energy_density, 0.0);
    }
    {
        const Scene s =
            load(replaced(kMinimalScene, one,
                          "  - materials: [sand, sand]\n    cohesion_energy_density: 2.5e4\n"));
        EXPECT_DOUBLE_EQ(s.interactions.at(0).cohesion_energy_density, 2.5e4);
        EXPECT_EQ(s.interactions.at(0).rolling_model, RollingKind::Cdt);  // the default
    }
}

TEST_F(SceneValidation, FullSceneLoadsIntoTheStructs) {
    const Scene s = load(kFullScene);
    EXPECT_EQ(s.format_version, 1);
    EXPECT_EQ(s.name, "drum test");
    EXPECT_EQ(s.path, scene_file());
    EXPECT_EQ(s.directory, dir_.string());
    EXPECT_EQ(s.seed, 7u);
    EXPECT_DOUBLE_EQ(s.gravity.z, -9.81);
    EXPECT_DOUBLE_EQ(s.domain_min.x, -0.1);
    EXPECT_DOUBLE_EQ(s.domain_max.z, 0.1);
    EXPECT_DOUBLE_EQ(s.duration, 2.5);
    ASSERT_TRUE(s.dt.has_value());
    EXPECT_DOUBLE_EQ(*s.dt, 1.0e-6);
    ASSERT_TRUE(s.characteristic_velocity.has_value());
    EXPECT_DOUBLE_EQ(*s.characteristic_velocity, 1.5);
    ASSERT_TRUE(s.skin.has_value());
    EXPECT_DOUBLE_EQ(*s.skin, 0.4e-3);
    EXPECT_EQ(s.sort_every, 10);

    ASSERT_EQ(s.materials.size(), 2u);
    EXPECT_EQ(s.materials[0].name, "glass");
    EXPECT_DOUBLE_EQ(s.materials[0].density, 2500.0);
    EXPECT_DOUBLE_EQ(s.materials[0].youngs_modulus, 5.0e6);
    EXPECT_DOUBLE_EQ(s.materials[0].poisson_ratio, 0.45);
    EXPECT_EQ(s.materials[0].where.line, 14);
    EXPECT_EQ(s.materials[0].where.column, 5);
    EXPECT_EQ(s.materials[0].where.key_path, "materials[0]");
    EXPECT_EQ(s.materials[1].name, "steel");

    ASSERT_EQ(s.interactions.size(), 2u);
    const auto& i0 = s.interactions[0];
    EXPECT_EQ(i0.material_a, "glass");
    EXPECT_EQ(i0.material_b, "glass");
    EXPECT_EQ(i0.law, grist::scene::LawKind::HertzMindlin);
    EXPECT_DOUBLE_EQ(i0.restitution, 0.3);
    EXPECT_DOUBLE_EQ(i0.friction, 0.5);
    EXPECT_DOUBLE_EQ(i0.rolling_friction, 0.01);
    EXPECT_FALSE(i0.characteristic_velocity.has_value());
    const auto& i1 = s.interactions[1];
    EXPECT_EQ(i1.material_a, "steel");
    EXPECT_EQ(i1.material_b, "glass");
    EXPECT_EQ(i1.law, grist::scene::LawKind::LinearSpring);
    ASSERT_TRUE(i1.characteristic_velocity.has_value());
    EXPECT_DOUBLE_EQ(*i1.characteristic_velocity, 2.0);

    ASSERT_EQ(s.walls.size(), 3u);
    const auto& drum = s.walls[0];
    EXPECT_EQ(drum.name, "drum");
    EXPECT_EQ(drum.kind, grist::scene::WallKind::Cylinder);
    EXPECT_EQ(drum.material, "steel");
    EXPECT_DOUBLE_EQ(drum.axis.y, 1.0);  // normalised from [0, 2, 0]
    EXPECT_DOUBLE_EQ(drum.axis.x, 0.0);
    EXPECT_DOUBLE_EQ(drum.radius, 0.05);
    EXPECT_DOUBLE_EQ(drum.length, 0.04);
    EXPECT_FALSE(drum.caps);
    EXPECT_DOUBLE_EQ(drum.motion.velocity.x, 0.1);
    EXPECT_DOUBLE_EQ(drum.motion.rotation_axis.y, 1.0);
    EXPECT_DOUBLE_EQ(drum.motion.rotation_point.y, 0.01);
    EXPECT_DOUBLE_EQ(drum.motion.rotation_speed, 3.14);
    const auto& plane = s.walls[1];
    EXPECT_EQ(plane.name, "wall1");  // default name: "wall" + its index
    EXPECT_EQ(plane.kind, grist::scene::WallKind::Plane);
    EXPECT_DOUBLE_EQ(plane.point.z, -0.05);
    EXPECT_DOUBLE_EQ(plane.normal.z, 1.0);
    const auto& bin = s.walls[2];
    EXPECT_EQ(bin.kind, grist::scene::WallKind::Box);
    EXPECT_DOUBLE_EQ(bin.min.x, -0.09);
    EXPECT_DOUBLE_EQ(bin.max.y, 0.09);

    ASSERT_EQ(s.particles.size(), 4u);
    const auto& beads = s.particles[0];
    EXPECT_EQ(beads.name, "beads");
    EXPECT_EQ(beads.material, "glass");
    EXPECT_EQ(beads.kind, grist::scene::SourceKind::Fill);
    EXPECT_EQ(beads.radius.kind, grist::scene::DistributionKind::Normal);
    EXPECT_DOUBLE_EQ(beads.radius.mean, 1.5e-3);
    EXPECT_DOUBLE_EQ(beads.radius.std_dev, 0.2e-3);
    EXPECT_DOUBLE_EQ(beads.radius.min, 1.0e-3);
    EXPECT_DOUBLE_EQ(beads.radius.max, 2.0e-3);
    EXPECT_DOUBLE_EQ(beads.velocity.z, -0.5);
    EXPECT_EQ(beads.region.kind, grist::scene::RegionKind::Box);
    EXPECT_DOUBLE_EQ(beads.region.min.y, -0.01);
    ASSERT_TRUE(beads.count.has_value());
    EXPECT_EQ(*beads.count, 3000u);
    EXPECT_FALSE(beads.solid_fraction.has_value());

    const auto& pour = s.particles[1];
    EXPECT_EQ(pour.kind, grist::scene::SourceKind::Stream);
    EXPECT_EQ(pour.radius.kind, grist::scene::DistributionKind::Discrete);
    EXPECT_EQ(pour.radius.values, (std::vector<double>{1.0e-3, 2.0e-3}));
    EXPECT_EQ(pour.radius.mass_fractions, (std::vector<double>{0.25, 0.75}));
    EXPECT_EQ(pour.region.kind, grist::scene::RegionKind::Cylinder);
    EXPECT_DOUBLE_EQ(pour.region.center.z, 0.03);
    EXPECT_DOUBLE_EQ(pour.region.axis.z, 1.0);
    EXPECT_DOUBLE_EQ(pour.region.radius, 0.01);
    EXPECT_DOUBLE_EQ(pour.region.length, 0.005);
    EXPECT_DOUBLE_EQ(pour.mass_rate, 0.5);
    EXPECT_DOUBLE_EQ(pour.start, 0.1);
    EXPECT_DOUBLE_EQ(pour.stop, 1.0);

    const auto& packed = s.particles[2];
    EXPECT_EQ(packed.name, "particles2");
    EXPECT_EQ(packed.kind, grist::scene::SourceKind::File);
    EXPECT_EQ(packed.file, (dir_ / "packing.csv").string());

    const auto& dust = s.particles[3];
    EXPECT_EQ(dust.radius.kind, grist::scene::DistributionKind::Lognormal);
    EXPECT_DOUBLE_EQ(dust.radius.median, 1.2e-3);
    EXPECT_DOUBLE_EQ(dust.radius.sigma, 0.3);
    ASSERT_TRUE(dust.solid_fraction.has_value());
    EXPECT_DOUBLE_EQ(*dust.solid_fraction, 0.3);
    EXPECT_FALSE(dust.count.has_value());

    EXPECT_DOUBLE_EQ(s.output.every, 0.05);
    EXPECT_DOUBLE_EQ(s.output.log_every, 0.005);
    EXPECT_FALSE(s.output.plot);
}

TEST_F(SceneValidation, MinimalSceneGetsTheDefaults) {
    const Scene s = load(kMinimalScene);
    EXPECT_EQ(s.name, "scene");  // the file stem
    EXPECT_EQ(s.seed, 1u);
    EXPECT_DOUBLE_EQ(s.gravity.z, -9.81);
    EXPECT_FALSE(s.dt.has_value());
    EXPECT_FALSE(s.characteristic_velocity.has_value());
    EXPECT_FALSE(s.skin.has_value());
    EXPECT_EQ(s.sort_every, 20);
    ASSERT_EQ(s.interactions.size(), 1u);
    EXPECT_EQ(s.interactions[0].law, grist::scene::LawKind::HertzMindlin);
    EXPECT_DOUBLE_EQ(s.interactions[0].restitution, 0.5);
    EXPECT_DOUBLE_EQ(s.interactions[0].friction, 0.5);
    EXPECT_DOUBLE_EQ(s.interactions[0].rolling_friction, 0.0);
    EXPECT_TRUE(s.walls.empty());
    ASSERT_EQ(s.particles.size(), 1u);
    EXPECT_EQ(s.particles[0].name, "particles0");
    EXPECT_EQ(s.particles[0].radius.kind, grist::scene::DistributionKind::Constant);
    EXPECT_DOUBLE_EQ(s.particles[0].radius.value, 1.0e-3);
    EXPECT_DOUBLE_EQ(s.particles[0].stop, 1e300);
    EXPECT_DOUBLE_EQ(s.output.every, 0.0);
    EXPECT_DOUBLE_EQ(s.output.log_every, 0.0);
    EXPECT_TRUE(s.output.plot);
    EXPECT_FALSE(s.output.energy_audit);  // docs/scene-format.md: default false
}

TEST_F(SceneValidation, EnergyAuditKeyIsRead) {
    std::string text = kFullScene;
    const std::string from = "  plot: false\n";
    text.replace(text.find(from), from.size(), "  plot: false\n  energy_audit: true\n");
    EXPECT_TRUE(load(text).output.energy_audit);
}

// The complete example of docs/scene-format.md is a valid scene.
TEST_F(SceneValidation, DocumentedExampleLoads) {
    std::ifstream doc(std::string(GRIST_SOURCE_DIR) + "/docs/scene-format.md");
    ASSERT_TRUE(doc) << "docs/scene-format.md not found";
    const std::string text((std::istreambuf_iterator<char>(doc)), std::istreambuf_iterator<char>());
    const auto section = text.find("## Complete example");
    ASSERT_NE(section, std::string::npos);
    const auto begin = text.find("```yaml\n", section);
    ASSERT_NE(begin, std::string::npos);
    const auto end = text.find("```", begin + 8);
    ASSERT_NE(end, std::string::npos);
    const Scene s = load(text.substr(begin + 8, end - begin - 8));
    EXPECT_EQ(s.name, "rotating drum");
    EXPECT_EQ(s.seed, 42u);
    EXPECT_EQ(s.materials.size(), 2u);
    EXPECT_EQ(s.walls.size(), 1u);
    EXPECT_DOUBLE_EQ(s.walls[0].motion.rotation_speed, 3.14);
    ASSERT_EQ(s.particles.size(), 2u);
    EXPECT_EQ(s.particles[1].kind, grist::scene::SourceKind::File);
}

TEST_F(SceneValidation, DtAutoAndOtherDistributions) {
    std::string text =
        replaced(kMinimalScene, "time: {duration: 1}", "time: {duration: 1, dt: auto}");
    text = replaced(text, "radius: 1.0e-3",
                    "radius: {distribution: uniform, min: 1.0e-3, max: 2.0e-3}");
    text += R"(  - material: sand
    radius: {distribution: constant, value: 4.0e-3}
    stream: {region: {type: box, min: [0, 0, 0], max: [1, 1, 1]}, mass_rate: 2}
)";
    const Scene s = load(text);
    EXPECT_FALSE(s.dt.has_value());
    EXPECT_EQ(s.particles[0].radius.kind, grist::scene::DistributionKind::Uniform);
    EXPECT_DOUBLE_EQ(s.particles[0].radius.min, 1.0e-3);
    EXPECT_DOUBLE_EQ(s.particles[0].radius.max, 2.0e-3);
    EXPECT_EQ(s.particles[1].radius.kind, grist::scene::DistributionKind::Constant);
    EXPECT_DOUBLE_EQ(s.particles[1].radius.value, 4.0e-3);
    EXPECT_DOUBLE_EQ(s.particles[1].start, 0.0);
    EXPECT_DOUBLE_EQ(s.particles[1].stop, 1e300);
}

// ------------------------------------------- one bad line, one diagnostic

// Test names for the parametrised cases, instead of a byte dump.
void PrintTo(const BadCase& c, std::ostream* os) {
    *os << c.name;
}

void SceneValidation::expect_bad_case(const std::string& base, const BadCase& c) {
    const std::string text = replaced(base, c.from, c.to);
    const auto diags = errors(text);
    ASSERT_EQ(diags.size(), c.count) << dump(diags);
    const auto it = std::find_if(diags.begin(), diags.end(), [&](const Diagnostic& x) {
        return x.where.key_path == c.key_path;
    });
    ASSERT_NE(it, diags.end()) << "no diagnostic for " << c.key_path << "\n" << dump(diags);
    const Diagnostic& d = *it;
    EXPECT_EQ(d.where.file, scene_file());
    EXPECT_EQ(d.where.key_path, c.key_path);
    EXPECT_NE(d.message.find(c.message), std::string::npos) << "message: " << d.message;
    const std::string at = c.at ? c.at : c.to;
    EXPECT_EQ(d.where.line, line_of(text, at)) << dump(diags);
    EXPECT_GT(d.where.column, 0);
}

// output.plots with a list of x columns (docs/scene-format.md, `output`):
// each y column is drawn against its own x column, so the lists must be
// equally long; a shorter list is refused at the x key.
TEST_F(SceneValidation, PlotWithOneXColumnPerY) {
    const std::string plots =
        "output:\n  plots:\n    - file: presses.png\n      x: [a_z, b_z]\n      y: [a_fz, b_fz]\n"
        "      x_label: lid position (m)\n";
    const Scene s = load(kMinimalScene + plots);
    ASSERT_EQ(s.output.plots.size(), 1u);
    const auto& plot = s.output.plots[0];
    EXPECT_EQ(plot.x_each, (std::vector<std::string>{"a_z", "b_z"}));
    EXPECT_EQ(plot.x, "a_z");
    EXPECT_EQ(plot.x_label, "lid position (m)");
    const std::string text = replaced(kMinimalScene + plots, "x: [a_z, b_z]", "x: [a_z]");
    const auto diags = errors(text);
    ASSERT_EQ(diags.size(), 1u) << dump(diags);
    EXPECT_EQ(diags[0].where.key_path, "output.plots[0].x");
    EXPECT_EQ(diags[0].where.line, line_of(text, "x: [a_z]"));
    EXPECT_NE(diags[0].message.find("needs one per y column: 1 x and 2 y columns"),
              std::string::npos)
        << diags[0].message;
}

class SceneBadValue : public SceneValidation, public ::testing::WithParamInterface<BadCase> {};

TEST_P(SceneBadValue, IsReportedAtItsLine) {
    expect_bad_case(kFullScene, GetParam());
}

const BadCase kBadCases[] = {
    // unknown keys, with and without a suggestion
    {"UnknownKeyTypo", "  characteristic_velocity: 1.5", "  characteristic_velocty: 1.5",
     "time.characteristic_velocty",
     "unknown key 'characteristic_velocty'; did you mean 'characteristic_velocity'?"},
    {"UnknownKeySwap", "    caps: false", "    cpas: false", "walls[0].cpas",
     "did you mean 'caps'?"},
    {"UnknownKeyCase", "  log_every: 0.005", "  Log_Every: 0.005", "output.Log_Every",
     "did you mean 'log_every'?"},
    // A typo in a required key also leaves that key missing: both are reported.
    {"UnknownRequiredKeyTypo", "  duration: 2.5", "  durtion: 2.5", "time.durtion",
     "unknown key 'durtion'; did you mean 'duration'?", nullptr, 2},
    {"UnknownRootKey", "seed: 7", "sede: 7", "sede", "did you mean 'seed'?"},
    {"UnknownKeyNoSuggestion", "  sort_every: 10", "  colour: red", "neighbor.colour",
     "unknown key 'colour'; allowed here: skin, sort_every"},
    {"KeyOfAnotherWallType", "    normal: [0, 0, 3]", "    normal: [0, 0, 3]\n    radius: 1",
     "walls[1].radius", "key 'radius' does not apply to a plane wall", "    radius: 1"},
    {"KeyOfAnotherDistribution", "sigma: 0.3,", "sigma: 0.3, std: 1,", "particles[3].radius.std",
     "does not apply to a lognormal distribution"},
    // missing required keys, reported at the key of the map that lacks them
    {"MissingDuration", "  duration: 2.5\n", "", "time.duration", "missing required key 'duration'",
     "time:"},
    {"MissingDensity", "    density: 2500\n", "", "materials[0].density",
     "missing required key 'density'", "- name: glass"},
    {"MissingWallMaterial", "  - type: plane\n    material: steel\n", "  - type: plane\n",
     "walls[1].material", "missing required key 'material'", "- type: plane"},
    {"MissingFormatVersion", "grist: 1\n", "", "grist", "missing required key 'grist'", "name:"},
    {"MissingRegion",
     "      region: {type: box, min: [-0.02, -0.01, -0.02], max: [0.02, 0.01, 0.02]}\n", "",
     "particles[0].fill.region", "missing required key 'region'", "    fill:"},
    {"MissingCountAndSolidFraction", "      count: 3000\n", "", "particles[0].fill",
     "missing 'count' or 'solid_fraction' (exactly one is required)", "    fill:"},
    {"MissingTruncation", ", min: 1.0e-3, max: 2.0e-3}", ", min: 1.0e-3}",
     "particles[0].radius.max", "missing required key 'max'", "radius: {distribution: normal"},
    // wrong types
    {"StringForNumber", "density: 2500", "density: heavy", "materials[0].density",
     "expected a number > 0 (kg/m^3), got 'heavy'"},
    {"QuotedNumber", "density: 7800", "density: '7800'", "materials[1].density",
     "got the quoted string '7800' (write numbers without quotes)"},
    {"ShortVector", "gravity: [0, 0, -9.81]", "gravity: [0, -9.81]", "gravity",
     "expected a list of 3 numbers [x, y, z], got a list of 2 items"},
    {"BadVectorElement", "velocity: [0, 0, -0.5]", "velocity: [0, zero, -0.5]",
     "particles[0].velocity[1]", "expected a number, got 'zero'"},
    {"NaN", "  duration: 2.5", "  duration: .nan", "time.duration",
     "duration .nan is not a finite number"},
    {"Infinity", "friction: 0.2", "friction: .inf", "interactions[1].friction",
     "friction .inf is not a finite number"},
    {"NonIntegerCount", "count: 3000", "count: 3000.5", "particles[0].fill.count",
     "expected an integer >= 1, got '3000.5'"},
    {"NonIntegerSeed", "seed: 7", "seed: 7.5", "seed",
     "expected a non-negative integer, got '7.5'"},
    {"NegativeSeed", "seed: 7", "seed: -7", "seed", "seed -7 must be a non-negative integer"},
    {"BadBool", "caps: false", "caps: maybe", "walls[0].caps",
     "expected true or false, got 'maybe'"},
    // output.energy_audit: a boolean, not a number, a quoted string or a map; typos suggested.
    {"EnergyAuditNumber", "  plot: false", "  plot: false\n  energy_audit: 1.5",
     "output.energy_audit", "expected true or false, got '1.5'", "  energy_audit: 1.5"},
    {"EnergyAuditQuoted", "  plot: false", "  plot: false\n  energy_audit: 'true'",
     "output.energy_audit", "expected true or false", "  energy_audit: 'true'"},
    {"EnergyAuditMap", "  plot: false", "  plot: false\n  energy_audit: {on: true}",
     "output.energy_audit", "expected true or false", "  energy_audit: {on: true}"},
    {"EnergyAuditTypo", "  plot: false", "  plot: false\n  energy_adit: true", "output.energy_adit",
     "did you mean 'energy_audit'?", "  energy_adit: true"},
    {"ListForMap", "neighbor:\n  skin: 0.4e-3\n  sort_every: 10", "neighbor: [0.4e-3, 10]",
     "neighbor", "expected a map with skin, sort_every, got a list of 2 items"},
    {"NumberForName", "  - name: bin", "  - name: [bin]", "walls[2].name",
     "expected a name, got a list of 1 item"},
    {"EmptyValue", "  dt: 1.0e-6", "  dt:", "time.dt",
     "expected 'auto' or a number > 0 (s), got an empty value"},
    {"FormatVersion", "grist: 1", "grist: 2", "grist", "format version 2 is not supported"},
    {"UnknownLaw", "law: linear_spring", "law: linear_sprin", "interactions[1].law",
     "law 'linear_sprin' is not one of hertz_mindlin, linear_spring, hysteretic_spring, "
     "rocky_linear_hysteresis, jkr; did you mean 'linear_spring'?"},
    {"UnknownWallType", "type: cylinder", "type: cylindre", "walls[0].type",
     "type 'cylindre' is not one of plane, box, cylinder, mesh; did you mean 'cylinder'?"},
    {"DuplicateYamlKey", "  sort_every: 10", "  sort_every: 10\n  sort_every: 11",
     "neighbor.sort_every", "duplicate key 'sort_every' (first given at line 12)",
     "  sort_every: 11"},
    // non-physical values
    {"WallRadiusZero", "radius: 0.05", "radius: 0", "walls[0].radius", "radius 0 must be > 0 (m)"},
    {"RegionRadiusNegative", "radius: 0.01,", "radius: -0.01,", "particles[1].stream.region.radius",
     "radius -0.01 must be > 0 (m)"},
    {"ParticleRadiusNegative",
     "radius: {distribution: lognormal, median: 1.2e-3, sigma: 0.3, min: 0.5e-3, max: 3.0e-3}",
     "radius: -1.5e-3", "particles[3].radius", "radius -1.5e-3 must be > 0 (m)"},
    {"ConstantRadiusZero",
     "radius: {distribution: lognormal, median: 1.2e-3, sigma: 0.3, min: 0.5e-3, max: 3.0e-3}",
     "radius: {distribution: constant, value: 0}", "particles[3].radius.value",
     "value 0 must be > 0 (m)"},
    {"PoissonTooLarge", "poisson_ratio: 0.45", "poisson_ratio: 0.6", "materials[0].poisson_ratio",
     "poisson_ratio 0.6 is outside [0, 0.5)"},
    {"PoissonHalf", "poisson_ratio: 0.3", "poisson_ratio: 0.5", "materials[1].poisson_ratio",
     "poisson_ratio 0.5 is outside [0, 0.5)"},
    {"PoissonNegative", "poisson_ratio: 0.3", "poisson_ratio: -0.1", "materials[1].poisson_ratio",
     "poisson_ratio -0.1 is outside [0, 0.5)"},
    {"RestitutionZero", "restitution: 0.3", "restitution: 0", "interactions[0].restitution",
     "restitution 0 is outside (0, 1]"},
    {"RestitutionAboveOne", "restitution: 0.8", "restitution: 1.5", "interactions[1].restitution",
     "restitution 1.5 is outside (0, 1]"},
    {"NegativeFriction", "    friction: 0.5", "    friction: -0.5", "interactions[0].friction",
     "friction -0.5 must be >= 0"},
    {"NegativeRollingFriction", "rolling_friction: 0.01", "rolling_friction: -0.01",
     "interactions[0].rolling_friction", "rolling_friction -0.01 must be >= 0"},
    {"DtZero", "  dt: 1.0e-6", "  dt: 0", "time.dt", "dt 0 must be > 0 (s), or 'auto'"},
    {"DtNegative", "  dt: 1.0e-6", "  dt: -1.0e-6", "time.dt", "dt -1.0e-6 must be > 0 (s)"},
    {"DurationZero", "  duration: 2.5", "  duration: 0", "time.duration",
     "duration 0 must be > 0 (s)"},
    {"DensityZero", "density: 2500", "density: 0", "materials[0].density",
     "density 0 must be > 0 (kg/m^3)"},
    {"ModulusNegative", "youngs_modulus: 2.0e11", "youngs_modulus: -2.0e11",
     "materials[1].youngs_modulus", "youngs_modulus -2.0e11 must be > 0 (Pa)"},
    {"ZeroWallAxis", "axis: [0, 2, 0]", "axis: [0, 0, 0]", "walls[0].axis",
     "axis [0, 0, 0] must be a non-zero vector"},
    {"ZeroNormal", "normal: [0, 0, 3]", "normal: [0, 0, 0]", "walls[1].normal",
     "normal [0, 0, 0] must be a non-zero vector"},
    {"ZeroRotationAxis", "rotation: {axis: [0, 1, 0]", "rotation: {axis: [0, 0, 0]",
     "walls[0].motion.rotation.axis", "axis [0, 0, 0] must be a non-zero vector"},
    {"ZeroRegionAxis", "axis: [0, 0, 1]", "axis: [0, 0, 0]", "particles[1].stream.region.axis",
     "must be a non-zero vector"},
    {"DomainMinNotBelowMax", "max: [0.1, 0.1, 0.1]}", "max: [0.1, -0.1, 0.1]}", "domain.min",
     "min [-0.1, -0.1, -0.1] must be < max [0.1, -0.1, 0.1] in every component (y: -0.1 >= -0.1)"},
    {"BoxWallMinNotBelowMax", "max: [0.09, 0.09, 0.09]", "max: [0.09, 0.09, -0.1]", "walls[2].min",
     "(z: -0.09 >= -0.1)", "min: [-0.09, -0.09, -0.09]"},
    {"RegionMinNotBelowMax", "max: [0.02, 0.01, 0.02]}", "max: [-0.03, 0.01, 0.02]}",
     "particles[0].fill.region.min", "(x: -0.02 >= -0.03)"},
    {"CylinderLengthZero", "length: 0.04", "length: 0", "walls[0].length",
     "length 0 must be > 0 (m)"},
    {"SkinZero", "skin: 0.4e-3", "skin: 0", "neighbor.skin", "skin 0 must be > 0 (m)"},
    {"SortEveryNegative", "sort_every: 10", "sort_every: -1", "neighbor.sort_every",
     "sort_every -1 must be an integer >= 0"},
    {"CharacteristicVelocityZero", "characteristic_velocity: 1.5", "characteristic_velocity: 0",
     "time.characteristic_velocity", "characteristic_velocity 0 must be > 0 (m/s)"},
    {"CharacteristicVelocityWithHertz", "law: linear_spring", "law: hertz_mindlin",
     "interactions[1].characteristic_velocity",
     "characteristic_velocity only applies to law linear_spring (this interaction uses "
     "hertz_mindlin)",
     "characteristic_velocity: 2.0"},
    {"CountZero", "count: 3000", "count: 0", "particles[0].fill.count",
     "count 0 must be an integer >= 1"},
    {"SolidFractionTooHigh", "solid_fraction: 0.3", "solid_fraction: 0.7",
     "particles[3].fill.solid_fraction", "solid_fraction 0.7 is outside (0, 0.6]"},
    {"CountAndSolidFraction", "      solid_fraction: 0.3",
     "      solid_fraction: 0.3\n      count: 5", "particles[3].fill.solid_fraction",
     "give either count or solid_fraction, not both", "      solid_fraction: 0.3"},
    {"MassRateZero", "mass_rate: 0.5", "mass_rate: 0", "particles[1].stream.mass_rate",
     "mass_rate 0 must be > 0 (kg/s)"},
    {"StartNegative", "start: 0.1", "start: -0.1", "particles[1].stream.start",
     "start -0.1 must be >= 0 (s)"},
    {"StopBeforeStart", "stop: 1.0", "stop: 0.1", "particles[1].stream.stop",
     "stop 0.1 must be > start 0.1 (s)"},
    {"NormalStdZero", "std: 0.2e-3", "std: 0", "particles[0].radius.std", "std 0 must be > 0 (m)"},
    {"NormalMeanOutsideBounds", "mean: 1.5e-3", "mean: 2.5e-3", "particles[0].radius.mean",
     "mean 0.0025 must lie strictly between min 0.001 and max 0.002"},
    {"TruncationMinAboveMax", "min: 0.5e-3, max: 3.0e-3", "min: 3.5e-3, max: 3.0e-3",
     "particles[3].radius.min", "min 0.0035 must be < max 0.003"},
    {"LognormalSigmaNegative", "sigma: 0.3", "sigma: -0.3", "particles[3].radius.sigma",
     "sigma -0.3 must be > 0"},
    {"UniformMinAboveMax",
     "radius: {distribution: lognormal, median: 1.2e-3, sigma: 0.3, min: 0.5e-3, max: 3.0e-3}",
     "radius: {distribution: uniform, min: 2.0e-3, max: 1.0e-3}", "particles[3].radius.min",
     "min 0.002 must be < max 0.001"},
    {"DiscreteFractionsSum", "mass_fractions: [0.25, 0.75]", "mass_fractions: [0.25, 0.65]",
     "particles[1].radius.mass_fractions",
     "mass_fractions sum to 0.9; they must sum to 1 (within 1e-6)"},
    {"DiscreteLengthMismatch", "mass_fractions: [0.25, 0.75]", "mass_fractions: [1.0]",
     "particles[1].radius.mass_fractions", "mass_fractions has 1 entries but values has 2"},
    {"DiscreteNegativeFraction", "mass_fractions: [0.25, 0.75]", "mass_fractions: [-0.25, 1.25]",
     "particles[1].radius.mass_fractions[0]", "mass_fractions -0.25 must be >= 0"},
    {"DiscreteRadiusZero", "values: [1.0e-3, 2.0e-3]", "values: [0, 2.0e-3]",
     "particles[1].radius.values[0]", "values 0 must be > 0 (m)"},
    {"OutputEveryNegative", "every: 0.05", "every: -0.05", "output.every",
     "every -0.05 must be >= 0 (s)"},
    // names and files
    {"UnknownMaterial",
     "  - material: glass\n    file:", "  - material: glas\n    file:", "particles[2].material",
     "material 'glas' is not defined under 'materials' (defined: glass, steel); "
     "did you mean 'glass'?",
     "- material: glas\n"},
    {"UnknownMaterialInPair", "materials: [glass, glass]", "materials: [glass, glsas]",
     "interactions[0].materials[1]", "material 'glsas' is not defined", nullptr, 2},
    {"PairOfThree", "materials: [glass, glass]", "materials: [glass, glass, steel]",
     "interactions[0].materials",
     "expected a list of 2 material names [a, b], got a list of 3 items", nullptr, 2},
    {"MissingFile", "file: packing.csv", "file: missing.csv", "particles[2].file",
     "file 'missing.csv' does not exist (looked for '"},
    {"RadiusWithFile", "    file: packing.csv", "    file: packing.csv\n    radius: 1.0e-3",
     "particles[2].radius", "radius does not apply to a 'file' source", "    radius: 1.0e-3"},
    {"VelocityWithFile", "    file: packing.csv", "    file: packing.csv\n    velocity: [0, 0, 1]",
     "particles[2].velocity", "velocity does not apply to a 'file' source",
     "    velocity: [0, 0, 1]"},
    {"TwoSourceKinds", "    file: packing.csv", "    file: packing.csv\n    stream: {}",
     "particles[2].stream", "'stream' cannot be combined with 'file'", "    stream: {}"},
    {"NoSourceKind", "    file: packing.csv", "    velocity: [0, 0, 0]", "particles[2]",
     "needs exactly one of 'fill', 'stream' or 'file'", "  - material: glass\n    velocity"},
    // contact-law library keys (force-laws.md 6.2, 6.8, 6.9, 6.12)
    {"LawTypo", "law: hertz_mindlin", "law: hysteretic_sprng", "interactions[0].law",
     "law 'hysteretic_sprng' is not one of hertz_mindlin, linear_spring, hysteretic_spring, "
     "rocky_linear_hysteresis, jkr; did you mean 'hysteretic_spring'?"},
    {"LawKeyTypo", "    rolling_friction: 0.01",
     "    rolling_friction: 0.01\n    cohesion_energy_densty: 1.0e4",
     "interactions[0].cohesion_energy_densty", "did you mean 'cohesion_energy_density'?",
     "    cohesion_energy_densty"},
    {"YieldStrengthZero", "law: hertz_mindlin", "law: hysteretic_spring\n    yield_strength: 0",
     "interactions[0].yield_strength", "yield_strength 0 must be > 0 (Pa)",
     "    yield_strength: 0"},
    {"YieldStrengthWithHertz", "    rolling_friction: 0.01",
     "    rolling_friction: 0.01\n    yield_strength: 1.0e6", "interactions[0].yield_strength",
     "yield_strength only applies to law hysteretic_spring (this interaction uses hertz_mindlin)",
     "    yield_strength: 1.0e6"},
    {"DampingFactorAboveOne", "law: hertz_mindlin",
     "law: hysteretic_spring\n    damping_factor: 1.5", "interactions[0].damping_factor",
     "damping_factor 1.5 is outside [0, 1]", "    damping_factor: 1.5"},
    {"TangentialFactorNegative", "law: hertz_mindlin",
     "law: hysteretic_spring\n    tangential_stiffness_factor: -1",
     "interactions[0].tangential_stiffness_factor", "tangential_stiffness_factor -1 must be > 0",
     "    tangential_stiffness_factor: -1"},
    {"UnloadingFloorWithHysteretic", "law: hertz_mindlin",
     "law: hysteretic_spring\n    unloading_floor: 0.001", "interactions[0].unloading_floor",
     "unloading_floor only applies to law rocky_linear_hysteresis (this interaction uses "
     "hysteretic_spring)",
     "    unloading_floor: 0.001"},
    {"UnloadingFloorOne", "law: hertz_mindlin",
     "law: rocky_linear_hysteresis\n    unloading_floor: 1", "interactions[0].unloading_floor",
     "unloading_floor 1 is outside [0, 1)", "    unloading_floor: 1"},
    {"ReloadStiffnessUnknown", "law: hertz_mindlin",
     "law: rocky_linear_hysteresis\n    reload_stiffness: loadng",
     "interactions[0].reload_stiffness",
     "reload_stiffness 'loadng' is not one of unloading, loading; did you mean 'loading'?",
     "    reload_stiffness: loadng"},
    {"TangentialRatioWithHertz", "    rolling_friction: 0.01",
     "    rolling_friction: 0.01\n    tangential_stiffness_ratio: 0.8",
     "interactions[0].tangential_stiffness_ratio",
     "tangential_stiffness_ratio only applies to law rocky_linear_hysteresis",
     "    tangential_stiffness_ratio: 0.8"},
    {"RollingModelUnknown", "    rolling_friction: 0.01",
     "    rolling_friction: 0.01\n    rolling_model: rdv", "interactions[0].rolling_model",
     "rolling_model 'rdv' is not one of cdt, rvd, epsd, cdt_liggghts; did you mean 'rvd'?",
     "    rolling_model: rdv"},
    {"RollingModelWithoutRollingFriction", "    characteristic_velocity: 2.0",
     "    characteristic_velocity: 2.0\n    rolling_model: cdt", "interactions[1].rolling_model",
     "rolling_model needs rolling_friction > 0", "    rolling_model: cdt"},
    {"RollingDampingWithCdt", "    rolling_friction: 0.01",
     "    rolling_friction: 0.01\n    rolling_damping: 0.3", "interactions[0].rolling_damping",
     "rolling_damping only applies to rolling_model epsd", "    rolling_damping: 0.3"},
    {"RollingDampingNegative", "    rolling_friction: 0.01",
     "    rolling_friction: 0.01\n    rolling_model: epsd\n    rolling_damping: -0.3",
     "interactions[0].rolling_damping", "rolling_damping -0.3 must be >= 0",
     "    rolling_damping: -0.3"},
    {"CohesionNegative", "    rolling_friction: 0.01",
     "    rolling_friction: 0.01\n    cohesion_energy_density: -5",
     "interactions[0].cohesion_energy_density", "cohesion_energy_density -5 must be >= 0 (J/m^3)",
     "    cohesion_energy_density: -5"},
    {"CohesionWithLinearSpring", "    characteristic_velocity: 2.0",
     "    characteristic_velocity: 2.0\n    cohesion_energy_density: 1.0e4",
     "interactions[1].cohesion_energy_density",
     "cohesion_energy_density only applies to law hertz_mindlin (this interaction uses "
     "linear_spring)",
     "    cohesion_energy_density: 1.0e4"},
    // part 2: Rocky tangential (6.14), Rocky adhesion (6.13), JKR (6.7)
    {"TangentialModelRockyWithHertz", "    rolling_friction: 0.01",
     "    rolling_friction: 0.01\n    tangential_model: rocky", "interactions[0].tangential_model",
     "tangential_model rocky only applies to law rocky_linear_hysteresis (this interaction uses "
     "hertz_mindlin",
     "    tangential_model: rocky"},
    {"TangentialModelTypo", "law: hertz_mindlin",
     "law: rocky_linear_hysteresis\n    tangential_model: rockey",
     "interactions[0].tangential_model",
     "tangential_model 'rockey' is not one of mindlin, rocky; did you mean 'rocky'?",
     "    tangential_model: rockey"},
    {"DynamicFrictionAboveStatic", "law: hertz_mindlin",
     "law: rocky_linear_hysteresis\n    tangential_model: rocky\n    dynamic_friction: 0.9",
     "interactions[0].dynamic_friction",
     "dynamic_friction 0.9 must not exceed friction (mu_s = 0.5)", "    dynamic_friction: 0.9"},
    {"DynamicFrictionWithoutRockyTangential", "law: hertz_mindlin",
     "law: rocky_linear_hysteresis\n    dynamic_friction: 0.3", "interactions[0].dynamic_friction",
     "dynamic_friction only applies to tangential_model rocky", "    dynamic_friction: 0.3"},
    {"AdhesionWithHertz", "    rolling_friction: 0.01",
     "    adhesion: linear\n    adhesion_distance: 1.0e-6\n    adhesion_stiffness_ratio: 0.1",
     "interactions[0].adhesion", "adhesion only applies to law rocky_linear_hysteresis",
     "    adhesion: linear"},
    {"AdhesionWithoutDistance",
     "law: hertz_mindlin\n    restitution: 0.3\n    friction: 0.5\n    rolling_friction: 0.01",
     "law: rocky_linear_hysteresis\n    restitution: 0.3\n    friction: 0.5\n    adhesion: "
     "constant\n    adhesion_force_fraction: 0.5",
     "interactions[0].adhesion", "adhesion needs adhesion_distance", "    adhesion: constant"},
    {"AdhesionConstantWithoutFraction",
     "law: hertz_mindlin\n    restitution: 0.3\n    friction: 0.5\n    rolling_friction: 0.01",
     "law: rocky_linear_hysteresis\n    restitution: 0.3\n    friction: 0.5\n    adhesion: "
     "constant\n    adhesion_distance: 1.0e-6",
     "interactions[0].adhesion", "adhesion constant needs adhesion_force_fraction",
     "    adhesion: constant"},
    {"AdhesionRatioWithConstant",
     "law: hertz_mindlin\n    restitution: 0.3\n    friction: 0.5\n    rolling_friction: 0.01",
     "law: rocky_linear_hysteresis\n    restitution: 0.3\n    friction: 0.5\n    adhesion: "
     "constant\n    adhesion_distance: 1.0e-6\n"
     "    adhesion_force_fraction: 0.5\n    adhesion_stiffness_ratio: 0.1",
     "interactions[0].adhesion_stiffness_ratio",
     "adhesion_stiffness_ratio only applies to adhesion linear",
     "    adhesion_stiffness_ratio: 0.1"},
    {"AdhesionDistanceWithoutAdhesion", "law: hertz_mindlin",
     "law: rocky_linear_hysteresis\n    adhesion_distance: 1.0e-6",
     "interactions[0].adhesion_distance",
     "adhesion_distance only applies to adhesion constant or linear",
     "    adhesion_distance: 1.0e-6"},
    {"AdhesionRatioAboveOne",
     "law: hertz_mindlin\n    restitution: 0.3\n    friction: 0.5\n    rolling_friction: 0.01",
     "law: rocky_linear_hysteresis\n    restitution: 0.3\n    friction: 0.5\n    adhesion: "
     "linear\n    adhesion_distance: 1.0e-6\n    adhesion_stiffness_ratio: 2",
     "interactions[0].adhesion_stiffness_ratio", "adhesion_stiffness_ratio 2 is outside [0, 1]",
     "    adhesion_stiffness_ratio: 2"},
    {"JkrWithoutSurfaceEnergy", "law: hertz_mindlin", "law: jkr", "interactions[0].law",
     "law jkr needs surface_energy", "law: jkr"},
    {"SurfaceEnergyWithHertz", "    rolling_friction: 0.01",
     "    rolling_friction: 0.01\n    surface_energy: 0.05", "interactions[0].surface_energy",
     "surface_energy only applies to law jkr (this interaction uses hertz_mindlin",
     "    surface_energy: 0.05"},
    {"SurfaceEnergyNegative", "law: hertz_mindlin", "law: jkr\n    surface_energy: -1",
     "interactions[0].surface_energy", "surface_energy -1 must be >= 0 (J/m^2)",
     "    surface_energy: -1"},
};

INSTANTIATE_TEST_SUITE_P(Scene, SceneBadValue, ::testing::ValuesIn(kBadCases),
                         [](const ::testing::TestParamInfo<BadCase>& p) {
                             return std::string(p.param.name);
                         });

// ------------------------------------------------------- whole-file cases

TEST_F(SceneValidation, SyntaxErrorIsOneDiagnosticAtItsLine) {
    const std::string text =
        replaced(kFullScene, "gravity: [0, 0, -9.81]", "gravity: [0, 0, -9.81");
    const auto diags = errors(text);
    ASSERT_EQ(diags.size(), 1u) << dump(diags);
    EXPECT_EQ(diags[0].where.file, scene_file());
    EXPECT_NE(diags[0].message.find("YAML syntax error"), std::string::npos) << diags[0].message;
    // yaml-cpp notices the unclosed list where the next line's key starts.
    EXPECT_EQ(diags[0].where.line, 5);

    const auto tab = errors("grist: 1\ntime:\n  duration: 1\n   dt: 2\n");
    ASSERT_EQ(tab.size(), 1u) << dump(tab);
    EXPECT_EQ(tab[0].where.line, 4);
    EXPECT_GT(tab[0].where.column, 0);
}

TEST_F(SceneValidation, EmptyOrNonMapFileIsRefused) {
    auto diags = errors("");
    ASSERT_EQ(diags.size(), 1u);
    EXPECT_NE(diags[0].message.find("the scene file is empty"), std::string::npos);
    diags = errors("- grist\n- 1\n");
    ASSERT_EQ(diags.size(), 1u);
    EXPECT_NE(diags[0].message.find("expected the scene to be a map"), std::string::npos);
}

TEST_F(SceneValidation, MapWhereAListBelongs) {
    const std::string text = replaced(kMinimalScene, "interactions:\n  - materials: [sand, sand]\n",
                                      "interactions:\n  materials: [sand, sand]\n");
    const auto diags = errors(text);
    ASSERT_EQ(diags.size(), 1u) << dump(diags);
    EXPECT_EQ(diags[0].where.key_path, "interactions");
    EXPECT_EQ(diags[0].where.line, 7);
    EXPECT_NE(diags[0].message.find("expected a list of interactions"), std::string::npos)
        << diags[0].message;
    EXPECT_NE(diags[0].message.find("got a map"), std::string::npos) << diags[0].message;
}

TEST_F(SceneValidation, MissingSceneFileIsRefused) {
    const std::string path = (dir_ / "nowhere.yaml").string();
    try {
        grist::scene::load_scene(path);
        FAIL() << "a missing scene file loaded";
    } catch (const SceneError& e) {
        ASSERT_EQ(e.diagnostics.size(), 1u);
        EXPECT_EQ(e.diagnostics[0].where.file, path);
        EXPECT_EQ(e.diagnostics[0].where.line, 0);
        EXPECT_EQ(std::string(e.what()), path + ": scene file not found");
    }
}

TEST_F(SceneValidation, MissingRequiredSectionsAtRoot) {
    const auto diags = errors("grist: 1\n");
    // domain, time, materials, particles, interactions
    ASSERT_EQ(diags.size(), 5u) << dump(diags);
    for (const Diagnostic& d : diags) {
        EXPECT_EQ(d.where.line, 1);
        EXPECT_EQ(d.where.column, 1);
        EXPECT_NE(d.message.find("missing required key '" + d.where.key_path + "'"),
                  std::string::npos)
            << d.message;
    }
}

TEST_F(SceneValidation, ColumnsPointAtTheValue) {
    const std::string text =
        replaced(kFullScene, "rotation: {axis: [0, 1, 0], point: [0, 0.01, 0], speed: 3.14}",
                 "rotation: {axis: [0, 1, 0], point: [0, 0.01, 0], speed: fast}");
    const auto diags = errors(text);
    ASSERT_EQ(diags.size(), 1u) << dump(diags);
    EXPECT_EQ(diags[0].where.key_path, "walls[0].motion.rotation.speed");
    EXPECT_EQ(diags[0].where.line, 44);
    EXPECT_EQ(diags[0].where.column, 63);
    EXPECT_EQ(grist::scene::format_diagnostic(diags[0]),
              scene_file() +
                  ":44:63: walls[0].motion.rotation.speed: expected a number (rad/s), got 'fast'");
}

TEST_F(SceneValidation, MissingInteractionPairs) {
    // Drop glass-glass; steel-glass stays defined as [steel, glass] (order does not matter).
    std::string text =
        replaced(kFullScene,
                 "  - materials: [glass, glass]\n    law: hertz_mindlin\n    restitution: 0.3\n"
                 "    friction: 0.5\n    rolling_friction: 0.01\n",
                 "");
    auto diags = errors(text);
    ASSERT_EQ(diags.size(), 1u) << dump(diags);
    EXPECT_EQ(diags[0].where.key_path, "interactions");
    EXPECT_EQ(diags[0].where.line, line_of(text, "interactions:"));
    EXPECT_NE(diags[0].message.find("no interaction defined for the material pair [glass, glass]"),
              std::string::npos)
        << diags[0].message;

    // Particle-wall pair: a glass-only scene with a rubber wall.
    text = replaced(kMinimalScene, "particles:",
                    "walls:\n  - {name: floor, type: plane, material: rubber, point: [0, 0, 0], "
                    "normal: [0, 0, 1]}\nparticles:");
    text =
        replaced(text, "interactions:",
                 "  - {name: rubber, density: 1100, youngs_modulus: 1.0e6, poisson_ratio: 0.45}\n"
                 "interactions:");
    diags = errors(text);
    ASSERT_EQ(diags.size(), 1u) << dump(diags);
    EXPECT_EQ(diags[0].where.line, line_of(text, "interactions:"));
    EXPECT_NE(diags[0].message.find("[rubber, sand], needed because particles of particle source "
                                    "'particles0' can touch wall 'floor'"),
              std::string::npos)
        << diags[0].message;

    // Two particle materials need their cross pair as well.
    text = kMinimalScene +
           "  - material: clay\n    radius: 2.0e-3\n    fill: {region: {type: box, "
           "min: [0, 0, 0], max: [1, 1, 1]}, count: 5}\n";
    text = replaced(text, "interactions:",
                    "  - {name: clay, density: 1800, youngs_modulus: 1.0e6, poisson_ratio: 0.4}\n"
                    "interactions:");
    diags = errors(text);
    ASSERT_EQ(diags.size(), 2u) << dump(diags);
    EXPECT_NE(diags[0].message.find("[clay, sand]"), std::string::npos) << diags[0].message;
    EXPECT_NE(diags[1].message.find("[clay, clay]"), std::string::npos) << diags[1].message;

    // Without any interactions key, the missing-key message lists the pairs needed.
    diags = errors(replaced(kMinimalScene, "interactions:\n  - materials: [sand, sand]\n", ""));
    ASSERT_EQ(diags.size(), 1u) << dump(diags);
    EXPECT_EQ(diags[0].where.key_path, "interactions");
    EXPECT_NE(diags[0].message.find("this scene needs the pairs [sand, sand]"), std::string::npos)
        << diags[0].message;
}

TEST_F(SceneValidation, DuplicateNames) {
    std::string text = replaced(kFullScene, "  - name: bin", "  - name: drum");
    auto diags = errors(text);
    ASSERT_EQ(diags.size(), 1u) << dump(diags);
    EXPECT_EQ(diags[0].where.key_path, "walls[2].name");
    EXPECT_EQ(diags[0].where.line, line_of(text, "  - name: drum\n    type: box"));
    EXPECT_NE(
        diags[0].message.find("duplicate wall name 'drum'; already used by walls[0] (line 34)"),
        std::string::npos)
        << diags[0].message;

    text = replaced(kFullScene, "  - name: dust", "  - name: pour");
    diags = errors(text);
    ASSERT_EQ(diags.size(), 1u) << dump(diags);
    EXPECT_EQ(diags[0].where.key_path, "particles[3].name");
    EXPECT_NE(diags[0].message.find("duplicate particle source name 'pour'"), std::string::npos);

    // An explicit name equal to another entry's default name clashes too.
    text = replaced(kFullScene, "  - name: bin", "  - name: wall1");
    diags = errors(text);
    ASSERT_EQ(diags.size(), 1u) << dump(diags);
    EXPECT_NE(diags[0].message.find("already used by walls[1] (line 45) as its default name"),
              std::string::npos)
        << diags[0].message;

    text = kMinimalScene;
    text = replaced(
        text, "interactions:",
        "  - {name: sand, density: 1, youngs_modulus: 1, poisson_ratio: 0}\ninteractions:");
    diags = errors(text);
    ASSERT_EQ(diags.size(), 1u) << dump(diags);
    EXPECT_EQ(diags[0].where.key_path, "materials[1].name");
    EXPECT_EQ(diags[0].where.line, 6);
    EXPECT_NE(diags[0].message.find("duplicate material name 'sand'"), std::string::npos);

    // [a, b] and [b, a] are the same pair.
    text = replaced(kFullScene, "  - materials: [steel, glass]",
                    "  - materials: [glass, steel]\n"
                    "  - materials: [steel, glass]");
    diags = errors(text);
    ASSERT_EQ(diags.size(), 1u) << dump(diags);
    EXPECT_EQ(diags[0].where.key_path, "interactions[2].materials");
    EXPECT_EQ(diags[0].where.line, line_of(text, "[steel, glass]"));
    EXPECT_NE(diags[0].message.find("duplicate interaction for the material pair [glass, steel]; "
                                    "first defined at line 28"),
              std::string::npos)
        << diags[0].message;
}

TEST_F(SceneValidation, EveryProblemIsReportedAtOnce) {
    std::string text = kFullScene;
    text = replaced(text, "seed: 7", "seed: lucky");                     // line 3
    text = replaced(text, "  dt: 1.0e-6", "  dt: -1");                   // line 8
    text = replaced(text, "poisson_ratio: 0.45", "poisson_ratio: 0.7");  // line 17
    text = replaced(text, "    radius: 0.05", "    radus: 0.05");  // line 39: unknown + missing
    text = replaced(text, "file: packing.csv", "file: gone.csv");  // line 71
    const auto diags = errors(text);
    ASSERT_EQ(diags.size(), 6u) << dump(diags);
    const std::vector<std::pair<int, std::string>> expected = {
        {3, "seed"},
        {8, "time.dt"},
        {17, "materials[0].poisson_ratio"},
        {34, "walls[0].radius"},  // missing, reported at the wall entry
        {39, "walls[0].radus"},
        {71, "particles[2].file"},
    };
    for (std::size_t i = 0; i < expected.size(); ++i) {
        EXPECT_EQ(diags[i].where.line, expected[i].first) << dump(diags);
        EXPECT_EQ(diags[i].where.key_path, expected[i].second) << dump(diags);
        EXPECT_EQ(diags[i].where.file, scene_file());
    }
    EXPECT_NE(diags[4].message.find("did you mean 'radius'?"), std::string::npos);

    // what() has one formatted line per diagnostic.
    try {
        load(text);
    } catch (const SceneError& e) {
        const std::string all = e.what();
        EXPECT_EQ(std::count(all.begin(), all.end(), '\n'), 5);
        EXPECT_EQ(all.substr(0, all.find('\n')), grist::scene::format_diagnostic(diags[0]));
    }
}

// ------------------------------------------------------------- overrides

TEST_F(SceneValidation, OverridesAreApplied) {
    const Scene s =
        load(kFullScene, {"time.dt=auto", "gravity=[0, 0, -1]", "walls.drum.radius=0.07",
                          "walls[1].normal=[1, 0, 0]", "particles.beads.fill.count=42",
                          "walls.drum.motion.rotation.speed=-1.5", "name=override test",
                          "output.plot=true", "seed=99"});
    EXPECT_FALSE(s.dt.has_value());
    EXPECT_DOUBLE_EQ(s.gravity.z, -1.0);
    EXPECT_DOUBLE_EQ(s.walls[0].radius, 0.07);
    EXPECT_DOUBLE_EQ(s.walls[1].normal.x, 1.0);
    EXPECT_EQ(*s.particles[0].count, 42u);
    EXPECT_DOUBLE_EQ(s.walls[0].motion.rotation_speed, -1.5);
    EXPECT_EQ(s.name, "override test");
    EXPECT_TRUE(s.output.plot);
    EXPECT_EQ(s.seed, 99u);

    // Keys that are absent are created, maps included; later overrides win.
    const Scene m =
        load(kMinimalScene, {"neighbor.skin=2e-4", "time.duration=5", "time.duration=6",
                             "particles[0].radius={distribution: uniform, min: 1e-3, max: 2e-3}"});
    ASSERT_TRUE(m.skin.has_value());
    EXPECT_DOUBLE_EQ(*m.skin, 2e-4);
    EXPECT_DOUBLE_EQ(m.duration, 6.0);
    EXPECT_EQ(m.particles[0].radius.kind, grist::scene::DistributionKind::Uniform);
}

TEST_F(SceneValidation, OverriddenValuesAreValidatedAndNameSet) {
    const auto diags =
        errors(kFullScene, {"time.dt=-1", "neighbor.skn=1", "walls.drum.radius=abc"});
    ASSERT_EQ(diags.size(), 3u) << dump(diags);
    for (const Diagnostic& d : diags) {
        EXPECT_EQ(d.where.file, "--set");
        EXPECT_EQ(d.where.line, 0);
    }
    EXPECT_EQ(grist::scene::format_diagnostic(diags[0]),
              "--set time.dt: dt -1 must be > 0 (s), or 'auto'");
    EXPECT_EQ(diags[1].where.key_path, "neighbor.skn");
    EXPECT_NE(diags[1].message.find("unknown key 'skn'; did you mean 'skin'?"), std::string::npos);
    EXPECT_EQ(diags[2].where.key_path, "walls[0].radius");
    EXPECT_NE(diags[2].message.find("got 'abc'"), std::string::npos);
}

TEST_F(SceneValidation, BadOverridesAreDiagnosed) {
    const auto diags =
        errors(kFullScene,
               {"time.duration", "walls[7].radius=1", "walls.tub.radius=1", "walls[x].radius=1",
                "time.duration.unit=s", "gravity=[0, 0", "=3", "time.dt=-5"});
    ASSERT_EQ(diags.size(), 8u) << dump(diags);
    for (const Diagnostic& d : diags) {
        EXPECT_EQ(d.where.file, "--set");
        EXPECT_EQ(d.where.line, 0);
    }
    EXPECT_EQ(diags[0].where.key_path, "time.duration");
    EXPECT_NE(diags[0].message.find("expected KEY=VALUE"), std::string::npos) << diags[0].message;
    EXPECT_EQ(diags[1].where.key_path, "walls[7].radius");
    EXPECT_NE(diags[1].message.find("index [7] is out of range: 'walls' has 3 entries"),
              std::string::npos)
        << diags[1].message;
    EXPECT_NE(diags[2].message.find("no entry named 'tub' in 'walls' (names: drum, bin)"),
              std::string::npos)
        << diags[2].message;
    EXPECT_NE(diags[3].message.find("malformed override key 'walls[x].radius'"), std::string::npos)
        << diags[3].message;
    EXPECT_NE(diags[4].message.find("'time.duration' holds '2.5', not a map"), std::string::npos)
        << diags[4].message;
    EXPECT_NE(diags[5].message.find("value '[0, 0' is not valid YAML"), std::string::npos)
        << diags[5].message;
    EXPECT_NE(diags[6].message.find("the key before '=' is empty"), std::string::npos)
        << diags[6].message;
    // A well-formed override is still applied and validated alongside the bad ones.
    EXPECT_EQ(grist::scene::format_diagnostic(diags[7]),
              "--set time.dt: dt -5 must be > 0 (s), or 'auto'");
}

// ------------------------------------------ mesh walls, motion, rigid bodies

TEST_F(SceneValidation, EquipmentSceneLoadsIntoTheStructs) {
    using grist::scene::BodyKindDef;
    using grist::scene::JointKindDef;
    using grist::scene::WallKind;
    const Scene s = load(kEquipmentScene);
    ASSERT_EQ(s.walls.size(), 4u);

    const auto& paddle = s.walls[0];
    EXPECT_EQ(paddle.kind, WallKind::Mesh);
    EXPECT_EQ(paddle.file, (dir_ / "meshes" / "paddle.stl").string());
    EXPECT_DOUBLE_EQ(paddle.placement.scale, 0.001);
    EXPECT_DOUBLE_EQ(paddle.placement.rotate_axis.z, 1.0);  // normalised from [0, 0, 2]
    EXPECT_DOUBLE_EQ(paddle.placement.rotate_angle, 0.5);
    EXPECT_DOUBLE_EQ(paddle.placement.translate.x, 0.1);
    EXPECT_DOUBLE_EQ(paddle.placement.translate.y, 0.2);
    EXPECT_DOUBLE_EQ(paddle.placement.translate.z, 0.3);
    EXPECT_DOUBLE_EQ(paddle.conveyor_velocity.x, 0.5);
    ASSERT_TRUE(paddle.body.has_value());
    EXPECT_EQ(paddle.body->kind, BodyKindDef::Kinematic);
    EXPECT_EQ(paddle.body->rigid_every, 2);
    EXPECT_EQ(paddle.body->where.key_path, "walls[0].body");
    EXPECT_EQ(paddle.body->where.line, line_of(kEquipmentScene, "    body: {kind: kinematic"));
    EXPECT_EQ(paddle.body->where.column, 5);

    const auto& m = paddle.motion;
    EXPECT_FALSE(m.constant());
    EXPECT_DOUBLE_EQ(m.rotation_axis.z, 1.0);
    EXPECT_DOUBLE_EQ(m.rotation_point.y, 0.2);
    EXPECT_DOUBLE_EQ(m.rotation_speed, 0.0);  // the table replaces it
    EXPECT_EQ(m.speed_table_times, (std::vector<double>{0, 0.5, 2}));
    EXPECT_EQ(m.speed_table_speeds, (std::vector<double>{0, 6.0, 6.0}));
    ASSERT_TRUE(m.angular_oscillation.has_value());
    EXPECT_DOUBLE_EQ(m.angular_oscillation->axis.x, 1.0);  // normalised from [2, 0, 0]
    EXPECT_DOUBLE_EQ(m.angular_oscillation->point.z, 0.3);
    EXPECT_DOUBLE_EQ(m.angular_oscillation->amplitude, 0.1);
    EXPECT_DOUBLE_EQ(m.angular_oscillation->frequency, 2.0);
    EXPECT_DOUBLE_EQ(m.angular_oscillation->phase, 0.5);
    EXPECT_DOUBLE_EQ(m.velocity.z, 0.01);
    ASSERT_TRUE(m.oscillation.has_value());
    EXPECT_DOUBLE_EQ(m.oscillation->direction.y, 1.0);  // normalised from [0, 3, 0]
    EXPECT_DOUBLE_EQ(m.oscillation->amplitude, 0.002);
    EXPECT_DOUBLE_EQ(m.oscillation->frequency, 25.0);
    EXPECT_DOUBLE_EQ(m.oscillation->phase, 0.0);  // default
    EXPECT_EQ(m.path_times, (std::vector<double>{0, 1, 2}));
    ASSERT_EQ(m.path_displacements.size(), 3u);
    EXPECT_DOUBLE_EQ(m.path_displacements[1].x, 0.1);
    EXPECT_DOUBLE_EQ(m.path_displacements[2].y, 0.1);
    EXPECT_DOUBLE_EQ(m.path_displacements[2].z, 0.0);
    EXPECT_DOUBLE_EQ(m.start, 0.25);
    EXPECT_DOUBLE_EQ(m.stop, 1.5);

    const auto& lid = s.walls[1];
    EXPECT_EQ(lid.kind, WallKind::Mesh);
    EXPECT_EQ(lid.file, (dir_ / "meshes" / "lid.obj").string());
    EXPECT_DOUBLE_EQ(lid.placement.scale, 1.0);  // defaults
    EXPECT_DOUBLE_EQ(lid.placement.rotate_angle, 0.0);
    EXPECT_DOUBLE_EQ(norm(lid.placement.translate), 0.0);
    EXPECT_TRUE(lid.motion.constant());
    ASSERT_TRUE(lid.body.has_value());
    EXPECT_EQ(lid.body->kind, BodyKindDef::Dynamic);  // default kind
    ASSERT_TRUE(lid.body->mass.has_value());
    EXPECT_DOUBLE_EQ(*lid.body->mass, 1.5);
    EXPECT_FALSE(lid.body->density.has_value());
    EXPECT_FALSE(lid.body->inertia.has_value());  // from the mesh
    EXPECT_FALSE(lid.body->center_of_mass.has_value());
    EXPECT_TRUE(lid.body->gravity);
    EXPECT_EQ(lid.body->rigid_every, 1);
    const auto& slider = lid.body->joint;
    EXPECT_EQ(slider.kind, JointKindDef::Slider);
    EXPECT_DOUBLE_EQ(slider.axis.z, 1.0);
    ASSERT_TRUE(slider.lower.has_value() && slider.upper.has_value());
    EXPECT_DOUBLE_EQ(*slider.lower, -0.05);
    EXPECT_DOUBLE_EQ(*slider.upper, 0.02);
    EXPECT_DOUBLE_EQ(slider.stiffness, 200.0);
    EXPECT_DOUBLE_EQ(slider.damping, 2.0);
    EXPECT_DOUBLE_EQ(slider.rest, 0.01);

    const auto& door = s.walls[2];
    EXPECT_EQ(door.kind, WallKind::Box);
    ASSERT_TRUE(door.body.has_value());
    const auto& b = *door.body;
    EXPECT_EQ(b.kind, BodyKindDef::Dynamic);
    EXPECT_DOUBLE_EQ(b.mass.value_or(0.0), 2.0);
    ASSERT_TRUE(b.inertia.has_value());
    EXPECT_DOUBLE_EQ(b.inertia->x, 0.007);
    EXPECT_DOUBLE_EQ(b.inertia->y, 0.008);
    EXPECT_DOUBLE_EQ(b.inertia->z, 0.002);
    ASSERT_TRUE(b.center_of_mass.has_value());
    EXPECT_DOUBLE_EQ(b.center_of_mass->z, 0.1);
    EXPECT_FALSE(b.gravity);
    EXPECT_DOUBLE_EQ(b.force.x, 1.0);
    EXPECT_DOUBLE_EQ(b.torque.z, 0.1);
    EXPECT_DOUBLE_EQ(b.velocity.y, 0.1);
    EXPECT_DOUBLE_EQ(b.angular_velocity.z, 1.0);
    EXPECT_EQ(b.rigid_every, 5);
    EXPECT_EQ(b.where.key_path, "walls[2].body");
    EXPECT_EQ(b.where.file, scene_file());
    EXPECT_EQ(b.where.line, line_of(kEquipmentScene, "    body:\n      kind: dynamic"));
    const auto& hinge = b.joint;
    EXPECT_EQ(hinge.kind, JointKindDef::Hinge);
    EXPECT_DOUBLE_EQ(hinge.axis.z, 1.0);
    EXPECT_DOUBLE_EQ(norm(hinge.point), 0.0);
    EXPECT_DOUBLE_EQ(hinge.lower.value_or(0.0), -1.5);
    EXPECT_DOUBLE_EQ(hinge.upper.value_or(1.0), 0.0);

    const auto& belt = s.walls[3];
    EXPECT_EQ(belt.kind, WallKind::Plane);
    EXPECT_DOUBLE_EQ(belt.conveyor_velocity.x, 0.2);
    EXPECT_FALSE(belt.body.has_value());
    EXPECT_TRUE(belt.motion.constant());
}

TEST_F(SceneValidation, MeshFilesBodyDefaultsAndFixedJoint) {
    // Absolute paths are kept; extensions are matched without case; a
    // kinematic body needs no motion (it stands still); density replaces mass
    // on a mesh; a fixed joint has no other keys.
    const std::string ply = kMeshData + "cube.ply";
    fs::copy_file(kMeshData + "cube_ascii.stl", dir_ / "meshes" / "CUBE.STL");
    std::string text = replaced(kMinimalScene, "particles:",
                                "walls:\n"
                                "  - {type: mesh, material: sand, file: '" +
                                    ply +
                                    "', body: {kind: kinematic}}\n"
                                    "  - {type: mesh, material: sand, file: meshes/CUBE.STL, body: "
                                    "{density: 2000, joint: {type: fixed}}}\n"
                                    "  - {type: box, material: sand, min: [0, 0, 0], max: [1, 1, "
                                    "1], body: {kind: static}}\n"
                                    "particles:");
    const Scene s = load(text);
    ASSERT_EQ(s.walls.size(), 3u);
    EXPECT_EQ(s.walls[0].file, ply);
    ASSERT_TRUE(s.walls[0].body.has_value());
    EXPECT_EQ(s.walls[0].body->kind, grist::scene::BodyKindDef::Kinematic);
    EXPECT_TRUE(s.walls[0].motion.constant());
    EXPECT_EQ(s.walls[1].file, (dir_ / "meshes" / "CUBE.STL").string());
    ASSERT_TRUE(s.walls[1].body.has_value());
    EXPECT_EQ(s.walls[1].body->kind, grist::scene::BodyKindDef::Dynamic);
    EXPECT_DOUBLE_EQ(s.walls[1].body->density.value_or(0.0), 2000.0);
    EXPECT_FALSE(s.walls[1].body->mass.has_value());
    EXPECT_EQ(s.walls[1].body->joint.kind, grist::scene::JointKindDef::Fixed);
    EXPECT_EQ(s.walls[2].body->kind, grist::scene::BodyKindDef::Static);
    EXPECT_EQ(s.walls[2].body->joint.kind, grist::scene::JointKindDef::None);
    // Walls without the new keys keep the old defaults.
    const Scene full = load(kFullScene);
    EXPECT_FALSE(full.walls[0].body.has_value());
    EXPECT_DOUBLE_EQ(norm(full.walls[0].conveyor_velocity), 0.0);
    EXPECT_TRUE(full.walls[0].motion.constant());
}

// The equipment example of docs/scene-format.md is valid next to the
// catalogue's meshes (scenes/catalogue/meshes/), which it names.
TEST_F(SceneValidation, DocumentedEquipmentExampleLoads) {
    std::ifstream doc(std::string(GRIST_SOURCE_DIR) + "/docs/scene-format.md");
    ASSERT_TRUE(doc) << "docs/scene-format.md not found";
    const std::string text((std::istreambuf_iterator<char>(doc)), std::istreambuf_iterator<char>());
    const auto section = text.find("### Example: moving equipment");
    ASSERT_NE(section, std::string::npos);
    const auto begin = text.find("```yaml\n", section);
    ASSERT_NE(begin, std::string::npos);
    const auto end = text.find("```", begin + 8);
    ASSERT_NE(end, std::string::npos);
    const std::string walls = text.substr(begin + 8, end - begin - 8);
    std::string scene = replaced(kMinimalScene, "particles:", walls + "particles:");
    scene =
        replaced(scene, "interactions:\n  - materials: [sand, sand]\n",
                 "  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}\n"
                 "interactions:\n  - materials: [sand, sand]\n  - materials: [sand, steel]\n");
    const std::string path = std::string(GRIST_SOURCE_DIR) + "/scenes/catalogue/example.yaml";
    try {
        const Scene s = grist::scene::parse_scene(scene, path);
        ASSERT_EQ(s.walls.size(), 4u);
        EXPECT_EQ(s.walls[0].kind, grist::scene::WallKind::Mesh);
        EXPECT_EQ(s.walls[0].body->kind, grist::scene::BodyKindDef::Kinematic);
        EXPECT_FALSE(s.walls[0].motion.speed_table_times.empty());
        EXPECT_DOUBLE_EQ(norm(s.walls[1].conveyor_velocity), 0.3);
        EXPECT_EQ(s.walls[2].body->joint.kind, grist::scene::JointKindDef::Slider);
        EXPECT_TRUE(s.walls[3].motion.oscillation.has_value());
    } catch (const SceneError& e) {
        FAIL() << e.what();
    }
}

class EquipmentBadValue : public SceneValidation, public ::testing::WithParamInterface<BadCase> {};

TEST_P(EquipmentBadValue, IsReportedAtItsLine) {
    expect_bad_case(kEquipmentScene, GetParam());
}

const BadCase kEquipmentBadCases[] = {
    // mesh walls
    {"MeshFileMissing", "file: meshes/paddle.stl", "file: meshes/gone.stl", "walls[0].file",
     "file 'meshes/gone.stl' does not exist (looked for '"},
    {"MeshFileKeyMissing", "    file: meshes/lid.obj\n", "", "walls[1].file",
     "missing required key 'file' (an STL, OBJ or PLY file, relative to the scene's folder)",
     "  - name: lid"},
    {"MeshFileIsADirectory", "file: meshes/paddle.stl", "file: meshes/folder.stl", "walls[0].file",
     "file 'meshes/folder.stl' is a directory, not an STL, OBJ or PLY mesh file"},
    {"MeshFileStep", "file: meshes/paddle.stl", "file: part.step", "walls[0].file",
     "file 'part.step' is a CAD model (STEP/IGES), which grist does not read; export the part "
     "from the CAD tool as a triangle mesh (STL, OBJ or PLY)"},
    {"MeshFileIgesMissing", "file: meshes/paddle.stl", "file: bracket.IGS", "walls[0].file",
     "file 'bracket.IGS' is a CAD model (STEP/IGES)"},
    {"MeshFileOtherFormat", "file: meshes/paddle.stl", "file: meshes/paddle.3mf", "walls[0].file",
     "file 'meshes/paddle.3mf' has the extension '.3mf'; a mesh wall reads .stl, .obj or .ply "
     "files"},
    {"MeshFileNoExtension", "file: meshes/paddle.stl", "file: meshes/paddle", "walls[0].file",
     "file 'meshes/paddle' has no extension"},
    {"MeshScaleZero", "scale: 0.001", "scale: 0", "walls[0].scale",
     "scale 0 must be > 0 (file unit to m, e.g. 0.001 for a file in mm)"},
    {"MeshScaleNegative", "scale: 0.001", "scale: -1", "walls[0].scale", "scale -1 must be > 0"},
    {"MeshRotateZeroAxis", "rotate: {axis: [0, 0, 2]", "rotate: {axis: [0, 0, 0]",
     "walls[0].rotate.axis", "axis [0, 0, 0] must be a non-zero vector"},
    {"MeshRotateMissingAngle", "{axis: [0, 0, 2], angle: 0.5}", "{axis: [0, 0, 2]}",
     "walls[0].rotate.angle", "missing required key 'angle' (rad, right-hand rule about the axis)"},
    {"MeshTranslateShort", "translate: [0.1, 0.2, 0.3]", "translate: [0.1, 0.2]",
     "walls[0].translate", "expected a list of 3 numbers [x, y, z], got a list of 2 items"},
    {"MeshKeyOnPlane", "    normal: [0, 0, 1]", "    normal: [0, 0, 1]\n    scale: 2",
     "walls[3].scale", "key 'scale' does not apply to a plane wall", "    scale: 2"},
    {"PlaneKeyOnMesh", "    translate: [0.1, 0.2, 0.3]",
     "    translate: [0.1, 0.2, 0.3]\n    normal: [0, 0, 1]", "walls[0].normal",
     "key 'normal' does not apply to a mesh wall (its keys: name, type, material, motion, "
     "conveyor_velocity, body, temperature, file, scale, rotate, translate, wear)",
     "    normal: [0, 0, 1]"},
    {"ConveyorVelocityShort", "conveyor_velocity: [0.2, 0, 0]", "conveyor_velocity: [0.2, 0]",
     "walls[3].conveyor_velocity", "expected a list of 3 numbers [x, y, z], got a list of 2 items"},
    // motion: rotation speed table
    {"SpeedAndSpeedTable", "speed_table: [[0, 0],", "speed: 3, speed_table: [[0, 0],",
     "walls[0].motion.rotation.speed_table", "give either speed or speed_table, not both"},
    {"NeitherSpeedNorSpeedTable", ", speed_table: [[0, 0], [0.5, 6.0], [2, 6.0]]", "",
     "walls[0].motion.rotation",
     "missing 'speed' or 'speed_table' (exactly one is required: a constant speed in rad/s, or "
     "rows [t, omega] in s, rad/s)",
     "      rotation:"},
    {"SpeedTableTimesNotIncreasing", "[0.5, 6.0], [2, 6.0]]", "[0.5, 6.0], [0.5, 7.0]]",
     "walls[0].motion.rotation.speed_table[2][0]",
     "time 0.5 must be > the previous row's time 0.5 (times strictly increasing)"},
    {"SpeedTableOneRow", "speed_table: [[0, 0], [0.5, 6.0], [2, 6.0]]", "speed_table: [[0, 1]]",
     "walls[0].motion.rotation.speed_table",
     "speed_table needs at least 2 rows [t, omega] (s, rad/s), got 1"},
    {"SpeedTableRowWidth", "[0.5, 6.0], [2, 6.0]]", "[0.5, 6.0, 1], [2, 6.0]]",
     "walls[0].motion.rotation.speed_table[1]",
     "expected a row [t, omega] of 2 numbers, got a list of 3 items"},
    {"SpeedTableNotATable", "speed_table: [[0, 0], [0.5, 6.0], [2, 6.0]]", "speed_table: 6",
     "walls[0].motion.rotation.speed_table",
     "expected a list of rows [t, omega] (s, rad/s), got '6'"},
    {"SpeedTableBadNumber", "[0.5, 6.0], [2, 6.0]]", "[0.5, fast], [2, 6.0]]",
     "walls[0].motion.rotation.speed_table[1][1]", "expected a number, got 'fast'"},
    // motion: oscillations
    {"OscillationFrequencyZero", "frequency: 25", "frequency: 0",
     "walls[0].motion.oscillation.frequency", "frequency 0 must be > 0 (Hz)"},
    {"AngularOscillationFrequencyNegative", "frequency: 2,", "frequency: -2,",
     "walls[0].motion.angular_oscillation.frequency", "frequency -2 must be > 0 (Hz)"},
    {"OscillationMissingFrequency", "amplitude: 0.002, frequency: 25}", "amplitude: 0.002}",
     "walls[0].motion.oscillation.frequency", "missing required key 'frequency' (Hz, > 0)",
     "      oscillation:"},
    {"OscillationMissingDirection", "{direction: [0, 3, 0], amplitude", "{amplitude",
     "walls[0].motion.oscillation.direction", "missing required key 'direction'",
     "      oscillation:"},
    {"OscillationNegativeAmplitude", "amplitude: 0.002", "amplitude: -0.002",
     "walls[0].motion.oscillation.amplitude", "amplitude -0.002 must be >= 0 (m)"},
    {"AngularOscillationZeroAxis", "angular_oscillation: {axis: [2, 0, 0]",
     "angular_oscillation: {axis: [0, 0, 0]", "walls[0].motion.angular_oscillation.axis",
     "axis [0, 0, 0] must be a non-zero vector"},
    {"AngularOscillationDirectionKey", "angular_oscillation: {axis: [2, 0, 0]",
     "angular_oscillation: {direction: [2, 0, 0]", "walls[0].motion.angular_oscillation.direction",
     "unknown key 'direction'; allowed here: axis, point, amplitude, frequency, phase", nullptr, 2},
    // motion: path and time window
    {"PathTimesNotIncreasing", "[2, 0.1, 0.1, 0]]", "[0.5, 0.1, 0.1, 0]]",
     "walls[0].motion.path[2][0]",
     "time 0.5 must be > the previous row's time 1 (times strictly increasing)"},
    {"PathRowWidth", "[1, 0.1, 0, 0]", "[1, 0.1, 0]", "walls[0].motion.path[1]",
     "expected a row [t, dx, dy, dz] of 4 numbers, got a list of 3 items"},
    {"PathOneRow", "path: [[0, 0, 0, 0], [1, 0.1, 0, 0], [2, 0.1, 0.1, 0]]", "path: [[0, 0, 0, 0]]",
     "walls[0].motion.path", "path needs at least 2 rows [t, dx, dy, dz] (s, m), got 1"},
    {"MotionStartNegative", "start: 0.25", "start: -1", "walls[0].motion.start",
     "start -1 must be >= 0 (s)"},
    {"MotionStopBeforeStart", "stop: 1.5", "stop: 0.25", "walls[0].motion.stop",
     "stop 0.25 must be > start 0.25 (s)"},
    {"MotionUnknownKey", "      velocity: [0, 0, 0.01]", "      velocty: [0, 0, 0.01]",
     "walls[0].motion.velocty", "unknown key 'velocty'; did you mean 'velocity'?"},
    // bodies
    {"DynamicBodyWithoutMassOrDensity", "      mass: 1.5\n", "", "walls[1].body",
     "a dynamic body needs 'mass' (kg) or 'density' (kg/m^3, mass = density x the mesh's volume)",
     "    body:\n      joint: {type: slider"},
    {"MassAndDensity", "      mass: 1.5", "      mass: 1.5\n      density: 7800",
     "walls[1].body.density", "give either mass or density, not both", "      density: 7800"},
    {"MassZero", "      mass: 1.5", "      mass: 0", "walls[1].body.mass",
     "mass 0 must be > 0 (kg)"},
    {"DensityNegative", "      mass: 1.5", "      density: -1", "walls[1].body.density",
     "density -1 must be > 0 (kg/m^3)"},
    {"DynamicBodyWithMotion", "    file: meshes/lid.obj",
     "    file: meshes/lid.obj\n    motion: {velocity: [0, 0, 1]}", "walls[1].motion",
     "wall 'lid' has a dynamic body (body.kind defaults to dynamic), which moves under the "
     "forces on it and cannot also have a motion; use body kind: kinematic for prescribed motion",
     "    motion: {velocity"},
    {"ExplicitDynamicBodyWithMotion", "    max: [0.1, 0.01, 0.2]",
     "    max: [0.1, 0.01, 0.2]\n    motion: {velocity: [0, 0, 1]}", "walls[2].motion",
     "wall 'door' has a dynamic body (body.kind: dynamic)", "    motion: {velocity"},
    {"StaticBodyWithMotion", "body: {kind: kinematic", "body: {kind: static", "walls[0].motion",
     "wall 'paddle' has a static body, which never moves; use body kind: kinematic",
     "    motion:\n      rotation"},
    {"UnknownBodyKind", "kind: dynamic", "kind: dynamc", "walls[2].body.kind",
     "kind 'dynamc' is not one of dynamic, kinematic, static; did you mean 'dynamic'?"},
    {"UnknownBodyKeyTypo", "      gravity: false", "      gravty: false", "walls[2].body.gravty",
     "unknown key 'gravty'; did you mean 'gravity'?"},
    {"ForceOnKinematicBody", "body: {kind: kinematic, rigid_every: 2}",
     "body: {kind: kinematic, rigid_every: 2, force: [1, 0, 0]}", "walls[0].body.force",
     "key 'force' does not apply to a kinematic body (its keys: kind, mass, density, "
     "center_of_mass, inertia, rigid_every)"},
    {"GravityNotBool", "gravity: false", "gravity: off-ish", "walls[2].body.gravity",
     "expected true or false, got 'off-ish'"},
    {"TorqueShort", "torque: [0, 0, 0.1]", "torque: [0.1]", "walls[2].body.torque",
     "expected a list of 3 numbers [x, y, z], got a list of 1 item"},
    {"RigidEveryZero", "rigid_every: 5", "rigid_every: 0", "walls[2].body.rigid_every",
     "rigid_every 0 must be an integer >= 1"},
    {"RigidEveryFraction", "rigid_every: 5", "rigid_every: 2.5", "walls[2].body.rigid_every",
     "expected an integer >= 1, got '2.5'"},
    {"DensityOnNonMeshWall", "      mass: 2", "      density: 7800", "walls[2].body.density",
     "density only applies to mesh walls (mass = density x the closed mesh's volume); give a box "
     "wall's body its mass and inertia",
     nullptr, 2},
    {"NonMeshDynamicBodyWithoutMass", "      mass: 2\n", "", "walls[2].body.mass",
     "missing required key 'mass' (kg > 0; a box wall has no mesh to compute it from)",
     "    body:\n      kind: dynamic"},
    {"NonMeshDynamicBodyWithoutInertia", "      inertia: [0.007, 0.008, 0.002]\n", "",
     "walls[2].body.inertia",
     "missing required key 'inertia' (3 principal moments, kg m^2; a box wall has no mesh to "
     "compute it from)",
     "    body:\n      kind: dynamic"},
    {"InertiaNotPositive", "inertia: [0.007, 0.008, 0.002]", "inertia: [0.007, 0, 0.002]",
     "walls[2].body.inertia",
     "inertia [0.007, 0, 0.002] must be 3 positive principal moments (kg m^2)"},
    {"InertiaNotOfARigidBody", "inertia: [0.007, 0.008, 0.002]", "inertia: [0.007, 0.008, 0.02]",
     "walls[2].body.inertia",
     "inertia [0.007, 0.008, 0.02] is not a rigid body's: each principal moment must be at most "
     "the sum of the other two"},
    {"BodyNotAMap", "body: {kind: kinematic, rigid_every: 2}", "body: kinematic", "walls[0].body",
     "expected a body (a map with kind, mass or density, joint, ...), got 'kinematic'"},
    // joints
    {"HingeWithoutAxis", "{type: hinge, axis: [0, 0, 1], point", "{type: hinge, point",
     "walls[2].body.joint.axis", "missing required key 'axis' (the hinge axis",
     "      joint: {type: hinge"},
    {"SliderWithoutAxis", "{type: slider, axis: [0, 0, 1], limits", "{type: slider, limits",
     "walls[1].body.joint.axis", "missing required key 'axis' (the sliding direction",
     "      joint: {type: slider"},
    {"HingeWithoutPoint", "axis: [0, 0, 1], point: [0, 0, 0], limits", "axis: [0, 0, 1], limits",
     "walls[2].body.joint.point",
     "missing required key 'point' (a point on the hinge axis, world, m)",
     "      joint: {type: hinge"},
    {"HingeLimitsNotIncreasing", "limits: [-1.5, 0]", "limits: [0, 0]",
     "walls[2].body.joint.limits", "limits: lower 0 must be < upper 0 (rad)"},
    {"SliderLimitsReversed", "limits: [-0.05, 0.02]", "limits: [0.02, -0.05]",
     "walls[1].body.joint.limits", "limits: lower 0.02 must be < upper -0.05 (m)"},
    {"LimitsNotAPair", "limits: [-1.5, 0]", "limits: [-1.5]", "walls[2].body.joint.limits",
     "expected a list of 2 numbers [lower, upper] (rad), got a list of 1 item"},
    {"StiffnessOnHinge", "limits: [-1.5, 0]}", "limits: [-1.5, 0], stiffness: 10}",
     "walls[2].body.joint.stiffness",
     "key 'stiffness' does not apply to a hinge joint (its keys: type, axis, point, limits)"},
    {"PointOnSlider", "{type: slider, axis: [0, 0, 1],",
     "{type: slider, axis: [0, 0, 1], point: [0, 0, 0],", "walls[1].body.joint.point",
     "key 'point' does not apply to a slider joint"},
    {"AxisOnFixedJoint",
     "{type: slider, axis: [0, 0, 1], limits: [-0.05, 0.02], stiffness: 200, damping: 2, rest: "
     "0.01}",
     "{type: fixed, axis: [0, 0, 1]}", "walls[1].body.joint.axis",
     "key 'axis' does not apply to a fixed joint (its keys: type)"},
    {"StiffnessNegative", "stiffness: 200", "stiffness: -200", "walls[1].body.joint.stiffness",
     "stiffness -200 must be >= 0 (N/m)"},
    {"DampingNegative", "damping: 2", "damping: -2", "walls[1].body.joint.damping",
     "damping -2 must be >= 0 (N s/m)"},
    {"UnknownJointType", "type: slider", "type: slidr", "walls[1].body.joint.type",
     "type 'slidr' is not one of hinge, slider, fixed; did you mean 'slider'?"},
    {"JointOnKinematicBody", "body: {kind: kinematic, rigid_every: 2}",
     "body: {kind: kinematic, rigid_every: 2, joint: {type: fixed}}", "walls[0].body.joint",
     "key 'joint' does not apply to a kinematic body"},
};

INSTANTIATE_TEST_SUITE_P(Scene, EquipmentBadValue, ::testing::ValuesIn(kEquipmentBadCases),
                         [](const ::testing::TestParamInfo<BadCase>& p) {
                             return std::string(p.param.name);
                         });

TEST_F(SceneValidation, EquipmentDiagnosticsNameLineAndColumn) {
    // A CAD file, a table time going back and a hinge without an axis, all at once.
    std::string text = replaced(kEquipmentScene, "file: meshes/paddle.stl", "file: part.step");
    text = replaced(text, "[0.5, 6.0], [2, 6.0]]", "[0.5, 6.0], [0.4, 6.0]]");
    text = replaced(text, "{type: hinge, axis: [0, 0, 1], point", "{type: hinge, point");
    const auto diags = errors(text);
    ASSERT_EQ(diags.size(), 3u) << dump(diags);
    EXPECT_EQ(grist::scene::format_diagnostic(diags[0]),
              scene_file() +
                  ":13:11: walls[0].file: file 'part.step' is a CAD model (STEP/IGES), which "
                  "grist does not read; export the part from the CAD tool as a triangle mesh "
                  "(STL, OBJ or PLY) and name that file here");
    const int table_line = line_of(text, "      rotation:");
    const auto table_column =
        static_cast<int>(text.find("0.4, 6.0]") - text.rfind('\n', text.find("0.4, 6.0]")));
    EXPECT_EQ(grist::scene::format_diagnostic(diags[1]),
              scene_file() + ":" + std::to_string(table_line) + ":" + std::to_string(table_column) +
                  ": walls[0].motion.rotation.speed_table[2][0]: time 0.4 must be > the "
                  "previous row's time 0.5 (times strictly increasing)");
    EXPECT_EQ(diags[2].where.key_path, "walls[2].body.joint.axis");
    EXPECT_EQ(diags[2].where.line, line_of(text, "      joint: {type: hinge"));
    EXPECT_EQ(diags[2].where.column, 7);  // at the 'joint' key
}

TEST_F(SceneValidation, OverridesReachTheNewKeys) {
    const Scene s = load(
        kEquipmentScene,
        {"walls.lid.body.mass=3", "walls[0].motion.oscillation.amplitude=0.01",
         "walls.lid.body.joint.stiffness=500",
         "walls.paddle.motion.rotation.speed_table=[[0, 1], [1, 2]]", "walls.paddle.scale=0.01",
         "walls.belt.conveyor_velocity=[0, 0.4, 0]", "walls.door.body.rigid_every=3",
         "walls[3].motion.path=[[0, 0, 0, 0], [1, 0, 0, 0.1]]"});
    EXPECT_DOUBLE_EQ(s.walls[1].body->mass.value_or(0.0), 3.0);
    EXPECT_DOUBLE_EQ(s.walls[0].motion.oscillation->amplitude, 0.01);
    EXPECT_DOUBLE_EQ(s.walls[1].body->joint.stiffness, 500.0);
    EXPECT_EQ(s.walls[0].motion.speed_table_speeds, (std::vector<double>{1, 2}));
    EXPECT_DOUBLE_EQ(s.walls[0].placement.scale, 0.01);
    EXPECT_DOUBLE_EQ(s.walls[3].conveyor_velocity.y, 0.4);
    EXPECT_EQ(s.walls[2].body->rigid_every, 3);
    EXPECT_DOUBLE_EQ(s.walls[3].motion.path_displacements[1].z, 0.1);

    // Overridden values are validated and reported at --set, maps created
    // by an override included.
    const auto diags =
        errors(kEquipmentScene, {"walls.lid.body.density=1000", "walls.door.body.rigid_every=0",
                                 "walls.belt.motion.oscillation.amplitude=0.01"});
    ASSERT_EQ(diags.size(), 4u) << dump(diags);
    for (const Diagnostic& d : diags) EXPECT_EQ(d.where.file, "--set") << dump(diags);
    std::vector<std::string> lines;
    for (const Diagnostic& d : diags) lines.push_back(grist::scene::format_diagnostic(d));
    const std::vector<std::string> expected = {
        "--set walls[1].body.density: give either mass or density, not both",
        "--set walls[2].body.rigid_every: rigid_every 0 must be an integer >= 1",
        "--set walls[3].motion.oscillation.direction: missing required key 'direction' (a "
        "non-zero 3-vector)",
        "--set walls[3].motion.oscillation.frequency: missing required key 'frequency' (Hz, > 0)",
    };
    for (const std::string& e : expected)
        EXPECT_NE(std::find(lines.begin(), lines.end(), e), lines.end()) << "missing: " << e << "\n"
                                                                         << dump(diags);
}

TEST(SceneDiagnosticFormat, Layout) {
    grist::scene::Diagnostic d{{"a/b.yaml", 3, 7, "walls[0].radius"}, "radius 0 must be > 0 (m)"};
    EXPECT_EQ(grist::scene::format_diagnostic(d),
              "a/b.yaml:3:7: walls[0].radius: radius 0 must be > 0 (m)");
    d.where.key_path.clear();
    EXPECT_EQ(grist::scene::format_diagnostic(d), "a/b.yaml:3:7: radius 0 must be > 0 (m)");
    d = {{"--set", 0, 0, "time.dt"}, "dt -1 must be > 0 (s), or 'auto'"};
    EXPECT_EQ(grist::scene::format_diagnostic(d),
              "--set time.dt: dt -1 must be > 0 (s), or 'auto'");
}

}  // namespace

// Plain definition structs a scene file is parsed into. The loader
// (scene_loader.cpp) fills and validates them completely before anything is
// simulated; build_system.cpp turns them into an engine System. Every field is
// SI. docs/scene-format.md documents each key.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vec3.hpp"

namespace grist::scene {

inline constexpr int kFormatVersion = 1;

// Where a definition came from in the scene file, for later error messages.
struct SourceLocation {
    std::string file;
    int line = 0;    // 1-based, 0 = unknown
    int column = 0;  // 1-based
    std::string key_path;  // e.g. "walls[0].motion.rotation.speed"
};

struct MaterialDef {
    std::string name;
    double density = 0.0;         // kg/m^3, > 0
    double youngs_modulus = 0.0;  // Pa, > 0
    double poisson_ratio = 0.0;   // [0, 0.5)
    SourceLocation where;
};

enum class LawKind { HertzMindlin, LinearSpring };

struct InteractionDefScene {
    std::string material_a, material_b;
    LawKind law = LawKind::HertzMindlin;
    double restitution = 0.5;       // (0, 1]
    double friction = 0.5;          // >= 0
    double rolling_friction = 0.0;  // >= 0 (CDT, EDEM standard)
    std::optional<double> characteristic_velocity;  // m/s > 0; linear spring only
    SourceLocation where;
};

struct MotionDef {
    Vec3 velocity{};              // m/s
    Vec3 rotation_axis{0, 0, 1};  // unit after validation
    Vec3 rotation_point{};        // m
    double rotation_speed = 0.0;  // rad/s (signed, right-hand rule about the axis)
};

enum class WallKind { Plane, Box, Cylinder };

struct WallDef {
    std::string name;
    WallKind kind = WallKind::Plane;
    std::string material;
    // plane
    Vec3 point{};
    Vec3 normal{0, 0, 1};  // unit after validation; particles on this side
    // box (particles inside)
    Vec3 min{}, max{};
    // cylinder (particles inside)
    Vec3 center{};
    Vec3 axis{0, 0, 1};  // unit after validation
    double radius = 0.0;
    double length = 0.0;
    bool caps = true;
    MotionDef motion;
    SourceLocation where;
};

enum class RegionKind { Box, Cylinder };

struct RegionDef {
    RegionKind kind = RegionKind::Box;
    Vec3 min{}, max{};       // box
    Vec3 center{};           // cylinder
    Vec3 axis{0, 0, 1};
    double radius = 0.0;
    double length = 0.0;
};

enum class DistributionKind { Constant, Uniform, Normal, Lognormal, Discrete };

// Radius distribution (by number, except Discrete, which is by mass fraction).
struct SizeDistributionDef {
    DistributionKind kind = DistributionKind::Constant;
    double value = 0.0;   // constant radius, m
    double min = 0.0;     // uniform bounds / truncation bounds for normal, lognormal, m
    double max = 0.0;
    double mean = 0.0;    // normal: mean radius, m
    double std_dev = 0.0; // normal: standard deviation, m
    double median = 0.0;  // lognormal: median radius exp(mu), m
    double sigma = 0.0;   // lognormal: standard deviation of ln(r), -
    std::vector<double> values;          // discrete radii, m
    std::vector<double> mass_fractions;  // discrete, sum to 1
};

enum class SourceKind { Fill, Stream, File };

struct ParticleSourceDef {
    std::string name;
    std::string material;
    SourceKind kind = SourceKind::Fill;
    SizeDistributionDef radius;
    Vec3 velocity{};  // m/s, initial velocity of created particles
    RegionDef region;
    // fill: exactly one of count or solid_fraction
    std::optional<std::uint64_t> count;
    std::optional<double> solid_fraction;
    // stream
    double mass_rate = 0.0;   // kg/s
    double start = 0.0;       // s
    double stop = 1e300;      // s
    // file (CSV: x,y,z,radius[,material][,vx,vy,vz]), path resolved against the scene's folder
    std::string file;
    SourceLocation where;
};

struct OutputDef {
    double every = 0.0;      // s between ParaView frames; 0 = first and last only
    double log_every = 0.0;  // s between time-series rows; 0 = automatic (1/200 of the run)
    bool plot = true;        // write a PNG of the headline quantity with gnuplot
};

struct Scene {
    int format_version = kFormatVersion;
    std::string name;
    std::string path;        // the scene file
    std::string directory;   // its folder, for relative paths
    std::uint64_t seed = 1;
    Vec3 gravity{0, 0, -9.81};
    Vec3 domain_min{}, domain_max{};  // particles leaving the domain are removed
    // time
    double duration = 0.0;          // s > 0
    std::optional<double> dt;       // s; empty = "auto"
    SourceLocation dt_where;        // where time.dt was given (for the too-large-step error)
    std::optional<double> characteristic_velocity;  // m/s; empty = estimated
    // neighbour search
    std::optional<double> skin;     // m; empty = 0.5 x smallest radius
    int sort_every = 20;
    std::vector<MaterialDef> materials;
    std::vector<InteractionDefScene> interactions;
    std::vector<WallDef> walls;
    std::vector<ParticleSourceDef> particles;
    OutputDef output;
};

}  // namespace grist::scene

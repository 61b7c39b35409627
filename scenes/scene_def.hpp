// Plain definition structs a scene file is parsed into. The loader
// (scene_loader.cpp) fills and validates them completely before anything is
// simulated; build_system.cpp turns them into an engine System. Every field is
// SI. docs/scene-format.md documents each key.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "materials.hpp"
#include "vec3.hpp"

namespace grist::scene {

inline constexpr int kFormatVersion = 1;

// Where a definition came from in the scene file, for later error messages.
struct SourceLocation {
    std::string file;
    int line = 0;          // 1-based, 0 = unknown
    int column = 0;        // 1-based
    std::string key_path;  // e.g. "walls[0].motion.rotation.speed"
};

struct MaterialDef {
    std::string name;
    double density = 0.0;         // kg/m^3, > 0
    double youngs_modulus = 0.0;  // Pa, > 0
    double poisson_ratio = 0.0;   // [0, 0.5)
    // Heat conduction (force-laws.md 6.6); required by a scene with `heat`
    // for the materials of particles (both) and of fixed-temperature walls
    // (conductivity).
    std::optional<double> thermal_conductivity;  // W/(m K), > 0
    std::optional<double> specific_heat;         // J/(kg K), > 0
    SourceLocation where;
};

// The top-level `heat` block: conduction through the contacts
// (force-laws.md 6.6). Without it nothing about heat is computed or stored.
enum class HeatModelKind { Chaudhuri, RockyLinear };
// Radius in the contact-radius bracket (force-laws.md section 9 point 11, UNCONFIRMED).
enum class HeatRadiusKind { Harmonic, GeometricMean };

struct HeatDef {
    HeatModelKind model = HeatModelKind::Chaudhuri;
    HeatRadiusKind contact_radius = HeatRadiusKind::Harmonic;
    double initial_temperature = 293.15;  // K, > 0: particles of sources without `temperature`
    SourceLocation where;
};

enum class LawKind { HertzMindlin, LinearSpring, HystereticSpring, RockyLinearHysteresis, Jkr };
enum class AdhesionKind { None, Constant, Linear };
// (The rolling model of an interaction is the engine's RollingLaw;
// kRollingModels in engine/materials.hpp lists them with their scene values.)

// interactions[].bond: bonded particles (force-laws.md 6.5).
struct BondDefScene {
    double radius_ratio = 1.0;          // R_B / min(R_i, R_j), (0, 1]
    double contact_radius_ratio = 1.0;  // bonded when |d| < ratio (R_i + R_j), >= 1
    double normal_stiffness = 0.0;      // S_n, N/m^3 > 0
    double shear_stiffness = 0.0;       // S_t, N/m^3 > 0
    double normal_strength = 0.0;       // sigma_max, Pa > 0
    double shear_strength = 0.0;        // tau_max, Pa > 0
    double formation_time = 0.0;        // t_bond, s, in [0, duration)
};

struct InteractionDefScene {
    std::string material_a, material_b;
    LawKind law = LawKind::HertzMindlin;
    double restitution = 0.5;                       // (0, 1]
    double friction = 0.5;                          // >= 0
    double rolling_friction = 0.0;                  // >= 0
    RollingLaw rolling_model = RollingLaw::Cdt;     // used when rolling_friction > 0
    std::optional<double> rolling_damping;          // epsd only: eta_r >= 0 (default 0.3)
    std::optional<double> characteristic_velocity;  // m/s > 0; linear spring only
    // hysteretic_spring (force-laws.md 6.9)
    std::optional<double> yield_strength;  // Pa > 0; empty = default rule (UNCONFIRMED)
    std::optional<double> damping_factor;  // b_n in [0, 1]
    std::optional<double> tangential_stiffness_factor;  // gamma_t > 0
    // rocky_linear_hysteresis (6.12)
    std::optional<double> unloading_floor;  // lambda in [0, 1)
    std::optional<bool>
        reload_with_loading_stiffness;  // reload_stiffness: loading (K_nl) | unloading (K_nu)
    std::optional<double> tangential_stiffness_ratio;  // r_K > 0
    // Linear cohesion (6.8), hertz_mindlin only.
    double cohesion_energy_density = 0.0;  // J/m^3 >= 0
    // Rocky elastic-frictional tangential law (6.14), rocky_linear_hysteresis only.
    bool rocky_tangential = false;           // tangential_model: rocky
    std::optional<double> dynamic_friction;  // mu_d in [0, friction]; default = friction
    // Rocky adhesion (6.13), rocky_linear_hysteresis only.
    AdhesionKind adhesion = AdhesionKind::None;
    double adhesion_distance = 0.0;         // delta_adh, m > 0
    double adhesion_force_fraction = 0.0;   // f_a >= 0 (constant)
    double adhesion_stiffness_ratio = 0.0;  // k_a in [0, 1] (linear)
    // JKR (6.7).
    double surface_energy = 0.0;       // gamma, J/m^2 >= 0
    std::optional<BondDefScene> bond;  // bonded particles (6.5), any law
    SourceLocation where;
};

// Prescribed motion. The constant part (velocity, rotation) is what every
// wall kind had from the start; the optional profiles below make it a
// general engine Motion (engine/motion.hpp), whose terms are composed in
// this fixed order: rotation (constant speed or speed table), angular
// oscillation, then translation (velocity), oscillation, path. Rotations
// therefore turn the body about axes that the later translations carry
// along (a drum spinning on a shaking table). Each profile may be limited
// to a time window [start, stop).
struct OscillationDef {
    Vec3 direction{1, 0, 0};  // translation: direction (unit after validation)
    Vec3 axis{0, 0, 1};       // angular: axis (unit after validation)
    Vec3 point{};             // angular: a point on the axis, m
    double amplitude = 0.0;   // m (translation) or rad (angular)
    double frequency = 0.0;   // Hz, > 0
    double phase = 0.0;       // rad
};

struct MotionDef {
    Vec3 velocity{};              // m/s
    Vec3 rotation_axis{0, 0, 1};  // unit after validation
    Vec3 rotation_point{};        // m
    double rotation_speed = 0.0;  // rad/s (signed, right-hand rule about the axis)
    // rotation.speed_table: [[t, omega], ...], t strictly increasing (s,
    // rad/s); replaces rotation.speed when given.
    std::vector<double> speed_table_times, speed_table_speeds;
    std::optional<OscillationDef> oscillation;          // motion.oscillation
    std::optional<OscillationDef> angular_oscillation;  // motion.angular_oscillation
    // motion.path: [[t, dx, dy, dz], ...] displacement waypoints (s, m),
    // t strictly increasing, linear in between, held outside.
    std::vector<double> path_times;
    std::vector<Vec3> path_displacements;
    double start = 0.0;   // s, motion.start: the whole motion begins here
    double stop = 1e300;  // s, motion.stop: and holds its pose from here
    // motion.reverse_at_force (N, > 0): a wall translating at `velocity`
    // (and nothing else) reverses when the particles push back on it with
    // this force along its direction of travel (a press driven to a target
    // force, then back).
    std::optional<double> reverse_at_force;
    // True when only the constant velocity and rotation are used.
    bool constant() const {
        return speed_table_times.empty() && !oscillation && !angular_oscillation &&
               path_times.empty() && start == 0.0 && stop == 1e300 && !reverse_at_force;
    }
};

// A Bullet rigid body behind a wall (walls[].body). Without it a wall is a
// boundary with prescribed motion only.
enum class BodyKindDef { Static, Kinematic, Dynamic };
enum class JointKindDef { None, Hinge, Slider, Fixed };

struct JointDef {
    JointKindDef kind = JointKindDef::None;
    Vec3 axis{0, 0, 1};                  // hinge / slider axis, world (unit after validation)
    Vec3 point{};                        // hinge: a point on the axis, world, m
    std::optional<double> lower, upper;  // limits: rad (hinge) or m (slider)
    // Linear spring-damper along the slider axis (slider only): F = -k (s - rest) - c s_dot.
    double stiffness = 0.0;  // N/m
    double damping = 0.0;    // N s/m
    double rest = 0.0;       // m, slider position where the spring is relaxed
};

struct BodyDef {
    BodyKindDef kind = BodyKindDef::Dynamic;
    std::optional<double> mass;          // kg; or from density x mesh volume
    std::optional<double> density;       // kg/m^3 (mesh walls with a closed mesh)
    std::optional<Vec3> center_of_mass;  // m, world at t = 0; default: the mesh's centroid
    std::optional<Vec3> inertia;  // kg m^2, principal moments about the centre of mass in world
                                  // axes at t = 0; default: from the mesh
    bool gravity = true;
    Vec3 force{};                         // N, constant external load through the centre of mass
    Vec3 torque{};                        // N m
    Vec3 velocity{}, angular_velocity{};  // initial, m/s and rad/s
    JointDef joint;
    int rigid_every = 1;  // Bullet steps once every this many DEM steps
    SourceLocation where;
};

enum class WallKind { Plane, Box, Cylinder, Mesh };

// Placement of a mesh file: x = rotation(scale x_file) + translate.
struct MeshPlacementDef {
    double scale = 1.0;         // file unit -> m (0.001 for a file in mm)
    Vec3 rotate_axis{0, 0, 1};  // unit after validation
    double rotate_angle = 0.0;  // rad
    Vec3 translate{};           // m
};

// walls[].wear (mesh walls): per-triangle wear, force-laws.md 6.3 and 6.4
// (engine/wear.hpp has the formulas and the deformation rule).
enum class NormalEnergyDef { LoadingOnly, AllSteps };
enum class WearRankingDef { ArchardDepth, NormalEnergy, TangentialEnergy };
struct WearDef {
    double archard_constant = 0.0;  // W = K / H, 1/Pa, >= 0 (0: relative wear only)
    NormalEnergyDef normal_energy = NormalEnergyDef::LoadingOnly;  // UNCONFIRMED point 6
    bool deform = false;            // move the vertices by the worn depth
    double deform_scale = 1.0;      // > 0, exaggeration of the displayed depth
    double deform_interval = 1e-2;  // s, > 0
    // Default: archard_depth with archard_constant > 0, else tangential_energy.
    WearRankingDef rank_by = WearRankingDef::ArchardDepth;
    double region_fraction = 0.5;  // (0, 1]
    int regions = 10;              // >= 1
    SourceLocation where;
};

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
    // mesh: STL, OBJ or PLY, path resolved against the scene's folder
    std::string file;
    MeshPlacementDef placement;
    // Conveyor (moving-plane model, force-laws.md 6.10): in-plane surface
    // velocity, world frame at t = 0, used only inside the contact law.
    Vec3 conveyor_velocity{};
    MotionDef motion;
    std::optional<BodyDef> body;
    std::optional<WearDef> wear;  // mesh walls only
    // Heat: a fixed wall temperature, K (> 0); none = adiabatic.
    std::optional<double> temperature;
    SourceLocation where;
};

enum class RegionKind { Box, Cylinder };

struct RegionDef {
    RegionKind kind = RegionKind::Box;
    Vec3 min{}, max{};  // box
    Vec3 center{};      // cylinder
    Vec3 axis{0, 0, 1};
    double radius = 0.0;
    double length = 0.0;
};

enum class DistributionKind { Constant, Uniform, Normal, Lognormal, Discrete };

// Radius distribution (by number, except Discrete, which is by mass fraction).
struct SizeDistributionDef {
    DistributionKind kind = DistributionKind::Constant;
    double value = 0.0;  // constant radius, m
    double min = 0.0;    // uniform bounds / truncation bounds for normal, lognormal, m
    double max = 0.0;
    double mean = 0.0;                   // normal: mean radius, m
    double std_dev = 0.0;                // normal: standard deviation, m
    double median = 0.0;                 // lognormal: median radius exp(mu), m
    double sigma = 0.0;                  // lognormal: standard deviation of ln(r), -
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
    double mass_rate = 0.0;  // kg/s
    double start = 0.0;      // s
    double stop = 1e300;     // s
    // file (CSV: x,y,z,radius[,material][,vx,vy,vz][,temperature]), path resolved against the
    // scene's folder
    std::string file;
    // Heat: initial temperature of the source's particles, K (> 0); none =
    // heat.initial_temperature (file sources: for rows without a temperature).
    std::optional<double> temperature;
    SourceLocation where;
};

// output.plots[]: a PNG of columns of series.csv or walls.csv.
struct PlotDef {
    std::string file;            // NAME.png in the output folder
    std::string title;           // default: the scene name and the file
    std::string x = "time";      // column on the x axis
    std::vector<std::string> y;  // columns on the y axis (one CSV for x and all y)
    // `x` given as a list: y[k] is drawn against x_each[k] (same length as y),
    // e.g. two presses' forces each against its own position.
    std::vector<std::string> x_each;
    std::string x_label;  // default: x, or the x_each columns
    std::string y_label;  // default: the y columns
    SourceLocation where;
};

struct OutputDef {
    double every = 0.0;      // s between ParaView frames; 0 = first and last only
    double log_every = 0.0;  // s between time-series rows; 0 = automatic (1/200 of the run)
    bool plot = true;  // write a PNG of the headline quantity with gnuplot (and the plots below)
    bool energy_audit =
        false;  // energy terms in series.csv and summary.json (engine/energy_audit.hpp)
    std::vector<PlotDef> plots;
};

struct Scene {
    int format_version = kFormatVersion;
    std::string name;
    std::string path;       // the scene file
    std::string directory;  // its folder, for relative paths
    std::uint64_t seed = 1;
    Vec3 gravity{0, 0, -9.81};
    Vec3 domain_min{}, domain_max{};  // particles leaving the domain are removed
    // time
    double duration = 0.0;     // s > 0
    std::optional<double> dt;  // s; empty = "auto"
    SourceLocation dt_where;   // where time.dt was given (for the too-large-step error)
    std::optional<double> characteristic_velocity;  // m/s; empty = estimated
    // neighbour search
    std::optional<double> skin;  // m; empty = 0.5 x smallest radius
    int sort_every = 20;
    std::vector<MaterialDef> materials;
    std::vector<InteractionDefScene> interactions;
    std::vector<WallDef> walls;
    std::vector<ParticleSourceDef> particles;
    OutputDef output;
    std::optional<HeatDef> heat;
};

}  // namespace grist::scene

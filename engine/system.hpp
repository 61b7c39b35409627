// The DEM system: particles, materials, walls and the time loop. One step is
// kick-drift (velocity Verlet), boundary poses at the new time, a neighbour
// rebuild when some particle or wall surface has moved far enough to break
// the skin guarantee, contact forces (one templated kernel per law batch),
// the layer-phased, thread-count-independent summation, and the closing
// kick. See docs/architecture.md.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "bonds.hpp"
#include "contacts.hpp"
#include "energy_audit.hpp"
#include "heat.hpp"
#include "materials.hpp"
#include "particles.hpp"
#include "vec3.hpp"
#include "walls.hpp"

namespace grist {

struct NeighborSettings {
    double skin = 0.0;    // m; candidates are kept while the gap is below the skin
    int sort_every = 20;  // spatial re-sort every this many rebuilds (0 = never)
};

struct Domain {
    Vec3 lo{-1e300, -1e300, -1e300};
    Vec3 hi{1e300, 1e300, 1e300};
    bool contains(const Vec3& x) const {
        return x.x >= lo.x && x.y >= lo.y && x.z >= lo.z && x.x <= hi.x && x.y <= hi.y &&
               x.z <= hi.z;
    }
};

// A particle whose state stopped being finite: where and when.
struct NonFiniteReport {
    ParticleId id = 0;
    std::uint64_t step = 0;
    double time = 0.0;
    std::string field;  // "position", "velocity", "angular_velocity" or "temperature"
};

// True when this CPU runs the AVX-512 contact kernels (checked once;
// engine/simd_kernels.hpp).
bool simd_kernels_supported();

// Chooses, step by step, between the thread team and the calling thread
// alone, by timing both (System::adaptive_threads). Each choice runs while
// it is the faster: every `period` steps the other one runs for kSample
// steps and is compared with the kSample steps just before; it takes over
// when it is at least kMargin faster. A probe that confirms the choice
// doubles the period (up to kMaxPeriod), a switch resets it, so a quiet
// machine soon pays almost nothing for the probes (under 0.2 % at the
// longest period) and a newly busy one is noticed within the period. Steps
// that rebuild the neighbour lists are not timed.
class TeamGovernor {
  public:
    static constexpr int kSample = 16;
    static constexpr std::uint64_t kFirstPeriod = 128, kMaxPeriod = 16384;
    static constexpr double kMargin = 0.95;

    bool use_team() const { return probing_ ? !team_ : team_; }
    // One timed step (seconds) run with use_team().
    void record(double seconds);
    // One step not timed (a rebuild) run with use_team().
    void count(bool team_step) {
        ++steps_;
        team_steps_ += team_step;
    }
    double team_fraction() const {
        return steps_ > 0 ? static_cast<double>(team_steps_) / static_cast<double>(steps_) : 0.0;
    }

  private:
    bool team_ = true;                         // the current choice
    bool probing_ = false;                     // running the other choice for one sample
    std::uint64_t until_probe_ = 2 * kSample;  // steps before the next probe
    std::uint64_t period_ = kFirstPeriod;
    int counted_ = 0;         // steps in the sample being taken
    double seconds_ = 0.0;    // their time
    double reference_ = 0.0;  // seconds per step of the current choice before the probe
    std::uint64_t steps_ = 0, team_steps_ = 0;
};

class System {
  public:
    ParticleStore particles;
    std::vector<Material> materials;
    InteractionTable table;
    std::vector<Wall> walls;
    Vec3 gravity{0, 0, -9.81};
    Domain domain;
    NeighborSettings neighbor;
    // Bonded particles (force-laws.md 6.5); empty and skipped unless some
    // material pair has a bond block.
    BondStore bonds;
    double dt = 1e-5;
    // Below this many particles every loop runs on the calling thread and
    // OpenMP is not entered at all (engine/parallel.hpp): waking a second
    // thread costs more than it saves. Which thread runs what never changes
    // the result, so this changes only speed (tests set 0 to exercise threads).
    std::size_t min_parallel_particles = 2048;
    // Threads on a shared machine (docs/architecture.md, "Threads on a shared
    // machine"): every barrier of a step waits for the slowest thread, so
    // while another process takes a core a team is slower than one thread.
    // When true the steps time themselves and run on the calling thread
    // while that is faster, trying the other choice now and then
    // (TeamGovernor). The results are the same bits either way; only the
    // speed changes (`grist run --fixed-threads` turns it off).
    bool adaptive_threads = true;
    // Energy audit (scene key output.energy_audit, engine/energy_audit.hpp):
    // set before initialize(); off runs exactly the unaudited kernels.
    bool energy_audit = false;
    // The AVX-512 law passes, where the CPU supports them
    // (engine/simd_kernels.hpp). They give the same bits as the scalar
    // passes, so this changes only speed (`grist run --no-simd`).
    bool simd_kernels = true;
    double time = 0.0;
    std::uint64_t step_count = 0;

    // Called once all particles, walls and materials are in place (and again
    // after particles are added or removed from outside the step loop).
    void initialize();

    // Advances one time step. Returns false, and fills `nonfinite`, if a
    // particle's state became NaN or Inf; the state is then not usable.
    bool step();

    // Heat conduction (force-laws.md 6.6), set by enable_heat(): one
    // conduction pass after the contact forces of every step. Empty = off.
    std::optional<HeatConduction> heat;

    // Adds a sphere with a fresh stable id; forces a neighbour rebuild.
    // `temperature` (K) is used only when heat is on.
    ParticleId add_sphere(const Vec3& x, const Vec3& v, const Vec3& omega, double radius,
                          std::uint16_t material, double temperature = 0.0);

    // Whether a sphere at x of radius r would touch any wall at its current
    // pose (a mesh's triangles, or a primitive's features); the particle
    // factories use it so fills and streams never start inside equipment.
    bool overlaps_wall(const Vec3& x, double r) const;

    // Called at the start of every step with the step's end time, before the
    // drift; used by stream insertion. Particles it adds join this step.
    std::function<void(System&)> before_step;

    // Diagnostics.
    double kinetic_energy() const;  // J, translational + rotational, order-independent sum
    double max_overlap_ratio() const { return max_overlap_ratio_; }  // over the run, delta/R_min
    double current_max_overlap_ratio() const { return current_overlap_ratio_; }
    // The audit's cumulative terms (all zero unless energy_audit).
    const EnergyAudit& energy() const { return audit_; }
    std::uint64_t rebuild_count() const { return rebuilds_; }
    std::uint64_t mesh_rebuild_count() const { return mesh_rebuilds_; }  // mesh candidates only
    std::uint64_t removed_count() const { return removed_; }
    std::size_t active_pair_contacts() const;
    std::size_t active_wall_contacts() const;
    // Share of the steps run on a team of two or more threads (1 without
    // adaptive_threads when the scene is large enough for threads, 0 when it
    // is not or only one thread is allowed).
    double team_step_fraction() const { return governor_.team_fraction(); }
    const PairContacts& pairs() const { return pairs_; }
    const WallContacts& wall_contacts() const { return wall_contacts_; }
    const MeshContacts& mesh_contacts() const { return mesh_contacts_; }
    const std::optional<NonFiniteReport>& nonfinite() const { return nonfinite_; }
    ParticleId next_id() const { return next_id_; }

    // Exposed for tests: rebuild the contact lists now (history carried over,
    // forces untouched), optionally with a spatial re-sort.
    void force_rebuild(bool resort);

    // Worn-mesh deformation (force-laws.md 6.4, engine/wear.hpp): moves the
    // vertices of every mesh wall with wear.settings.deform to their worn
    // positions now, rebuilds its triangle grid and schedules a neighbour
    // rebuild (new mesh candidates). step() calls it for each such wall once
    // deform_interval has passed since its last deformation and its worn
    // volume has grown. Returns how many walls moved.
    int deform_worn_meshes(bool only_due = false);

  private:
    void rebuild(bool resort);
    void build_pairs(const std::vector<std::uint32_t>& cell_start,
                     const std::vector<std::uint32_t>& cell_items, const std::array<int, 3>& dims,
                     const Vec3& grid_lo, double cell_size);
    void build_wall_contacts();
    void build_mesh_contacts();
    // The mesh groups before a rebuild, indexed by (stable particle id, wall).
    struct MeshHistory {
        MeshContacts groups;
        KeyedHistory index;
    };
    MeshHistory save_mesh_history();
    void carry_mesh_history(const MeshHistory& h);
    void rebuild_mesh_groups(double particle_displacement);
    // forces_preset: force = m g and torque = 0 were already set (by the drift).
    // defer_wall_gather: leave the wall-contact slots for the caller to add
    // (the closing kick does it in its own pass).
    void compute_forces(double history_dt, bool forces_preset = false,
                        bool defer_wall_gather = false);
    // load_dt: time the loads act for (per-triangle impulses; 0 = none).
    void accumulate_wall_loads(double load_dt);
    // Per-triangle wear of the live mesh contacts (walls with wear only),
    // in group order: the same sums on any thread count.
    void accumulate_mesh_wear(double load_dt);
    // Adds particle p's wall and mesh contact terms in slot order.
    void gather_wall_terms(std::size_t p, Vec3& f, Vec3& t) const;
    bool report_nonfinite();
    bool advance();  // one step, the body of step()
    // Energy audit: sums the contacts' terms of the force pass just done, in
    // list order (thread-count independent), and the bonds' stored energy.
    // accumulate = false (initialize): only the stored energies, the
    // per-step terms of a force pass with dt = 0 are not work done.
    void collect_audit(bool accumulate);
    double domain_reach() const;

    PairContacts pairs_;
    std::array<int, 3> grid_axes_{0, 1, 2};  // cell numbering: fastest .. slowest axis
    std::vector<int> layer_owner_;           // compute_forces: (law, layer) -> thread
    std::vector<std::vector<std::uint32_t>>
        pair_search_scratch_;             // build_pairs: partners found per chunk
    std::vector<Vec3> wall_load_chunks_;  // scratch of accumulate_wall_loads
    bool any_wear_ = false;               // some wall has wear (set by initialize)
    bool any_deform_ = false;             // some wall's wear deforms its mesh
    bool parallel_eligible_ = false;      // at least min_parallel_particles at the last rebuild
    bool parallel_ = false;               // this step runs its loops on a team of threads
    TeamGovernor governor_;
    WallContacts wall_contacts_;
    MeshContacts mesh_contacts_;
    std::vector<Vec3> reference_position_;  // positions at the last rebuild
    double reference_time_ = 0.0;
    double max_displacement2_ = 0.0;
    bool rebuild_pending_ = true;
    std::uint64_t rebuilds_ = 0;
    std::uint64_t mesh_rebuilds_ = 0;
    double mesh_reference_displacement_ =
        0.0;  // particle displacement at the last mesh-only rebuild
    std::uint64_t removed_ = 0;
    double range_margin_ =
        0.0;  // largest interaction range beyond contact (JKR, Rocky adhesion), m
    ParticleId next_id_ = 0;
    double max_overlap_ratio_ = 0.0;
    double current_overlap_ratio_ = 0.0;
    std::optional<NonFiniteReport> nonfinite_;
    EnergyAudit audit_;
    bool audit_started_ = false;  // the t = 0 energies are recorded
};

// Turns heat on for `s` (once its particles, walls and materials are in
// place): the particle store becomes thermal with every particle present at
// `initial_temperature` (K), and `heat` is checked (one conductivity and
// specific heat per material, one temperature per wall, std::invalid_argument
// otherwise).
void enable_heat(System& s, HeatConduction heat, double initial_temperature);

}  // namespace grist

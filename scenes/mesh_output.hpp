// Geometry frames for ParaView: a mesh wall in its current pose with its
// per-triangle loads as cell data, one .vtp per wall and frame, listed in
// geometry.pvd beside particles.pvd so moving equipment moves in ParaView.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "output.hpp"
#include "walls.hpp"

namespace grist::output {

// Writes `wall` (kind Mesh) at its current pose: points in world
// coordinates, one polygon per triangle, cell data normal_force,
// shear_force, pressure (normal force / area), normal_impulse and
// shear_impulse (see docs/outputs.md), field data TIME and TimeValue.
// ASCII VTK XML: meshes are small next to the particle frames, and the
// files stay readable. Written atomically.
// Walls with wear add archard_depth, worn_volume, normal_energy,
// tangential_energy, cumulative_normal_force and cumulative_tangential_force.
void write_mesh_vtp(const std::filesystem::path& file, const Wall& wall, double time);

// End-of-run wear of one wall (force-laws.md 6.3, 6.4): totals and its
// ranked regions (engine/wear.hpp, worn_regions), centroids in world
// coordinates at the wall's final pose.
struct WallWearSummary {
    std::string wall;
    WearRanking ranking = WearRanking::ArchardDepth;
    WearTotals totals;
    std::vector<WearRegion> regions;
    std::uint64_t deformations = 0;
};
std::vector<WallWearSummary> summarize_wear(const std::vector<Wall>& walls);
// wear_summary.csv (docs/outputs.md): one row per region, ranked per wall. Atomic.
void write_wear_summary_csv(const std::filesystem::path& file,
                            const std::vector<WallWearSummary>& walls);
// The "wear" block of summary.json: one object per wall.
JsonObject wear_summary_json(const std::vector<WallWearSummary>& walls);
// The console table printed at the end of a run.
std::string wear_summary_text(const std::vector<WallWearSummary>& walls);

}  // namespace grist::output

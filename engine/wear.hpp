// Wear of mesh walls: per triangle, the EDEM relative-wear accumulators
// (force-laws.md 6.3: normal and tangential energy, cumulative normal and
// tangential force) and Archard wear (6.4: worn volume and depth), the
// optional deformation of the mesh by the worn depth, and the ranking of
// the most worn regions for the run summary. A wall without wear carries no
// MeshWear and costs nothing: the contact kernels never look at it; the
// accumulation is a separate pass over the live mesh contact slots that
// runs only when some wall has wear (System::accumulate_mesh_wear).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mesh.hpp"
#include "vec3.hpp"

namespace grist {

// Which steps add to the normal energy E_n (force-laws.md 6.3).
// UNCONFIRMED (force-laws.md section 9 point 6): EDEM accumulating E_n only
// while loading is inferred from its remark that v_n < 0 when loading;
// "all steps" adds the unloading half too (twice the loading value for an
// elastic impact).
enum class NormalEnergyRule : std::uint8_t { LoadingOnly, AllSteps };

// The per-triangle field that ranks the most worn regions.
enum class WearRanking : std::uint8_t {
    ArchardDepth,      // m; a region's weight is its worn volume
    NormalEnergy,      // E_n per area, J/m^2; weight: E_n
    TangentialEnergy,  // E_t per area, J/m^2; weight: E_t
};

struct WearSettings {
    double archard_constant = 0.0;  // W = K / H, 1/Pa (force-laws.md 6.4); 0 = relative wear only
    NormalEnergyRule normal_energy = NormalEnergyRule::LoadingOnly;
    // Deformation: vertex v moves to X_v - deform_scale * d_v * N_v from its
    // original position X_v, where d_v is the area-weighted mean Archard
    // depth of the triangles at v and N_v the unit area-weighted mean of
    // their original normals (move_worn_vertices). Applied at most once
    // every deform_interval seconds of simulated time.
    bool deform = false;
    double deform_scale = 1.0;      // 1 = true depth; > 1 exaggerates it
    double deform_interval = 1e-2;  // s
    // Regions of the summary: connected (edge-sharing) triangles whose
    // ranking field is at least region_fraction of the wall's maximum; the
    // region_count heaviest are listed.
    WearRanking ranking = WearRanking::ArchardDepth;
    double region_fraction = 0.5;
    int region_count = 10;
};

// The accumulators of one mesh wall, one entry per triangle.
struct MeshWear {
    WearSettings settings;
    std::vector<double> normal_energy;                // E_n, J
    std::vector<double> tangential_energy;            // E_t, J
    std::vector<double> cumulative_normal_force;      // Fn_cum = sum over steps of |F_n|, N
    std::vector<double> cumulative_tangential_force;  // Ft_cum = sum over steps of |F_t|, N
    std::vector<double> worn_volume;                  // Archard Q, m^3
    std::vector<double> depth;                        // Archard depth Q / A_tri, m
    // The undeformed mesh (body frame): its areas divide the worn volume,
    // its vertices and normals are what deformation moves from.
    std::shared_ptr<const geometry::TriangleMesh> original;
    double last_deform_time = 0.0;  // s
    double deformed_volume = 0.0;   // m^3, total worn volume at the last deformation
    std::uint64_t deformations = 0;
    double max_vertex_move = 0.0;  // m, largest vertex displacement at the last deformation

    MeshWear(const WearSettings& s, std::shared_ptr<const geometry::TriangleMesh> mesh);
};

// One step of one particle-triangle contact (force-laws.md 6.3 and 6.4):
//   E_n    += |F_n delta_dot| dt   (loading only: delta_dot > 0, unless AllSteps)
//   E_t    += |dot(F_t, v_t)| dt
//   Fn_cum += |F_n|,  Ft_cum += |F_t|
//   dQ = W |F_n| |v_t| dt,  Q += dQ,  depth += dQ / A_tri (A_tri of the original mesh)
// force: on the particle, N; normal: unit, particle centre -> surface;
// contact_velocity: of the particle's contact point relative to the wall
// (what the law saw), so delta_dot = dot(contact_velocity, normal) and
// v_t = contact_velocity - delta_dot normal.
void add_contact_wear(MeshWear& wear, std::uint32_t triangle, const Vec3& force, const Vec3& normal,
                      const Vec3& contact_velocity, double dt);

// Vertex positions of the worn mesh (body frame), by the rule of
// WearSettings::deform; also returns the largest displacement in *max_move.
std::vector<Vec3> move_worn_vertices(const MeshWear& wear, double* max_move = nullptr);

// One ranked region of a worn wall. Centroids are area-weighted, in the
// frame of `to_world` (see worn_regions); depth statistics are area-weighted
// over the region's triangles.
struct WearRegion {
    std::size_t triangles = 0;
    std::uint32_t first_triangle = 0;  // smallest triangle id (stable tie-break)
    Vec3 centroid{};                   // m
    double area = 0.0;                 // m^2 (original mesh)
    double max_depth = 0.0;            // m
    double mean_depth = 0.0;           // m, area-weighted
    double worn_volume = 0.0;          // m^3
    double normal_energy = 0.0;        // J
    double tangential_energy = 0.0;    // J
    double weight = 0.0;               // the ranking total: worn volume (m^3) or energy (J)
};

// The wall's regions by its settings: triangles whose ranking field
// (depth, or energy per area) is > 0 and >= region_fraction x its maximum,
// joined across shared edges, heaviest first (ties: smaller first
// triangle), at most region_count. Centroids are mapped by
// rotation * x + origin (the wall's pose).
std::vector<WearRegion> worn_regions(const MeshWear& wear, const Mat3& rotation,
                                     const Vec3& origin);

// Wall totals.
struct WearTotals {
    double max_depth = 0.0, worn_volume = 0.0, normal_energy = 0.0, tangential_energy = 0.0;
    double cumulative_normal_force = 0.0, cumulative_tangential_force = 0.0;
};
WearTotals wear_totals(const MeshWear& wear);

}  // namespace grist

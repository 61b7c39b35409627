// Turns a validated Scene into a ready-to-run coupled Simulation: materials
// and the interaction table, walls with their motion, particle sources
// (fills, streams, particle files), the neighbour skin and the time step.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "factories.hpp"
#include "mesh.hpp"
#include "scene_def.hpp"
#include "simulation.hpp"
#include "timestep.hpp"

namespace grist::scene {

// A problem found while building (a region too small for its fill, a bad
// row in a particle file, a time step above the stable limit), located in
// the scene or particle file.
class BuildError : public std::runtime_error {
  public:
    BuildError(SourceLocation where, const std::string& message);
    SourceLocation where;
    std::string detail;
};

struct BuildOptions {
    bool allow_large_dt = false;  // --allow-large-dt: accept a dt above the limit
};

struct BuiltScene {
    std::vector<std::shared_ptr<StreamInserter>> streams;
    TimeStepEstimate estimate;
    bool dt_auto = true;
    std::vector<std::string> material_names;
    std::vector<std::string> warnings;
    // One line per mesh wall (triangles, vertices, what was dropped or is
    // open), for `grist check` and the run log, and the full reports.
    std::vector<std::string> mesh_notes;
    std::vector<geometry::MeshReport> mesh_reports;
};

BuiltScene build_simulation(const Scene& scene, coupling::Simulation& sim,
                            const BuildOptions& options = {});

// Reads a particle CSV (header with x,y,z,radius and optional material,
// vx,vy,vz, temperature) into the system. Material names resolve against
// `material_names`; rows without a material column use `default_material`.
// The temperature column (K, > 0) is read only when the system has heat on;
// without the column particles start at `default_temperature`.
std::size_t read_particle_csv(const std::string& path, System& system,
                              const std::vector<std::string>& material_names,
                              std::uint16_t default_material, const SourceLocation& where,
                              double default_temperature = 0.0);

}  // namespace grist::scene

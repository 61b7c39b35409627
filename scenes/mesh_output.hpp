// Geometry frames for ParaView: a mesh wall in its current pose with its
// per-triangle loads as cell data, one .vtp per wall and frame, listed in
// geometry.pvd beside particles.pvd so moving equipment moves in ParaView.
#pragma once

#include <filesystem>
#include <string>

#include "walls.hpp"

namespace grist::output {

// Writes `wall` (kind Mesh) at its current pose: points in world
// coordinates, one polygon per triangle, cell data normal_force,
// shear_force, pressure (normal force / area), normal_impulse and
// shear_impulse (see docs/outputs.md), field data TIME and TimeValue.
// ASCII VTK XML: meshes are small next to the particle frames, and the
// files stay readable. Written atomically.
void write_mesh_vtp(const std::filesystem::path& file, const Wall& wall, double time);

}  // namespace grist::output

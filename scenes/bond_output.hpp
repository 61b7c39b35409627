// Bond frames for ParaView: every intact bond as a line between its two
// particle centres with its loads as cell data, one .vtp per particle frame,
// listed in bonds.pvd, so the breaking of a bonded agglomerate can be watched
// beside particles.pvd. Written only by scenes with bonds (force-laws.md 6.5).
#pragma once

#include <filesystem>

#include "bonds.hpp"
#include "particles.hpp"

namespace grist::output {

// Points: the centres of i and j of each bond (2 k, 2 k + 1); one line cell
// per bond; cell data normal_force (f_n, N, compression > 0), shear_force
// (|F_t|, N), normal_stress (sigma, Pa), shear_stress (tau, Pa) and
// utilisation (max(sigma / sigma_max, tau / tau_max), breaks at 1), see
// docs/outputs.md; field data TIME and TimeValue. ASCII VTK XML, written
// atomically. Throws std::runtime_error if a value is not finite.
void write_bonds_vtp(const std::filesystem::path& file, const BondStore& bonds,
                     const ParticleStore& particles, double time);

}  // namespace grist::output

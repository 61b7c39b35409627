// Helpers shared by the physics tests: build a System by hand with a few
// materials, one interaction definition for every pair, and no scene file.
#pragma once

#include <numbers>
#include <vector>

#include "system.hpp"

namespace grist::testing {

inline double sphere_mass(double r, double density) {
    return density * (4.0 / 3.0) * std::numbers::pi * r * r * r;
}

// A system whose materials all interact with `def`; gravity off unless set.
inline System make_system(const std::vector<Material>& materials, const InteractionDef& def,
                          double dt, double skin) {
    System s;
    s.materials = materials;
    std::vector<InteractionDef> defs(materials.size() * materials.size(), def);
    s.table = InteractionTable(s.materials, defs);
    s.gravity = Vec3{};
    s.dt = dt;
    s.neighbor.skin = skin;
    return s;
}

// A material stiff enough to act as a rigid wall (E* -> E/(1 - nu^2) of the particle).
inline Material rigid_material() { return Material{"rigid", 7800.0, 1e40, 0.3}; }

}  // namespace grist::testing

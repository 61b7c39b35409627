// A simulation = the DEM system plus the rigid-body world it is coupled to.
// The scenes layer drives a Simulation; each step advances the DEM and then
// Bullet by the same dt.
#pragma once

#include "rigid_world.hpp"
#include "system.hpp"

namespace grist::coupling {

class Simulation {
public:
    System dem;
    RigidWorld rigid;

    // Returns false when the DEM state became non-finite (see System::step).
    bool step();
};

}  // namespace grist::coupling

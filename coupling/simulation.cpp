// Advances the coupled DEM and rigid-body world by one DEM step.
#include "simulation.hpp"

namespace grist::coupling {

bool Simulation::step() {
    if (!dem.step()) return false;
    rigid.step(dem.dt);
    return true;
}

}  // namespace grist::coupling

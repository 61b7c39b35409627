// A simulation = the DEM system plus the rigid-body world it is coupled to.
// The scenes layer drives a Simulation. Walls that are Bullet bodies are
// linked to them: a dynamic body's wall takes its pose from Bullet, and its
// contact load goes back to Bullet as the body's wrench; a kinematic body
// follows its wall's prescribed motion (the DEM evaluates it exactly) so
// joints attached to it see it move.
//
// Ordering (one DEM step from t to t + dt): Bullet is always one step ahead.
// Before the DEM step each dynamic wall is put where Bullet has the body at
// t + dt; the DEM computes the contact forces at t + dt; those loads go to
// Bullet, which then advances the bodies from t + dt to t + 2 dt. Each body
// therefore receives the impulse F(t_k) dt for every DEM time t_k, the same
// forces the particles receive: momentum is exchanged exactly (to round-off).
#pragma once

#include <cstddef>
#include <vector>

#include "rigid_world.hpp"
#include "system.hpp"

namespace grist::coupling {

struct BodyLink {
    BodyId body;
    std::size_t wall = 0;  // index into System::walls
    BodyKind kind = BodyKind::Dynamic;
};

class Simulation {
  public:
    System dem;
    RigidWorld rigid;
    std::vector<BodyLink> links;

    // After dem.initialize() and once every body and link is in place: hands
    // the loads at t = 0 to Bullet and takes its first step (to t = dt).
    void initialize();

    // Returns false when the DEM state became non-finite (see System::step).
    bool step();

  private:
    void advance_rigid();
};

}  // namespace grist::coupling

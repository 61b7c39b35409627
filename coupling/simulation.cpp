// Advances the coupled DEM and rigid-body world by one DEM step (the order
// and why it exchanges momentum exactly: simulation.hpp).
#include "simulation.hpp"

#include <limits>

namespace grist::coupling {

void Simulation::advance_rigid() {
    // Kinematic bodies: the state at the end of the coming rigid step.
    const double t_next = dem.time + dem.dt;
    for (const BodyLink& link : links) {
        const Wall& wall = dem.walls[link.wall];
        if (link.kind == BodyKind::Kinematic) {
            const Wall::Pose p = wall.prescribed_pose(t_next);
            rigid.set_kinematic_state(link.body, p.rotation, p.origin, p.velocity,
                                      p.angular_velocity);
        } else if (link.kind == BodyKind::Dynamic) {
            // The wall's load is about its origin, which is the body's centre of mass.
            rigid.add_wrench(link.body, wall.force, wall.torque);
        }
    }
    rigid.step(dem.dt);
}

void Simulation::initialize() {
    if (!links.empty()) advance_rigid();
}

bool Simulation::step() {
    const double t_next = dem.time + dem.dt;
    for (const BodyLink& link : links)
        if (link.kind == BodyKind::Dynamic) {
            const BodyState s = rigid.state_at(link.body, t_next);
            dem.walls[link.wall].set_pose(s.rotation, s.com_position, s.velocity,
                                          s.angular_velocity);
        }
    if (!dem.step()) return false;
    // Presses driven to a target force: once the particles push back along
    // the travel with that force, the travel reverses from this instant (a
    // translation of -2 v from now on, so the pose stays continuous).
    for (Wall& w : dem.walls) {
        if (w.reverse_at_force <= 0.0 || w.reversed_at >= 0.0 || dem.time < w.reverse_after)
            continue;
        const Vec3 travel = unit_or_zero(w.reverse_velocity);
        if (-dot(w.force, travel) >= w.reverse_at_force) {
            w.reversed_at = dem.time;
            w.profile.add(MotionTerm::translation(-2.0 * w.reverse_velocity)
                              .active_between(dem.time, std::numeric_limits<double>::infinity()));
        }
    }
    if (!links.empty())
        advance_rigid();
    else
        rigid.step(dem.dt);
    return true;
}

}  // namespace grist::coupling

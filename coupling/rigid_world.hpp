// The Bullet side of Grist: a double-precision dynamics world that will hold
// the rigid bodies (kinematic and dynamic equipment) coupled to the DEM.
// Bullet types stay inside coupling/ (pimpl), so no other layer sees them.
#pragma once

#include <cstddef>
#include <memory>

namespace grist::coupling {

class RigidWorld {
public:
    RigidWorld();
    ~RigidWorld();
    RigidWorld(const RigidWorld&) = delete;
    RigidWorld& operator=(const RigidWorld&) = delete;

    // sizeof(btScalar) == 8: the build links Bullet's -float64 libraries.
    static bool double_precision();
    std::size_t body_count() const;
    // One Bullet step of exactly dt (stepSimulation(dt, 0): no accumulator,
    // which would drop forces; see shared/docs/dependency-notes.md section 1).
    void step(double dt);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace grist::coupling

// Owns the Bullet dynamics world (double precision).
#include "rigid_world.hpp"

#include <btBulletDynamicsCommon.h>

namespace grist::coupling {

struct RigidWorld::Impl {
    btDefaultCollisionConfiguration configuration;
    btCollisionDispatcher dispatcher{&configuration};
    btDbvtBroadphase broadphase;
    btSequentialImpulseConstraintSolver solver;
    btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &configuration};
};

RigidWorld::RigidWorld() : impl_(std::make_unique<Impl>()) {
    impl_->world.setGravity(btVector3(0, 0, 0));
}

RigidWorld::~RigidWorld() = default;

bool RigidWorld::double_precision() { return sizeof(btScalar) == 8; }

std::size_t RigidWorld::body_count() const {
    return static_cast<std::size_t>(impl_->world.getNumCollisionObjects());
}

void RigidWorld::step(double dt) {
    if (body_count() > 0) impl_->world.stepSimulation(dt, 0);
}

}  // namespace grist::coupling

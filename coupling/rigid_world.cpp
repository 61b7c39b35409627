// Owns the Bullet dynamics world (double precision) and translates between
// Grist's body specs, joints, springs and wrenches and Bullet's objects. The
// rules it follows (one internal step per rigid step, impulse averaging,
// no sleeping, no body-body collision) are explained in rigid_world.hpp.
#include "rigid_world.hpp"

#include <LinearMath/btTransformUtil.h>
#include <btBulletDynamicsCommon.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace grist::coupling {
namespace {

btVector3 to_bullet(const Vec3& v) {
    return btVector3(v.x, v.y, v.z);
}
Vec3 from_bullet(const btVector3& v) {
    return {v.x(), v.y(), v.z()};
}

btMatrix3x3 to_bullet(const Mat3& r) {
    return btMatrix3x3(r.m[0][0], r.m[0][1], r.m[0][2], r.m[1][0], r.m[1][1], r.m[1][2], r.m[2][0],
                       r.m[2][1], r.m[2][2]);
}
Mat3 from_bullet(const btMatrix3x3& b) {
    Mat3 r;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) r.m[i][j] = b[i][j];
    return r;
}

Mat3 times_transpose(const Mat3& a, const Mat3& b) {
    return a * b.transposed();
}

bool is_rotation(const Mat3& r) {
    const Mat3 rtr = r.transposed() * r;
    double off = 0.0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) off = std::max(off, std::fabs(rtr.m[i][j] - (i == j ? 1 : 0)));
    const double det = r.m[0][0] * (r.m[1][1] * r.m[2][2] - r.m[1][2] * r.m[2][1]) -
                       r.m[0][1] * (r.m[1][0] * r.m[2][2] - r.m[1][2] * r.m[2][0]) +
                       r.m[0][2] * (r.m[1][0] * r.m[2][1] - r.m[1][1] * r.m[2][0]);
    return off < 1e-9 && det > 0.0;
}

// A rotation whose first column is the unit vector `e` (Bullet's slider
// axis is the frame's x axis): a cyclic permutation of frame_with_z_axis.
Mat3 frame_with_x_axis(const Vec3& e) {
    const Mat3 z = frame_with_z_axis(e);  // columns e1, e2, e
    Mat3 r;
    for (int i = 0; i < 3; ++i) {
        r.m[i][0] = z.m[i][2];
        r.m[i][1] = z.m[i][0];
        r.m[i][2] = z.m[i][1];
    }
    return r;
}

Vec3 unit_axis(const Vec3& v, const char* what) {
    const double n = norm(v);
    if (!(n > 0.0) || !std::isfinite(n))
        throw std::invalid_argument(std::string("rigid world: ") + what + " must be nonzero");
    return (1.0 / n) * v;
}

bool finite(const Vec3& v) {
    return all_finite(v);
}

// The pose Bullet reads from a kinematic body at each step.
struct PoseMotionState final : btMotionState {
    btTransform pose = btTransform::getIdentity();
    void getWorldTransform(btTransform& out) const override { out = pose; }
    void setWorldTransform(const btTransform&) override {}
};

}  // namespace

struct RigidWorld::Impl {
    struct Body {
        BodySpec spec;
        // Columns: the principal axes of the inertia in the body frame, so
        // Bullet's frame is R_bullet = R_body * principal (identity when the
        // given tensor is diagonal).
        Mat3 principal{};
        bool diagonal = true;
        std::unique_ptr<PoseMotionState> motion_state;  // kinematic only
        std::unique_ptr<btRigidBody> rigid;
        BodyState set_state;  // static and kinematic: the last pose set
        // Kinematic: pose at the start of the coming rigid step, pose in the
        // current solve, and the average velocities over the rigid step.
        btTransform step_start = btTransform::getIdentity();
        btTransform solve_pose = btTransform::getIdentity();
        btVector3 mean_velocity{0, 0, 0}, mean_angular_velocity{0, 0, 0};
        double smallest_moment = 0.0;       // dynamic: smallest principal moment of inertia
        Vec3 force{}, torque{};             // this DEM step
        Vec3 impulse{}, angular_impulse{};  // since the last rigid step
    };
    struct Joint {
        JointSpec spec;
        std::unique_ptr<btTypedConstraint> constraint;
        std::unique_ptr<btJointFeedback> feedback;
    };
    struct Spring {
        SpringSpec spec;
        Vec3 body_anchor_local{}, base_anchor_local{}, axis_local{};  // in the Bullet frames
    };

    btDefaultCollisionConfiguration configuration;
    btCollisionDispatcher dispatcher{&configuration};
    btDbvtBroadphase broadphase;
    btSequentialImpulseConstraintSolver solver;
    btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &configuration};
    btEmptyShape empty_shape;
    // The world as a joint partner: a static body at the identity pose, not
    // added to the world (what btTypedConstraint::getFixedBody() is, but owned).
    btRigidBody ground{btRigidBody::btRigidBodyConstructionInfo(0.0, nullptr, nullptr)};

    std::vector<Body> bodies;
    std::vector<Joint> joints;
    std::vector<Spring> springs;
    Vec3 gravity{};
    int rigid_every = 1;
    int calls_since_rigid = 0;
    double elapsed_since_rigid = 0.0;
    double time = 0.0;
    double state_time = 0.0;

    Impl() {
        world.setGravity(btVector3(0, 0, 0));
        world.setInternalTickCallback(&Impl::before_solve, this, /*isPreTick=*/true);
    }

    // Bullet's saveKinematicState() moves each kinematic body to its new
    // (end-of-step) pose and sets its velocity to the finite difference over
    // the step, before the constraint solve, while the dynamic bodies are
    // still at the start of the step. A joint to a kinematic body then sees
    // a false position error of one step's motion, and Baumgarte
    // stabilisation drives the jointed body one step ahead (measured: 2e-5 m
    // at 2 cm/s and 1 ms). So each solve runs with the kinematic bodies at
    // their pose at the start of that (sub)step and their average velocity
    // over the rigid step; step() restores the end pose afterwards.
    static void before_solve(btDynamicsWorld* dynamics, btScalar) {
        auto& self = *static_cast<Impl*>(dynamics->getWorldUserInfo());
        for (Body& b : self.bodies)
            if (b.spec.kind == BodyKind::Kinematic) {
                b.rigid->setWorldTransform(b.solve_pose);
                b.rigid->setLinearVelocity(b.mean_velocity);
                b.rigid->setAngularVelocity(b.mean_angular_velocity);
            }
    }

    // Kinematic pose `elapsed` seconds into the rigid step, moving from the
    // start pose with the average velocities (reaches the end pose at T).
    static btTransform kinematic_pose_after(const Body& b, double elapsed) {
        const Vec3 omega = from_bullet(b.mean_angular_velocity);
        const double rate = norm(omega);
        Mat3 r = from_bullet(b.step_start.getBasis());
        if (rate > 0.0) r = rotation_about_axis((1.0 / rate) * omega, rate * elapsed) * r;
        return btTransform(to_bullet(r), b.step_start.getOrigin() + elapsed * b.mean_velocity);
    }
    ~Impl() {
        for (Joint& j : joints) world.removeConstraint(j.constraint.get());
        for (Body& b : bodies) world.removeRigidBody(b.rigid.get());
    }

    Body& body(BodyId id) {
        if (id.index >= bodies.size()) throw std::out_of_range("rigid world: unknown body id");
        return bodies[id.index];
    }
    const Body& body(BodyId id) const {
        if (id.index >= bodies.size()) throw std::out_of_range("rigid world: unknown body id");
        return bodies[id.index];
    }
    btRigidBody& partner(const std::optional<BodyId>& id) { return id ? *body(*id).rigid : ground; }

    // The pose a body has for the solve and the spring forces: Bullet's for
    // static and dynamic bodies, the start-of-substep pose for kinematic ones
    // (Bullet's own is already the end pose then), identity for the world.
    btTransform pose_of(const std::optional<BodyId>& id) const {
        if (!id) return btTransform::getIdentity();
        const Body& b = body(*id);
        return b.spec.kind == BodyKind::Kinematic ? b.solve_pose
                                                  : b.rigid->getCenterOfMassTransform();
    }

    // Body-frame state from Bullet's principal-frame transform.
    BodyState read(const Body& b) const {
        if (b.spec.kind == BodyKind::Static) return b.set_state;
        const btTransform& t = b.rigid->getCenterOfMassTransform();
        BodyState s;
        const Mat3 r_bullet = from_bullet(t.getBasis());
        s.rotation = b.diagonal ? r_bullet : times_transpose(r_bullet, b.principal);
        s.com_position = from_bullet(t.getOrigin());
        if (b.spec.kind == BodyKind::Kinematic) {
            s.velocity = b.set_state.velocity;
            s.angular_velocity = b.set_state.angular_velocity;
        } else {
            s.velocity = from_bullet(b.rigid->getLinearVelocity());
            s.angular_velocity = from_bullet(b.rigid->getAngularVelocity());
        }
        return s;
    }

    // A point and the velocity of the material there, for a body or the world.
    struct Point {
        Vec3 position, velocity;
    };
    // Kinematic bodies are taken as in the solve (pose at the start of the
    // substep, average velocities over the rigid step).
    Point material_point(const std::optional<BodyId>& id, const Vec3& local) const {
        if (!id) return {local, {}};
        const btTransform t = pose_of(id);
        const Vec3 com = from_bullet(t.getOrigin());
        const Vec3 x = from_bullet(t * to_bullet(local));
        return {x, linear_velocity_of(id) + cross(angular_velocity_of(id), x - com)};
    }
    Vec3 local_point(const std::optional<BodyId>& id, const Vec3& world_point) const {
        return from_bullet(pose_of(id).inverse() * to_bullet(world_point));
    }
    Vec3 world_direction(const std::optional<BodyId>& id, const Vec3& local) const {
        return from_bullet(pose_of(id).getBasis() * to_bullet(local));
    }
    Vec3 local_direction(const std::optional<BodyId>& id, const Vec3& direction) const {
        return from_bullet(pose_of(id).getBasis().transpose() * to_bullet(direction));
    }
    Vec3 linear_velocity_of(const std::optional<BodyId>& id) const {
        if (!id) return {};
        const Body& b = body(*id);
        return b.spec.kind == BodyKind::Kinematic ? from_bullet(b.mean_velocity) : read(b).velocity;
    }
    Vec3 angular_velocity_of(const std::optional<BodyId>& id) const {
        if (!id) return {};
        const Body& b = body(*id);
        return b.spec.kind == BodyKind::Kinematic ? from_bullet(b.mean_angular_velocity)
                                                  : read(b).angular_velocity;
    }

    void apply_force_at(const std::optional<BodyId>& id, const Vec3& force, const Vec3& point) {
        if (!id) return;
        Body& b = body(*id);
        if (b.spec.kind != BodyKind::Dynamic) return;
        const Vec3 com = from_bullet(b.rigid->getCenterOfMassPosition());
        b.rigid->applyForce(to_bullet(force), to_bullet(point - com));
    }

    // Spring-damper force from the state at the start of the Bullet step.
    void apply_spring(const Spring& s) {
        const Point p_body = material_point(s.spec.body, s.body_anchor_local);
        const Point p_base = material_point(s.spec.base, s.base_anchor_local);
        const Vec3 separation = p_body.position - p_base.position;
        const Vec3 relative_velocity = p_body.velocity - p_base.velocity;
        Vec3 direction;
        double extension = 0.0, rate = 0.0;
        if (norm2(s.spec.axis) > 0.0) {
            direction = world_direction(s.spec.base, s.axis_local);
            extension = dot(direction, separation);
            // d/dt (a . d) with a carried by the base: a . d' + (w_base x a) . d
            rate = dot(direction, relative_velocity) +
                   dot(cross(angular_velocity_of(s.spec.base), direction), separation);
        } else {
            extension = norm(separation);
            if (extension == 0.0) return;  // direction undefined: no force
            direction = (1.0 / extension) * separation;
            rate = dot(direction, relative_velocity);
        }
        const double tension =
            s.spec.stiffness * (extension - s.spec.rest_length) + s.spec.damping * rate;
        const Vec3 force_on_body = -tension * direction;
        apply_force_at(s.spec.body, force_on_body, p_body.position);
        apply_force_at(s.spec.base, -force_on_body, p_base.position);
    }
};

RigidWorld::RigidWorld() : impl_(std::make_unique<Impl>()) {}

RigidWorld::~RigidWorld() = default;

bool RigidWorld::double_precision() {
    return sizeof(btScalar) == 8;
}

std::size_t RigidWorld::body_count() const {
    return impl_->bodies.size();
}

const BodySpec& RigidWorld::spec(BodyId id) const {
    return impl_->body(id).spec;
}

std::optional<BodyId> RigidWorld::find_body(const std::string& name) const {
    for (std::size_t i = 0; i < impl_->bodies.size(); ++i)
        if (impl_->bodies[i].spec.name == name) return BodyId{i};
    return std::nullopt;
}

void RigidWorld::set_gravity(const Vec3& g) {
    impl_->gravity = g;
    // Bodies flagged BT_DISABLE_WORLD_GRAVITY (gravity off) keep zero.
    impl_->world.setGravity(to_bullet(g));
}

Vec3 RigidWorld::gravity() const {
    return impl_->gravity;
}

void RigidWorld::set_rigid_every(int n) {
    if (n < 1) throw std::invalid_argument("rigid world: rigid_every must be >= 1");
    impl_->rigid_every = n;
}

int RigidWorld::rigid_every() const {
    return impl_->rigid_every;
}

BodyId RigidWorld::add_body(const BodySpec& spec) {
    Impl& w = *impl_;
    if (!is_rotation(spec.rotation))
        throw std::invalid_argument("rigid world: body '" + spec.name +
                                    "' rotation is not a proper rotation matrix");
    if (!finite(spec.com_position) || !finite(spec.velocity) || !finite(spec.angular_velocity) ||
        !finite(spec.external_force) || !finite(spec.external_torque))
        throw std::invalid_argument("rigid world: body '" + spec.name + "' has a non-finite state");
    Impl::Body b;
    b.spec = spec;
    btVector3 principal_moments(0, 0, 0);
    double mass = 0.0;
    if (spec.kind == BodyKind::Dynamic) {
        if (!(spec.mass > 0.0) || !std::isfinite(spec.mass))
            throw std::invalid_argument("rigid world: dynamic body '" + spec.name +
                                        "' needs a positive mass");
        mass = spec.mass;
        const Mat3& inertia = spec.inertia;
        double largest = 0.0, off_diagonal = 0.0, asymmetry = 0.0;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) {
                largest = std::max(largest, std::fabs(inertia.m[i][j]));
                if (i != j) off_diagonal = std::max(off_diagonal, std::fabs(inertia.m[i][j]));
                asymmetry = std::max(asymmetry, std::fabs(inertia.m[i][j] - inertia.m[j][i]));
            }
        if (!(largest > 0.0) || !std::isfinite(largest) || asymmetry > 1e-12 * largest)
            throw std::invalid_argument("rigid world: body '" + spec.name +
                                        "' inertia must be finite, nonzero and symmetric");
        if (off_diagonal == 0.0) {
            principal_moments = btVector3(inertia.m[0][0], inertia.m[1][1], inertia.m[2][2]);
        } else {
            Eigen::Matrix3d tensor;
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j)
                    tensor(i, j) = 0.5 * (inertia.m[i][j] + inertia.m[j][i]);
            const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(tensor);
            Eigen::Matrix3d axes = eigen.eigenvectors();
            if (axes.determinant() < 0.0) axes.col(2) = -axes.col(2);
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) b.principal.m[i][j] = axes(i, j);
            principal_moments =
                btVector3(eigen.eigenvalues()(0), eigen.eigenvalues()(1), eigen.eigenvalues()(2));
            b.diagonal = false;
        }
        if (!(principal_moments.x() > 0.0 && principal_moments.y() > 0.0 &&
              principal_moments.z() > 0.0))
            throw std::invalid_argument("rigid world: body '" + spec.name +
                                        "' inertia must be positive definite");
        b.smallest_moment = principal_moments[principal_moments.minAxis()];
    }

    const Mat3 r_bullet = b.diagonal ? spec.rotation : spec.rotation * b.principal;
    const btTransform start(to_bullet(r_bullet), to_bullet(spec.com_position));
    if (spec.kind == BodyKind::Kinematic) {
        b.motion_state = std::make_unique<PoseMotionState>();
        b.motion_state->pose = start;
        b.step_start = start;
        b.solve_pose = start;
    }
    btRigidBody::btRigidBodyConstructionInfo info(mass, b.motion_state.get(), &w.empty_shape,
                                                  principal_moments);
    info.m_startWorldTransform = start;
    info.m_linearDamping = 0.0;
    info.m_angularDamping = 0.0;
    b.rigid = std::make_unique<btRigidBody>(info);
    btRigidBody& rigid = *b.rigid;
    rigid.setCollisionFlags(rigid.getCollisionFlags() | btCollisionObject::CF_NO_CONTACT_RESPONSE);
    if (spec.kind == BodyKind::Kinematic)
        rigid.setCollisionFlags(rigid.getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    if (spec.kind == BodyKind::Dynamic) {
        rigid.setLinearVelocity(to_bullet(spec.velocity));
        rigid.setAngularVelocity(to_bullet(spec.angular_velocity));
        if (!spec.gravity) rigid.setFlags(rigid.getFlags() | BT_DISABLE_WORLD_GRAVITY);
        // Bullet's implicit gyroscopic step solves a 3x3 system with
        // btMatrix3x3::solve33, which skips the solve when the determinant is
        // below DBL_EPSILON (an absolute threshold): for centimetre-scale
        // parts (principal moments below ~6e-6 kg m^2) the gyroscopic term
        // silently vanishes and a free spin keeps w instead of I w. Such
        // bodies use Bullet's explicit gyroscopic torque, which needs no
        // solve (first order in the step, like the implicit one).
        const double moment_product =
            principal_moments.x() * principal_moments.y() * principal_moments.z();
        if (moment_product < 1e3 * DBL_EPSILON)
            rigid.setFlags((rigid.getFlags() & ~BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY) |
                           BT_ENABLE_GYROSCOPIC_FORCE_EXPLICIT);
    }
    b.set_state = {spec.rotation, spec.com_position,
                   spec.kind == BodyKind::Static ? Vec3{} : spec.velocity,
                   spec.kind == BodyKind::Static ? Vec3{} : spec.angular_velocity};
    // Mask 0: the broadphase never pairs this body with anything.
    w.world.addRigidBody(&rigid, btBroadphaseProxy::DefaultFilter, 0);
    if (spec.kind == BodyKind::Dynamic && !spec.gravity) rigid.setGravity(btVector3(0, 0, 0));
    // Never sleep: a sleeping body ignores forces, a sleeping kinematic body
    // stops reading its motion state (Bullet puts static bodies to sleep on add).
    rigid.forceActivationState(DISABLE_DEACTIVATION);
    w.bodies.push_back(std::move(b));
    return BodyId{w.bodies.size() - 1};
}

JointId RigidWorld::add_joint(const JointSpec& spec) {
    Impl& w = *impl_;
    Impl::Body& b = w.body(spec.body);
    if (spec.base && spec.base->index == spec.body.index)
        throw std::invalid_argument("rigid world: joint '" + spec.name +
                                    "' joins a body to itself");
    if (spec.base) w.body(*spec.base);  // validates the id
    if (!finite(spec.pivot))
        throw std::invalid_argument("rigid world: joint '" + spec.name + "' pivot is not finite");
    const Vec3 axis = unit_axis(spec.axis, "joint axis");
    if (spec.limited && !(spec.lower <= spec.upper))
        throw std::invalid_argument("rigid world: joint '" + spec.name + "' needs lower <= upper");

    // The joint frame in the world at t = 0, then in each body's Bullet frame.
    Mat3 basis;
    switch (spec.kind) {
        case JointKind::Hinge:
            basis = frame_with_z_axis(axis);
            break;  // Bullet hinge axis: z
        case JointKind::Slider:
            basis = frame_with_x_axis(axis);
            break;  // Bullet slider axis: x
        case JointKind::Fixed:
            basis = Mat3::identity();
            break;
    }
    const btTransform joint_frame(to_bullet(basis), to_bullet(spec.pivot));
    btRigidBody& base = w.partner(spec.base);
    btRigidBody& body = *b.rigid;
    const btTransform in_base = w.pose_of(spec.base).inverse() * joint_frame;
    const btTransform in_body = w.pose_of(spec.body).inverse() * joint_frame;

    Impl::Joint j;
    j.spec = spec;
    // Bullet's A is the base, B the body, so coordinates are body relative to base.
    switch (spec.kind) {
        case JointKind::Hinge: {
            // useReferenceFrameA = true: getHingeAngle() is the right-handed
            // rotation of B relative to A about the axis (checked by a test).
            auto hinge = std::make_unique<btHingeConstraint>(base, body, in_base, in_body, true);
            if (spec.limited) hinge->setLimit(spec.lower, spec.upper);
            j.constraint = std::move(hinge);
            break;
        }
        case JointKind::Slider: {
            auto slider = std::make_unique<btSliderConstraint>(base, body, in_base, in_body, true);
            if (spec.limited) {
                slider->setLowerLinLimit(spec.lower);
                slider->setUpperLinLimit(spec.upper);
            } else {
                slider->setLowerLinLimit(1.0);  // lower > upper: free
                slider->setUpperLinLimit(-1.0);
            }
            slider->setLowerAngLimit(0.0);  // no rotation about the axis
            slider->setUpperAngLimit(0.0);
            j.constraint = std::move(slider);
            break;
        }
        case JointKind::Fixed:
            j.constraint = std::make_unique<btFixedConstraint>(base, body, in_base, in_body);
            break;
    }
    j.feedback = std::make_unique<btJointFeedback>();
    j.feedback->m_appliedForceBodyA.setZero();
    j.feedback->m_appliedTorqueBodyA.setZero();
    j.feedback->m_appliedForceBodyB.setZero();
    j.feedback->m_appliedTorqueBodyB.setZero();
    j.constraint->setJointFeedback(j.feedback.get());
    j.constraint->enableFeedback(true);
    w.world.addConstraint(j.constraint.get(), /*disableCollisionsBetweenLinkedBodies=*/true);
    w.joints.push_back(std::move(j));
    return JointId{w.joints.size() - 1};
}

SpringId RigidWorld::add_spring(const SpringSpec& spec) {
    Impl& w = *impl_;
    w.body(spec.body);
    if (spec.base) w.body(*spec.base);
    if (spec.base && spec.base->index == spec.body.index)
        throw std::invalid_argument("rigid world: spring '" + spec.name +
                                    "' joins a body to itself");
    if (!finite(spec.body_anchor) || !finite(spec.base_anchor) || !finite(spec.axis) ||
        !std::isfinite(spec.stiffness) || !std::isfinite(spec.damping) ||
        !std::isfinite(spec.rest_length) || spec.stiffness < 0.0 || spec.damping < 0.0)
        throw std::invalid_argument("rigid world: spring '" + spec.name +
                                    "' needs finite anchors and non-negative k and c");
    Impl::Spring s;
    s.spec = spec;
    s.body_anchor_local = w.local_point(spec.body, spec.body_anchor);
    s.base_anchor_local = w.local_point(spec.base, spec.base_anchor);
    if (norm2(spec.axis) > 0.0)
        s.axis_local = w.local_direction(spec.base, unit_axis(spec.axis, "spring axis"));
    w.springs.push_back(s);
    return SpringId{w.springs.size() - 1};
}

void RigidWorld::set_kinematic_state(BodyId id, const Mat3& rotation, const Vec3& com_position,
                                     const Vec3& velocity, const Vec3& angular_velocity) {
    Impl::Body& b = impl_->body(id);
    if (b.spec.kind != BodyKind::Kinematic)
        throw std::invalid_argument("rigid world: body '" + b.spec.name + "' is not kinematic");
    const btTransform pose(to_bullet(rotation), to_bullet(com_position));
    b.motion_state->pose = pose;       // read by Bullet at the next step
    b.rigid->setWorldTransform(pose);  // so state() sees it before that step
    b.set_state = {rotation, com_position, velocity, angular_velocity};
}

void RigidWorld::add_wrench(BodyId id, const Vec3& force, const Vec3& torque_about_com) {
    Impl::Body& b = impl_->body(id);
    b.force += force;
    b.torque += torque_about_com;
}

void RigidWorld::step(double dt) {
    Impl& w = *impl_;
    if (!(dt > 0.0) || !std::isfinite(dt))
        throw std::invalid_argument("rigid world: step needs a positive finite dt");
    w.time += dt;
    for (Impl::Body& b : w.bodies) {
        b.impulse += dt * b.force;
        b.angular_impulse += dt * b.torque;
        b.force = {};
        b.torque = {};
    }
    w.elapsed_since_rigid += dt;
    if (++w.calls_since_rigid < w.rigid_every) return;
    const double rigid_dt = w.elapsed_since_rigid;
    w.calls_since_rigid = 0;
    w.elapsed_since_rigid = 0.0;
    w.state_time = w.time;
    if (w.bodies.empty()) return;

    // Bullet's exponential-map update turns a body by a wrong angle once
    // |omega| h exceeds pi/4 (btTransformUtil::integrateTransform clamps the
    // rate but not the sine factor: 100 rad/s over 0.02 s turned 1.62 rad,
    // not 2). Split the rigid step so that no dynamic body turns more than
    // pi/8 per Bullet step (bounded from the current rate and the torque
    // impulse); normally this is one step.
    int substeps = 1;
    for (const Impl::Body& b : w.bodies) {
        if (b.spec.kind != BodyKind::Dynamic) continue;
        const double turn = norm(from_bullet(b.rigid->getAngularVelocity())) * rigid_dt +
                            norm(b.angular_impulse + rigid_dt * b.spec.external_torque) * rigid_dt /
                                b.smallest_moment;
        const double needed = std::ceil(turn / (0.125 * std::numbers::pi));
        if (std::isfinite(needed) && needed > substeps)
            substeps = static_cast<int>(std::min(needed, 1e4));
    }
    const double h = rigid_dt / substeps;
    for (Impl::Body& b : w.bodies)
        if (b.spec.kind == BodyKind::Kinematic)
            btTransformUtil::calculateVelocity(b.step_start, b.motion_state->pose, rigid_dt,
                                               b.mean_velocity, b.mean_angular_velocity);

    // Bullet integrates the force it holds over the whole step, so the
    // time-averaged force delivers the accumulated impulse exactly.
    const double inverse = 1.0 / rigid_dt;
    for (int k = 0; k < substeps; ++k) {
        for (Impl::Body& b : w.bodies) {
            if (b.spec.kind == BodyKind::Dynamic) {
                b.rigid->applyCentralForce(to_bullet(inverse * b.impulse + b.spec.external_force));
                b.rigid->applyTorque(
                    to_bullet(inverse * b.angular_impulse + b.spec.external_torque));
            } else if (b.spec.kind == BodyKind::Kinematic) {
                b.solve_pose = Impl::kinematic_pose_after(b, k * h);
            }
        }
        for (const Impl::Spring& s : w.springs) w.apply_spring(s);
        // Exactly one internal step of h; Bullet clears the forces after it.
        w.world.stepSimulation(h, 0);
    }
    for (Impl::Body& b : w.bodies) {
        b.impulse = {};
        b.angular_impulse = {};
        if (b.spec.kind == BodyKind::Kinematic) {
            b.rigid->setWorldTransform(b.motion_state->pose);
            b.step_start = b.motion_state->pose;
            b.solve_pose = b.step_start;
        }
    }
}

double RigidWorld::time() const {
    return impl_->time;
}

double RigidWorld::state_time() const {
    return impl_->state_time;
}

BodyState RigidWorld::state(BodyId id) const {
    return impl_->read(impl_->body(id));
}

BodyState RigidWorld::state_at(BodyId id, double t) const {
    const Impl::Body& b = impl_->body(id);
    BodyState s = impl_->read(b);
    if (b.spec.kind != BodyKind::Dynamic) return s;
    const double ahead = t - impl_->state_time;
    s.com_position += ahead * s.velocity;
    const double rate = norm(s.angular_velocity);
    if (rate > 0.0)
        s.rotation =
            rotation_about_axis((1.0 / rate) * s.angular_velocity, rate * ahead) * s.rotation;
    return s;
}

bool RigidWorld::awake(BodyId id) const {
    return impl_->body(id).rigid->isActive();
}

double RigidWorld::joint_position(JointId id) const {
    if (id.index >= impl_->joints.size()) throw std::out_of_range("rigid world: unknown joint id");
    btTypedConstraint& c = *impl_->joints[id.index].constraint;
    switch (impl_->joints[id.index].spec.kind) {
        case JointKind::Hinge:
            return static_cast<btHingeConstraint&>(c).getHingeAngle();
        case JointKind::Slider: {
            auto& slider = static_cast<btSliderConstraint&>(c);
            slider.calculateTransforms(slider.getRigidBodyA().getCenterOfMassTransform(),
                                       slider.getRigidBodyB().getCenterOfMassTransform());
            return slider.getLinearPos();
        }
        case JointKind::Fixed:
            return 0.0;
    }
    return 0.0;
}

Wrench RigidWorld::joint_reaction(JointId id) const {
    if (id.index >= impl_->joints.size()) throw std::out_of_range("rigid world: unknown joint id");
    const btJointFeedback& f = *impl_->joints[id.index].feedback;
    return {from_bullet(f.m_appliedForceBodyB), from_bullet(f.m_appliedTorqueBodyB)};
}

}  // namespace grist::coupling

// The Bullet side of Grist: a double-precision dynamics world holding the
// rigid equipment coupled to the DEM. Static bodies anchor joints;
// kinematic bodies follow a pose the DEM computes analytically (engine
// Motion); dynamic bodies move under the contact wrench the DEM hands over,
// gravity, constant loads, joints (hinge, slider, fixed) and spring-dampers.
// Bullet types stay inside coupling/*.cpp (pimpl), so no other layer sees them.
//
// Bullet never collides these bodies with each other: the DEM computes every
// particle contact itself, equipment-equipment contact is not modelled, and
// Bullet's default 0.04 m collision margin would make contacts out of thin
// air at millimetre scale. Each body gets an empty collision shape and a
// collision mask of 0 (the broadphase never pairs it).
//
// Time stepping. step(dt) is called once per DEM step. Every `rigid_every`
// calls, Bullet advances by exactly the accumulated time T = sum of those
// dt with stepSimulation(T, 0): one internal step, no accumulator. (The
// accumulator form stepSimulation(dt, n, fixed) integrates only the forces
// applied in the call that triggers a substep and clears the others; see
// shared/docs/dependency-notes.md section 1.) The DEM wrench added between
// two rigid steps is accumulated as an impulse sum(F_k dt_k) and applied as
// the constant force sum(F_k dt_k) / T over the rigid step, so Bullet's
// velocity update  v += F T / m  transfers exactly the impulse the particles
// delivered (momentum is exchanged exactly, to round-off). Between rigid
// steps state_at() extrapolates the last Bullet state with its velocities.
//
// Bullet defects and limits handled here:
//   - Bullet's exponential-map update turns a body by a wrong angle once
//     |omega| h > pi/4 (btTransformUtil::integrateTransform clamps the rate
//     but not the sine factor). A rigid step in which a dynamic body could
//     turn more than pi/8 is split into equal Bullet steps, each with the
//     same averaged force, so the impulse stays exact.
//   - saveKinematicState() puts kinematic bodies at their end-of-step pose
//     before the constraint solve, while dynamic bodies are still at the
//     start: a body jointed to a kinematic one saw a false error of one
//     step's motion and was driven one step ahead (2e-5 m at 2 cm/s, 1 ms).
//     The solve now runs with kinematic bodies at their start-of-step pose
//     and their average velocity over the step (error 7e-10 m).
// Limits that remain (measured in tests/test_rigid_world.cpp):
//   - symplectic Euler (v first, then x with the new v): a body falling from
//     rest has z_n = z_0 - g h^2 n (n + 1) / 2 after n steps of h, i.e.
//     g t h / 2 below the exact g t^2 / 2;
//   - the implicit gyroscopic term keeps the angular momentum of a
//     torque-free asymmetric body only to first order in h (9e-5 relative
//     over 1 s at h = 1e-4 s for omega ~ 3 rad/s);
//   - joints are velocity-level with Baumgarte correction (ERP 0.2): a body
//     welded at radius r to a body turning at omega lags by about
//     r (omega h)^2 / (2 ERP), so keep omega T small when joints turn fast.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "vec3.hpp"

namespace grist::coupling {

enum class BodyKind {
    Static,     // never moves (anchor for joints and springs)
    Kinematic,  // follows set_kinematic_state(); unaffected by forces
    Dynamic,    // integrated by Bullet
};

struct BodyId {
    std::size_t index = 0;
    friend bool operator==(BodyId, BodyId) = default;
};
struct JointId {
    std::size_t index = 0;
};
struct SpringId {
    std::size_t index = 0;
};

struct BodySpec {
    std::string name;
    BodyKind kind = BodyKind::Dynamic;
    double mass = 0.0;  // kg, > 0 for a dynamic body
    // kg m^2, body frame, about the centre of mass; symmetric positive
    // definite for a dynamic body. Bullet wants principal axes: a
    // non-diagonal tensor is diagonalised (Eigen) and the principal frame is
    // kept internally; every pose this class returns is of the body frame.
    Mat3 inertia{};
    Mat3 rotation{};          // body frame -> world, at t = 0
    Vec3 com_position{};      // m, centre of mass at t = 0
    Vec3 velocity{};          // m/s, of the centre of mass
    Vec3 angular_velocity{};  // rad/s, world frame
    bool gravity = true;      // feels the world gravity (dynamic bodies)
    Vec3 external_force{};    // N, constant, world frame, through the centre of mass
    Vec3 external_torque{};   // N m, constant, world frame
};

struct BodyState {
    Mat3 rotation{};          // body frame -> world
    Vec3 com_position{};      // m
    Vec3 velocity{};          // m/s, centre of mass
    Vec3 angular_velocity{};  // rad/s, world frame
};

struct Wrench {
    Vec3 force{};   // N
    Vec3 torque{};  // N m, about the body's centre of mass
};

enum class JointKind {
    Hinge,   // rotation about `axis` through `pivot` only
    Slider,  // translation along `axis` only (no rotation)
    Fixed,   // no relative motion
};

// A joint between `body` and `base` (the world when `base` is empty). Pivot
// and axis are world quantities at the poses the bodies have when the joint
// is added (t = 0 normally); the joint is built so that it is exactly
// satisfied there, and its coordinate (hinge angle of `body` relative to
// `base`, right-handed about `axis`, in [-pi, pi], or the slider
// displacement of `body` along `axis`) is 0 there; limits are in that
// coordinate. The axis is carried by `base`.
struct JointSpec {
    std::string name;
    JointKind kind = JointKind::Hinge;
    BodyId body;
    std::optional<BodyId> base;  // empty: the world
    Vec3 pivot{};                // m
    Vec3 axis{0, 0, 1};          // any nonzero length
    bool limited = false;        // hinge or slider limits
    double lower = 0.0;          // rad (hinge) or m (slider)
    double upper = 0.0;
};

// A linear spring-damper between a point of `body` and a point of `base`
// (the world when empty), applied by this class at each Bullet step from the
// state at its start (explicit). With a nonzero `axis` (world, carried by
// `base`), the extension is s = a . (p_body - p_base) and the force on
// `body` is -(k (s - L0) + c ds/dt) a, the opposite on `base`; with a zero
// axis it acts along the line joining the two points and s is their
// distance (no force while they coincide). Anchors and axis are world
// quantities at the poses the bodies have when the spring is added.
struct SpringSpec {
    std::string name;
    BodyId body;
    std::optional<BodyId> base;
    Vec3 body_anchor{};        // m
    Vec3 base_anchor{};        // m
    Vec3 axis{};               // zero: along the line between the anchors
    double stiffness = 0.0;    // N/m
    double damping = 0.0;      // N s/m
    double rest_length = 0.0;  // m
};

class RigidWorld {
  public:
    RigidWorld();
    ~RigidWorld();
    RigidWorld(const RigidWorld&) = delete;
    RigidWorld& operator=(const RigidWorld&) = delete;

    // sizeof(btScalar) == 8: the build links Bullet's -float64 libraries.
    static bool double_precision();

    // Throws std::invalid_argument on an invalid spec (non-positive mass,
    // inertia not symmetric positive definite, unknown body id...).
    BodyId add_body(const BodySpec& spec);
    JointId add_joint(const JointSpec& spec);
    SpringId add_spring(const SpringSpec& spec);

    std::size_t body_count() const;
    const BodySpec& spec(BodyId id) const;
    std::optional<BodyId> find_body(const std::string& name) const;

    // World gravity (m/s^2), felt by dynamic bodies with gravity on. Default 0.
    void set_gravity(const Vec3& g);
    Vec3 gravity() const;

    // Bullet advances once every n calls of step() (n >= 1, default 1).
    void set_rigid_every(int n);
    int rigid_every() const;

    // The pose and velocities of a kinematic body, evaluated analytically by
    // the caller. Call it before step() with the state at the end of that
    // step. Bullet derives its own velocity from consecutive poses (for its
    // joints); state() reports the velocities given here.
    void set_kinematic_state(BodyId id, const Mat3& rotation, const Vec3& com_position,
                             const Vec3& velocity, const Vec3& angular_velocity);

    // Adds to the wrench on a body for the current DEM step (force through
    // the centre of mass, torque about it, world frame). Only dynamic bodies
    // respond; the others ignore it.
    void add_wrench(BodyId id, const Vec3& force, const Vec3& torque_about_com);

    // One DEM step of dt (> 0): turns this step's wrenches into impulse, and
    // every rigid_every calls steps Bullet by the accumulated time (see above).
    void step(double dt);

    double time() const;        // s, sum of the dt given to step()
    double state_time() const;  // s, time of Bullet's current state

    // The state Bullet holds, at state_time().
    BodyState state(BodyId id) const;
    // The state at time t (normally state_time() <= t <= the next rigid
    // step): for a dynamic body, Bullet's state extrapolated with its
    // velocities, x = x_b + v (t - t_b), R = Rot(omega (t - t_b)) R_b
    // (first order: off by at most |a| T^2 and |alpha| T^2 from the next
    // Bullet state); for static and kinematic bodies, the last state set.
    BodyState state_at(BodyId id, double t) const;

    // False if Bullet put the body to sleep (never: every body has
    // DISABLE_DEACTIVATION, since a sleeping body ignores applied forces and
    // a sleeping kinematic body stops following its pose).
    bool awake(BodyId id) const;

    // Joint coordinate now: hinge angle (rad) or slider displacement (m),
    // 0 for a fixed joint.
    double joint_position(JointId id) const;
    // Wrench the joint applied to `body` during the last rigid step.
    Wrench joint_reaction(JointId id) const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace grist::coupling

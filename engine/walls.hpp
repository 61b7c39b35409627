// Walls: analytic primitives (plane, box seen from inside, cylinder seen from
// inside with optional caps) and triangle meshes, each with prescribed rigid
// motion evaluated exactly at each DEM time or a pose handed in from outside
// (a Bullet body), an optional conveyor surface velocity, and the load
// (force, torque, per-triangle loads) the particles put on them.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "mesh.hpp"
#include "motion.hpp"
#include "primitives.hpp"
#include "triangle_grid.hpp"
#include "vec3.hpp"
#include "wear.hpp"

namespace grist {

// Rigid motion: translation at constant velocity plus rotation at constant
// angular velocity about an axis through `rotation_point` (which travels with
// the translation). Pose at time t:
//   X(t) = p + v t + Rot(omega t) (X(0) - p).
struct WallMotion {
    Vec3 velocity{};          // m/s
    Vec3 angular_velocity{};  // rad/s, axis times rate
    Vec3 rotation_point{};    // m, a point on the rotation axis at t = 0
    bool moving() const { return norm2(velocity) > 0.0 || norm2(angular_velocity) > 0.0; }
};

struct Wall {
    std::string name;
    geometry::PrimitiveKind kind = geometry::PrimitiveKind::Plane;
    std::uint16_t material = 0;
    // Body-frame shape.
    Vec3 half_extents{};     // box
    double radius = 0.0;     // cylinder
    double half_length = 0;  // cylinder
    bool caps = false;       // cylinder
    // Pose at t = 0 (body frame -> world) and motion.
    Mat3 rotation0{};
    Vec3 origin0{};
    WallMotion motion{};
    // General prescribed motion (tables, oscillations, paths, time windows;
    // engine/motion.hpp). When it has terms it replaces `motion`; its
    // reference configuration is the wall's pose at t = 0.
    Motion profile{};

    // Triangle mesh (kind Mesh) in the body frame, with its candidate grid;
    // read-only and shared (walls are copied around at set-up).
    std::shared_ptr<const geometry::TriangleMesh> mesh;
    std::shared_ptr<const geometry::TriangleGrid> mesh_grid;
    double mesh_reach = 0.0;  // m, largest distance of a mesh vertex from the body origin

    // Conveyor (moving plane, force-laws.md 6.10): an in-plane velocity of the
    // surface, body frame, that exists only inside the contact law; the
    // geometry itself does not move with it.
    Vec3 surface_velocity{};
    // Sets surface_velocity from a world-frame velocity at t = 0.
    void set_conveyor_velocity(const Vec3& world) {
        surface_velocity = rotation0.transpose_times(world);
    }

    // A press: translating at `reverse_velocity` through `profile` until the
    // particles push back with this force along the travel (N, 0 = never);
    // then the profile gets a term that reverses the travel (see
    // coupling::Simulation::step). reversed_at is the time that happened.
    double reverse_at_force = 0.0;
    Vec3 reverse_velocity{};
    double reverse_after = 0.0;  // s: the force is watched from the motion's start
    double reversed_at = -1.0;

    // Pose set from outside (a dynamic Bullet body) instead of `motion`:
    // set_time() then leaves the pose alone; set_pose() writes it.
    bool externally_driven = false;

    // Current pose, set by set_time() or set_pose(), and the rigid velocity
    // field: v(x) = velocity_now + angular_velocity_now x (x - origin).
    Mat3 rotation{};
    Vec3 origin{};
    Vec3 velocity_now{};
    Vec3 angular_velocity_now{};
    // Pose at the last neighbour rebuild (mesh motion bound).
    Mat3 rotation_at_rebuild{};
    Vec3 origin_at_rebuild{};
    // Load accumulated by the last force evaluation, about `origin`.
    Vec3 force{};
    Vec3 torque{};
    // Mesh walls: per-triangle loads of the last force evaluation (sum of the
    // normal and tangential force magnitudes of the contacts the triangle
    // produced, N) and their time integrals since the start (N s).
    std::vector<double> triangle_normal_force, triangle_shear_force;
    std::vector<double> triangle_normal_impulse, triangle_shear_impulse;
    // Mesh walls with wear (force-laws.md 6.3, 6.4; engine/wear.hpp): the
    // per-triangle accumulators. Empty on every other wall, which then pays
    // nothing for wear. With settings.deform, `mesh` and `mesh_grid` are
    // replaced by the worn geometry from time to time (System).
    std::optional<MeshWear> wear;
    // Turns wear on for this mesh wall (before System::initialize); a wall
    // without a mesh throws std::invalid_argument.
    void enable_wear(const WearSettings& settings) {
        if (kind != geometry::PrimitiveKind::Mesh || !mesh)
            throw std::invalid_argument("wall '" + name + "': wear needs a mesh wall");
        wear.emplace(settings, mesh);
    }

    static Wall plane(const std::string& name, const Vec3& point, const Vec3& unit_normal);
    static Wall box(const std::string& name, const Vec3& lo, const Vec3& hi);
    static Wall cylinder(const std::string& name, const Vec3& centre, const Vec3& unit_axis,
                         double radius, double length, bool caps);
    // A mesh whose body frame is placed at `origin` with `rotation` at t = 0.
    static Wall triangle_mesh(const std::string& name,
                              std::shared_ptr<const geometry::TriangleMesh> mesh,
                              const Mat3& rotation, const Vec3& origin);

    // Analytic features (0 for a mesh: its contacts are per triangle).
    int feature_count() const;
    // The prescribed pose and rigid velocity field at time t (from `profile`
    // when it has terms, else from `motion`).
    struct Pose {
        Mat3 rotation{};
        Vec3 origin{};
        Vec3 velocity{};          // of the origin, m/s
        Vec3 angular_velocity{};  // rad/s
    };
    Pose prescribed_pose(double t) const;
    // Moves the wall to its prescribed pose at t (no-op when externally driven).
    void set_time(double t);
    void set_pose(const Mat3& rotation_now, const Vec3& origin_now, const Vec3& velocity,
                  const Vec3& angular_velocity);

    // Distance from a world point to feature `f` and the world normal from the
    // point towards the surface (distance = +inf when the point does not
    // project onto the feature).
    inline geometry::FeatureDistance feature_distance(int f, const Vec3& x) const {
        const Vec3 c = rotation.transpose_times(x - origin);
        geometry::FeatureDistance d{};
        switch (kind) {
            case geometry::PrimitiveKind::Plane:
                d = geometry::plane_feature(c);
                break;
            case geometry::PrimitiveKind::Box:
                d = geometry::box_feature(f, c, half_extents);
                break;
            case geometry::PrimitiveKind::Cylinder:
                if (f == 0 && !geometry::cylinder_side_covers(c, half_length))
                    return {std::numeric_limits<double>::infinity(), Vec3{}};
                d = geometry::cylinder_feature(f, c, radius, half_length);
                break;
            case geometry::PrimitiveKind::Mesh:
                return {std::numeric_limits<double>::infinity(), Vec3{}};
        }
        return {d.distance, rotation * d.normal};
    }

    // Velocity of the wall material at world point x.
    inline Vec3 velocity_at(const Vec3& x) const {
        return velocity_now + cross(angular_velocity_now, x - origin);
    }

    // Velocity the contact law sees at world point x on a surface of world
    // normal n: the material velocity plus the in-plane part of the conveyor
    // velocity, V_p - (V_p . n) n (force-laws.md 6.10).
    inline Vec3 contact_velocity_at(const Vec3& x, const Vec3& n) const {
        const Vec3 vp = rotation * surface_velocity;
        return velocity_at(x) + (vp - dot(vp, n) * n);
    }

    // Upper bound on how far any surface point inside the domain can have
    // moved over `elapsed` seconds (0 for a surface that maps onto itself,
    // such as a drum turning about its own axis). `domain_reach` bounds the
    // distance from the rotation point to any relevant surface point of an
    // unbounded plane.
    double surface_motion_bound(double elapsed, double domain_reach) const;

    // Upper bound on how far any surface point (within the domain) moved
    // since the last rebuild. Constant motion of a primitive uses
    // surface_motion_bound (which knows surfaces that map onto themselves);
    // meshes, general profiles and externally driven walls compare the two
    // poses: |origin shift| + 2 sin(turn / 2) x reach.
    double motion_since_rebuild(double elapsed, double domain_reach) const;
};

}  // namespace grist

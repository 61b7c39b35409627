// Analytic walls (plane, box seen from inside, cylinder seen from inside with
// optional caps) with prescribed rigid motion evaluated exactly at each DEM
// time, and the load (force, torque) the particles put on them.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "primitives.hpp"
#include "vec3.hpp"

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

    // Current pose, set by set_time().
    Mat3 rotation{};
    Vec3 origin{};
    Vec3 rotation_point_now{};
    // Load accumulated by the last force evaluation, about `origin`.
    Vec3 force{};
    Vec3 torque{};

    static Wall plane(const std::string& name, const Vec3& point, const Vec3& unit_normal);
    static Wall box(const std::string& name, const Vec3& lo, const Vec3& hi);
    static Wall cylinder(const std::string& name, const Vec3& centre, const Vec3& unit_axis,
                         double radius, double length, bool caps);

    int feature_count() const;
    void set_time(double t);

    // Distance from a world point to feature `f` and the world normal from the
    // point towards the surface (distance = +inf when the point does not
    // project onto the feature).
    inline geometry::FeatureDistance feature_distance(int f, const Vec3& x) const {
        const Vec3 c = rotation.transpose_times(x - origin);
        geometry::FeatureDistance d{};
        switch (kind) {
            case geometry::PrimitiveKind::Plane: d = geometry::plane_feature(c); break;
            case geometry::PrimitiveKind::Box: d = geometry::box_feature(f, c, half_extents); break;
            case geometry::PrimitiveKind::Cylinder:
                if (f == 0 && !geometry::cylinder_side_covers(c, half_length))
                    return {std::numeric_limits<double>::infinity(), Vec3{}};
                d = geometry::cylinder_feature(f, c, radius, half_length);
                break;
        }
        return {d.distance, rotation * d.normal};
    }

    // Velocity of the wall material at world point x.
    inline Vec3 velocity_at(const Vec3& x) const {
        return motion.velocity + cross(motion.angular_velocity, x - rotation_point_now);
    }

    // Upper bound on how far any surface point inside the domain can have
    // moved over `elapsed` seconds (0 for a surface that maps onto itself,
    // such as a drum turning about its own axis). `domain_reach` bounds the
    // distance from the rotation point to any relevant surface point of an
    // unbounded plane.
    double surface_motion_bound(double elapsed, double domain_reach) const;
};

}  // namespace grist

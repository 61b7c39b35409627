// Construction, pose update and motion bounds of analytic walls.
#include "walls.hpp"

#include <cmath>

namespace grist {

Wall Wall::plane(const std::string& name, const Vec3& point, const Vec3& unit_normal) {
    Wall w;
    w.name = name;
    w.kind = geometry::PrimitiveKind::Plane;
    w.origin0 = point;
    w.rotation0 = frame_with_z_axis(unit_normal);
    w.set_time(0.0);
    return w;
}

Wall Wall::box(const std::string& name, const Vec3& lo, const Vec3& hi) {
    Wall w;
    w.name = name;
    w.kind = geometry::PrimitiveKind::Box;
    w.origin0 = 0.5 * (lo + hi);
    w.half_extents = 0.5 * (hi - lo);
    w.set_time(0.0);
    return w;
}

Wall Wall::cylinder(const std::string& name, const Vec3& centre, const Vec3& unit_axis,
                    double radius, double length, bool caps) {
    Wall w;
    w.name = name;
    w.kind = geometry::PrimitiveKind::Cylinder;
    w.origin0 = centre;
    w.rotation0 = frame_with_z_axis(unit_axis);
    w.radius = radius;
    w.half_length = 0.5 * length;
    w.caps = caps;
    w.set_time(0.0);
    return w;
}

int Wall::feature_count() const {
    switch (kind) {
        case geometry::PrimitiveKind::Plane: return 1;
        case geometry::PrimitiveKind::Box: return 6;
        case geometry::PrimitiveKind::Cylinder: return caps ? 3 : 1;
    }
    return 0;
}

void Wall::set_time(double t) {
    const Vec3 shift = t * motion.velocity;
    rotation_point_now = motion.rotation_point + shift;
    const double rate = norm(motion.angular_velocity);
    if (rate > 0.0) {
        const Mat3 turn = rotation_about_axis((1.0 / rate) * motion.angular_velocity, rate * t);
        rotation = turn * rotation0;
        origin = rotation_point_now + turn * (origin0 - motion.rotation_point);
    } else {
        rotation = rotation0;
        origin = origin0 + shift;
    }
}

double Wall::surface_motion_bound(double elapsed, double domain_reach) const {
    double bound = norm(motion.velocity) * elapsed;
    const double rate = norm(motion.angular_velocity);
    if (rate == 0.0) return bound;
    const Vec3 axis = (1.0 / rate) * motion.angular_velocity;
    const Vec3 own_axis = rotation0 * Vec3{0, 0, 1};
    const Vec3 offset = origin0 - motion.rotation_point;
    const bool parallel = norm(cross(axis, own_axis)) < 1e-12;
    // A plane turning about its normal, or a cylinder about its own axis, maps
    // onto itself: its distance field does not change.
    if (kind == geometry::PrimitiveKind::Plane && parallel) return bound;
    if (kind == geometry::PrimitiveKind::Cylinder && parallel && norm(cross(offset, axis)) < 1e-12)
        return bound;
    double reach = norm(offset);
    switch (kind) {
        case geometry::PrimitiveKind::Plane: reach += domain_reach; break;
        case geometry::PrimitiveKind::Box: reach += norm(half_extents); break;
        case geometry::PrimitiveKind::Cylinder:
            reach += std::sqrt(radius * radius + half_length * half_length);
            break;
    }
    return bound + rate * elapsed * reach;
}

}  // namespace grist

// Construction, pose update and motion bounds of analytic walls.
#include "walls.hpp"

#include <algorithm>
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

Wall Wall::triangle_mesh(const std::string& name,
                         std::shared_ptr<const geometry::TriangleMesh> mesh_in,
                         const Mat3& rotation_t0, const Vec3& origin_t0) {
    Wall w;
    w.name = name;
    w.kind = geometry::PrimitiveKind::Mesh;
    w.rotation0 = rotation_t0;
    w.origin0 = origin_t0;
    w.mesh_grid = std::make_shared<const geometry::TriangleGrid>(*mesh_in);
    for (const Vec3& v : mesh_in->vertices()) w.mesh_reach = std::max(w.mesh_reach, norm(v));
    const std::size_t triangles = mesh_in->triangle_count();
    w.triangle_normal_force.assign(triangles, 0.0);
    w.triangle_shear_force.assign(triangles, 0.0);
    w.triangle_normal_impulse.assign(triangles, 0.0);
    w.triangle_shear_impulse.assign(triangles, 0.0);
    w.mesh = std::move(mesh_in);
    w.set_time(0.0);
    w.rotation_at_rebuild = w.rotation;
    w.origin_at_rebuild = w.origin;
    return w;
}

int Wall::feature_count() const {
    switch (kind) {
        case geometry::PrimitiveKind::Plane:
            return 1;
        case geometry::PrimitiveKind::Box:
            return 6;
        case geometry::PrimitiveKind::Cylinder:
            return caps ? 3 : 1;
        case geometry::PrimitiveKind::Mesh:
            return 0;
    }
    return 0;
}

Wall::Pose Wall::prescribed_pose(double t) const {
    Pose p;
    if (profile.moving()) {
        const MotionPose pose = profile.pose_at(t);
        p.rotation = pose.rotation * rotation0;
        p.origin = pose.position_of(origin0);
        p.velocity = grist::velocity_at(p.origin, pose);
        p.angular_velocity = pose.angular_velocity;
        return p;
    }
    // X(t) = p + v t + Rot(omega t) (X(0) - p), p travelling with v.
    const Vec3 shift = t * motion.velocity;
    const Vec3 rotation_point_now = motion.rotation_point + shift;
    const double rate = norm(motion.angular_velocity);
    if (rate > 0.0) {
        const Mat3 turn = rotation_about_axis((1.0 / rate) * motion.angular_velocity, rate * t);
        p.rotation = turn * rotation0;
        p.origin = rotation_point_now + turn * (origin0 - motion.rotation_point);
    } else {
        p.rotation = rotation0;
        p.origin = origin0 + shift;
    }
    p.angular_velocity = motion.angular_velocity;
    p.velocity = motion.velocity + cross(motion.angular_velocity, p.origin - rotation_point_now);
    return p;
}

void Wall::set_time(double t) {
    if (externally_driven) return;
    const Pose p = prescribed_pose(t);
    set_pose(p.rotation, p.origin, p.velocity, p.angular_velocity);
}

void Wall::set_pose(const Mat3& rotation_now, const Vec3& origin_now, const Vec3& velocity,
                    const Vec3& angular_velocity) {
    rotation = rotation_now;
    origin = origin_now;
    velocity_now = velocity;
    angular_velocity_now = angular_velocity;
}

double Wall::motion_since_rebuild(double elapsed, double domain_reach) const {
    if (kind != geometry::PrimitiveKind::Mesh && !externally_driven && !profile.moving())
        return surface_motion_bound(elapsed, domain_reach);
    double reach = 0.0;
    switch (kind) {
        case geometry::PrimitiveKind::Plane:
            reach = domain_reach;
            break;
        case geometry::PrimitiveKind::Box:
            reach = norm(half_extents);
            break;
        case geometry::PrimitiveKind::Cylinder:
            reach = std::sqrt(radius * radius + half_length * half_length);
            break;
        case geometry::PrimitiveKind::Mesh:
            reach = mesh_reach;
            break;
    }
    // |R - R_ref|_2 = 2 sin(theta / 2) = sqrt(2 (1 - cos theta)), with
    // cos theta = (tr(R R_ref^T) - 1) / 2 (a chord, never below the true
    // displacement of a point at distance `reach` from the origin).
    double trace = 0.0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) trace += rotation.m[i][j] * rotation_at_rebuild.m[i][j];
    const double c = std::clamp(0.5 * (trace - 1.0), -1.0, 1.0);
    const double chord = std::sqrt(2.0 * (1.0 - c));
    // Round-off margin: 1e-12 of the reach.
    return norm(origin - origin_at_rebuild) + (chord + 1e-12) * reach;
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
        case geometry::PrimitiveKind::Plane:
            reach += domain_reach;
            break;
        case geometry::PrimitiveKind::Box:
            reach += norm(half_extents);
            break;
        case geometry::PrimitiveKind::Cylinder:
            reach += std::sqrt(radius * radius + half_length * half_length);
            break;
        case geometry::PrimitiveKind::Mesh:
            reach += mesh_reach;
            break;
    }
    return bound + rate * elapsed * reach;
}

}  // namespace grist

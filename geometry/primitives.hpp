// Analytic boundary primitives (plane, box seen from inside, cylinder seen from
// inside with optional caps) expressed in their own body frame. Each primitive
// is a small set of "features" (a face, the curved side, a cap); a sphere's
// contact with a feature is the signed distance from its centre to the feature
// surface and the unit normal pointing from the centre towards the surface.
// Keeping one contact per feature gives one contact per face in a concave
// corner, which is the physically right answer for a sphere wedged there.
#pragma once

#include <cmath>
#include <cstdint>

#include "vec3.hpp"

namespace grist::geometry {

// Mesh: a triangle mesh (mesh.hpp); its contacts come from sphere_mesh.hpp,
// not from the per-feature distances below.
enum class PrimitiveKind : std::uint8_t { Plane, Box, Cylinder, Mesh };

// Distance from a sphere centre to one feature of a primitive, in the body
// frame. `distance` > radius means no contact; `normal` points from the centre
// towards the surface (the direction the wall pushes the sphere is -normal).
struct FeatureDistance {
    double distance;
    Vec3 normal;
};

// Plane through the body-frame origin with outward normal +z: particles live
// at z > 0.
inline FeatureDistance plane_feature(const Vec3& c) {
    return {c.z, Vec3{0, 0, -1}};
}

// Box centred at the origin with half extents `half`, particles inside.
// Features 0..5 are the faces -x, +x, -y, +y, -z, +z.
inline FeatureDistance box_feature(int feature, const Vec3& c, const Vec3& half) {
    const int axis = feature >> 1;
    const double side = (feature & 1) ? 1.0 : -1.0;
    Vec3 n{};
    n[axis] = side;
    return {half[axis] - side * c[axis], n};
}

// Cylinder with axis +z centred at the origin (radius, half length),
// particles inside. Feature 0 is the curved side, 1 the cap at -z, 2 at +z.
inline FeatureDistance cylinder_feature(int feature, const Vec3& c, double radius,
                                        double half_length) {
    if (feature == 0) {
        const double rho = std::sqrt(c.x * c.x + c.y * c.y);
        if (rho > 0.0) return {radius - rho, Vec3{c.x / rho, c.y / rho, 0.0}};
        return {radius, Vec3{1, 0, 0}};
    }
    if (feature == 1) return {c.z + half_length, Vec3{0, 0, -1}};
    return {half_length - c.z, Vec3{0, 0, 1}};
}

// Whether a sphere centre projects onto the feature's surface patch (a
// cylinder without caps ends at +-half_length; a sphere beyond an open end
// does not touch the side).
inline bool cylinder_side_covers(const Vec3& c, double half_length) {
    return std::fabs(c.z) <= half_length;
}

}  // namespace grist::geometry

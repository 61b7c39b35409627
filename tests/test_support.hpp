// Helpers shared by the physics tests: build a System by hand with a few
// materials, one interaction definition for every pair, and no scene file.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <numbers>
#include <vector>

#include "mesh.hpp"
#include "system.hpp"

namespace grist::testing {

inline double sphere_mass(double r, double density) {
    return density * (4.0 / 3.0) * std::numbers::pi * r * r * r;
}

// A system whose materials all interact with `def`; gravity off unless set.
inline System make_system(const std::vector<Material>& materials, const InteractionDef& def,
                          double dt, double skin) {
    System s;
    s.materials = materials;
    std::vector<InteractionDef> defs(materials.size() * materials.size(), def);
    s.table = InteractionTable(s.materials, defs);
    s.gravity = Vec3{};
    s.dt = dt;
    s.neighbor.skin = skin;
    return s;
}

// A material stiff enough to act as a rigid wall (E* -> E/(1 - nu^2) of the particle).
inline Material rigid_material() {
    return Material{"rigid", 7800.0, 1e40, 0.3};
}

// The square [-half, half]^2 at z = 0 tiled into n x n squares of two
// triangles each, normals +z (mesh-wall tests against the analytic plane).
inline std::shared_ptr<const geometry::TriangleMesh> tiled_square(double half, int n) {
    std::vector<Vec3> v;
    std::vector<std::array<std::uint32_t, 3>> t;
    const double h = 2.0 * half / n;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) v.push_back({-half + i * h, -half + j * h, 0.0});
    auto id = [&](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            t.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            t.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    return std::make_shared<const geometry::TriangleMesh>(
        geometry::TriangleMesh::from_triangles(v, t, 0.0));
}

}  // namespace grist::testing

// Per-triangle wear accumulators, worn-mesh vertex positions and the ranked
// worn regions (force-laws.md 6.3, 6.4); see wear.hpp.
#include "wear.hpp"

#include <algorithm>
#include <cmath>

namespace grist {

MeshWear::MeshWear(const WearSettings& s, std::shared_ptr<const geometry::TriangleMesh> mesh)
    : settings(s), original(std::move(mesh)) {
    const std::size_t nt = original->triangle_count();
    for (std::vector<double>* v : {&normal_energy, &tangential_energy, &cumulative_normal_force,
                                   &cumulative_tangential_force, &worn_volume, &depth})
        v->assign(nt, 0.0);
}

void add_contact_wear(MeshWear& wear, std::uint32_t triangle, const Vec3& force, const Vec3& normal,
                      const Vec3& contact_velocity, double dt) {
    // force-laws.md 6.3: normal and tangential parts of the force and of the
    // relative velocity at the contact point.
    const double fn = dot(force, normal);
    const Vec3 ft = force - fn * normal;
    const double delta_dot =
        dot(contact_velocity, normal);  // > 0 while the overlap grows (loading)
    const Vec3 vt = contact_velocity - delta_dot * normal;
    const double fn_abs = std::fabs(fn);
    // Loading only (UNCONFIRMED, section 9 point 6) or every step, without a
    // branch on the wall's setting: the step counts with weight 1 or 0.
    const double all_steps = wear.settings.normal_energy == NormalEnergyRule::AllSteps ? 1.0 : 0.0;
    const double counts = std::max(all_steps, delta_dot > 0.0 ? 1.0 : 0.0);
    wear.normal_energy[triangle] += counts * std::fabs(fn * delta_dot) * dt;
    wear.tangential_energy[triangle] += std::fabs(dot(ft, vt)) * dt;
    wear.cumulative_normal_force[triangle] += fn_abs;
    wear.cumulative_tangential_force[triangle] += norm(ft);
    // force-laws.md 6.4: dQ = W F_n |v_t| dt, depth += dQ / A_tri.
    const double dq = wear.settings.archard_constant * fn_abs * norm(vt) * dt;
    wear.worn_volume[triangle] += dq;
    wear.depth[triangle] += dq / wear.original->area(triangle);
}

std::vector<Vec3> move_worn_vertices(const MeshWear& wear, double* max_move) {
    const geometry::TriangleMesh& mesh = *wear.original;
    std::vector<Vec3> out(mesh.vertex_count());
    double largest = 0.0;
    for (std::uint32_t v = 0; v < mesh.vertex_count(); ++v) {
        // Area-weighted mean depth of the triangles at v, along the unit
        // area-weighted mean of their normals, into the wall (against the
        // normals, which point to the particle side).
        double area = 0.0, weighted_depth = 0.0;
        Vec3 normal{};
        for (std::uint32_t t : mesh.vertex_faces(v)) {
            area += mesh.area(t);
            weighted_depth += mesh.area(t) * wear.depth[t];
            normal += mesh.area(t) * mesh.normal(t);
        }
        const double d = area > 0.0 ? weighted_depth / area : 0.0;
        const Vec3 move = (-wear.settings.deform_scale * d) * unit_or_zero(normal);
        out[v] = mesh.vertex(v) + move;
        largest = std::max(largest, norm(move));
    }
    if (max_move) *max_move = largest;
    return out;
}

namespace {

double ranking_value(const MeshWear& wear, std::uint32_t t) {
    const double a = wear.original->area(t);
    switch (wear.settings.ranking) {
        case WearRanking::ArchardDepth:
            return wear.depth[t];
        case WearRanking::NormalEnergy:
            return wear.normal_energy[t] / a;
        case WearRanking::TangentialEnergy:
            break;
    }
    return wear.tangential_energy[t] / a;
}

}  // namespace

std::vector<WearRegion> worn_regions(const MeshWear& wear, const Mat3& rotation,
                                     const Vec3& origin) {
    const geometry::TriangleMesh& mesh = *wear.original;
    const std::uint32_t nt = static_cast<std::uint32_t>(mesh.triangle_count());
    double top = 0.0;
    for (std::uint32_t t = 0; t < nt; ++t) top = std::max(top, ranking_value(wear, t));
    std::vector<WearRegion> regions;
    if (!(top > 0.0) || !std::isfinite(top)) return regions;
    const double threshold = wear.settings.region_fraction * top;
    std::vector<std::uint8_t> in(nt, 0), seen(nt, 0);
    for (std::uint32_t t = 0; t < nt; ++t) {
        const double value = ranking_value(wear, t);
        in[t] = value > 0.0 && value >= threshold;
    }
    std::vector<std::uint32_t> stack;
    for (std::uint32_t start = 0; start < nt; ++start) {
        if (!in[start] || seen[start]) continue;
        // Flood fill across shared edges, seeded in ascending id order.
        WearRegion r;
        r.first_triangle = start;
        Vec3 moment{};
        stack.assign(1, start);
        seen[start] = 1;
        while (!stack.empty()) {
            const std::uint32_t t = stack.back();
            stack.pop_back();
            const double a = mesh.area(t);
            const auto& c = mesh.triangle(t);
            const Vec3 centre =
                (1.0 / 3.0) * (mesh.vertex(c[0]) + mesh.vertex(c[1]) + mesh.vertex(c[2]));
            ++r.triangles;
            r.area += a;
            moment += a * centre;
            r.max_depth = std::max(r.max_depth, wear.depth[t]);
            r.mean_depth += a * wear.depth[t];
            r.worn_volume += wear.worn_volume[t];
            r.normal_energy += wear.normal_energy[t];
            r.tangential_energy += wear.tangential_energy[t];
            for (std::uint32_t e : mesh.triangle_edges(t))
                for (std::uint32_t u : mesh.edge_faces(e))
                    if (in[u] && !seen[u]) {
                        seen[u] = 1;
                        stack.push_back(u);
                    }
        }
        r.centroid = rotation * ((1.0 / r.area) * moment) + origin;
        r.mean_depth /= r.area;
        r.weight = wear.settings.ranking == WearRanking::ArchardDepth   ? r.worn_volume
                   : wear.settings.ranking == WearRanking::NormalEnergy ? r.normal_energy
                                                                        : r.tangential_energy;
        regions.push_back(r);
    }
    std::stable_sort(regions.begin(), regions.end(),
                     [](const WearRegion& a, const WearRegion& b) { return a.weight > b.weight; });
    if (regions.size() > static_cast<std::size_t>(wear.settings.region_count))
        regions.resize(static_cast<std::size_t>(wear.settings.region_count));
    return regions;
}

WearTotals wear_totals(const MeshWear& wear) {
    WearTotals s;
    for (std::size_t t = 0; t < wear.depth.size(); ++t) {
        s.max_depth = std::max(s.max_depth, wear.depth[t]);
        s.worn_volume += wear.worn_volume[t];
        s.normal_energy += wear.normal_energy[t];
        s.tangential_energy += wear.tangential_energy[t];
        s.cumulative_normal_force += wear.cumulative_normal_force[t];
        s.cumulative_tangential_force += wear.cumulative_tangential_force[t];
    }
    return s;
}

}  // namespace grist

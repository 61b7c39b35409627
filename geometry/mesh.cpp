// Builds TriangleMesh from a triangle soup (weld, drop degenerates,
// adjacency, report) and imports STL/OBJ/PLY through assimp. This is the only
// file that includes assimp, so its types never leak into other layers.
#include "mesh.hpp"

#include <assimp/config.h>
#include <assimp/mesh.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <unordered_map>

namespace grist::geometry {
namespace {

// Twice the area below this fraction of the longest edge squared counts as
// zero: the cross product of exactly collinear corners is round-off of order
// 1e-16 L^2, and a normal computed from 2A = 1e-12 L^2 still carries up to
// ~1e-4 rad of it.
constexpr double kDegenerateAreaRatio = 1e-12;

// Welding cell key: integer cell coordinates (tolerance > 0) or the bit
// patterns of the coordinates themselves (tolerance 0, identical positions).
struct WeldKey {
    std::int64_t i, j, k;
    bool operator==(const WeldKey&) const = default;
};
struct WeldKeyHash {
    std::size_t operator()(const WeldKey& key) const {
        // splitmix64-style mixing (Steele, Lea, Flood 2014); only lookups are
        // made, never iteration, so the hash does not affect the result.
        auto mix = [](std::uint64_t z) {
            z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
            z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
            return z ^ (z >> 31);
        };
        const std::uint64_t h = mix(static_cast<std::uint64_t>(key.i)) ^
                                (mix(static_cast<std::uint64_t>(key.j)) * 3) ^
                                (mix(static_cast<std::uint64_t>(key.k)) * 7);
        return static_cast<std::size_t>(h);
    }
};

// Representative (kept-vertex) index for every input vertex. A vertex joins
// the earliest kept vertex within `tolerance` (searched in the 27 cells of
// edge `tolerance` around it), else becomes a kept vertex itself.
std::vector<std::uint32_t> weld(const std::vector<Vec3>& in, double tolerance,
                                std::vector<std::uint32_t>& kept_input_index) {
    std::vector<std::uint32_t> representative(in.size());
    std::unordered_map<WeldKey, std::uint32_t, WeldKeyHash> cell_head;  // kept index + 1
    std::vector<std::uint32_t> next_in_cell;                            // kept index + 1
    cell_head.reserve(in.size());
    const bool exact = tolerance <= 0.0;
    const double tol2 = tolerance * tolerance;
    auto key_of = [&](const Vec3& p) -> WeldKey {
        if (exact) {
            // +0.0 for -0.0 so that the two zeros weld.
            return {std::bit_cast<std::int64_t>(p.x + 0.0), std::bit_cast<std::int64_t>(p.y + 0.0),
                    std::bit_cast<std::int64_t>(p.z + 0.0)};
        }
        return {static_cast<std::int64_t>(std::floor(p.x / tolerance)),
                static_cast<std::int64_t>(std::floor(p.y / tolerance)),
                static_cast<std::int64_t>(std::floor(p.z / tolerance))};
    };
    const int reach = exact ? 0 : 1;
    for (std::size_t v = 0; v < in.size(); ++v) {
        const Vec3& p = in[v];
        const WeldKey key = key_of(p);
        std::uint32_t best = std::numeric_limits<std::uint32_t>::max();
        for (int di = -reach; di <= reach; ++di)
            for (int dj = -reach; dj <= reach; ++dj)
                for (int dk = -reach; dk <= reach; ++dk) {
                    const auto it = cell_head.find({key.i + di, key.j + dj, key.k + dk});
                    if (it == cell_head.end()) continue;
                    for (std::uint32_t r = it->second; r != 0; r = next_in_cell[r - 1]) {
                        const Vec3& q = in[kept_input_index[r - 1]];
                        const bool same =
                            exact ? (p.x == q.x && p.y == q.y && p.z == q.z) : norm2(p - q) <= tol2;
                        if (same && r - 1 < best) best = r - 1;
                    }
                }
        if (best == std::numeric_limits<std::uint32_t>::max()) {
            best = static_cast<std::uint32_t>(kept_input_index.size());
            kept_input_index.push_back(static_cast<std::uint32_t>(v));
            auto [it, inserted] = cell_head.try_emplace(key, 0u);
            next_in_cell.push_back(it->second);
            it->second = best + 1;
        }
        representative[v] = best;
    }
    return representative;
}

// Mass properties of the solid bounded by a closed, consistently wound
// triangle mesh at unit density: D. Eberly, "Polyhedral Mass Properties
// (Revisited)", Geometric Tools, 2002 (after B. Mirtich, "Fast and Accurate
// Computation of Polyhedral Mass Properties", J. Graphics Tools 1(2), 1996).
// The integrals of 1, x, y, z, x^2, y^2, z^2, xy, yz, zx over the solid come
// from the divergence theorem as sums over the triangles. Vertices are taken
// relative to `origin` (the bounding-box centre) to limit cancellation.
struct MassIntegrals {
    double value[10] = {};
};

void eberly_subexpressions(double w0, double w1, double w2, double& f1, double& f2, double& f3,
                           double& g0, double& g1, double& g2) {
    const double temp0 = w0 + w1;
    f1 = temp0 + w2;
    const double temp1 = w0 * w0;
    const double temp2 = temp1 + w1 * temp0;
    f2 = temp2 + w2 * f1;
    f3 = w0 * temp1 + w1 * temp2 + w2 * f2;
    g0 = f2 + w0 * (f1 + w0);
    g1 = f2 + w1 * (f1 + w1);
    g2 = f2 + w2 * (f1 + w2);
}

MassIntegrals eberly_integrals(const std::vector<Vec3>& vertices,
                               const std::vector<std::array<std::uint32_t, 3>>& triangles,
                               const Vec3& origin) {
    MassIntegrals in;
    double* intg = in.value;
    for (const auto& tri : triangles) {
        const Vec3 p0 = vertices[tri[0]] - origin;
        const Vec3 p1 = vertices[tri[1]] - origin;
        const Vec3 p2 = vertices[tri[2]] - origin;
        const Vec3 d = cross(p1 - p0, p2 - p0);
        double f1x, f2x, f3x, g0x, g1x, g2x;
        double f1y, f2y, f3y, g0y, g1y, g2y;
        double f1z, f2z, f3z, g0z, g1z, g2z;
        eberly_subexpressions(p0.x, p1.x, p2.x, f1x, f2x, f3x, g0x, g1x, g2x);
        eberly_subexpressions(p0.y, p1.y, p2.y, f1y, f2y, f3y, g0y, g1y, g2y);
        eberly_subexpressions(p0.z, p1.z, p2.z, f1z, f2z, f3z, g0z, g1z, g2z);
        intg[0] += d.x * f1x;
        intg[1] += d.x * f2x;
        intg[2] += d.y * f2y;
        intg[3] += d.z * f2z;
        intg[4] += d.x * f3x;
        intg[5] += d.y * f3y;
        intg[6] += d.z * f3z;
        intg[7] += d.x * (p0.y * g0x + p1.y * g1x + p2.y * g2x);
        intg[8] += d.y * (p0.z * g0y + p1.z * g1y + p2.z * g2y);
        intg[9] += d.z * (p0.x * g0z + p1.x * g1z + p2.x * g2z);
    }
    constexpr double mult[10] = {1.0 / 6,  1.0 / 24, 1.0 / 24,  1.0 / 24,  1.0 / 60,
                                 1.0 / 60, 1.0 / 60, 1.0 / 120, 1.0 / 120, 1.0 / 120};
    for (int i = 0; i < 10; ++i) intg[i] *= mult[i];
    return in;
}

void fill_mass_properties(MeshReport& report, const MassIntegrals& integrals, const Vec3& origin) {
    MassIntegrals in = integrals;
    report.signed_volume = in.value[0];
    report.normals_outward = in.value[0] > 0.0;
    // Inward normals negate every integral; the enclosed solid is the same.
    if (in.value[0] < 0.0)
        for (double& v : in.value) v = -v;
    const double mass = in.value[0];
    const Vec3 cm{in.value[1] / mass, in.value[2] / mass, in.value[3] / mass};
    Mat3 inertia;
    // Eberly (2002), inertia relative to the centre of mass.
    inertia.m[0][0] = in.value[5] + in.value[6] - mass * (cm.y * cm.y + cm.z * cm.z);
    inertia.m[1][1] = in.value[4] + in.value[6] - mass * (cm.z * cm.z + cm.x * cm.x);
    inertia.m[2][2] = in.value[4] + in.value[5] - mass * (cm.x * cm.x + cm.y * cm.y);
    inertia.m[0][1] = inertia.m[1][0] = -(in.value[7] - mass * cm.x * cm.y);
    inertia.m[1][2] = inertia.m[2][1] = -(in.value[8] - mass * cm.y * cm.z);
    inertia.m[0][2] = inertia.m[2][0] = -(in.value[9] - mass * cm.z * cm.x);
    report.enclosed_volume = mass;
    report.centroid = cm + origin;
    report.inertia_about_centroid = inertia;
}

std::string lower_extension(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

}  // namespace

TriangleMesh TriangleMesh::from_triangles(
    const std::vector<Vec3>& vertices, const std::vector<std::array<std::uint32_t, 3>>& triangles,
    double weld_tolerance) {
    if (!std::isfinite(weld_tolerance) || weld_tolerance < 0.0)
        throw MeshError("weld tolerance must be finite and >= 0");
    for (std::size_t v = 0; v < vertices.size(); ++v) {
        if (!all_finite(vertices[v]))
            throw MeshError("vertex " + std::to_string(v) + " has a non-finite coordinate");
        if (weld_tolerance > 0.0) {
            const double m = std::max(
                {std::fabs(vertices[v].x), std::fabs(vertices[v].y), std::fabs(vertices[v].z)});
            if (m / weld_tolerance > 1e15)
                throw MeshError("weld tolerance " + std::to_string(weld_tolerance) +
                                " is too small for coordinates of magnitude " + std::to_string(m));
        }
    }
    for (std::size_t t = 0; t < triangles.size(); ++t)
        for (const std::uint32_t v : triangles[t])
            if (v >= vertices.size())
                throw MeshError("triangle " + std::to_string(t) + " uses vertex " +
                                std::to_string(v) + " but there are " +
                                std::to_string(vertices.size()) + " vertices");
    if (triangles.empty()) throw MeshError("no triangles");

    TriangleMesh mesh;
    MeshReport& report = mesh.report_;
    report.input_vertices = vertices.size();
    report.input_triangles = triangles.size();

    std::vector<std::uint32_t> kept_input_index;
    const std::vector<std::uint32_t> representative =
        weld(vertices, weld_tolerance, kept_input_index);
    report.merged_vertices = vertices.size() - kept_input_index.size();

    // Remap, drop degenerates.
    std::vector<std::array<std::uint32_t, 3>> kept;  // in representative ids
    kept.reserve(triangles.size());
    for (std::size_t t = 0; t < triangles.size(); ++t) {
        const std::array<std::uint32_t, 3> r{representative[triangles[t][0]],
                                             representative[triangles[t][1]],
                                             representative[triangles[t][2]]};
        bool degenerate = r[0] == r[1] || r[1] == r[2] || r[2] == r[0];
        if (!degenerate) {
            const Vec3& a = vertices[kept_input_index[r[0]]];
            const Vec3& b = vertices[kept_input_index[r[1]]];
            const Vec3& c = vertices[kept_input_index[r[2]]];
            const double longest2 = std::max({norm2(b - a), norm2(c - b), norm2(a - c)});
            const double twice_area = norm(cross(b - a, c - a));
            degenerate = !(twice_area > kDegenerateAreaRatio * longest2);
        }
        if (degenerate) {
            ++report.degenerate_triangles;
            continue;
        }
        kept.push_back(r);
        mesh.input_triangle_.push_back(static_cast<std::uint32_t>(t));
    }
    if (kept.empty())
        throw MeshError("all " + std::to_string(triangles.size()) + " triangles are degenerate");

    // Compact the vertices that kept triangles use, in representative order.
    std::vector<std::uint32_t> final_id(kept_input_index.size(), kNoFace);
    for (const auto& tri : kept)
        for (const std::uint32_t r : tri) final_id[r] = 0;
    std::uint32_t next = 0;
    for (std::size_t r = 0; r < final_id.size(); ++r) {
        if (final_id[r] == kNoFace) continue;
        final_id[r] = next++;
        mesh.vertices_.push_back(vertices[kept_input_index[r]]);
    }
    report.unused_vertices = kept_input_index.size() - mesh.vertices_.size();
    report.vertices = mesh.vertices_.size();

    const std::size_t nt = kept.size();
    mesh.triangles_.resize(nt);
    for (std::size_t t = 0; t < nt; ++t) {
        auto& tri = mesh.triangles_[t];
        for (int k = 0; k < 3; ++k) tri[k] = final_id[kept[t][k]];
    }
    report.triangles = nt;

    // Duplicates: the same three vertices in any order.
    {
        std::vector<std::array<std::uint32_t, 3>> sorted(mesh.triangles_);
        for (auto& tri : sorted) std::sort(tri.begin(), tri.end());
        std::sort(sorted.begin(), sorted.end());
        for (std::size_t t = 1; t < sorted.size(); ++t)
            if (sorted[t] == sorted[t - 1]) ++report.duplicate_triangles;
    }

    // Edges: sort the 3 nt directed half-edges by (undirected key, triangle).
    struct HalfEdge {
        std::uint64_t key;
        std::uint32_t triangle;
        std::uint8_t corner;
    };
    std::vector<HalfEdge> half(3 * nt);
    for (std::size_t t = 0; t < nt; ++t)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = mesh.triangles_[t][k], b = mesh.triangles_[t][(k + 1) % 3];
            const std::uint64_t lo = std::min(a, b), hi = std::max(a, b);
            half[3 * t + k] = {(lo << 32) | hi, static_cast<std::uint32_t>(t),
                               static_cast<std::uint8_t>(k)};
        }
    std::sort(half.begin(), half.end(), [](const HalfEdge& p, const HalfEdge& q) {
        return p.key != q.key ? p.key < q.key : p.triangle < q.triangle;
    });
    mesh.triangle_edges_.resize(nt);
    mesh.edge_face_begin_.push_back(0);
    for (std::size_t i = 0; i < half.size();) {
        std::size_t j = i;
        while (j < half.size() && half[j].key == half[i].key) ++j;
        const auto id = static_cast<std::uint32_t>(mesh.edges_.size());
        MeshEdge edge;
        edge.vertex = {static_cast<std::uint32_t>(half[i].key >> 32),
                       static_cast<std::uint32_t>(half[i].key & 0xffffffffu)};
        edge.face_count = static_cast<std::uint32_t>(j - i);
        for (std::size_t h = i; h < j; ++h) {
            if (h - i < 2) edge.face[h - i] = half[h].triangle;
            mesh.triangle_edges_[half[h].triangle][half[h].corner] = id;
            mesh.edge_face_list_.push_back(half[h].triangle);
        }
        mesh.edge_face_begin_.push_back(static_cast<std::uint32_t>(mesh.edge_face_list_.size()));
        if (edge.face_count == 1) {
            edge.shape = EdgeShape::Open;
            ++report.open_edges;
        } else if (edge.face_count > 2) {
            edge.shape = EdgeShape::NonManifold;
            ++report.non_manifold_edges;
        } else {
            // Consistent winding: the two faces run the edge in opposite directions.
            auto forward = [&](const HalfEdge& h) {
                return mesh.triangles_[h.triangle][h.corner] == edge.vertex[0];
            };
            edge.misoriented = forward(half[i]) == forward(half[i + 1]);
            if (edge.misoriented) ++report.misoriented_edges;
            edge.shape = EdgeShape::Flat;  // the bend is classified by compute_geometry
        }
        mesh.edges_.push_back(edge);
        i = j;
    }
    report.edges = mesh.edges_.size();
    report.watertight =
        report.open_edges == 0 && report.non_manifold_edges == 0 && report.misoriented_edges == 0;

    // Vertex -> faces and vertex -> edges (CSR, ascending ids).
    const std::size_t nv = mesh.vertices_.size();
    auto build_csr = [nv](auto&& for_each_pair, std::vector<std::uint32_t>& begin,
                          std::vector<std::uint32_t>& list) {
        begin.assign(nv + 1, 0);
        for_each_pair([&](std::uint32_t v, std::uint32_t) { ++begin[v + 1]; });
        std::partial_sum(begin.begin(), begin.end(), begin.begin());
        list.resize(begin[nv]);
        std::vector<std::uint32_t> fill(begin.begin(), begin.end() - 1);
        for_each_pair([&](std::uint32_t v, std::uint32_t id) { list[fill[v]++] = id; });
    };
    build_csr(
        [&](auto&& emit) {
            for (std::size_t t = 0; t < nt; ++t)
                for (const std::uint32_t v : mesh.triangles_[t])
                    emit(v, static_cast<std::uint32_t>(t));
        },
        mesh.vertex_face_begin_, mesh.vertex_face_list_);
    build_csr(
        [&](auto&& emit) {
            for (std::size_t e = 0; e < mesh.edges_.size(); ++e)
                for (const std::uint32_t v : mesh.edges_[e].vertex)
                    emit(v, static_cast<std::uint32_t>(e));
        },
        mesh.vertex_edge_begin_, mesh.vertex_edge_list_);

    mesh.compute_geometry();
    return mesh;
}

void TriangleMesh::compute_geometry() {
    MeshReport& report = report_;
    const std::size_t nt = triangles_.size();
    normals_.resize(nt);
    areas_.resize(nt);
    report.area = 0.0;
    for (std::size_t t = 0; t < nt; ++t) {
        const auto& tri = triangles_[t];
        const Vec3& a = vertices_[tri[0]];
        const Vec3 n = cross(vertices_[tri[1]] - a, vertices_[tri[2]] - a);
        const double twice_area = norm(n);
        normals_[t] = (1.0 / twice_area) * n;
        areas_[t] = 0.5 * twice_area;
        report.area += 0.5 * twice_area;
    }
    for (std::size_t e = 0; e < edges_.size(); ++e) {
        MeshEdge& edge = edges_[e];
        if (edge.face_count != 2) continue;
        // Bend: height of face 1's far corner over face 0's plane, divided
        // by its distance from the edge line = sin of the deviation from flat.
        const std::uint32_t f0 = edge.face[0], f1 = edge.face[1];
        int corner = 0;
        while (triangle_edges_[f1][corner] != e) ++corner;
        const Vec3& a = vertices_[edge.vertex[0]];
        const Vec3 along = unit_or_zero(vertices_[edge.vertex[1]] - a);
        const Vec3& far = vertices_[triangles_[f1][(corner + 2) % 3]];
        const Vec3 offset = far - a;
        const double height = dot(normals_[f0], offset);
        const double reach = norm(offset - dot(offset, along) * along);
        const double sine = height / reach;
        edge.shape = std::fabs(sine) < kFlatEdgeSine
                         ? EdgeShape::Flat
                         : (sine < 0.0 ? EdgeShape::Convex : EdgeShape::Concave);
    }
    // Bounds and mass properties.
    report.bounds_lo = report.bounds_hi = vertices_[0];
    for (const Vec3& p : vertices_)
        for (int k = 0; k < 3; ++k) {
            report.bounds_lo[k] = std::min(report.bounds_lo[k], p[k]);
            report.bounds_hi[k] = std::max(report.bounds_hi[k], p[k]);
        }
    report.has_mass_properties = false;
    if (report.watertight) {
        const Vec3 origin = 0.5 * (report.bounds_lo + report.bounds_hi);
        const MassIntegrals integrals = eberly_integrals(vertices_, triangles_, origin);
        const double diagonal = norm(report.bounds_hi - report.bounds_lo);
        if (std::fabs(integrals.value[0]) > 1e-12 * diagonal * diagonal * diagonal) {
            report.has_mass_properties = true;
            fill_mass_properties(report, integrals, origin);
        }
    }
}

TriangleMesh TriangleMesh::with_vertices(const std::vector<Vec3>& moved) const {
    if (moved.size() != vertices_.size())
        throw MeshError("moved mesh has " + std::to_string(moved.size()) + " vertices, expected " +
                        std::to_string(vertices_.size()));
    for (std::size_t v = 0; v < moved.size(); ++v)
        if (!all_finite(moved[v]))
            throw MeshError("moved vertex " + std::to_string(v) + " is not finite");
    TriangleMesh out = *this;
    out.vertices_ = moved;
    out.compute_geometry();
    for (std::size_t t = 0; t < triangles_.size(); ++t) {
        const Vec3& a = moved[triangles_[t][0]];
        const double longest2 = std::max({norm2(moved[triangles_[t][1]] - a),
                                          norm2(moved[triangles_[t][2]] - moved[triangles_[t][1]]),
                                          norm2(a - moved[triangles_[t][2]])});
        if (!(2.0 * out.areas_[t] > kDegenerateAreaRatio * longest2) ||
            !(dot(out.normals_[t], normals_[t]) > 0.0))
            throw MeshError("moving the vertices made triangle " + std::to_string(t) +
                            " degenerate or turned it over");
    }
    return out;
}

TriangleMesh load_mesh(const std::filesystem::path& path, const MeshPlacement& placement,
                       std::optional<double> weld_tolerance) {
    const std::string name = path.string();
    auto fail = [&](const std::string& what) -> MeshError { return MeshError(name + ": " + what); };

    const std::string ext = lower_extension(path);
    if (ext == ".step" || ext == ".stp" || ext == ".igs" || ext == ".iges")
        throw fail(
            "STEP/IGES files are not supported (assimp reads STEP as IFC and has no IGES "
            "reader); export the part as STL, OBJ or PLY from the CAD tool");
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw fail("file not found");
    if (!std::filesystem::is_regular_file(path, ec)) throw fail("not a regular file");
    if (!(placement.scale > 0.0) || !std::isfinite(placement.scale))
        throw fail("scale must be finite and > 0, got " + std::to_string(placement.scale));
    {
        // Proper rotation: R^T R = I and det R = +1, to 1e-9.
        const Mat3& r = placement.rotation;
        const Mat3 rtr = r.transposed() * r;
        double worst = 0.0;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                worst = std::max(worst, std::fabs(rtr.m[i][j] - (i == j ? 1.0 : 0.0)));
        const double det = r.m[0][0] * (r.m[1][1] * r.m[2][2] - r.m[1][2] * r.m[2][1]) -
                           r.m[0][1] * (r.m[1][0] * r.m[2][2] - r.m[1][2] * r.m[2][0]) +
                           r.m[0][2] * (r.m[1][0] * r.m[2][1] - r.m[1][1] * r.m[2][0]);
        if (!(worst < 1e-9) || !(det > 0.0))
            throw fail("placement rotation is not a proper rotation matrix");
        if (!all_finite(placement.translation)) throw fail("placement translation is not finite");
    }

    Assimp::Importer importer;
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                                aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    // No aiProcess_FindDegenerates: from_triangles drops and counts them.
    const unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                           aiProcess_PreTransformVertices | aiProcess_SortByPType |
                           aiProcess_ValidateDataStructure;
    const aiScene* scene = importer.ReadFile(name, flags);
    if (scene == nullptr) {
        const std::string why = importer.GetErrorString();
        throw fail("cannot import (" + (why.empty() ? std::string("unknown assimp error") : why) +
                   ")");
    }

    std::vector<Vec3> vertices;
    std::vector<std::array<std::uint32_t, 3>> triangles;
    for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
        const aiMesh* mesh = scene->mMeshes[m];
        if ((mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) == 0) continue;
        const auto base = static_cast<std::uint32_t>(vertices.size());
        for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
            const aiVector3D& p = mesh->mVertices[v];
            const Vec3 file{static_cast<double>(p.x), static_cast<double>(p.y),
                            static_cast<double>(p.z)};
            vertices.push_back(placement.rotation * (placement.scale * file) +
                               placement.translation);
        }
        for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
            const aiFace& face = mesh->mFaces[f];
            if (face.mNumIndices != 3) continue;
            triangles.push_back(
                {base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]});
        }
    }
    if (triangles.empty()) throw fail("contains no triangles");

    double tolerance = 0.0;
    if (weld_tolerance) {
        tolerance = *weld_tolerance;
    } else {
        Vec3 lo = vertices[0], hi = vertices[0];
        for (const Vec3& p : vertices)
            for (int k = 0; k < 3; ++k) {
                lo[k] = std::min(lo[k], p[k]);
                hi[k] = std::max(hi[k], p[k]);
            }
        tolerance = kDefaultRelativeWeld * norm(hi - lo);
    }
    try {
        return TriangleMesh::from_triangles(vertices, triangles, tolerance);
    } catch (const MeshError& e) {
        throw fail(e.what());
    }
}

}  // namespace grist::geometry

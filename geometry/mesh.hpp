// Triangle meshes as rigid boundaries (drums with lifters, impellers, chutes):
// the welded, cleaned triangle soup of a CAD export plus the adjacency that
// sphere contact needs to count a tiled surface exactly once (which faces
// share an edge, which faces and edges meet at a vertex), and the checks and
// mass properties a user needs before trusting an imported file. Everything
// is in the mesh's body frame; a rigidly moving mesh is never rebuilt.
// assimp stays in mesh.cpp: no importer type appears here.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "vec3.hpp"

namespace grist::geometry {

// Every failure to read or build a mesh; the message names the file (when
// there is one) and what is wrong with it.
class MeshError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

inline constexpr std::uint32_t kNoFace = 0xffffffffu;

// Shape of the surface across an edge, seen from the side the normals point
// to (the particle side): a box seen from outside has convex edges, the same
// box with inward normals (a container) has concave ones.
enum class EdgeShape : std::uint8_t {
    Open,         // one face: the rim of an open surface
    NonManifold,  // three or more faces
    Flat,         // two faces, dihedral within kFlatEdgeSine of flat
    Convex,       // two faces bending away from the normal side
    Concave,      // two faces bending towards the normal side
};

// |sin| of the bend below which an edge counts as flat. STL, OBJ and PLY
// reach us through assimp as float32, which tilts the triangles of a
// coplanar tiling by about 6e-8 |x| / (triangle size): 2.4e-6 rad for 1 cm
// triangles 0.4 m from the origin, 2.4e-5 for 5 mm ones 2 m away.
inline constexpr double kFlatEdgeSine = 1e-4;

// An undirected edge; vertex[0] < vertex[1]. face[] holds the two smallest
// adjacent triangle ids (kNoFace when absent); edge_faces() lists all of them.
struct MeshEdge {
    std::array<std::uint32_t, 2> vertex{};
    std::array<std::uint32_t, 2> face{kNoFace, kNoFace};
    std::uint32_t face_count = 0;
    EdgeShape shape = EdgeShape::Open;
    // Two faces that traverse the edge in the same direction (inconsistent
    // winding): the divergence-theorem volume is then meaningless.
    bool misoriented = false;
};

// What from_triangles / load_mesh found and did.
struct MeshReport {
    std::size_t input_vertices = 0;
    std::size_t input_triangles = 0;
    std::size_t merged_vertices = 0;       // input vertices welded onto an earlier one
    std::size_t unused_vertices = 0;       // distinct vertices no kept triangle uses (removed)
    std::size_t vertices = 0;              // vertices after welding (what the mesh holds)
    std::size_t degenerate_triangles = 0;  // dropped: repeated vertex or zero area
    std::size_t triangles = 0;             // kept
    std::size_t duplicate_triangles = 0;  // kept triangles on the same 3 vertices as an earlier one
    std::size_t edges = 0;
    std::size_t open_edges = 0;          // edges with one face
    std::size_t non_manifold_edges = 0;  // edges with more than two faces
    std::size_t misoriented_edges = 0;   // two faces with the same winding along the edge
    // Closed, two faces per edge, consistently wound.
    bool watertight = false;
    double area = 0.0;  // m^2
    Vec3 bounds_lo{}, bounds_hi{};
    // Valid when has_mass_properties (watertight and non-zero volume).
    bool has_mass_properties = false;
    // Divergence theorem with the stored normals: negative when the normals
    // point into the enclosed region (a container seen from inside).
    double signed_volume = 0.0;  // m^3
    bool normals_outward = false;
    // Of the enclosed solid at unit density (multiply by the density in
    // kg/m^3): volume = mass, centroid, inertia tensor about the centroid in
    // body axes (kg m^2 per kg/m^3).
    double enclosed_volume = 0.0;
    Vec3 centroid{};
    Mat3 inertia_about_centroid{{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}};
};

// A welded, cleaned triangle mesh with adjacency. Conventions:
// - triangle t has corners triangle(t)[0..2], counter-clockwise seen from the
//   side its normal points to (normal = unit (v1 - v0) x (v2 - v0));
// - triangle_edges(t)[k] is the edge joining corners k and (k + 1) % 3;
// - edge ids follow the sorted (vertex[0], vertex[1]) pairs, so they depend
//   only on the welded vertex ids, never on hashing;
// - every CSR list (faces and edges of a vertex, faces of an edge) is in
//   ascending id order.
class TriangleMesh {
  public:
    // Welds vertices closer than weld_tolerance (metres; 0 = only identical
    // positions), drops triangles with a repeated vertex or zero area, removes
    // unused vertices and builds the adjacency and the report. Welding keeps
    // the first vertex (in input order) of each cluster at its own position;
    // a vertex joins the earliest already kept vertex within the tolerance,
    // so the result depends only on the input order. Throws MeshError on an
    // out-of-range index, a non-finite coordinate, or when no triangle is left.
    static TriangleMesh from_triangles(const std::vector<Vec3>& vertices,
                                       const std::vector<std::array<std::uint32_t, 3>>& triangles,
                                       double weld_tolerance);

    std::size_t vertex_count() const { return vertices_.size(); }
    std::size_t triangle_count() const { return triangles_.size(); }
    std::size_t edge_count() const { return edges_.size(); }

    const std::vector<Vec3>& vertices() const { return vertices_; }
    const Vec3& vertex(std::uint32_t v) const { return vertices_[v]; }
    const std::array<std::uint32_t, 3>& triangle(std::uint32_t t) const { return triangles_[t]; }
    const Vec3& normal(std::uint32_t t) const { return normals_[t]; }
    double area(std::uint32_t t) const { return areas_[t]; }
    const std::array<std::uint32_t, 3>& triangle_edges(std::uint32_t t) const {
        return triangle_edges_[t];
    }
    // Index of the triangle in the from_triangles input (or the import order).
    std::uint32_t input_triangle(std::uint32_t t) const { return input_triangle_[t]; }
    const MeshEdge& edge(std::uint32_t e) const { return edges_[e]; }
    std::span<const std::uint32_t> edge_faces(std::uint32_t e) const {
        return {edge_face_list_.data() + edge_face_begin_[e],
                edge_face_begin_[e + 1] - edge_face_begin_[e]};
    }
    std::span<const std::uint32_t> vertex_faces(std::uint32_t v) const {
        return {vertex_face_list_.data() + vertex_face_begin_[v],
                vertex_face_begin_[v + 1] - vertex_face_begin_[v]};
    }
    std::span<const std::uint32_t> vertex_edges(std::uint32_t v) const {
        return {vertex_edge_list_.data() + vertex_edge_begin_[v],
                vertex_edge_begin_[v + 1] - vertex_edge_begin_[v]};
    }
    const MeshReport& report() const { return report_; }

    // The same mesh (topology, ids, input order) with its vertices moved to
    // `moved` (one per vertex): normals, areas, edge shapes (the flat/convex/
    // concave classification the contact rule uses), bounds, area and mass
    // properties are recomputed; the adjacency is kept. Used by worn-mesh
    // deformation (force-laws.md 6.4). Throws MeshError on a size mismatch,
    // a non-finite vertex, or a triangle that the move made degenerate or
    // turned over (its new normal against the old one).
    TriangleMesh with_vertices(const std::vector<Vec3>& moved) const;

  private:
    // Normals, areas, edge shapes, bounds and mass properties from the
    // vertices, triangles and edges (the part with_vertices repeats).
    void compute_geometry();

    std::vector<Vec3> vertices_;
    std::vector<std::array<std::uint32_t, 3>> triangles_;
    std::vector<Vec3> normals_;
    std::vector<double> areas_;
    std::vector<std::array<std::uint32_t, 3>> triangle_edges_;
    std::vector<std::uint32_t> input_triangle_;
    std::vector<MeshEdge> edges_;
    std::vector<std::uint32_t> edge_face_begin_, edge_face_list_;
    std::vector<std::uint32_t> vertex_face_begin_, vertex_face_list_;
    std::vector<std::uint32_t> vertex_edge_begin_, vertex_edge_list_;
    MeshReport report_;
};

// File units -> body frame: x_body = rotation * (scale * x_file) + translation.
// STL, OBJ and PLY carry no unit, so the scale is always explicit (0.001 for
// a file in millimetres). The rotation must be proper (orthonormal, det +1):
// a mirror would turn every normal inside out.
struct MeshPlacement {
    double scale = 1.0;
    Mat3 rotation{};
    Vec3 translation{};
};

// Default weld tolerance of load_mesh, relative to the placed mesh's
// bounding-box diagonal: catches vertices that an exporter rounded
// differently for neighbouring facets (six-digit ASCII STL) while being far
// below any triangle that matters to a particle.
inline constexpr double kDefaultRelativeWeld = 1e-6;

// Reads an STL (ASCII or binary), OBJ or PLY file with assimp, applies the
// placement, welds (weld_tolerance in metres after placement; default
// kDefaultRelativeWeld times the bounding-box diagonal) and builds the mesh.
// Refuses STEP and IGES (assimp sends STEP to its IFC importer and has no
// IGES reader; export STL, OBJ or PLY from the CAD tool instead). Throws
// MeshError naming the file: missing, unreadable or unsupported (with
// assimp's message), no triangles, all triangles degenerate, bad placement.
TriangleMesh load_mesh(const std::filesystem::path& path, const MeshPlacement& placement = {},
                       std::optional<double> weld_tolerance = std::nullopt);

}  // namespace grist::geometry

// Sphere against triangle mesh: the contacts a sphere feels from a tiled
// surface, counted once. A flat area tiled by many triangles, or a sphere
// resting on a shared edge or vertex, must give what one plane gives; a
// concave corner gives one contact per face; a convex edge or corner gives
// one contact on it (design.md, "Mesh contact without double counting").
//
// Rule. The sphere touches the surface where the distance from its centre to
// the surface has a local minimum closer than the radius. For each candidate
// triangle the closest feature (face interior, edge, vertex) is found
// (Ericson); then
// - a face contact is kept (its point is interior to the face, so it is a
//   local minimum);
// - an edge contact is kept once (edge id, reported by the smallest adjacent
//   triangle id), and only if no face adjacent to the edge has a face contact
//   and the edge point is the closest point of *every* face on that edge
//   (the centre is in the edge's Voronoi region of the surface);
// - a vertex contact is kept once, and only if no face at the vertex has a
//   face contact, no edge at the vertex has a kept edge contact, and the
//   vertex is the closest point of every edge at it (its Voronoi region).
// The Voronoi conditions are what make a finely tiled plane give one contact:
// without them the edge of a triangle two tiles away, whose own faces have no
// face contact, would add a second, oblique contact. Last, contacts whose
// normals agree within kSameDirectionCosine are one contact (round-off at a
// shared edge gives a face contact on both sides; float32 noise makes a
// flat tiling slightly concave at some edges; a coincident duplicate
// triangle, or the far face of a plate thinner than the sphere, lies along
// the same ray); the nearest is kept (ties: face, then edge, then vertex,
// then smaller triangle id).
//
// Sides. The normal is the unit vector from the centre to the closest point,
// so the contact is two-sided: an open surface (a chute) pushes a sphere
// back to whichever side its centre is on. For a closed mesh this means a
// sphere whose centre has crossed a face (overlap > radius, i.e. tunnelling)
// is pushed further through it; MeshContact::from_back_side tells the caller
// the centre is behind the producing triangle's normal, so one-sided walls
// can ignore or flag such contacts. A centre exactly on the surface
// (distance 0) takes the normal -n of the producing triangle: particles are
// assumed to live on the side the triangle normals point to.
//
// Known limitation: a concave edge bending by more than the merge angle
// (1e-3 rad) but still nearly flat (a tessellated drum wall seen from inside
// bends 2 pi / N per edge: 0.03 rad for N = 200) gives two face contacts,
// with normals differing by the bend, to a sphere whose centre is within
// about (r - overlap) x bend of the edge: the per-face rule counts the
// overlap there twice. Curved concave walls are better served by the
// analytic cylinder wall, or by a finer tessellation.
#pragma once

#include <cstdint>

#include "mesh.hpp"

namespace grist::geometry {

enum class FeatureKind : std::uint8_t { Face, Edge, Vertex };

// Closest point of one triangle to a point. feature is the triangle id for
// Face, the mesh edge id for Edge, the mesh vertex id for Vertex. Edge
// points are computed on the edge's own endpoints (vertex[0], vertex[1]), so
// both faces of an edge give the identical point.
struct ClosestFeature {
    Vec3 point;
    double distance2;
    FeatureKind kind;
    std::uint32_t feature;
};

// Ericson, Real-Time Collision Detection, 2005, section 5.1.5
// ClosestPtPointTriangle (Voronoi-region classification); boundary points
// (zero barycentric) go to the edge or vertex.
ClosestFeature closest_feature(const TriangleMesh& mesh, std::uint32_t triangle,
                               const Vec3& centre);

// One contact of a sphere with a mesh, in the mesh's body frame.
struct MeshContact {
    Vec3 point;              // closest point on the surface
    Vec3 normal;             // unit, from the centre towards the surface
    double distance;         // centre to point, < radius; overlap = radius - distance
    std::uint32_t triangle;  // producing triangle (smallest id among those giving this feature)
    FeatureKind kind;
    std::uint32_t feature;  // triangle, edge or vertex id as in ClosestFeature
    // Centre on the side opposite the producing triangle's normal (for an
    // edge or vertex: behind that triangle's plane).
    bool from_back_side;
};

// At most this many distinct contacts are considered per sphere (a sphere
// touching more local minima of a surface than this is not a DEM contact).
inline constexpr int kMaxMeshContacts = 64;

// Normals within 1e-3 rad (cos = 1 - 5e-7) are one contact. Float32 vertex
// noise bends a flat tiling by up to a few 1e-5 rad, and half of those bends
// are concave, where two face contacts would otherwise double the force in a
// band of width (r - overlap) x bend; 1e-3 rad leaves a margin of about 40.
// Two genuine contacts this close in direction only occur at a concave edge
// this close to flat, where one contact is the better model anyway.
inline constexpr double kSameDirectionCosine = 1.0 - 5e-7;

// Slack of the Voronoi-region tests and of distance ties, relative to the
// radius (round-off only; far below any physical length).
inline constexpr double kRelativeSlack = 1e-9;

// The de-duplicated contacts (distance < radius) of a sphere with the mesh,
// written to out[0..n) in ascending (triangle, kind, feature) order; returns
// n <= max_out. With more than max_out contacts the deepest max_out are kept.
// `candidates` must list, once each and in any order, every triangle closer
// than `radius` to the centre; extra triangles are harmless. TriangleGrid::
// query over [centre - radius, centre + radius] (or a larger box) gives such
// a list. The faces that decide an edge or vertex contact contain its point,
// so they are always among them. No allocation; re-entrant.
//
// Cost: candidates that surely cannot touch (a lower bound on their distance
// exceeds the radius by a round-off margin) are dropped before or during the
// closest-feature classification, and the decisions about an edge or vertex
// reuse the evaluations of the triangles around it; the contacts are bitwise
// those of classifying every candidate and re-evaluating every neighbour.
int sphere_mesh_contacts(const TriangleMesh& mesh, const std::uint32_t* candidates, int count,
                         const Vec3& centre, double radius, MeshContact* out, int max_out);

}  // namespace grist::geometry

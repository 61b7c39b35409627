// Sphere-mesh contact without double counting; the rule and its reasons are
// in sphere_mesh.hpp. Everything here runs per particle per step, so nothing
// allocates: decisions about an edge or vertex re-evaluate the few triangles
// around it (about 25 ns each) instead of storing per-candidate results.
#include "sphere_mesh.hpp"

#include <algorithm>
#include <cmath>

namespace grist::geometry {
namespace {

// Closest point of segment p0 p1 to c, clamped to the segment: Ericson, Real-Time
// Collision Detection, 2005, section 5.1.2 ClosestPtPointSegment.
Vec3 closest_on_segment(const Vec3& p0, const Vec3& p1, const Vec3& c) {
    const Vec3 d = p1 - p0;
    double s = dot(c - p0, d) / norm2(d);
    s = std::clamp(s, 0.0, 1.0);
    return p0 + s * d;
}

ClosestFeature edge_feature(const TriangleMesh& mesh, std::uint32_t triangle, int local_edge,
                            const Vec3& c) {
    const std::uint32_t e = mesh.triangle_edges(triangle)[local_edge];
    const MeshEdge& edge = mesh.edge(e);
    const Vec3 q = closest_on_segment(mesh.vertex(edge.vertex[0]), mesh.vertex(edge.vertex[1]), c);
    return {q, norm2(c - q), FeatureKind::Edge, e};
}

ClosestFeature vertex_feature(const TriangleMesh& mesh, std::uint32_t triangle, int corner,
                              const Vec3& c) {
    const std::uint32_t v = mesh.triangle(triangle)[corner];
    const Vec3& q = mesh.vertex(v);
    return {q, norm2(c - q), FeatureKind::Vertex, v};
}

// A triangle's closest feature and the contact distance the rest of the file
// uses for it: |signed plane distance| for a face, |c - q| otherwise. One
// function, so every decision about a triangle sees the same numbers.
struct Evaluation {
    ClosestFeature feature;
    double distance;
    double plane_height;  // dot(c - v0, n): > 0 on the normal side
};

Evaluation evaluate(const TriangleMesh& mesh, std::uint32_t t, const Vec3& c) {
    Evaluation ev;
    ev.feature = closest_feature(mesh, t, c);
    const Vec3& a = mesh.vertex(mesh.triangle(t)[0]);
    ev.plane_height = dot(c - a, mesh.normal(t));
    ev.distance = ev.feature.kind == FeatureKind::Face ? std::fabs(ev.plane_height)
                                                       : std::sqrt(ev.feature.distance2);
    return ev;
}

bool edge_has_vertex(const MeshEdge& edge, std::uint32_t v) {
    return edge.vertex[0] == v || edge.vertex[1] == v;
}

// Whether the edge point q is the closest point of every face on edge e: for
// each face, the centre must not lie on the face's side of the edge, i.e.
// (c - q) . w <= slack |w|, with w the in-plane direction from the edge to the
// face's far corner (Ericson 2005, 5.1.5: the edge's Voronoi region of that
// triangle). Works from either side of an open surface.
bool in_edge_region(const TriangleMesh& mesh, std::uint32_t e, const Vec3& q, const Vec3& c,
                    double slack) {
    const MeshEdge& edge = mesh.edge(e);
    const Vec3& p0 = mesh.vertex(edge.vertex[0]);
    const Vec3 along = mesh.vertex(edge.vertex[1]) - p0;
    const double along2 = norm2(along);
    const Vec3 cq = c - q;
    for (const std::uint32_t f : mesh.edge_faces(e)) {
        const auto& tri = mesh.triangle(f);
        std::uint32_t far = tri[0];
        for (const std::uint32_t v : tri)
            if (v != edge.vertex[0] && v != edge.vertex[1]) far = v;
        const Vec3 offset = mesh.vertex(far) - p0;
        const Vec3 w = offset - (dot(offset, along) / along2) * along;
        if (dot(cq, w) > slack * norm(w)) return false;
    }
    return true;
}

// Whether vertex v is the closest point of every edge at it: (c - v) . (w - v)
// <= slack |w - v| for each neighbour w (Ericson 2005, 5.1.5 vertex regions).
bool in_vertex_region(const TriangleMesh& mesh, std::uint32_t v, const Vec3& c, double slack) {
    const Vec3& p = mesh.vertex(v);
    const Vec3 cv = c - p;
    for (const std::uint32_t e : mesh.vertex_edges(v)) {
        const MeshEdge& edge = mesh.edge(e);
        const Vec3 d = mesh.vertex(edge.vertex[0] == v ? edge.vertex[1] : edge.vertex[0]) - p;
        if (dot(cv, d) > slack * norm(d)) return false;
    }
    return true;
}

// Edge contact of triangle t on edge e: emitted by t only if the centre is in
// the edge's region, no face on e has a face contact, and t is the smallest
// face on e reporting e.
bool keep_edge(const TriangleMesh& mesh, std::uint32_t t, std::uint32_t e, const Vec3& q,
               const Vec3& c, double radius, double slack) {
    // The region test first: it is cheap and rejects most edge hits.
    if (!in_edge_region(mesh, e, q, c, slack)) return false;
    for (const std::uint32_t f : mesh.edge_faces(e)) {
        if (f == t) continue;
        const Evaluation ev = evaluate(mesh, f, c);
        if (!(ev.distance < radius)) continue;
        if (ev.feature.kind == FeatureKind::Face) return false;
        if (ev.feature.kind == FeatureKind::Edge && ev.feature.feature == e && f < t) return false;
    }
    return true;
}

// Vertex contact of triangle t on vertex v, the same way; an incident edge
// reported by a face at v is kept (and so suppresses v) when its point is in
// its region, since the first pass found no face contact at v.
bool keep_vertex(const TriangleMesh& mesh, std::uint32_t t, std::uint32_t v, const Vec3& c,
                 double radius, double slack) {
    if (!in_vertex_region(mesh, v, c, slack)) return false;
    for (const std::uint32_t f : mesh.vertex_faces(v)) {
        if (f == t) continue;
        const Evaluation ev = evaluate(mesh, f, c);
        if (!(ev.distance < radius)) continue;
        if (ev.feature.kind == FeatureKind::Face) return false;
        if (ev.feature.kind == FeatureKind::Vertex && ev.feature.feature == v && f < t)
            return false;
    }
    for (const std::uint32_t f : mesh.vertex_faces(v)) {
        const Evaluation ev = evaluate(mesh, f, c);
        if (!(ev.distance < radius) || ev.feature.kind != FeatureKind::Edge) continue;
        const std::uint32_t e = ev.feature.feature;
        if (edge_has_vertex(mesh.edge(e), v) && in_edge_region(mesh, e, ev.feature.point, c, slack))
            return false;
    }
    return true;
}

MeshContact make_contact(const TriangleMesh& mesh, std::uint32_t t, const Evaluation& ev,
                         const Vec3& c) {
    MeshContact contact;
    contact.point = ev.feature.point;
    contact.distance = ev.distance;
    contact.triangle = t;
    contact.kind = ev.feature.kind;
    contact.feature = ev.feature.feature;
    contact.from_back_side = ev.plane_height < 0.0;
    const Vec3& n = mesh.normal(t);
    if (ev.feature.kind == FeatureKind::Face) {
        // c - q is along the normal: use it exactly (height 0 -> -n).
        contact.normal = ev.plane_height >= 0.0 ? -n : n;
    } else if (ev.distance > 0.0) {
        contact.normal = (1.0 / ev.distance) * (ev.feature.point - c);
    } else {
        contact.normal = -n;
    }
    return contact;
}

int kind_rank(FeatureKind k) {
    return static_cast<int>(k);
}

bool output_order(const MeshContact& a, const MeshContact& b) {
    if (a.triangle != b.triangle) return a.triangle < b.triangle;
    if (a.kind != b.kind) return kind_rank(a.kind) < kind_rank(b.kind);
    return a.feature < b.feature;
}

bool deeper(const MeshContact& a, const MeshContact& b) {
    if (a.distance != b.distance) return a.distance < b.distance;
    return output_order(a, b);
}

}  // namespace

ClosestFeature closest_feature(const TriangleMesh& mesh, std::uint32_t triangle,
                               const Vec3& centre) {
    // Ericson, Real-Time Collision Detection, 2005, section 5.1.5
    // ClosestPtPointTriangle, with the region tests in his order.
    const auto& tri = mesh.triangle(triangle);
    const Vec3& a = mesh.vertex(tri[0]);
    const Vec3& b = mesh.vertex(tri[1]);
    const Vec3& c = mesh.vertex(tri[2]);
    const Vec3& p = centre;
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0.0 && d2 <= 0.0) return vertex_feature(mesh, triangle, 0, p);
    const Vec3 bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0.0 && d4 <= d3) return vertex_feature(mesh, triangle, 1, p);
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return edge_feature(mesh, triangle, 0, p);
    const Vec3 cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0.0 && d5 <= d6) return vertex_feature(mesh, triangle, 2, p);
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return edge_feature(mesh, triangle, 2, p);
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
        return edge_feature(mesh, triangle, 1, p);
    // Interior: the orthogonal projection onto the plane (the same point as
    // Ericson's barycentric a + v ab + w ac, with less round-off).
    const Vec3& n = mesh.normal(triangle);
    const double h = dot(ap, n);
    return {p - h * n, h * h, FeatureKind::Face, triangle};
}

int sphere_mesh_contacts(const TriangleMesh& mesh, const std::uint32_t* candidates, int count,
                         const Vec3& centre, double radius, MeshContact* out, int max_out) {
    if (max_out <= 0 || !(radius > 0.0)) return 0;
    const double slack = kRelativeSlack * radius;
    // Uninitialised scratch (Vec3's member initialisers would zero 4.6 kB per
    // call, most calls finding nothing).
    union Scratch {
        Scratch() {}
        MeshContact items[kMaxMeshContacts];
    } scratch;
    MeshContact* found = scratch.items;
    int n = 0;
    for (int i = 0; i < count; ++i) {
        const std::uint32_t t = candidates[i];
        const Evaluation ev = evaluate(mesh, t, centre);
        if (!(ev.distance < radius)) continue;
        bool keep = true;
        if (ev.feature.kind == FeatureKind::Edge)
            keep = keep_edge(mesh, t, ev.feature.feature, ev.feature.point, centre, radius, slack);
        else if (ev.feature.kind == FeatureKind::Vertex)
            keep = keep_vertex(mesh, t, ev.feature.feature, centre, radius, slack);
        if (!keep) continue;
        const MeshContact contact = make_contact(mesh, t, ev, centre);
        if (n < kMaxMeshContacts) {
            found[n++] = contact;
        } else {
            // Full: replace the shallowest if this one is deeper.
            MeshContact* shallowest = std::max_element(found, found + n, deeper);
            if (deeper(contact, *shallowest)) *shallowest = contact;
        }
    }
    // Candidate order must not matter: merge in output order.
    std::sort(found, found + n, output_order);
    int kept = 0;
    for (int i = 0; i < n; ++i) {
        const MeshContact& c = found[i];
        int same = -1;
        for (int j = 0; j < kept; ++j)
            if (dot(c.normal, found[j].normal) >= kSameDirectionCosine) {
                same = j;
                break;
            }
        if (same < 0) {
            found[kept++] = c;
            continue;
        }
        // One contact: the nearer wins; within the slack, the lower kind
        // (face, edge, vertex), then the smaller triangle (already first).
        const MeshContact& other = found[same];
        const bool nearer = c.distance < other.distance - slack;
        const bool tie = std::fabs(c.distance - other.distance) <= slack;
        if (nearer || (tie && kind_rank(c.kind) < kind_rank(other.kind))) found[same] = c;
    }
    if (kept > max_out) {
        std::partial_sort(found, found + max_out, found + kept, deeper);
        kept = max_out;
    }
    std::sort(found, found + kept, output_order);
    std::copy(found, found + kept, out);
    return kept;
}

}  // namespace grist::geometry

// Sphere-mesh contact without double counting; the rule and its reasons are
// in sphere_mesh.hpp. Everything here runs per particle per step, so nothing
// allocates. The contacts are exactly (bitwise) those of the direct rule,
// which classifies every candidate (Ericson) and re-evaluates the triangles
// around an edge or vertex for each decision about it; the shortcuts below
// make it cheaper without changing a bit (tests/test_mesh.cpp
// ShortcutsChangeNoBit holds the direct rule and compares):
// - a candidate whose distance is surely >= the radius is dropped before the
//   classification (plane bound) or during it (cutoffs), before its edge
//   point or square root is computed;
// - the candidates closer than the radius ("hits", few) are kept with their
//   evaluations, and the decisions about an edge or vertex look the faces
//   around it up there instead of re-evaluating them (a face on an edge or
//   at a vertex closer than the radius is itself closer than the radius, so
//   it is a hit; one that is not found is evaluated as before);
// - region tests skip the square root when the sign already decides;
// - one contact (the common case) skips the merge.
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

ClosestFeature vertex_feature(std::uint32_t v, const Vec3& q, const Vec3& c) {
    return {q, norm2(c - q), FeatureKind::Vertex, v};
}

// What a classification may leave out: a vertex or edge result surely at
// least the radius away. A vertex at squared distance > vertex2 (the
// radius squared, raised past its rounding) is: sqrt is monotone and
// correctly rounded, and the squared distance is the very value the
// evaluation takes the root of. An edge whose line is farther than `line` (the
// radius plus the bound's round-off margin) is, through the identity
// |w|^2 |e|^2 - (w . e)^2 = |w x e|^2 = (distance to the line)^2 |e|^2, whose
// computed value is within 16 eps |w|^2 |e|^2 of exact (64 is used).
struct Cutoff {
    double vertex2;
    double line;
    bool vertex_beyond(double d2) const { return d2 > vertex2; }
    bool line_beyond(const Vec3& e, const Vec3& w) const {
        const double e2 = norm2(e), w2 = norm2(w), t = dot(e, w);
        return w2 * e2 - t * t > (line * line + 64.0 * 0x1p-53 * w2) * e2;
    }
};

// Ericson, Real-Time Collision Detection, 2005, section 5.1.5
// ClosestPtPointTriangle, with the region tests in his order, on the corners
// a, b, c (= mesh.vertex(triangle(t)[0..2])) the caller has loaded. With
// kCut, returns false (f unset) for a vertex or edge result the cutoff
// settles as too far; otherwise sets f and returns true.
template <bool kCut>
bool classify(const TriangleMesh& mesh, std::uint32_t triangle, const Vec3& a, const Vec3& b,
              const Vec3& c, const Vec3& p, const Cutoff& cut, ClosestFeature& f) {
    const auto& tri = mesh.triangle(triangle);
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0.0 && d2 <= 0.0) {
        if (kCut && cut.vertex_beyond(norm2(ap))) return false;
        f = vertex_feature(tri[0], a, p);
        return true;
    }
    const Vec3 bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0.0 && d4 <= d3) {
        if (kCut && cut.vertex_beyond(norm2(bp))) return false;
        f = vertex_feature(tri[1], b, p);
        return true;
    }
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
        if (kCut && cut.line_beyond(ab, ap)) return false;
        f = edge_feature(mesh, triangle, 0, p);
        return true;
    }
    const Vec3 cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0.0 && d5 <= d6) {
        if (kCut && cut.vertex_beyond(norm2(cp))) return false;
        f = vertex_feature(tri[2], c, p);
        return true;
    }
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
        if (kCut && cut.line_beyond(ac, ap)) return false;
        f = edge_feature(mesh, triangle, 2, p);
        return true;
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
        if (kCut && cut.line_beyond(c - b, bp)) return false;
        f = edge_feature(mesh, triangle, 1, p);
        return true;
    }
    // Interior: the orthogonal projection onto the plane (the same point as
    // Ericson's barycentric a + v ab + w ac, with less round-off).
    const Vec3& n = mesh.normal(triangle);
    const double h = dot(ap, n);
    f = {p - h * n, h * h, FeatureKind::Face, triangle};
    return true;
}

ClosestFeature closest_feature_of(const TriangleMesh& mesh, std::uint32_t triangle, const Vec3& a,
                                  const Vec3& b, const Vec3& c, const Vec3& p) {
    ClosestFeature f;
    classify<false>(mesh, triangle, a, b, c, p, Cutoff{}, f);
    return f;
}

// A triangle's evaluation: its closest feature and the contact distance the
// rest of the file uses for it, |signed plane distance| for a face, |c - q|
// otherwise. Made by classify() and finish() only, so every decision about a
// triangle sees the same numbers.
struct Evaluation {
    ClosestFeature feature;
    double distance;
    double plane_height;  // dot(c - v0, n): > 0 on the normal side
};

// Evaluations are written in place (callers evaluate into their tables:
// returning the struct and copying it costs more than the arithmetic).
void finish(const TriangleMesh& mesh, std::uint32_t t, const Vec3& a, const Vec3& c,
            Evaluation& ev) {
    ev.plane_height = dot(c - a, mesh.normal(t));
    ev.distance = ev.feature.kind == FeatureKind::Face ? std::fabs(ev.plane_height)
                                                       : std::sqrt(ev.feature.distance2);
}

// The evaluation, or false when the cutoff settles the triangle as too far.
bool evaluate_within(const TriangleMesh& mesh, std::uint32_t t, const Vec3& a, const Vec3& b,
                     const Vec3& c3, const Vec3& c, const Cutoff& cut, Evaluation& ev) {
    if (!classify<true>(mesh, t, a, b, c3, c, cut, ev.feature)) return false;
    finish(mesh, t, a, c, ev);
    return true;
}

// Candidates that cannot touch. A candidate is dropped before the closest-
// feature classification when a lower bound on the distance its evaluation
// would give exceeds the radius by a margin for round-off, so that the
// evaluation would surely give distance >= radius (and the candidate be
// dropped then).
//
// Bound. With h(x) = n . (x - v0) for the stored unit normal n, and misfit
// H = max(|h(v1)|, |h(v2)|) (0 up to round-off for a well-shaped triangle),
// every point q of the triangle has |h(q)| <= H, so |p - q| >= |h(p)| - H;
// that also bounds the evaluation's face distance |h(p)| itself. So
//     distance >= |h(p)| - H - round-off.
// Round-off: every quantity here and in the evaluation is within a few ulps
// of the coordinates involved; the margin is kBoundRoundoff (about 1e4 ulps)
// times their magnitudes (|p|_1 + 2 |v0|_1 + |v1 - v0|_1 + |v2 - v0|_1) plus
// the radius. Candidates within the margin of the radius take the full path,
// which decides exactly. The plane settles every candidate of a sphere that
// does not touch a flat wall; the classification's cutoffs (Cutoff) most of
// the others.
constexpr double kBoundRoundoff = 1e-12;
constexpr double kEps = 0x1p-53;  // unit round-off of double

inline double l1(const Vec3& v) {
    return std::fabs(v.x) + std::fabs(v.y) + std::fabs(v.z);
}

// True when triangle t surely has distance >= radius from p; otherwise its
// evaluation goes to ev.
struct Bound {
    const TriangleMesh& mesh;
    const Vec3& p;
    double need;     // radius + kBoundRoundoff (|p|_1 + radius)
    double vertex2;  // Cutoff::vertex2

    Bound(const TriangleMesh& m, const Vec3& centre, double radius)
        : mesh(m),
          p(centre),
          need(radius + kBoundRoundoff * (l1(centre) + radius)),
          vertex2(radius * radius * (1.0 + 4.0 * kEps)) {}

    bool skip_or_evaluate(std::uint32_t t, Evaluation& ev) const {
        const auto& tri = mesh.triangle(t);
        const Vec3& a = mesh.vertex(tri[0]);
        const Vec3& b = mesh.vertex(tri[1]);
        const Vec3& c = mesh.vertex(tri[2]);
        const Vec3& n = mesh.normal(t);
        const Vec3 ab = b - a, ac = c - a;
        const double misfit = std::max(std::fabs(dot(ab, n)), std::fabs(dot(ac, n)));
        const double need_t = need + misfit + kBoundRoundoff * (2.0 * l1(a) + l1(ab) + l1(ac));
        if (std::fabs(dot(p - a, n)) > need_t) return true;
        return !evaluate_within(mesh, t, a, b, c, p, Cutoff{vertex2, need_t}, ev);
    }
};

// A candidate closer than the radius, with its evaluation.
struct Hit {
    std::uint32_t triangle;
    Evaluation ev;
};

// The hits of the current pass, and how the decisions about edges and
// vertices see another triangle: its stored evaluation when it is a hit,
// otherwise (not a candidate, or a candidate at >= radius) its evaluation,
// or the knowledge that its distance is >= radius. Callers read the
// evaluation only when the triangle is closer than the radius.
struct HitTable {
    const Bound& bound;
    double radius;
    const Hit* hits;
    int count;

    // Sets `out` and returns true when triangle f is closer than the radius.
    bool closer(std::uint32_t f, const Evaluation*& out, Evaluation& scratch) const {
        for (int i = 0; i < count; ++i)
            if (hits[i].triangle == f) {
                out = &hits[i].ev;
                return true;
            }
        if (bound.skip_or_evaluate(f, scratch)) return false;
        out = &scratch;
        return scratch.distance < radius;
    }
    const TriangleMesh& mesh() const { return bound.mesh; }
    const Vec3& centre() const { return bound.p; }
};

bool edge_has_vertex(const MeshEdge& edge, std::uint32_t v) {
    return edge.vertex[0] == v || edge.vertex[1] == v;
}

// Whether the edge point q is the closest point of every face on edge e: for
// each face, the centre must not lie on the face's side of the edge, i.e.
// (c - q) . w <= slack |w|, with w the in-plane direction from the edge to the
// face's far corner (Ericson 2005, 5.1.5: the edge's Voronoi region of that
// triangle). Works from either side of an open surface. (c - q) . w <= 0
// passes without |w| (slack |w| >= 0).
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
        const double side = dot(cq, w);
        if (side > 0.0 && side > slack * norm(w)) return false;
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
        const double side = dot(cv, d);
        if (side > 0.0 && side > slack * norm(d)) return false;
    }
    return true;
}

// Edge contact of triangle t on edge e: emitted by t only if the centre is in
// the edge's region, no face on e has a face contact, and t is the smallest
// face on e reporting e.
bool keep_edge(const HitTable& hits, std::uint32_t t, std::uint32_t e, const Vec3& q,
               double slack) {
    const TriangleMesh& mesh = hits.mesh();
    // The region test first: it is cheap and rejects most edge hits.
    if (!in_edge_region(mesh, e, q, hits.centre(), slack)) return false;
    Evaluation scratch;
    for (const std::uint32_t f : mesh.edge_faces(e)) {
        if (f == t) continue;
        const Evaluation* ev = nullptr;
        if (!hits.closer(f, ev, scratch)) continue;
        if (ev->feature.kind == FeatureKind::Face) return false;
        if (ev->feature.kind == FeatureKind::Edge && ev->feature.feature == e && f < t)
            return false;
    }
    return true;
}

// Vertex contact of triangle t on vertex v, the same way; an incident edge
// reported by a face at v is kept (and so suppresses v) when its point is in
// its region, since the first pass found no face contact at v. (The direct
// rule tests the faces at v in two sweeps; any failed test rejects, so one
// sweep decides the same. t itself reports v, not an edge.)
bool keep_vertex(const HitTable& hits, std::uint32_t t, std::uint32_t v, double slack) {
    const TriangleMesh& mesh = hits.mesh();
    if (!in_vertex_region(mesh, v, hits.centre(), slack)) return false;
    Evaluation scratch;
    for (const std::uint32_t f : mesh.vertex_faces(v)) {
        if (f == t) continue;
        const Evaluation* ev = nullptr;
        if (!hits.closer(f, ev, scratch)) continue;
        const FeatureKind kind = ev->feature.kind;
        if (kind == FeatureKind::Face) return false;
        if (kind == FeatureKind::Vertex && ev->feature.feature == v && f < t) return false;
        if (kind == FeatureKind::Edge && edge_has_vertex(mesh.edge(ev->feature.feature), v) &&
            in_edge_region(mesh, ev->feature.feature, ev->feature.point, hits.centre(), slack))
            return false;
    }
    return true;
}

void make_contact(const TriangleMesh& mesh, std::uint32_t t, const Evaluation& ev, const Vec3& c,
                  MeshContact& contact) {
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
    const auto& tri = mesh.triangle(triangle);
    return closest_feature_of(mesh, triangle, mesh.vertex(tri[0]), mesh.vertex(tri[1]),
                              mesh.vertex(tri[2]), centre);
}

int sphere_mesh_contacts(const TriangleMesh& mesh, const std::uint32_t* candidates, int count,
                         const Vec3& centre, double radius, MeshContact* out, int max_out) {
    if (max_out <= 0 || !(radius > 0.0)) return 0;
    const Bound bound(mesh, centre, radius);
    const double slack = kRelativeSlack * radius;
    // Uninitialised scratch (Vec3's member initialisers would zero 4.6 kB per
    // call, most calls finding nothing).
    union Scratch {
        Scratch() {}
        MeshContact items[kMaxMeshContacts];
    } scratch;
    constexpr int kHitCapacity = 64;
    union HitScratch {
        HitScratch() {}
        Hit items[kHitCapacity];
    } hit_scratch;
    MeshContact* found = scratch.items;
    Hit* hit = hit_scratch.items;
    int n = 0;
    // Keeps or drops the hits [0, nh) in candidate order, the direct rule's
    // order (the pass below collects up to kHitCapacity at a time).
    auto decide = [&](int nh) {
        const HitTable table{bound, radius, hit, nh};
        for (int i = 0; i < nh; ++i) {
            const std::uint32_t t = hit[i].triangle;
            const Evaluation& ev = hit[i].ev;
            bool keep = true;
            if (ev.feature.kind == FeatureKind::Edge)
                keep = keep_edge(table, t, ev.feature.feature, ev.feature.point, slack);
            else if (ev.feature.kind == FeatureKind::Vertex)
                keep = keep_vertex(table, t, ev.feature.feature, slack);
            if (!keep) continue;
            if (n < kMaxMeshContacts) {
                make_contact(mesh, t, ev, centre, found[n++]);
            } else {
                MeshContact contact;
                make_contact(mesh, t, ev, centre, contact);
                // Full: replace the shallowest if this one is deeper.
                MeshContact* shallowest = std::max_element(found, found + n, deeper);
                if (deeper(contact, *shallowest)) *shallowest = contact;
            }
        }
    };
    int nh = 0;
    for (int i = 0; i < count; ++i) {
        const std::uint32_t t = candidates[i];
        if (nh == kHitCapacity) {  // full: decide these first (the order is kept)
            decide(nh);
            nh = 0;
        }
        Hit& h = hit[nh];
        if (bound.skip_or_evaluate(t, h.ev) || !(h.ev.distance < radius)) continue;
        h.triangle = t;
        ++nh;
    }
    decide(nh);
    if (n <= 1) {  // the common cases; what the merge below leaves of them
        if (n == 1) out[0] = found[0];
        return n;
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

// Triangle meshes as boundaries (geometry/mesh, triangle_grid, sphere_mesh):
// - import of the same unit cube as ASCII STL, binary STL, OBJ with quads and
//   PLY: 8 vertices, 12 triangles, 18 edges, watertight, volume 1 (1e-12);
//   scale and placement applied; degenerate triangles dropped and counted;
//   open edges reported; missing, empty, unreadable and STEP files refused
//   with the file named;
// - mass properties against closed forms: box (exact, 1e-12 relative) and a
//   regular-polygon prism (exact for the polygon, 1e-12);
// - grid queries equal brute-force bounding-box overlap, exactly (also on a
//   tiling whose boxes end on cell boundaries);
// - sphere contacts counted once: a tiled plane gives the plane's single
//   contact anywhere (over shared edges and vertices of 6- and 8-triangle
//   fans too), a concave corner one contact per face, a convex edge or
//   corner one edge or vertex contact, all against the analytic distance and
//   normal to 1e-9 relative;
// - the shortcuts of sphere_mesh_contacts (distance bounds and cutoffs,
//   reused evaluations) change no output bit against the direct rule;
// - the catalogue meshes written by scripts/make_meshes are what they claim.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "mesh.hpp"
#include "sphere_mesh.hpp"
#include "triangle_grid.hpp"

namespace grist::geometry {
namespace {

std::string test_mesh(const std::string& name) {
    return std::string(GRIST_SOURCE_DIR) + "/tests/data/meshes/" + name;
}
std::string catalogue_mesh(const std::string& name) {
    return std::string(GRIST_SOURCE_DIR) + "/scenes/catalogue/meshes/" + name;
}

// SplitMix64 (Steele, Lea, Flood 2014): the same numbers on every platform.
struct TestRng {
    std::uint64_t state;
    std::uint64_t next() {
        std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    double uniform(double lo, double hi) {
        return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53;
    }
};

// Triangle soup with exact shared positions (the same formula gives the same
// double), oriented on request so that the normal has a positive component
// along `want`.
struct SoupBuilder {
    std::vector<Vec3> vertices;
    std::vector<std::array<std::uint32_t, 3>> triangles;
    void triangle(const Vec3& a, Vec3 b, Vec3 c, const Vec3& want) {
        if (dot(cross(b - a, c - a), want) < 0.0) std::swap(b, c);
        const auto base = static_cast<std::uint32_t>(vertices.size());
        vertices.insert(vertices.end(), {a, b, c});
        triangles.push_back({base, base + 1, base + 2});
    }
    // Quad a b c d in order around it, split along a-c.
    void quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, const Vec3& want) {
        triangle(a, b, c, want);
        triangle(a, c, d, want);
    }
    TriangleMesh build() const { return TriangleMesh::from_triangles(vertices, triangles, 0.0); }
};

// Square [0, n s]^2 in the plane z = 0, normals +z. union_jack = false splits
// every square along the same diagonal (interior vertices in 6 triangles);
// true alternates the diagonal (vertices in 8 or 4 triangles).
TriangleMesh tiled_square(int n, double s, bool union_jack) {
    SoupBuilder b;
    auto p = [s](int i, int j) { return Vec3{i * s, j * s, 0.0}; };
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            if (union_jack && (i + j) % 2 == 1)
                b.quad(p(i + 1, j), p(i + 1, j + 1), p(i, j + 1), p(i, j), {0, 0, 1});
            else
                b.quad(p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1), {0, 0, 1});
        }
    return b.build();
}

// Box [-h, h]^3 with every face tiled n x n, normals outward or inward.
TriangleMesh tiled_box(double h, int n, bool outward) {
    SoupBuilder b;
    auto coord = [h, n](int i) { return -h + 2.0 * h * i / n; };
    for (int axis = 0; axis < 3; ++axis)
        for (const double side : {-1.0, 1.0}) {
            Vec3 want{};
            want[axis] = outward ? side : -side;
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    Vec3 c[4];
                    const int du[4] = {0, 1, 1, 0}, dv[4] = {0, 0, 1, 1};
                    for (int k = 0; k < 4; ++k) {
                        c[k][axis] = side * h;
                        c[k][u] = coord(i + du[k]);
                        c[k][v] = coord(j + dv[k]);
                    }
                    b.quad(c[0], c[1], c[2], c[3], want);
                }
        }
    return b.build();
}

double max_abs_diff(const Vec3& a, const Vec3& b) {
    return std::max({std::fabs(a.x - b.x), std::fabs(a.y - b.y), std::fabs(a.z - b.z)});
}

double max_abs_diff(const Mat3& a, const Mat3& b) {
    double worst = 0.0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) worst = std::max(worst, std::fabs(a.m[i][j] - b.m[i][j]));
    return worst;
}

Mat3 diagonal(double a, double b, double c) {
    Mat3 m;
    m.m[0][0] = a;
    m.m[1][1] = b;
    m.m[2][2] = c;
    return m;
}

// Largest distance error (relative to the radius) and normal error seen by a
// test, printed so the report can quote measured errors.
struct WorstError {
    double distance = 0.0, normal = 0.0;
    void add(double got, double want, double r, const Vec3& n_got, const Vec3& n_want) {
        distance = std::max(distance, std::fabs(got - want) / r);
        normal = std::max(normal, max_abs_diff(n_got, n_want));
    }
    void print(const char* what) const {
        std::printf("%s: max |distance error| / r %.2e, max normal error %.2e\n", what, distance,
                    normal);
    }
};

// Contacts of a sphere through the grid, as a caller would do it.
std::vector<MeshContact> contacts_of(const TriangleMesh& mesh, const TriangleGrid& grid,
                                     const Vec3& c, double r) {
    std::vector<std::uint32_t> candidates;
    grid.query(c - Vec3{r, r, r}, c + Vec3{r, r, r}, candidates);
    std::vector<MeshContact> out(kMaxMeshContacts);
    const int n = sphere_mesh_contacts(mesh, candidates.data(), static_cast<int>(candidates.size()),
                                       c, r, out.data(), kMaxMeshContacts);
    out.resize(static_cast<std::size_t>(n));
    return out;
}

void expect_unit_cube(const TriangleMesh& mesh, const std::string& what) {
    const MeshReport& r = mesh.report();
    EXPECT_EQ(r.vertices, 8u) << what;
    EXPECT_EQ(r.triangles, 12u) << what;
    EXPECT_EQ(r.edges, 18u) << what;
    EXPECT_EQ(r.open_edges, 0u) << what;
    EXPECT_EQ(r.non_manifold_edges, 0u) << what;
    EXPECT_EQ(r.misoriented_edges, 0u) << what;
    EXPECT_TRUE(r.watertight) << what;
    ASSERT_TRUE(r.has_mass_properties) << what;
    EXPECT_TRUE(r.normals_outward) << what;
    EXPECT_NEAR(r.enclosed_volume, 1.0, 1e-12) << what;
    EXPECT_NEAR(r.area, 6.0, 1e-12) << what;
    EXPECT_LE(max_abs_diff(r.centroid, {0.5, 0.5, 0.5}), 1e-12) << what;
    // Unit cube about its centre: m (1 + 1) / 12 = 1/6 on the diagonal.
    EXPECT_LE(max_abs_diff(r.inertia_about_centroid, diagonal(1.0 / 6, 1.0 / 6, 1.0 / 6)), 1e-12)
        << what;
    int convex = 0, flat = 0;
    for (std::uint32_t e = 0; e < mesh.edge_count(); ++e) {
        convex += mesh.edge(e).shape == EdgeShape::Convex;
        flat += mesh.edge(e).shape == EdgeShape::Flat;
    }
    EXPECT_EQ(convex, 12) << what;  // the cube's edges
    EXPECT_EQ(flat, 6) << what;     // the face diagonals
}

// Source: a unit cube [0,1]^3 in four formats (tests/data/meshes, written by
// scripts/make_meshes --test-data); closed-form counts, volume 1, centroid
// 0.5, inertia 1/6 about the centroid, to 1e-12.
TEST(MeshImport, UnitCubeInEveryFormat) {
    for (const char* name : {"cube_ascii.stl", "cube_binary.stl", "cube_quads.obj", "cube.ply"}) {
        const TriangleMesh mesh = load_mesh(test_mesh(name));
        expect_unit_cube(mesh, name);
        EXPECT_EQ(mesh.report().degenerate_triangles, 0u) << name;
        // Adjacency: each edge has 2 faces; the vertex lists hold each edge
        // twice and each triangle three times; each vertex is on 3 cube edges.
        std::size_t edge_refs = 0, face_refs = 0;
        for (std::uint32_t e = 0; e < mesh.edge_count(); ++e)
            EXPECT_EQ(mesh.edge_faces(e).size(), 2u) << name;
        for (std::uint32_t v = 0; v < mesh.vertex_count(); ++v) {
            edge_refs += mesh.vertex_edges(v).size();
            face_refs += mesh.vertex_faces(v).size();
            int cube_edges = 0;
            for (const std::uint32_t e : mesh.vertex_edges(v))
                cube_edges += mesh.edge(e).shape == EdgeShape::Convex;
            EXPECT_EQ(cube_edges, 3) << name;
        }
        EXPECT_EQ(edge_refs, 36u) << name;
        EXPECT_EQ(face_refs, 36u) << name;
    }
}

// x_body = R (s x_file) + t: a unit cube at scale 2, turned 90 degrees about
// z and moved by (1, 2, 3) spans [-1,1] x [2,4] x [3,5], volume 8, centroid
// (0, 3, 4), inertia m (2^2 + 2^2) / 12 = 16/3; a file in millimetres at
// scale 0.001 has volume 1e-9 m^3. Tolerance 1e-12 relative.
TEST(MeshImport, ScaleAndPlacementApplied) {
    MeshPlacement placement;
    placement.scale = 2.0;
    placement.rotation = rotation_about_axis({0, 0, 1}, 0.5 * std::numbers::pi);
    placement.translation = {1, 2, 3};
    const TriangleMesh mesh = load_mesh(test_mesh("cube_binary.stl"), placement);
    const MeshReport& r = mesh.report();
    EXPECT_LE(max_abs_diff(r.bounds_lo, {-1, 2, 3}), 1e-12);
    EXPECT_LE(max_abs_diff(r.bounds_hi, {1, 4, 5}), 1e-12);
    EXPECT_NEAR(r.enclosed_volume, 8.0, 8e-12);
    EXPECT_LE(max_abs_diff(r.centroid, {0, 3, 4}), 1e-12);
    EXPECT_LE(max_abs_diff(r.inertia_about_centroid, diagonal(16.0 / 3, 16.0 / 3, 16.0 / 3)),
              16e-12);
    EXPECT_TRUE(r.normals_outward);  // a proper rotation keeps them outward

    MeshPlacement mm;
    mm.scale = 0.001;
    const TriangleMesh small = load_mesh(test_mesh("cube_ascii.stl"), mm);
    EXPECT_NEAR(small.report().enclosed_volume, 1e-9, 1e-21);
    EXPECT_EQ(small.report().vertices, 8u);

    MeshPlacement mirror;
    mirror.rotation = diagonal(1, 1, -1);
    EXPECT_THROW(load_mesh(test_mesh("cube_ascii.stl"), mirror), MeshError);
}

// The cube plus one zero-area triangle along an edge: 1 dropped, the cube
// intact and watertight, the degenerate's extra vertex removed.
TEST(MeshImport, DegenerateTriangleIsDroppedAndCounted) {
    const TriangleMesh mesh = load_mesh(test_mesh("cube_degenerate.stl"));
    EXPECT_EQ(mesh.report().input_triangles, 13u);
    EXPECT_EQ(mesh.report().degenerate_triangles, 1u);
    EXPECT_EQ(mesh.report().unused_vertices, 1u);
    expect_unit_cube(mesh, "cube_degenerate.stl");
}

// The cube without its top face: 10 triangles, 17 edges, the 4 rim edges open.
TEST(MeshImport, OpenMeshReportsBoundaryEdges) {
    const TriangleMesh mesh = load_mesh(test_mesh("open_box.stl"));
    const MeshReport& r = mesh.report();
    EXPECT_EQ(r.triangles, 10u);
    EXPECT_EQ(r.edges, 17u);
    EXPECT_EQ(r.open_edges, 4u);
    EXPECT_FALSE(r.watertight);
    EXPECT_FALSE(r.has_mass_properties);
    for (std::uint32_t e = 0; e < mesh.edge_count(); ++e) {
        if (mesh.edge(e).shape != EdgeShape::Open) continue;
        EXPECT_EQ(mesh.edge(e).face_count, 1u);
        EXPECT_EQ(mesh.edge(e).face[1], kNoFace);
        EXPECT_DOUBLE_EQ(mesh.vertex(mesh.edge(e).vertex[0]).z, 1.0);  // on the rim
    }
}

// Every refusal names the file and says what is wrong.
TEST(MeshImport, ErrorsNameTheFile) {
    auto message_of = [](const std::string& path) -> std::string {
        try {
            load_mesh(path);
        } catch (const MeshError& e) {
            return e.what();
        }
        return "";
    };
    const std::string missing = test_mesh("no_such_file.stl");
    const std::string empty = test_mesh("empty.stl");
    const std::string step = test_mesh("part.step");
    const std::string garbage = test_mesh("not_a_mesh.ply");
    const std::string m1 = message_of(missing), m2 = message_of(empty), m3 = message_of(step),
                      m4 = message_of(garbage);
    std::printf("missing: %s\nempty: %s\nstep: %s\ngarbage: %s\n", m1.c_str(), m2.c_str(),
                m3.c_str(), m4.c_str());
    EXPECT_NE(m1.find(missing), std::string::npos);
    EXPECT_NE(m1.find("not found"), std::string::npos);
    EXPECT_NE(m2.find(empty), std::string::npos);
    EXPECT_NE(m3.find(step), std::string::npos);
    EXPECT_NE(m3.find("STL"), std::string::npos);  // tells the user what to export
    EXPECT_NE(m4.find(garbage), std::string::npos);
}

// Welding: a vertex joins the earliest kept vertex within the tolerance
// (first one keeps its position); zero tolerance joins identical positions
// only; a wrong index or a NaN is refused; three faces on one edge are
// non-manifold.
TEST(MeshBuild, WeldingDegeneratesAndTopology) {
    const std::vector<Vec3> v{{0, 0, 0},    {1, 0, 0}, {0, 1, 0},
                              {1, 1e-9, 0}, {1, 1, 0}, {0, 1, 1e-9}};
    const std::vector<std::array<std::uint32_t, 3>> t{{0, 1, 2}, {3, 4, 5}};
    const TriangleMesh welded = TriangleMesh::from_triangles(v, t, 1e-6);
    EXPECT_EQ(welded.report().vertices, 4u);
    EXPECT_EQ(welded.report().merged_vertices, 2u);
    EXPECT_EQ(welded.report().edges, 5u);
    EXPECT_EQ(welded.report().open_edges, 4u);
    EXPECT_EQ(welded.vertex(1).y, 0.0);  // the first of the cluster keeps its position
    const TriangleMesh exact = TriangleMesh::from_triangles(v, t, 0.0);
    EXPECT_EQ(exact.report().vertices, 6u);
    EXPECT_EQ(exact.report().edges, 6u);

    EXPECT_THROW(TriangleMesh::from_triangles(v, {{0, 1, 9}}, 0.0), MeshError);
    std::vector<Vec3> bad = v;
    bad[2].x = std::nan("");
    EXPECT_THROW(TriangleMesh::from_triangles(bad, t, 0.0), MeshError);
    EXPECT_THROW(TriangleMesh::from_triangles(v, {{0, 0, 1}}, 0.0), MeshError);  // all degenerate

    const std::vector<Vec3> fin{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
    const TriangleMesh fins =
        TriangleMesh::from_triangles(fin, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}, 0);
    EXPECT_EQ(fins.report().non_manifold_edges, 1u);
    EXPECT_FALSE(fins.report().watertight);
    for (std::uint32_t e = 0; e < fins.edge_count(); ++e)
        if (fins.edge(e).shape == EdgeShape::NonManifold) {
            EXPECT_EQ(fins.edge_faces(e).size(), 3u);
        }
}

// Box a x b x c, rotated by R and moved far from the origin: volume abc,
// centroid at the translation, inertia R diag(m(b^2+c^2)/12, ...) R^T
// (rigid-body closed form), to 1e-12 relative. With the normals flipped
// (a container) the signed volume is -abc and the solid's properties are
// unchanged.
TEST(MeshMassProperties, RotatedBoxExact) {
    const double a = 0.3, b = 0.5, c = 0.7;
    const Mat3 rot = rotation_about_axis(unit_or_zero(Vec3{1, 2, 3}), 0.7);
    const Vec3 at{10.0, -20.0, 5.0};
    for (const bool outward : {true, false}) {
        SoupBuilder s;
        const double hx = a / 2, hy = b / 2, hz = c / 2;
        auto corner = [&](int i, int j, int k) {
            return rot * Vec3{i ? hx : -hx, j ? hy : -hy, k ? hz : -hz} + at;
        };
        for (int axis = 0; axis < 3; ++axis)
            for (int side = 0; side < 2; ++side) {
                Vec3 q[4];
                const int du[4] = {0, 1, 1, 0}, dv[4] = {0, 0, 1, 1};
                for (int k = 0; k < 4; ++k) {
                    int ijk[3];
                    ijk[axis] = side;
                    ijk[(axis + 1) % 3] = du[k];
                    ijk[(axis + 2) % 3] = dv[k];
                    q[k] = corner(ijk[0], ijk[1], ijk[2]);
                }
                Vec3 local{};
                local[axis] = (side ? 1.0 : -1.0) * (outward ? 1.0 : -1.0);
                s.quad(q[0], q[1], q[2], q[3], rot * local);
            }
        const MeshReport r = s.build().report();
        const double m = a * b * c;
        ASSERT_TRUE(r.has_mass_properties);
        EXPECT_EQ(r.normals_outward, outward);
        EXPECT_NEAR(r.signed_volume, outward ? m : -m, 1e-12 * m);
        EXPECT_NEAR(r.enclosed_volume, m, 1e-12 * m);
        EXPECT_LE(max_abs_diff(r.centroid, at), 1e-12 * norm(at));
        const Mat3 body =
            diagonal(m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12);
        const Mat3 expected = rot * body * rot.transposed();
        const double err = max_abs_diff(r.inertia_about_centroid, expected);
        std::printf("box inertia max error %.3e (scale %.3e)\n", err, body.m[2][2]);
        EXPECT_LE(err, 1e-12 * body.m[2][2]);
    }
}

// Regular n-gon prism, circumradius R, height h, axis z: area A = n R^2
// sin(t)/2 with t = 2 pi/n, polar moment J = n R^4 sin(t)(2 + cos t)/12 (sum
// of the n triangles' (area/6)(|a|^2 + |b|^2 + a.b)), Izz = h J, Ixx = Iyy =
// h J/2 + A h^3/12 (the second-moment tensor of a regular polygon is
// isotropic). Exact for the polygon: 1e-12 relative. Against the circular
// cylinder (pi R^2 h) it is within the polygon's t^2/6 deficit.
TEST(MeshMassProperties, PolygonPrismMatchesClosedForm) {
    const int n = 64;
    const double radius = 0.05, h = 0.2, t = 2.0 * std::numbers::pi / n;
    SoupBuilder s;
    auto rim = [&](int i, double z) {
        const double ang = t * (i % n);
        return Vec3{radius * std::cos(ang), radius * std::sin(ang), z};
    };
    for (int i = 0; i < n; ++i) {
        s.triangle({0, 0, h / 2}, rim(i, h / 2), rim(i + 1, h / 2), {0, 0, 1});
        s.triangle({0, 0, -h / 2}, rim(i, -h / 2), rim(i + 1, -h / 2), {0, 0, -1});
        const Vec3 out{std::cos(t * (i + 0.5)), std::sin(t * (i + 0.5)), 0};
        s.quad(rim(i, -h / 2), rim(i + 1, -h / 2), rim(i + 1, h / 2), rim(i, h / 2), out);
    }
    const MeshReport r = s.build().report();
    ASSERT_TRUE(r.has_mass_properties);
    const double area = 0.5 * n * radius * radius * std::sin(t);
    const double polar = n * std::pow(radius, 4) * std::sin(t) * (2.0 + std::cos(t)) / 12.0;
    const double volume = area * h;
    const double izz = h * polar, ixx = h * polar / 2 + area * h * h * h / 12;
    EXPECT_NEAR(r.enclosed_volume, volume, 1e-12 * volume);
    EXPECT_LE(max_abs_diff(r.centroid, {}), 1e-12 * radius);
    const double err = max_abs_diff(r.inertia_about_centroid, diagonal(ixx, ixx, izz));
    std::printf("prism inertia max error %.3e (Izz %.6e, Ixx %.6e)\n", err, izz, ixx);
    EXPECT_LE(err, 1e-12 * ixx);
    const double cylinder = std::numbers::pi * radius * radius * h;
    EXPECT_NEAR(r.enclosed_volume / cylinder, 1.0, t * t / 6 * 1.01);
}

// The grid's candidates equal a brute-force overlap test of the triangles'
// bounding boxes against the query box (touching counts), exactly, in
// ascending order without repeats, on a mesh mixing a wavy tiled surface with
// random triangles of sizes spanning 300x, for automatic and overridden cell
// sizes (a tiny override is coarsened to the reference budget).
TEST(TriangleGridQuery, EqualsBruteForce) {
    TestRng rng{42};
    SoupBuilder s;
    const int n = 30;
    auto wave = [](int i, int j) {
        const double x = i / 30.0, y = j / 30.0;
        return Vec3{x, y, 0.05 * std::sin(7 * x) * std::cos(5 * y)};
    };
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            s.quad(wave(i, j), wave(i + 1, j), wave(i + 1, j + 1), wave(i, j + 1), {0, 0, 1});
    for (int k = 0; k < 300; ++k) {
        const double size = std::exp(rng.uniform(std::log(1e-3), std::log(0.3)));
        const Vec3 c{rng.uniform(-0.2, 1.2), rng.uniform(-0.2, 1.2), rng.uniform(-0.5, 0.5)};
        auto corner = [&] {
            return c + size * Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
        };
        s.triangle(corner(), corner(), corner(), {0, 0, 1});
    }
    const TriangleMesh mesh = s.build();
    for (const double cell : {0.0, 1e-5, 0.02, 0.5}) {
        const TriangleGrid grid(mesh, cell);
        EXPECT_LE(
            static_cast<double>(grid.references()),
            TriangleGrid::kMaxReferencesPerTriangle * static_cast<double>(mesh.triangle_count()));
        std::vector<std::uint32_t> got, expected;
        std::size_t total = 0;
        for (int q = 0; q < 3000; ++q) {
            const double size = std::exp(rng.uniform(std::log(1e-3), std::log(0.6)));
            const Vec3 lo{rng.uniform(-0.5, 1.5), rng.uniform(-0.5, 1.5), rng.uniform(-0.8, 0.8)};
            const Vec3 hi =
                lo + size * Vec3{rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0, 1)};
            got.assign(1, 12345u);  // query appends
            grid.query(lo, hi, got);
            ASSERT_EQ(got.front(), 12345u);
            got.erase(got.begin());
            expected.clear();
            for (std::uint32_t t = 0; t < mesh.triangle_count(); ++t) {
                const Vec3& a = grid.triangle_lo(t);
                const Vec3& b = grid.triangle_hi(t);
                if (a.x <= hi.x && lo.x <= b.x && a.y <= hi.y && lo.y <= b.y && a.z <= hi.z &&
                    lo.z <= b.z)
                    expected.push_back(t);
            }
            ASSERT_EQ(got, expected) << "cell " << cell << " query " << q;
            total += got.size();
        }
        std::printf("cell %.3g -> %.4g, %zu occupied cells, %zu refs, %zu candidates in total\n",
                    cell, grid.cell_size(), grid.occupied_cells(), grid.references(), total);
        EXPECT_GT(total, 1000u);
    }
}

// Ericson (2005) 5.1.5 regions of the triangle (0,0,0) (1,0,0) (0,1,0) with
// points chosen inside each region and on its borders; the closest points are
// the closed forms (projection, clamped edge point, vertex).
TEST(SphereMesh, ClosestFeatureRegions) {
    const TriangleMesh mesh =
        TriangleMesh::from_triangles({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}, 0.0);
    const auto& e = mesh.triangle_edges(0);
    struct Case {
        Vec3 p;
        FeatureKind kind;
        std::uint32_t feature;
        Vec3 closest;
    };
    const Case cases[] = {
        {{0.2, 0.3, 0.5}, FeatureKind::Face, 0, {0.2, 0.3, 0}},
        {{0.2, 0.3, -0.5}, FeatureKind::Face, 0, {0.2, 0.3, 0}},
        {{-1, -2, 0.3}, FeatureKind::Vertex, 0, {0, 0, 0}},
        {{2, -0.5, 0.1}, FeatureKind::Vertex, 1, {1, 0, 0}},
        {{-0.5, 2, 0.1}, FeatureKind::Vertex, 2, {0, 1, 0}},
        {{0.4, -1, 0.2}, FeatureKind::Edge, e[0], {0.4, 0, 0}},
        {{1, 1, 0.2}, FeatureKind::Edge, e[1], {0.5, 0.5, 0}},
        {{-1, 0.25, 0.2}, FeatureKind::Edge, e[2], {0, 0.25, 0}},
        {{0.5, 0, 0.3}, FeatureKind::Edge, e[0], {0.5, 0, 0}},  // on the edge's border plane
        {{0, 0, 0.3}, FeatureKind::Vertex, 0, {0, 0, 0}},       // over the vertex
    };
    for (const Case& c : cases) {
        const ClosestFeature f = closest_feature(mesh, 0, c.p);
        EXPECT_EQ(f.kind, c.kind) << c.p.x << " " << c.p.y << " " << c.p.z;
        EXPECT_EQ(f.feature, c.feature);
        EXPECT_LE(max_abs_diff(f.point, c.closest), 1e-15);
        EXPECT_NEAR(f.distance2, norm2(c.p - c.closest), 1e-15);
    }
}

// A sphere over a tiled square (10 x 10 squares of 1/64 m, split into 200
// triangles in the 6-fan and in the 8/4-fan pattern) must feel exactly what
// the plane z = 0 gives: ONE contact, distance |z|, normal (0, 0, -sign z),
// to 1e-9 relative, at random points and exactly over shared edges (axis and
// diagonal) and shared vertices, for radii below and above the tile size (the
// larger one reaches triangles that share nothing with the one below the
// centre), from above and from below, and on the surface (distance 0, normal
// -n). Source: the analytic plane.
TEST(SphereMesh, TiledPlaneGivesOnePlaneContact) {
    const double s = 1.0 / 64;
    const int n = 10;
    TestRng rng{7};
    WorstError worst;
    for (const bool union_jack : {false, true}) {
        const TriangleMesh mesh = tiled_square(n, s, union_jack);
        ASSERT_EQ(mesh.triangle_count(), 200u);
        const TriangleGrid grid(mesh);
        for (const double r : {0.004, 0.03}) {
            std::vector<Vec3> xy;
            const int lo = static_cast<int>(std::ceil(r / s)), hi = n - lo;
            for (int i = lo; i <= hi; ++i)
                for (int j = lo; j <= hi; ++j) {
                    xy.push_back({i * s, j * s, 0});          // shared vertex
                    xy.push_back({(i + 0.5) * s, j * s, 0});  // shared axis edge
                    xy.push_back({i * s, (j + 0.5) * s, 0});  // shared axis edge
                    if (i < hi && j < hi)
                        xy.push_back({(i + 0.5) * s, (j + 0.5) * s, 0});  // diagonal
                }
            for (int k = 0; k < 400; ++k)
                xy.push_back({rng.uniform(r, n * s - r), rng.uniform(r, n * s - r), 0});
            int checked = 0, by_kind[3] = {0, 0, 0};
            for (const Vec3& p : xy)
                for (const double sign : {1.0, -1.0}) {
                    const double z = sign * rng.uniform(0.0, r);
                    for (const double height : {z, 0.0}) {
                        if (height == 0.0 && sign < 0) continue;
                        const Vec3 c{p.x, p.y, height};
                        const auto found = contacts_of(mesh, grid, c, r);
                        ASSERT_EQ(found.size(), 1u) << "jack " << union_jack << " r " << r << " at "
                                                    << c.x << " " << c.y << " " << c.z;
                        const MeshContact& k = found[0];
                        EXPECT_NEAR(k.distance, std::fabs(height), 1e-9 * r);
                        const Vec3 expected{0, 0, height < 0 ? 1.0 : -1.0};
                        worst.add(k.distance, std::fabs(height), r, k.normal, expected);
                        EXPECT_LE(max_abs_diff(k.normal, expected), 1e-9);
                        EXPECT_LE(std::fabs(k.point.z), 1e-15);
                        EXPECT_EQ(k.from_back_side, height < 0);
                        ++by_kind[static_cast<int>(k.kind)];
                        ++checked;
                    }
                }
            std::printf("jack %d r %.3f: %d spheres, face/edge/vertex contacts %d/%d/%d\n",
                        union_jack, r, checked, by_kind[0], by_kind[1], by_kind[2]);
        }
    }
    worst.print("tiled plane");
}

// Concave 90-degree corner: floor z = 0 (normal +z) and wall x = 0 (normal
// +x), each tiled, sharing their common edge line. A sphere touching both
// gets two face contacts, distances x and z, normals (-1,0,0) and (0,0,-1),
// to 1e-9 relative; touching only the floor, one. The shared edges are concave.
TEST(SphereMesh, ConcaveCornerGivesOneContactPerFace) {
    const double s = 0.01;
    const int n = 12;
    SoupBuilder b;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            b.quad({i * s, j * s, 0}, {(i + 1) * s, j * s, 0}, {(i + 1) * s, (j + 1) * s, 0},
                   {i * s, (j + 1) * s, 0}, {0, 0, 1});
            b.quad({0, j * s, i * s}, {0, (j + 1) * s, i * s}, {0, (j + 1) * s, (i + 1) * s},
                   {0, j * s, (i + 1) * s}, {1, 0, 0});
        }
    const TriangleMesh mesh = b.build();
    int concave = 0;
    for (std::uint32_t e = 0; e < mesh.edge_count(); ++e)
        concave += mesh.edge(e).shape == EdgeShape::Concave;
    EXPECT_EQ(concave, n);
    const TriangleGrid grid(mesh);
    TestRng rng{11};
    const double r = 0.015;
    WorstError worst;
    for (int k = 0; k < 500; ++k) {
        const Vec3 c{rng.uniform(0.05 * r, 0.999 * r), rng.uniform(r, n * s - r),
                     rng.uniform(0.05 * r, 0.999 * r)};
        const auto found = contacts_of(mesh, grid, c, r);
        ASSERT_EQ(found.size(), 2u) << c.x << " " << c.y << " " << c.z;
        int wall = 0, floor = 0;
        for (const MeshContact& m : found) {
            EXPECT_EQ(m.kind, FeatureKind::Face);
            if (std::fabs(m.normal.x) > 0.5) {
                ++wall;
                EXPECT_NEAR(m.distance, c.x, 1e-9 * r);
                EXPECT_LE(max_abs_diff(m.normal, {-1, 0, 0}), 1e-9);
                worst.add(m.distance, c.x, r, m.normal, {-1, 0, 0});
            } else {
                ++floor;
                EXPECT_NEAR(m.distance, c.z, 1e-9 * r);
                EXPECT_LE(max_abs_diff(m.normal, {0, 0, -1}), 1e-9);
                worst.add(m.distance, c.z, r, m.normal, {0, 0, -1});
            }
        }
        EXPECT_EQ(wall, 1);
        EXPECT_EQ(floor, 1);
        const Vec3 floor_only{rng.uniform(1.001 * r, 2 * r), c.y, c.z};
        const auto one = contacts_of(mesh, grid, floor_only, r);
        ASSERT_EQ(one.size(), 1u);
        EXPECT_NEAR(one[0].distance, c.z, 1e-9 * r);
    }
    worst.print("concave corner");
}

// Outside a convex box [-h, h]^3 whose faces are tiled 4 x 4 (so each box
// edge is 4 mesh edges with vertices between them): near an edge, one
// contact on the edge with distance and normal along the centre-to-edge line;
// near a corner, one vertex contact; anywhere within r of the surface, one
// contact equal to the analytic distance to the box, |max(|c| - h, 0)|
// componentwise, to 1e-9 relative.
TEST(SphereMesh, ConvexEdgeAndCornerGiveOneContact) {
    const double h = 0.05, r = 0.01;
    const TriangleMesh mesh = tiled_box(h, 4, true);
    ASSERT_TRUE(mesh.report().normals_outward);
    const TriangleGrid grid(mesh);
    TestRng rng{5};
    WorstError edge_worst, corner_worst, any_worst;
    for (int k = 0; k < 300; ++k) {
        // Edge along z at x = y = h.
        const double ang = rng.uniform(0.01, 0.5 * std::numbers::pi - 0.01);
        const double d = rng.uniform(0.0, 0.999 * r);
        const Vec3 c{h + d * std::cos(ang), h + d * std::sin(ang), rng.uniform(-0.9 * h, 0.9 * h)};
        const auto found = contacts_of(mesh, grid, c, r);
        ASSERT_EQ(found.size(), 1u) << c.x << " " << c.y << " " << c.z;
        EXPECT_EQ(found[0].kind, FeatureKind::Edge);
        EXPECT_NEAR(found[0].distance, d, 1e-9 * r);
        EXPECT_LE(max_abs_diff(found[0].normal, {-std::cos(ang), -std::sin(ang), 0}), 1e-9);
        edge_worst.add(found[0].distance, d, r, found[0].normal,
                       {-std::cos(ang), -std::sin(ang), 0});
        // Corner (h, h, h).
        const Vec3 off{rng.uniform(0.001, 1), rng.uniform(0.001, 1), rng.uniform(0.001, 1)};
        const Vec3 dir = unit_or_zero(off);
        const Vec3 cc = Vec3{h, h, h} + d * dir;
        const auto corner = contacts_of(mesh, grid, cc, r);
        ASSERT_EQ(corner.size(), 1u);
        EXPECT_EQ(corner[0].kind, FeatureKind::Vertex);
        EXPECT_NEAR(corner[0].distance, d, 1e-9 * r);
        EXPECT_LE(max_abs_diff(corner[0].normal, -dir), 1e-9);
        corner_worst.add(corner[0].distance, d, r, corner[0].normal, -dir);
    }
    int by_kind[3] = {0, 0, 0};
    for (int k = 0; k < 3000; ++k) {
        Vec3 c{rng.uniform(-h - r, h + r), rng.uniform(-h - r, h + r), rng.uniform(-h - r, h + r)};
        Vec3 outside{};
        for (int a = 0; a < 3; ++a)
            outside[a] = std::copysign(std::max(std::fabs(c[a]) - h, 0.0), c[a]);
        const double dist = norm(outside);
        if (!(dist > 0.0) || !(dist < r)) continue;
        const auto found = contacts_of(mesh, grid, c, r);
        ASSERT_EQ(found.size(), 1u) << c.x << " " << c.y << " " << c.z;
        EXPECT_NEAR(found[0].distance, dist, 1e-9 * r);
        EXPECT_LE(max_abs_diff(found[0].normal, -(1.0 / dist) * outside), 1e-9);
        any_worst.add(found[0].distance, dist, r, found[0].normal, -(1.0 / dist) * outside);
        ++by_kind[static_cast<int>(found[0].kind)];
    }
    std::printf("outside box: face/edge/vertex contacts %d/%d/%d\n", by_kind[0], by_kind[1],
                by_kind[2]);
    EXPECT_GT(by_kind[1], 0);
    EXPECT_GT(by_kind[2], 0);
    edge_worst.print("convex edge");
    corner_worst.print("convex corner");
    any_worst.print("outside box");
}

// Inside the catalogue's tiled box (inward normals, 20 x 20 squares per face,
// scripts/make_meshes): a sphere gets one face contact per wall closer than
// its radius, at the analytic distance h - |c_k| with normal along the
// wall's outward axis, to 1e-9 relative; up to three in a corner. With
// max_out 2 in a corner, the two deepest are kept.
TEST(SphereMesh, InsideTiledBoxOneContactPerTouchedWall) {
    const TriangleMesh mesh = load_mesh(catalogue_mesh("tiled_box.stl"));
    ASSERT_FALSE(mesh.report().normals_outward);
    const double h = mesh.report().bounds_hi.x;  // 0.05 as read from the file (float)
    const TriangleGrid grid(mesh);
    TestRng rng{3};
    const double r = 0.008;
    WorstError worst;
    int by_count[4] = {0, 0, 0, 0};
    for (int k = 0; k < 3000; ++k) {
        const Vec3 c{rng.uniform(-h + 0.01 * r, h - 0.01 * r),
                     rng.uniform(-h + 0.01 * r, h - 0.01 * r),
                     rng.uniform(-h + 0.01 * r, h - 0.01 * r)};
        int expected = 0;
        for (int a = 0; a < 3; ++a) expected += h - std::fabs(c[a]) < r;
        const auto found = contacts_of(mesh, grid, c, r);
        ASSERT_EQ(static_cast<int>(found.size()), expected) << c.x << " " << c.y << " " << c.z;
        for (const MeshContact& m : found) {
            EXPECT_EQ(m.kind, FeatureKind::Face);
            EXPECT_FALSE(m.from_back_side);
            int axis = 0;
            for (int a = 1; a < 3; ++a)
                if (std::fabs(m.normal[a]) > std::fabs(m.normal[axis])) axis = a;
            EXPECT_NEAR(m.distance, h - std::fabs(c[axis]), 1e-9 * r);
            Vec3 n{};
            n[axis] = std::copysign(1.0, c[axis]);
            EXPECT_LE(max_abs_diff(m.normal, n), 1e-9);
            worst.add(m.distance, h - std::fabs(c[axis]), r, m.normal, n);
        }
        ++by_count[expected];
    }
    std::printf("inside box: spheres touching 0/1/2/3 walls %d/%d/%d/%d\n", by_count[0],
                by_count[1], by_count[2], by_count[3]);
    EXPECT_GT(by_count[3], 0);
    worst.print("inside box");

    const Vec3 c{h - 0.001, h - 0.002, h - 0.003};
    std::vector<std::uint32_t> candidates;
    grid.query(c - Vec3{r, r, r}, c + Vec3{r, r, r}, candidates);
    MeshContact two[2];
    ASSERT_EQ(sphere_mesh_contacts(mesh, candidates.data(), static_cast<int>(candidates.size()), c,
                                   r, two, 2),
              2);
    EXPECT_NEAR(std::min(two[0].distance, two[1].distance), 0.001, 1e-9);
    EXPECT_NEAR(std::max(two[0].distance, two[1].distance), 0.002, 1e-9);
}

// The open catalogue chute is two-sided: a sphere over its floor from the
// material side and from underneath gets one contact each, at the analytic
// distance to the inclined floor plane (normal (sin 30, 0, cos 30) through
// the origin), normals opposite, the second flagged from_back_side. The
// file's vertices are read as float32, so the floor is that plane to about
// 6e-8 x 0.4 m: tolerance 1e-7 m in distance, 1e-5 in the normal.
// Candidate order does not change the result (bitwise).
TEST(SphereMesh, OpenChuteIsTwoSidedAndOrderIndependent) {
    const TriangleMesh mesh = load_mesh(catalogue_mesh("chute.obj"));
    const TriangleGrid grid(mesh);
    const double ang = 30.0 * std::numbers::pi / 180.0;
    const Vec3 up{std::sin(ang), 0.0, std::cos(ang)}, down_slope{std::cos(ang), 0, -std::sin(ang)};
    TestRng rng{9};
    const double r = 0.004;
    for (int k = 0; k < 300; ++k) {
        const Vec3 on_floor =
            rng.uniform(0.02, 0.38) * down_slope + Vec3{0, rng.uniform(-0.04, 0.04), 0};
        for (const double side : {1.0, -1.0}) {
            const double d = rng.uniform(0.0, 0.99 * r);
            const Vec3 c = on_floor + side * d * up;
            std::vector<std::uint32_t> candidates;
            grid.query(c - Vec3{r, r, r}, c + Vec3{r, r, r}, candidates);
            MeshContact a[8], b[8];
            const int na = sphere_mesh_contacts(mesh, candidates.data(),
                                                static_cast<int>(candidates.size()), c, r, a, 8);
            ASSERT_EQ(na, 1);
            EXPECT_NEAR(a[0].distance, std::fabs(dot(c, up)), 1e-7);
            EXPECT_LE(max_abs_diff(a[0].normal, -side * up), 1e-5);
            EXPECT_EQ(a[0].from_back_side, side < 0);
            std::reverse(candidates.begin(), candidates.end());
            const int nb = sphere_mesh_contacts(mesh, candidates.data(),
                                                static_cast<int>(candidates.size()), c, r, b, 8);
            ASSERT_EQ(nb, na);
            for (int i = 0; i < na; ++i) {
                EXPECT_EQ(a[i].triangle, b[i].triangle);
                EXPECT_EQ(a[i].kind, b[i].kind);
                EXPECT_EQ(a[i].feature, b[i].feature);
                EXPECT_EQ(a[i].distance, b[i].distance);  // bitwise
                EXPECT_EQ(max_abs_diff(a[i].normal, b[i].normal), 0.0);
                EXPECT_EQ(max_abs_diff(a[i].point, b[i].point), 0.0);
            }
        }
    }
}

// On any mesh, the deepest contact is the globally closest surface point
// (brute force over every triangle, Ericson 2005 5.1.5), so no touching
// sphere is missed, to 1e-12 relative; on the convex lid (seen from outside)
// it is the only contact. Random spheres around the catalogue impeller
// (closed, blades and hub), chute (open, both sides) and lid.
TEST(SphereMesh, DeepestContactIsTheGlobalClosestPoint) {
    TestRng rng{21};
    for (const char* name : {"paddle_impeller.stl", "chute.obj", "lid_disc.stl"}) {
        const TriangleMesh mesh = load_mesh(catalogue_mesh(name));
        const TriangleGrid grid(mesh);
        const MeshReport& rep = mesh.report();
        const bool convex = std::string(name) == "lid_disc.stl";
        int touching = 0, most = 0;
        for (int k = 0; k < 3000; ++k) {
            const double r = rng.uniform(0.001, 0.01);
            Vec3 c;
            for (int a = 0; a < 3; ++a)
                c[a] = rng.uniform(rep.bounds_lo[a] - r, rep.bounds_hi[a] + r);
            double best2 = INFINITY;
            for (std::uint32_t t = 0; t < mesh.triangle_count(); ++t)
                best2 = std::min(best2, closest_feature(mesh, t, c).distance2);
            const double best = std::sqrt(best2);
            const auto found = contacts_of(mesh, grid, c, r);
            if (!(best < r)) {
                EXPECT_TRUE(found.empty());
                continue;
            }
            // The lid's inside is not "outside a convex body".
            if (convex && std::fabs(c.z) < 0.005 && std::hypot(c.x, c.y) < 0.049) continue;
            ++touching;
            ASSERT_FALSE(found.empty()) << name << " " << c.x << " " << c.y << " " << c.z;
            double deepest = INFINITY;
            for (const MeshContact& m : found) {
                deepest = std::min(deepest, m.distance);
                EXPECT_NEAR(norm(m.normal), 1.0, 1e-12);
                EXPECT_GE(m.distance, best * (1 - 1e-12));
            }
            EXPECT_NEAR(deepest, best, 1e-12 * r) << name;
            if (convex) {
                EXPECT_EQ(found.size(), 1u) << c.x << " " << c.y << " " << c.z;
            }
            most = std::max(most, static_cast<int>(found.size()));
        }
        std::printf("%s: %d touching spheres, at most %d contacts\n", name, touching, most);
        EXPECT_GT(touching, 100);
    }
}

// The meshes scripts/make_meshes writes: counts as the script prints them;
// the impeller and the lid closed with outward normals, their volumes the
// polygon-exact values (float32 STL: 1e-6 relative) and centroids on the
// axis; the tiled box closed with inward normals, volume 0.1^3; the chute
// open (120 rim edges), its 80 floor-wall edges concave from the material
// side and every other interior edge flat.
TEST(CatalogueMeshes, AreWhatTheyClaim) {
    const TriangleMesh impeller = load_mesh(catalogue_mesh("paddle_impeller.stl"));
    EXPECT_EQ(impeller.report().triangles, 3168u);
    EXPECT_TRUE(impeller.report().watertight);
    EXPECT_TRUE(impeller.report().normals_outward);
    EXPECT_NEAR(impeller.report().enclosed_volume, 2.427910535867e-04, 1e-6 * 2.43e-4);
    EXPECT_LE(norm(impeller.report().centroid), 1e-8);
    EXPECT_NEAR(impeller.report().bounds_hi.x, 0.085, 1e-8);

    const TriangleMesh lid = load_mesh(catalogue_mesh("lid_disc.stl"));
    EXPECT_EQ(lid.report().triangles, 4096u);
    EXPECT_TRUE(lid.report().watertight);
    EXPECT_TRUE(lid.report().normals_outward);
    const double t = 2 * std::numbers::pi / 128;
    const double lid_volume = 0.5 * 128 * 0.049 * 0.049 * std::sin(t) * 0.01;
    EXPECT_NEAR(lid.report().enclosed_volume, lid_volume, 1e-6 * lid_volume);
    EXPECT_LE(norm(lid.report().centroid), 1e-8);

    const TriangleMesh box = load_mesh(catalogue_mesh("tiled_box.stl"));
    EXPECT_EQ(box.report().triangles, 4800u);
    EXPECT_EQ(box.report().vertices, 2402u);
    EXPECT_TRUE(box.report().watertight);
    EXPECT_FALSE(box.report().normals_outward);
    EXPECT_NEAR(box.report().enclosed_volume, 1e-3, 1e-6 * 1e-3);

    const TriangleMesh chute = load_mesh(catalogue_mesh("chute.obj"));
    EXPECT_EQ(chute.report().triangles, 1600u);
    EXPECT_EQ(chute.report().open_edges, 120u);
    EXPECT_EQ(chute.report().non_manifold_edges, 0u);
    EXPECT_EQ(chute.report().misoriented_edges, 0u);
    EXPECT_FALSE(chute.report().has_mass_properties);
    int concave = 0, convex = 0, flat = 0;
    for (std::uint32_t e = 0; e < chute.edge_count(); ++e) {
        concave += chute.edge(e).shape == EdgeShape::Concave;
        convex += chute.edge(e).shape == EdgeShape::Convex;
        flat += chute.edge(e).shape == EdgeShape::Flat;
    }
    EXPECT_EQ(concave, 80);
    EXPECT_EQ(convex, 0);
    EXPECT_EQ(flat, static_cast<int>(chute.edge_count()) - 120 - 80);
}

// The direct rule as first written (geometry/sphere_mesh.cpp before its
// shortcuts): every candidate classified (Ericson 2005, 5.1.5), the
// triangles around an edge or vertex re-evaluated for each decision about
// it. The oracle of ShortcutsChangeNoBit; kept verbatim, so that test pins
// every output bit of the library to it.
namespace direct_rule {

Vec3 closest_on_segment(const Vec3& p0, const Vec3& p1, const Vec3& c) {
    const Vec3 d = p1 - p0;
    double s = dot(c - p0, d) / norm2(d);
    s = std::clamp(s, 0.0, 1.0);
    return p0 + s * d;
}

ClosestFeature edge_feature(const TriangleMesh& mesh, std::uint32_t t, int local_edge,
                            const Vec3& c) {
    const std::uint32_t e = mesh.triangle_edges(t)[local_edge];
    const MeshEdge& edge = mesh.edge(e);
    const Vec3 q = closest_on_segment(mesh.vertex(edge.vertex[0]), mesh.vertex(edge.vertex[1]), c);
    return {q, norm2(c - q), FeatureKind::Edge, e};
}

ClosestFeature vertex_feature(const TriangleMesh& mesh, std::uint32_t t, int corner,
                              const Vec3& c) {
    const std::uint32_t v = mesh.triangle(t)[corner];
    const Vec3& q = mesh.vertex(v);
    return {q, norm2(c - q), FeatureKind::Vertex, v};
}

ClosestFeature closest(const TriangleMesh& mesh, std::uint32_t t, const Vec3& p) {
    const auto& tri = mesh.triangle(t);
    const Vec3& a = mesh.vertex(tri[0]);
    const Vec3& b = mesh.vertex(tri[1]);
    const Vec3& c = mesh.vertex(tri[2]);
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0.0 && d2 <= 0.0) return vertex_feature(mesh, t, 0, p);
    const Vec3 bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0.0 && d4 <= d3) return vertex_feature(mesh, t, 1, p);
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return edge_feature(mesh, t, 0, p);
    const Vec3 cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0.0 && d5 <= d6) return vertex_feature(mesh, t, 2, p);
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return edge_feature(mesh, t, 2, p);
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) return edge_feature(mesh, t, 1, p);
    const Vec3& n = mesh.normal(t);
    const double h = dot(ap, n);
    return {p - h * n, h * h, FeatureKind::Face, t};
}

struct Evaluation {
    ClosestFeature feature;
    double distance;
    double plane_height;
};

Evaluation evaluate(const TriangleMesh& mesh, std::uint32_t t, const Vec3& c) {
    Evaluation ev;
    ev.feature = closest(mesh, t, c);
    const Vec3& a = mesh.vertex(mesh.triangle(t)[0]);
    ev.plane_height = dot(c - a, mesh.normal(t));
    ev.distance = ev.feature.kind == FeatureKind::Face ? std::fabs(ev.plane_height)
                                                       : std::sqrt(ev.feature.distance2);
    return ev;
}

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

bool keep_edge(const TriangleMesh& mesh, std::uint32_t t, std::uint32_t e, const Vec3& q,
               const Vec3& c, double radius, double slack) {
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
        const MeshEdge& edge = mesh.edge(e);
        if ((edge.vertex[0] == v || edge.vertex[1] == v) &&
            in_edge_region(mesh, e, ev.feature.point, c, slack))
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
        contact.normal = ev.plane_height >= 0.0 ? -n : n;
    } else if (ev.distance > 0.0) {
        contact.normal = (1.0 / ev.distance) * (ev.feature.point - c);
    } else {
        contact.normal = -n;
    }
    return contact;
}

bool output_order(const MeshContact& a, const MeshContact& b) {
    if (a.triangle != b.triangle) return a.triangle < b.triangle;
    if (a.kind != b.kind) return static_cast<int>(a.kind) < static_cast<int>(b.kind);
    return a.feature < b.feature;
}

bool deeper(const MeshContact& a, const MeshContact& b) {
    if (a.distance != b.distance) return a.distance < b.distance;
    return output_order(a, b);
}

std::vector<MeshContact> contacts(const TriangleMesh& mesh,
                                  const std::vector<std::uint32_t>& candidates, const Vec3& centre,
                                  double radius, int max_out) {
    const double slack = kRelativeSlack * radius;
    std::vector<MeshContact> found;
    for (const std::uint32_t t : candidates) {
        const Evaluation ev = evaluate(mesh, t, centre);
        if (!(ev.distance < radius)) continue;
        bool keep = true;
        if (ev.feature.kind == FeatureKind::Edge)
            keep = keep_edge(mesh, t, ev.feature.feature, ev.feature.point, centre, radius, slack);
        else if (ev.feature.kind == FeatureKind::Vertex)
            keep = keep_vertex(mesh, t, ev.feature.feature, centre, radius, slack);
        if (!keep) continue;
        const MeshContact contact = make_contact(mesh, t, ev, centre);
        if (found.size() < static_cast<std::size_t>(kMaxMeshContacts)) {
            found.push_back(contact);
        } else {
            auto shallowest = std::max_element(found.begin(), found.end(), deeper);
            if (deeper(contact, *shallowest)) *shallowest = contact;
        }
    }
    std::sort(found.begin(), found.end(), output_order);
    std::vector<MeshContact> kept;
    for (const MeshContact& c : found) {
        int same = -1;
        for (std::size_t j = 0; j < kept.size(); ++j)
            if (dot(c.normal, kept[j].normal) >= kSameDirectionCosine) {
                same = static_cast<int>(j);
                break;
            }
        if (same < 0) {
            kept.push_back(c);
            continue;
        }
        const MeshContact& other = kept[static_cast<std::size_t>(same)];
        const bool nearer = c.distance < other.distance - slack;
        const bool tie = std::fabs(c.distance - other.distance) <= slack;
        if (nearer || (tie && static_cast<int>(c.kind) < static_cast<int>(other.kind)))
            kept[static_cast<std::size_t>(same)] = c;
    }
    if (kept.size() > static_cast<std::size_t>(max_out)) {
        std::partial_sort(kept.begin(), kept.begin() + max_out, kept.end(), deeper);
        kept.resize(static_cast<std::size_t>(max_out));
    }
    std::sort(kept.begin(), kept.end(), output_order);
    return kept;
}

}  // namespace direct_rule

bool same_bits(const Vec3& a, const Vec3& b) {
    return std::memcmp(&a, &b, sizeof(Vec3)) == 0;
}
bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof(double)) == 0;
}

// The shortcuts of sphere_mesh_contacts (a candidate dropped when a bound on
// its distance from its plane exceeds the radius, or when its classification
// finds a vertex or an edge line beyond it; the evaluations of the closer
// triangles reused by the edge and vertex decisions; the merge skipped for
// one contact) change no bit: against the direct rule, the same contacts in
// the same order, every double bitwise equal. Spheres are placed near
// random triangles of the catalogue meshes, of a convex tiled box, of tiled
// squares, of a fan of
// slivers (width 1e-10 of their length, so that their stored normals carry
// ~1e-6 rad of round-off), and of the tiled box placed 1 km from the origin;
// a quarter at a distance within 1e-11 relative of the radius from their
// triangle's plane, a quarter as close to the radius from one of its
// corners or edges (inside and outside the margins); radii up to
// four times the tile size, so that more than 64 triangles are closer than
// the radius (the hit table refills); candidate lists shuffled; max_out 1,
// 2, 4 or 64. Also the face/edge/vertex mix, to show every path is taken.
TEST(SphereMesh, ShortcutsChangeNoBit) {
    TestRng rng{77};
    struct Case {
        std::string name;
        TriangleMesh mesh;
        double r_lo, r_hi;
    };
    std::vector<Case> cases;
    for (const char* name :
         {"paddle_impeller.stl", "chute.obj", "lid_disc.stl", "tiled_box.stl", "belt.obj"})
        cases.push_back({name, load_mesh(catalogue_mesh(name)), 0.001, 0.01});
    cases.push_back({"convex box", tiled_box(0.05, 4, true), 0.001, 0.01});
    cases.push_back({"tiled square", tiled_square(10, 1.0 / 64, false), 0.002, 0.06});
    cases.push_back({"union jack", tiled_square(10, 1.0 / 64, true), 0.002, 0.06});
    {
        // A fan of 200 slivers about a tilted axis.
        std::vector<Vec3> v{{0, 0, 0}};
        std::vector<std::array<std::uint32_t, 3>> t;
        const Mat3 tilt = rotation_about_axis(unit_or_zero(Vec3{1, 2, 3}), 0.7);
        for (int k = 0; k <= 200; ++k) {
            const double ang = 1e-10 * k, len = 0.1 * (1 + 0.3 * std::sin(k));
            v.push_back(tilt * Vec3{len * std::cos(ang), len * std::sin(ang), 1e-12 * (k % 3)});
            if (k > 0)
                t.push_back({0, static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(k + 1)});
        }
        cases.push_back({"slivers", TriangleMesh::from_triangles(v, t, 0.0), 0.001, 0.01});
    }
    {
        MeshPlacement far;
        far.translation = {1000.0, -2000.0, 500.0};
        cases.push_back({"far box", load_mesh(catalogue_mesh("tiled_box.stl"), far), 0.001, 0.01});
    }
    for (const Case& k : cases) {
        const TriangleMesh& mesh = k.mesh;
        const TriangleGrid grid(mesh);
        int by_kind[3] = {0, 0, 0}, spheres_touching = 0, most_found = 0;
        for (int q = 0; q < 2000; ++q) {
            const double r = std::exp(rng.uniform(std::log(k.r_lo), std::log(k.r_hi)));
            // A point of a random triangle, moved along its normal and a bit sideways.
            const auto t = static_cast<std::uint32_t>(rng.next() % mesh.triangle_count());
            const auto& tri = mesh.triangle(t);
            double u = rng.uniform(0, 1), w = rng.uniform(0, 1);
            if (u + w > 1) u = 1 - u, w = 1 - w;
            const Vec3& a = mesh.vertex(tri[0]);
            const Vec3 on = a + u * (mesh.vertex(tri[1]) - a) + w * (mesh.vertex(tri[2]) - a);
            const Vec3& n = mesh.normal(t);
            double height = rng.uniform(-1.5 * r, 1.5 * r);
            Vec3 c =
                on +
                Vec3{rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2)} * r;
            if (q % 4 == 0) {
                // At the radius from the plane, within 1e-11 relative.
                c = on;
                height = r * (1.0 + 1e-11 * rng.uniform(-1, 1)) * (q % 8 == 0 ? 1.0 : -1.0);
            }
            c = c + height * n;
            if (q % 4 == 2) {
                // At the radius from a corner or an edge point of t, within
                // 1e-11 relative, roughly along the surface normal there: the
                // vertex and edge cutoffs' margins.
                Vec3 out{}, from, along{};
                if (q % 8 == 2) {
                    const std::uint32_t v = tri[rng.next() % 3];
                    for (const std::uint32_t f : mesh.vertex_faces(v)) out += mesh.normal(f);
                    from = mesh.vertex(v);
                } else {
                    const std::uint32_t e = mesh.triangle_edges(t)[rng.next() % 3];
                    for (const std::uint32_t f : mesh.edge_faces(e)) out += mesh.normal(f);
                    const Vec3& p0 = mesh.vertex(mesh.edge(e).vertex[0]);
                    along = unit_or_zero(mesh.vertex(mesh.edge(e).vertex[1]) - p0);
                    from = p0 + rng.uniform(0.1, 0.9) * (mesh.vertex(mesh.edge(e).vertex[1]) - p0);
                }
                const Vec3 jitter{rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2),
                                  rng.uniform(-0.2, 0.2)};
                Vec3 dir = unit_or_zero(out) + jitter;
                dir = unit_or_zero(dir - dot(dir, along) * along);  // normal to an edge
                c = from + r * (1.0 + 1e-11 * rng.uniform(-1, 1)) * dir;
            }
            const double reach = r * rng.uniform(1.0, 1.5);
            std::vector<std::uint32_t> candidates;
            grid.query(c - Vec3{reach, reach, reach}, c + Vec3{reach, reach, reach}, candidates);
            for (std::size_t i = candidates.size(); i > 1; --i)  // Fisher-Yates, half the time
                if (q % 2 == 1) std::swap(candidates[i - 1], candidates[rng.next() % i]);
            const int max_out = std::array<int, 4>{1, 2, 4, 64}[rng.next() % 4];
            const std::vector<MeshContact> want =
                direct_rule::contacts(mesh, candidates, c, r, max_out);
            std::vector<MeshContact> got(static_cast<std::size_t>(max_out));
            const int n_got =
                sphere_mesh_contacts(mesh, candidates.data(), static_cast<int>(candidates.size()),
                                     c, r, got.data(), max_out);
            ASSERT_EQ(static_cast<std::size_t>(n_got), want.size()) << k.name << " sphere " << q;
            for (std::size_t i = 0; i < want.size(); ++i) {
                const MeshContact& g = got[i];
                const MeshContact& e = want[i];
                EXPECT_EQ(g.triangle, e.triangle) << k.name << " sphere " << q;
                EXPECT_EQ(g.kind, e.kind) << k.name << " sphere " << q;
                EXPECT_EQ(g.feature, e.feature) << k.name << " sphere " << q;
                EXPECT_EQ(g.from_back_side, e.from_back_side) << k.name << " sphere " << q;
                EXPECT_TRUE(same_bits(g.point, e.point)) << k.name << " sphere " << q;
                EXPECT_TRUE(same_bits(g.normal, e.normal)) << k.name << " sphere " << q;
                EXPECT_TRUE(same_bits(g.distance, e.distance)) << k.name << " sphere " << q;
            }
            spheres_touching += !want.empty();
            most_found = std::max(most_found, static_cast<int>(want.size()));
            for (const MeshContact& m : want) ++by_kind[static_cast<int>(m.kind)];
            // closest_feature itself is unchanged too.
            for (std::size_t i = 0; i < std::min<std::size_t>(candidates.size(), 4); ++i) {
                const ClosestFeature f = closest_feature(mesh, candidates[i], c);
                const ClosestFeature e = direct_rule::closest(mesh, candidates[i], c);
                EXPECT_TRUE(f.kind == e.kind && f.feature == e.feature &&
                            same_bits(f.point, e.point) && same_bits(f.distance2, e.distance2))
                    << k.name << " sphere " << q;
            }
        }
        std::printf(
            "%s: %d of 2000 spheres touching, at most %d contacts, face/edge/vertex %d/%d/%d\n",
            k.name.c_str(), spheres_touching, most_found, by_kind[0], by_kind[1], by_kind[2]);
        EXPECT_GT(spheres_touching, 400) << k.name;
    }
}

// The grid's de-duplication (a triangle is reported by the first of its
// cells in the query's range) on a flat tiling whose triangle boxes end
// exactly on cell boundaries, so every triangle sits in 2 x 2 cells, with
// query boxes that start, end or lie exactly on those boundaries: the
// candidates equal the brute-force box overlap, ascending, each once.
TEST(TriangleGridQuery, BoundaryAlignedTilingEqualsBruteForce) {
    const double s = 1.0 / 64;
    const TriangleMesh mesh = tiled_square(16, s, true);
    const TriangleGrid grid(mesh, s);
    EXPECT_EQ(grid.cell_size(), s);
    TestRng rng{13};
    std::vector<std::uint32_t> got, expected;
    for (int q = 0; q < 4000; ++q) {
        Vec3 lo, hi;
        for (int a = 0; a < 2; ++a) {
            const int i = static_cast<int>(rng.next() % 18) - 1;
            const int j = i + static_cast<int>(rng.next() % 4);
            lo[a] = q % 3 == 0 ? i * s : rng.uniform(i * s, (i + 1) * s);
            hi[a] = q % 3 == 1 ? (j + 1) * s : rng.uniform(std::max(lo[a], j * s), (j + 1) * s);
        }
        lo.z = q % 5 == 0 ? 0.0 : -rng.uniform(0, s);
        hi.z = q % 7 == 0 ? 0.0 : rng.uniform(0, s);
        got.clear();
        grid.query(lo, hi, got);
        expected.clear();
        for (std::uint32_t t = 0; t < mesh.triangle_count(); ++t) {
            const Vec3& a = grid.triangle_lo(t);
            const Vec3& b = grid.triangle_hi(t);
            if (a.x <= hi.x && lo.x <= b.x && a.y <= hi.y && lo.y <= b.y && a.z <= hi.z &&
                lo.z <= b.z)
                expected.push_back(t);
        }
        ASSERT_EQ(got, expected) << "query " << q;
    }
}

}  // namespace
}  // namespace grist::geometry

// Wear of mesh walls (engine/wear.hpp) against force-laws.md 6.3, 6.4 and
// the numbers of 8.13:
// - Archard worked check (6.4): W = 1e-12 1/Pa, F_n = 2 N, |v_t| = 0.5 m/s
//   for 10 s on one triangle of 1e-4 m^2 gives Q = 1.0e-11 m^3 and depth
//   1.0e-7 m; the accumulator itself, to round-off (1e-12 relative);
// - steady sliding with locked rotation at v_s under F_n = m g (gravity
//   tilted by mu so that friction is balanced): E_t = mu m g v_s T and
//   Ft_cum = N_steps mu m g (8.13), 1e-6 relative (the residue of the
//   damped settling); Archard Q = W m g v_s T the same, and the same worn
//   volume on a plane of 2 triangles and of 3200 (1e-9 relative);
// - relative wear of an elastic impact (6.3 worked check): R = 5 mm,
//   rho = 2500, v0 = 1 m/s, e = 1: E_n loading-only = m v0^2 / 2 =
//   6.544985e-4 J, all-steps twice that, sum of |F_n| dt = 2 m v0 =
//   2.617994e-3 N s, each within 0.5 % (8.13);
// - deformation: vertices move by the area-weighted mean depth of their
//   triangles along the vertex normal (exact for a uniform depth, D/k for a
//   vertex with k equal triangles one of which is worn), and a sphere then
//   rests on the worn floor exactly as on the unworn floor lowered by the
//   depth (1e-9 relative: round-off of the closest-point arithmetic);
// - worn regions: two separate patches found, ranked, with their areas and
//   centroids (exact);
// - outputs: the geometry frame of a wall with wear has the six wear cell
//   arrays (a wall without wear has none), wear_summary.csv and the
//   summary.json block list the ranked region;
// - determinism: wear arrays, deformed vertices and particle state bitwise
//   equal on 1 and 2 threads;
// - bad wear keys refused at their line with their key path.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <random>

#include "mesh_output.hpp"
#include "rng.hpp"
#include "scene_loader.hpp"
#include "test_support.hpp"

namespace grist {
namespace {

namespace fs = std::filesystem;

constexpr double kR = 0.005, kRho = 2500.0, kG = 9.81;
const Material kBeads{"beads", kRho, 1.0e8, 0.25};

using testing::tiled_square;

Wall worn_floor(double half, int n, const WearSettings& ws, const Vec3& origin = {}) {
    Wall w = Wall::triangle_mesh("floor", tiled_square(half, n), Mat3::identity(), origin);
    w.enable_wear(ws);
    return w;
}

System one_sphere(const InteractionDef& def, const Wall& wall, const Vec3& x0, const Vec3& v0,
                  double dt, const Vec3& gravity, bool lock_rotation) {
    System s = testing::make_system({kBeads, testing::rigid_material()}, def, dt, 0.2 * kR);
    s.gravity = gravity;
    s.walls.push_back(wall);
    s.walls.back().material = 1;
    s.add_sphere(x0, v0, {}, kR, 0);
    if (lock_rotation) s.particles.inv_inertia[0] = 0.0;
    s.initialize();
    return s;
}

double e_star_of(const InteractionDef& def) {
    return InteractionTable({kBeads, testing::rigid_material()},
                            std::vector<InteractionDef>(4, def))
        .get(0, 1)
        .e_star;
}

// force-laws.md 6.4 worked check, on the accumulator the engine calls.
TEST(Wear, ArchardWorkedCheckOnOneTriangle) {
    const double leg = std::sqrt(2e-4);  // right triangle of area 1e-4 m^2
    auto mesh =
        std::make_shared<const geometry::TriangleMesh>(geometry::TriangleMesh::from_triangles(
            {{0, 0, 0}, {leg, 0, 0}, {0, leg, 0}}, {{0, 1, 2}}, 0.0));
    ASSERT_NEAR(mesh->area(0), 1e-4, 1e-18);
    WearSettings ws;
    ws.archard_constant = 1e-12;
    MeshWear wear(ws, mesh);
    const double dt = 1e-3;
    const int steps = 10000;  // 10 s
    // A sphere above the face: normal centre -> surface is -z; the wall
    // pushes it up with 2 N; it slides at 0.5 m/s.
    for (int k = 0; k < steps; ++k)
        add_contact_wear(wear, 0, {0, 0, 2.0}, {0, 0, -1}, {0.5, 0, 0}, dt);
    std::printf("Archard: Q %.12e m^3 (1.0e-11), depth %.12e m (1.0e-7)\n", wear.worn_volume[0],
                wear.depth[0]);
    EXPECT_NEAR(wear.worn_volume[0], 1.0e-11, 1e-12 * 1.0e-11);
    EXPECT_NEAR(wear.depth[0], 1.0e-7, 1e-12 * 1.0e-7);
    EXPECT_NEAR(wear.cumulative_normal_force[0], 2.0 * steps, 1e-12 * 2.0 * steps);
    EXPECT_EQ(wear.tangential_energy[0], 0.0);  // no tangential force
    EXPECT_EQ(wear.normal_energy[0], 0.0);      // no normal velocity
}

struct SlidingResult {
    double normal_energy, tangential_energy, fn_cum, ft_cum, volume, depth_times_area;
    double elapsed;
    int steps;
    double vx;
};

// A sphere sliding along +x at v_s with locked rotation on a tiled floor,
// gravity (mu g, 0, -g) so that friction mu m g balances the pull: the
// speed stays v_s, F_n = m g. Accumulators measured over [settle, settle + T].
SlidingResult slide(int tiles, double v_s, double mu, double settle, double span, double dt) {
    InteractionDef def;
    def.restitution = 0.3;
    def.friction = mu;
    WearSettings ws;
    ws.archard_constant = 1e-12;
    const double m = testing::sphere_mass(kR, kRho);
    const double overlap =
        std::pow(3.0 * m * kG / (4.0 * e_star_of(def) * std::sqrt(kR)), 2.0 / 3.0);
    System s = one_sphere(def, worn_floor(0.1, tiles, ws), {-0.08, 0.0013, kR - overlap},
                          {v_s, 0, 0}, dt, {mu * kG, 0, -kG}, true);
    const int settle_steps = static_cast<int>(std::lround(settle / dt));
    const int steps = static_cast<int>(std::lround(span / dt));
    for (int k = 0; k < settle_steps; ++k) EXPECT_TRUE(s.step());
    const WearTotals a = wear_totals(*s.walls[0].wear);
    const double t0 = s.time;
    for (int k = 0; k < steps; ++k) EXPECT_TRUE(s.step());
    const MeshWear& w = *s.walls[0].wear;
    const WearTotals b = wear_totals(w);
    double depth_area = 0.0;
    for (std::uint32_t t = 0; t < w.depth.size(); ++t)
        depth_area += w.depth[t] * w.original->area(t);
    return {b.normal_energy - a.normal_energy,
            b.tangential_energy - a.tangential_energy,
            b.cumulative_normal_force - a.cumulative_normal_force,
            b.cumulative_tangential_force - a.cumulative_tangential_force,
            b.worn_volume - a.worn_volume,
            depth_area,
            s.time - t0,
            steps,
            s.particles.velocity[0].x};
}

// force-laws.md 8.13 steady sliding; 6.4 worn volume W F_n s, independent
// of the tiling.
TEST(Wear, SteadySlidingWithLockedRotationAndMeshIndependentVolume) {
    const double v_s = 0.4, mu = 0.5, dt = 2e-6, settle = 0.02, span = 0.08;
    const double m = testing::sphere_mass(kR, kRho);
    const SlidingResult coarse = slide(1, v_s, mu, settle, span, dt);
    const SlidingResult fine = slide(40, v_s, mu, settle, span, dt);
    const double e_t = mu * m * kG * v_s * coarse.elapsed;
    const double ft_cum = coarse.steps * mu * m * kG;
    const double q = 1e-12 * m * kG * v_s * coarse.elapsed;
    std::printf(
        "sliding: vx %.9f (%.3f); E_t %.9e (mu m g v T %.9e); Ft_cum %.9e (N mu m g %.9e); Fn_cum "
        "%.9e "
        "(%.9e)\n",
        coarse.vx, v_s, coarse.tangential_energy, e_t, coarse.ft_cum, ft_cum, coarse.fn_cum,
        coarse.steps * m * kG);
    std::printf("worn volume: coarse %.12e, fine %.12e, W m g v T %.12e; E_n %.3e J\n",
                coarse.volume, fine.volume, q, coarse.normal_energy);
    EXPECT_NEAR(coarse.vx, v_s, 1e-6 * v_s);
    EXPECT_NEAR(coarse.tangential_energy, e_t, 1e-6 * e_t);
    EXPECT_NEAR(coarse.ft_cum, ft_cum, 1e-6 * ft_cum);
    EXPECT_NEAR(coarse.fn_cum, coarse.steps * m * kG, 1e-6 * coarse.steps * m * kG);
    EXPECT_NEAR(coarse.volume, q, 1e-6 * q);
    EXPECT_NEAR(fine.volume, coarse.volume, 1e-9 * coarse.volume);
    EXPECT_NEAR(fine.tangential_energy, coarse.tangential_energy, 1e-9 * coarse.tangential_energy);
    // depth x area adds up to the volume (whole run, both tilings).
    for (const SlidingResult* r : {&coarse, &fine}) EXPECT_GT(r->depth_times_area, r->volume);
    EXPECT_NEAR(fine.depth_times_area, coarse.depth_times_area, 1e-9 * coarse.depth_times_area);
}

// force-laws.md 6.3 worked check: elastic impact on a rigid triangle mesh.
TEST(Wear, RelativeWearOfAnElasticImpact) {
    InteractionDef def;
    def.restitution = 1.0;
    def.friction = 0.0;
    const double m = testing::sphere_mass(kR, kRho);  // 1.308997e-3 kg
    ASSERT_NEAR(m, 1.308997e-3, 1e-9);
    double results[2][2] = {};
    for (int rule = 0; rule < 2; ++rule) {
        WearSettings ws;
        ws.normal_energy = rule == 0 ? NormalEnergyRule::LoadingOnly : NormalEnergyRule::AllSteps;
        const double dt = 2e-7;
        System s = one_sphere(def, worn_floor(0.05, 4, ws), {0.0013, 0.0021, kR + 1e-5},
                              {0, 0, -1.0}, dt, {}, false);
        double impulse = 0.0;
        for (int k = 0;
             k < 20000 && !(s.particles.velocity[0].z > 0 && s.active_wall_contacts() == 0); ++k) {
            const double before = wear_totals(*s.walls[0].wear).cumulative_normal_force;
            ASSERT_TRUE(s.step());
            impulse += (wear_totals(*s.walls[0].wear).cumulative_normal_force - before) * dt;
        }
        results[rule][0] = wear_totals(*s.walls[0].wear).normal_energy;
        results[rule][1] = impulse;
        std::printf("impact (%s): E_n %.7e J, sum |F_n| dt %.7e N s, rebound %.7f m/s\n",
                    rule == 0 ? "loading only" : "all steps", results[rule][0], impulse,
                    s.particles.velocity[0].z);
    }
    EXPECT_NEAR(results[0][0], 6.544985e-4, 5e-3 * 6.544985e-4);
    EXPECT_NEAR(results[1][0], 2.0 * 6.544985e-4, 5e-3 * 2.0 * 6.544985e-4);
    EXPECT_NEAR(results[0][1], 2.617994e-3, 5e-3 * 2.617994e-3);
    EXPECT_NEAR(results[1][1], results[0][1], 1e-12);  // the rule changes E_n only
}

// Deformation rule (wear.hpp) and contacts on the deformed mesh.
TEST(Wear, DeformationMovesVerticesByTheDepthAndContactsStillWork) {
    WearSettings ws;
    ws.archard_constant = 1e-12;
    ws.deform = true;
    // One worn triangle: corner vertex 0 has 2 equal triangles (D / 2),
    // vertex 1 has 3 (D / 3); vertices away from it do not move.
    {
        System s;
        s.walls.push_back(worn_floor(0.05, 4, ws));
        s.initialize();
        const double D = 1e-4;
        s.walls[0].wear->depth[0] = D;
        ASSERT_EQ(s.deform_worn_meshes(), 1);
        const geometry::TriangleMesh& mesh = *s.walls[0].mesh;
        EXPECT_NEAR(mesh.vertex(0).z, -D / 2.0, 1e-18);
        EXPECT_NEAR(mesh.vertex(1).z, -D / 3.0, 1e-18);
        EXPECT_EQ(mesh.vertex(3).z, 0.0);
        EXPECT_EQ(mesh.vertex(0).x, -0.05);
        EXPECT_NEAR(s.walls[0].wear->max_vertex_move, D / 2.0, 1e-18);
        // Scale exaggerates the move.
        s.walls[0].wear->settings.deform_scale = 10.0;
        s.deform_worn_meshes();
        EXPECT_NEAR(s.walls[0].mesh->vertex(0).z, -10.0 * D / 2.0, 1e-17);
    }
    // Uniform depth d: the worn floor is the floor lowered by d; a sphere
    // dropped on it moves as on an unworn floor placed d lower.
    const double d = 1e-3;
    InteractionDef def;
    def.restitution = 0.5;
    def.friction = 0.4;
    WearSettings off = ws;
    off.deform = false;
    System worn = one_sphere(def, worn_floor(0.05, 10, ws), {0.0031, 0.0017, kR + 2e-4},
                             {0.1, 0, -0.3}, 2e-6, {0, 0, -kG}, false);
    std::fill(worn.walls[0].wear->depth.begin(), worn.walls[0].wear->depth.end(), d);
    ASSERT_EQ(worn.deform_worn_meshes(), 1);
    for (const Vec3& v : worn.walls[0].mesh->vertices()) ASSERT_NEAR(v.z, -d, 1e-18);
    EXPECT_NEAR(worn.walls[0].mesh->report().bounds_lo.z, -d, 1e-18);
    System lowered =
        one_sphere(def, worn_floor(0.05, 10, off, {0, 0, -d}), {0.0031, 0.0017, kR + 2e-4},
                   {0.1, 0, -0.3}, 2e-6, {0, 0, -kG}, false);
    double worst = 0.0;
    for (int k = 0; k < 40000; ++k) {
        ASSERT_TRUE(worn.step());
        ASSERT_TRUE(lowered.step());
        worst =
            std::max(worst, norm(worn.particles.position[0] - lowered.particles.position[0]) / kR);
    }
    std::printf("deformed floor: final z %.9f (lowered floor %.9f), max gap %.3e R\n",
                worn.particles.position[0].z, lowered.particles.position[0].z, worst);
    EXPECT_LT(worst, 1e-9);
    EXPECT_LT(worn.particles.position[0].z,
              kR - d);  // resting in the worn floor, below the unworn top
    EXPECT_GT(worn.particles.position[0].z, kR - d - 0.01 * kR);
}

// During a run: each automatic deformation puts the vertices where the rule
// puts them for the depth worn up to that step (exact), at most once per
// deform_interval, and the sliding sphere stays in contact.
TEST(Wear, AutomaticDeformationFollowsTheWornDepth) {
    InteractionDef def;
    def.restitution = 0.3;
    def.friction = 0.5;
    WearSettings ws;
    ws.archard_constant = 1e-6;  // accelerated: micrometres in milliseconds
    ws.deform = true;
    ws.deform_interval = 1e-3;
    const double m = testing::sphere_mass(kR, kRho);
    const double overlap =
        std::pow(3.0 * m * kG / (4.0 * e_star_of(def) * std::sqrt(kR)), 2.0 / 3.0);
    System s = one_sphere(def, worn_floor(0.05, 20, ws), {-0.02, 0.0013, kR - overlap}, {0.4, 0, 0},
                          2e-6, {0.5 * kG, 0, -kG}, true);
    std::uint64_t seen = 0;
    double last_time = 0.0;
    for (int k = 0; k < 10000; ++k) {
        const MeshWear before = *s.walls[0].wear;  // the depth the next deformation uses
        ASSERT_TRUE(s.step());
        const MeshWear& w = *s.walls[0].wear;
        if (w.deformations == seen) continue;
        ++seen;
        EXPECT_GE(s.time - last_time, ws.deform_interval * (1.0 - 1e-6));
        last_time = s.time;
        const std::vector<Vec3> expected = move_worn_vertices(before);
        const std::vector<Vec3>& got = s.walls[0].mesh->vertices();
        ASSERT_EQ(expected.size(), got.size());
        for (std::size_t v = 0; v < got.size(); ++v)
            ASSERT_EQ(std::memcmp(&got[v], &expected[v], sizeof(Vec3)), 0);
        EXPECT_GT(s.active_wall_contacts(), 0u);
    }
    std::printf("automatic deformation: %llu deformations, max vertex move %.3e m, sphere z %.9f\n",
                static_cast<unsigned long long>(seen), s.walls[0].wear->max_vertex_move,
                s.particles.position[0].z);
    EXPECT_GE(seen, 15u);  // 0.02 s at one per 1e-3 s
    EXPECT_GT(s.walls[0].wear->max_vertex_move, 0.0);
}

// The closed-mesh properties follow the moved vertices.
TEST(Wear, MovedMeshRecomputesNormalsAndMassProperties) {
    // Unit cube, outward normals.
    const std::vector<Vec3> v{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                              {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    const std::vector<std::array<std::uint32_t, 3>> t{{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7},
                                                      {0, 1, 5}, {0, 5, 4}, {1, 2, 6}, {1, 6, 5},
                                                      {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
    const geometry::TriangleMesh cube = geometry::TriangleMesh::from_triangles(v, t, 0.0);
    ASSERT_TRUE(cube.report().has_mass_properties);
    std::vector<Vec3> moved = cube.vertices();
    for (Vec3& p : moved) p.z *= 2.0;  // a 1 x 1 x 2 box
    const geometry::TriangleMesh box = cube.with_vertices(moved);
    EXPECT_NEAR(box.report().enclosed_volume, 2.0, 1e-12);
    EXPECT_NEAR(box.report().centroid.z, 1.0, 1e-12);
    EXPECT_NEAR(box.report().area, 10.0, 1e-12);
    EXPECT_NEAR(box.area(4), 1.0, 1e-12);  // a side triangle doubled
    EXPECT_EQ(box.edge(0).shape, cube.edge(0).shape);
    std::vector<Vec3> flipped = cube.vertices();
    for (Vec3& p : flipped) p.z = -p.z;  // turns every side over
    EXPECT_THROW(cube.with_vertices(flipped), geometry::MeshError);
}

TEST(Wear, WornRegionsAreConnectedPatchesRankedByVolume) {
    WearSettings ws;
    ws.archard_constant = 1e-12;
    ws.region_fraction = 0.5;
    auto mesh = tiled_square(0.05, 4);  // squares of 25 mm, triangles of 3.125e-4 m^2
    MeshWear wear(ws, mesh);
    // Patch A: both triangles of square (0, 0), depth 2 and 1.5; patch B: the
    // two of square (3, 3), depth 1.2; a triangle of square (2, 0) at 0.4
    // (below half of the maximum).
    auto tri = [](int i, int j, int k) { return static_cast<std::uint32_t>(2 * (j * 4 + i) + k); };
    const double a = mesh->area(0);
    auto wear_triangle = [&](std::uint32_t t, double depth) {
        wear.depth[t] = depth;
        wear.worn_volume[t] = depth * a;
    };
    wear_triangle(tri(0, 0, 0), 2.0);
    wear_triangle(tri(0, 0, 1), 1.5);
    wear_triangle(tri(3, 3, 0), 1.2);
    wear_triangle(tri(3, 3, 1), 1.2);
    wear_triangle(tri(2, 0, 0), 0.4);
    const std::vector<WearRegion> r = worn_regions(wear, Mat3::identity(), Vec3{0, 0, 1});
    ASSERT_EQ(r.size(), 2u);
    EXPECT_EQ(r[0].triangles, 2u);
    EXPECT_NEAR(r[0].worn_volume, 3.5 * a, 1e-18);
    EXPECT_NEAR(r[0].area, 2 * a, 1e-18);
    EXPECT_EQ(r[0].max_depth, 2.0);
    EXPECT_NEAR(r[0].mean_depth, 1.75, 1e-15);
    EXPECT_NEAR(r[0].centroid.x, -0.0375, 1e-15);  // the centre of square (0, 0): area-weighted
    EXPECT_NEAR(r[0].centroid.y, -0.0375, 1e-15);
    EXPECT_NEAR(r[0].centroid.z, 1.0, 1e-15);  // the pose's origin
    EXPECT_NEAR(r[1].worn_volume, 2.4 * a, 1e-18);
    EXPECT_NEAR(r[1].centroid.x, 0.0375, 1e-15);  // the centre of square (3, 3)
    EXPECT_NEAR(r[1].centroid.y, 0.0375, 1e-15);
    wear.settings.region_count = 1;
    EXPECT_EQ(worn_regions(wear, Mat3::identity(), Vec3{}).size(), 1u);
}

// The geometry frame of a wall with wear carries the six wear fields; a wall
// without wear does not. wear_summary.csv and the summary.json block list
// the ranked regions (docs/outputs.md).
TEST(Wear, OutputsCarryTheWearFieldsAndTheRankedRegions) {
    WearSettings ws;
    ws.archard_constant = 1e-12;
    Wall worn = worn_floor(0.05, 4, ws);
    worn.name = "liner";
    worn.wear->depth[3] = 2e-6;
    worn.wear->worn_volume[3] = 2e-6 * worn.mesh->area(3);
    worn.wear->tangential_energy[3] = 0.25;
    const Wall plain =
        Wall::triangle_mesh("plain", tiled_square(0.05, 4), Mat3::identity(), Vec3{});
    const fs::path dir =
        fs::temp_directory_path() / ("grist_wear_out_" + std::to_string(std::random_device{}()));
    fs::create_directories(dir);
    auto read = [](const fs::path& p) {
        std::ifstream in(p);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    output::write_mesh_vtp(dir / "worn.vtp", worn, 0.5);
    output::write_mesh_vtp(dir / "plain.vtp", plain, 0.5);
    const std::string a = read(dir / "worn.vtp"), b = read(dir / "plain.vtp");
    for (const char* name : {"archard_depth", "worn_volume", "normal_energy", "tangential_energy",
                             "cumulative_normal_force", "cumulative_tangential_force"}) {
        const std::string key = std::string("Name=\"") + name + "\"";
        EXPECT_NE(a.find(key), std::string::npos) << name;
        EXPECT_EQ(b.find(key), std::string::npos) << name;
    }
    const auto summary = output::summarize_wear({worn, plain});
    ASSERT_EQ(summary.size(), 1u);
    output::write_wear_summary_csv(dir / "wear_summary.csv", summary);
    const std::string csv = read(dir / "wear_summary.csv");
    EXPECT_EQ(csv.substr(0, csv.find('\n')),
              "wall,rank,ranked_by,triangles,centroid_x,centroid_y,centroid_z,area,max_depth,mean_"
              "depth,worn_volume,"
              "normal_energy,tangential_energy");
    EXPECT_NE(csv.find("\nliner,1,archard_depth,1,"), std::string::npos) << csv;
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 2);
    const std::string json = output::wear_summary_json(summary).dump();
    EXPECT_NE(json.find("\"liner\""), std::string::npos);
    EXPECT_NE(json.find("\"max_depth\": 1.9999999999999999e-06"), std::string::npos) << json;
    EXPECT_NE(output::wear_summary_text(summary).find("liner: max depth 2e-06 m"),
              std::string::npos);
    std::error_code ec;
    fs::remove_all(dir, ec);
}

std::vector<double> wear_run(int threads) {
    omp_set_num_threads(threads);
    InteractionDef def;
    def.restitution = 0.4;
    def.friction = 0.5;
    System s = testing::make_system({kBeads, testing::rigid_material()}, def, 5e-6, 2e-4);
    s.gravity = {2.0, 0.5, -9.81};
    s.min_parallel_particles = 0;
    s.adaptive_threads = false;  // the team on every step
    s.neighbor.sort_every = 1;
    WearSettings ws;
    ws.archard_constant = 1e-9;
    ws.deform = true;
    ws.deform_interval = 2e-4;
    ws.deform_scale = 100.0;
    s.walls.push_back(worn_floor(0.03, 12, ws));
    s.walls.back().material = 1;
    Rng rng(5);
    for (int k = 0; k < 200; ++k)
        s.add_sphere(
            {rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), rng.uniform(0.0015, 0.012)},
            {rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-1, 0)}, {},
            rng.uniform(6e-4, 1e-3), 0);
    s.initialize();
    for (int k = 0; k < 800; ++k) EXPECT_TRUE(s.step());
    const MeshWear& w = *s.walls[0].wear;
    EXPECT_GT(w.deformations, 0u);
    std::vector<double> out;
    for (const std::vector<double>* a :
         {&w.normal_energy, &w.tangential_energy, &w.cumulative_normal_force,
          &w.cumulative_tangential_force, &w.worn_volume, &w.depth})
        out.insert(out.end(), a->begin(), a->end());
    for (const Vec3& v : s.walls[0].mesh->vertices()) out.insert(out.end(), {v.x, v.y, v.z});
    std::vector<std::size_t> by_id(s.particles.size());
    for (std::size_t p = 0; p < s.particles.size(); ++p) by_id[s.particles.id[p]] = p;
    for (std::size_t q : by_id)
        for (const Vec3* v : {&s.particles.position[q], &s.particles.velocity[q]})
            out.insert(out.end(), {v->x, v->y, v->z});
    return out;
}

TEST(Determinism, WearOneAndTwoThreadsBitwiseIdentical) {
    const std::vector<double> one = wear_run(1);
    const std::vector<double> two = wear_run(2);
    ASSERT_EQ(one.size(), two.size());
    EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(double)), 0);
    double total = 0.0;
    for (double x : one) total += std::fabs(x);
    EXPECT_TRUE(std::isfinite(total));
    omp_set_num_threads(omp_get_num_procs());
}

// ------------------------------------------------------------ scene keys

const std::string kWearScene = R"(grist: 1
domain: {min: [-1, -1, -1], max: [1, 1, 1]}
time: {duration: 1}
materials:
  - {name: sand, density: 2650, youngs_modulus: 1.0e7, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}
interactions:
  - materials: [sand, sand]
  - materials: [sand, steel]
walls:
  - name: liner
    type: mesh
    file: liner.stl
    material: steel
    wear:
      archard_constant: 1.0e-12
      normal_energy: all_steps
      deform: true
      deform_scale: 50
      deform_interval: 0.02
      rank_by: tangential_energy
      region_fraction: 0.25
      regions: 5
  - name: floor
    type: plane
    point: [0, 0, -0.5]
    normal: [0, 0, 1]
    material: steel
particles:
  - material: sand
    radius: 1.0e-3
    fill: {region: {type: box, min: [-0.5, -0.5, -0.5], max: [0.5, 0.5, 0.5]}, count: 10}
)";

class WearKeys : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() / ("grist_wear_" + std::to_string(std::random_device{}()));
        fs::create_directories(dir_);
        fs::copy_file(std::string(GRIST_SOURCE_DIR) + "/tests/data/meshes/open_box.stl",
                      dir_ / "liner.stl");
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }
    scene::Scene load(const std::string& text) {
        std::ofstream(dir_ / "scene.yaml") << text;
        return scene::load_scene((dir_ / "scene.yaml").string());
    }
    // The scene with `from` replaced by `to` must be refused with a
    // diagnostic at key_path, on the line of `at` (default: `to`), saying message.
    void expect_refused(const std::string& from, const std::string& to, const std::string& key_path,
                        const std::string& message, const std::string& at = {}) {
        std::string text = kWearScene;
        const auto pos = text.find(from);
        ASSERT_NE(pos, std::string::npos) << from;
        text.replace(pos, from.size(), to);
        try {
            load(text);
            ADD_FAILURE() << "accepted: " << to;
        } catch (const scene::SceneError& e) {
            bool found = false;
            const std::string mark = at.empty() ? to.substr(0, to.find('\n')) : at;
            const int line =
                1 + static_cast<int>(std::count(
                        text.begin(), text.begin() + static_cast<long>(text.find(mark)), '\n'));
            for (const scene::Diagnostic& d : e.diagnostics)
                if (d.where.key_path == key_path) {
                    found = true;
                    EXPECT_NE(d.message.find(message), std::string::npos) << d.message;
                    EXPECT_EQ(d.where.line, line) << d.message;
                }
            EXPECT_TRUE(found) << "no diagnostic at " << key_path << ":\n" << e.what();
        }
    }
    fs::path dir_;
};

TEST_F(WearKeys, FullBlockLoads) {
    const scene::Scene s = load(kWearScene);
    ASSERT_TRUE(s.walls[0].wear.has_value());
    const scene::WearDef& w = *s.walls[0].wear;
    EXPECT_EQ(w.archard_constant, 1.0e-12);
    EXPECT_EQ(w.normal_energy, scene::NormalEnergyDef::AllSteps);
    EXPECT_TRUE(w.deform);
    EXPECT_EQ(w.deform_scale, 50.0);
    EXPECT_EQ(w.deform_interval, 0.02);
    EXPECT_EQ(w.rank_by, scene::WearRankingDef::TangentialEnergy);
    EXPECT_EQ(w.region_fraction, 0.25);
    EXPECT_EQ(w.regions, 5);
    EXPECT_FALSE(s.walls[1].wear.has_value());
    // Defaults: loading only, no deformation, ranked by depth when W > 0.
    const std::string minimal = "    wear:\n      archard_constant: 1.0e-12\n";
    std::string text = kWearScene;
    const auto a = text.find("    wear:\n"), b = text.find("  - name: floor");
    text.replace(a, b - a, minimal);
    const scene::WearDef d = *load(text).walls[0].wear;
    EXPECT_EQ(d.normal_energy, scene::NormalEnergyDef::LoadingOnly);
    EXPECT_FALSE(d.deform);
    EXPECT_EQ(d.rank_by, scene::WearRankingDef::ArchardDepth);
}

TEST_F(WearKeys, BadValuesAreRefusedAtTheirLine) {
    expect_refused("archard_constant: 1.0e-12", "archard_constant: -1.0e-12",
                   "walls[0].wear.archard_constant", "must be >= 0");
    expect_refused("normal_energy: all_steps", "normal_energy: sometimes",
                   "walls[0].wear.normal_energy", "loading_only");
    expect_refused("deform_scale: 50", "deform_scale: 0", "walls[0].wear.deform_scale",
                   "must be > 0");
    expect_refused("deform_interval: 0.02", "deform_interval: -1", "walls[0].wear.deform_interval",
                   "must be > 0");
    expect_refused("region_fraction: 0.25", "region_fraction: 1.5", "walls[0].wear.region_fraction",
                   "outside (0, 1]");
    expect_refused("regions: 5", "regions: 0", "walls[0].wear.regions", "integer >= 1");
    expect_refused("rank_by: tangential_energy", "rank_by: depth", "walls[0].wear.rank_by",
                   "archard_depth");
    expect_refused("regions: 5", "regoins: 5", "walls[0].wear.regoins", "did you mean 'regions'?");
}

TEST_F(WearKeys, InconsistentChoicesAreRefused) {
    // Deformation needs a depth; so does ranking by depth.
    expect_refused("      archard_constant: 1.0e-12\n", "      archard_constant: 0\n",
                   "walls[0].wear.deform", "needs archard_constant > 0", "deform: true");
    expect_refused("      deform: true", "      deform: false", "walls[0].wear.deform_scale",
                   "only applies with deform: true", "deform_scale: 50");
    // Wear belongs to mesh walls.
    expect_refused("    normal: [0, 0, 1]\n",
                   "    normal: [0, 0, 1]\n    wear: {archard_constant: 1.0e-12}\n",
                   "walls[1].wear", "does not apply to a plane wall", "wear: {archard_constant");
    // A dynamic body keeps its mass properties: no deformation.
    expect_refused("    material: steel\n    wear:",
                   "    material: steel\n    body: {mass: 1}\n    wear:", "walls[0].wear",
                   "dynamic body", "    wear:");
}

}  // namespace
}  // namespace grist

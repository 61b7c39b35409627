// Triangle-mesh walls through the full time loop, against the analytic walls
// they must reproduce (design.md "Mesh contact without double counting";
// issue 3):
// - a sphere bouncing on a finely tiled plane, landing on a face, on a shared
//   edge and on a shared vertex, follows the analytic plane's trajectory to
//   1e-9 relative (same law, same overlap, same normal: only round-off in
//   the closest-point arithmetic differs);
// - a sphere sliding across many triangles decelerates and starts rolling
//   exactly as on the analytic plane (the tangential spring hands over from
//   triangle to triangle), 1e-9 relative, and at 5/7 of its initial speed
//   (rigid-body Coulomb friction, as force-laws.md 8.12 with a resting
//   plane), 0.5 %;
// - a sphere bouncing around inside a box made of triangles and inside the
//   analytic box gives the same rebound, 1e-9 relative;
// - the conveyor (moving plane, force-laws.md 6.10 / 8.12): a sphere set down
//   at rest on a belt moving at V ends at 2V/7 and spin 5V/(7R) after
//   t = 2V/(7 mu g), 1 %, on an analytic plane and on a tiled mesh alike;
// - the torque a rotating paddle reports equals the sum of (x_c - o) x F over
//   its contacts, to round-off (1e-12 relative).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <memory>

#include "test_support.hpp"

namespace grist {
namespace {

constexpr double kR = 0.005, kRho = 2500.0, kG = 9.81;
const Material kBeads{"beads", kRho, 1.0e8, 0.25};

using testing::tiled_square;

// The inside of the box [lo, hi] as triangles, each face tiled n x n,
// normals pointing into the box.
std::shared_ptr<const geometry::TriangleMesh> tiled_box(const Vec3& lo, const Vec3& hi, int n) {
    std::vector<Vec3> v;
    std::vector<std::array<std::uint32_t, 3>> t;
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
            const std::uint32_t base = static_cast<std::uint32_t>(v.size());
            for (int j = 0; j <= n; ++j)
                for (int i = 0; i <= n; ++i) {
                    Vec3 p{};
                    p[axis] = side ? hi[axis] : lo[axis];
                    p[a1] = lo[a1] + (hi[a1] - lo[a1]) * i / n;
                    p[a2] = lo[a2] + (hi[a2] - lo[a2]) * j / n;
                    v.push_back(p);
                }
            auto id = [&](int i, int j) {
                return base + static_cast<std::uint32_t>(j * (n + 1) + i);
            };
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    // (a1, a2, axis) is right-handed: counter-clockwise in
                    // (a1, a2) has normal +axis, which points inwards on the
                    // low side.
                    if (side == 0) {
                        t.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
                        t.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
                    } else {
                        t.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
                        t.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
                    }
                }
        }
    return std::make_shared<const geometry::TriangleMesh>(
        geometry::TriangleMesh::from_triangles(v, t, 1e-12));
}

System one_sphere(const InteractionDef& def, const Wall& wall, const Vec3& x0, const Vec3& v0,
                  double dt) {
    System s = testing::make_system({kBeads, testing::rigid_material()}, def, dt, 0.2 * kR);
    s.gravity = {0, 0, -kG};
    s.walls.push_back(wall);
    s.walls.back().material = 1;
    s.add_sphere(x0, v0, {}, kR, 0);
    s.initialize();
    return s;
}

Wall tiled_floor(double half, int n) {
    return Wall::triangle_mesh("floor", tiled_square(half, n), Mat3::identity(), Vec3{});
}

double relative_gap(const Vec3& a, const Vec3& b, double scale) {
    return norm(a - b) / scale;
}

// Same run on two walls: the largest relative difference of position and
// velocity over the run (scales: the radius and the largest speed).
double trajectory_gap(System& a, System& b, int steps, double speed_scale) {
    double worst = 0.0;
    for (int k = 0; k < steps; ++k) {
        EXPECT_TRUE(a.step());
        EXPECT_TRUE(b.step());
        worst = std::max(worst, relative_gap(a.particles.position[0], b.particles.position[0], kR));
        worst = std::max(
            worst, relative_gap(a.particles.velocity[0], b.particles.velocity[0], speed_scale));
        worst = std::max(worst, relative_gap(a.particles.angular_velocity[0],
                                             b.particles.angular_velocity[0], speed_scale / kR));
        if (std::getenv("GRIST_DEBUG_GAP") && worst > 1e-9) {
            std::printf("step %d gap %.3e x %.9f %.9f live %d xi_a %.3e xi_b %.3e rebuilds %llu\n",
                        k, worst, b.particles.position[0].x, b.particles.position[0].y,
                        b.mesh_contacts().size() ? b.mesh_contacts().live[0] : -1,
                        a.wall_contacts().xi.empty() ? 0.0 : norm(a.wall_contacts().xi[0]),
                        b.mesh_contacts().size() ? norm(b.mesh_contacts().xi[0]) : 0.0,
                        static_cast<unsigned long long>(b.rebuild_count()));
            return worst;
        }
    }
    return worst;
}

TEST(MeshWall, BounceOnTiledPlaneMatchesAnalyticPlaneOnFaceEdgeAndVertex) {
    InteractionDef def;
    def.restitution = 0.5;
    def.friction = 0.4;
    const double h = 0.1 / 20;  // tile size of tiled_square(0.05, 20)
    // Landing points: inside a face, on a shared (diagonal and axis) edge, on
    // a vertex shared by six triangles; an oblique velocity makes it slide.
    const Vec3 spots[] = {
        {0.3 * h, 0.1 * h, 0}, {0.5 * h, 0.5 * h, 0}, {h, 0.37 * h, 0}, {2 * h, 3 * h, 0}};
    for (const Vec3& spot : spots) {
        const Vec3 x0 = spot + Vec3{0, 0, 1.05 * kR};
        const Vec3 v0{0.2, 0.05, -0.5};
        System analytic = one_sphere(def, Wall::plane("floor", {0, 0, 0}, {0, 0, 1}), x0, v0, 2e-6);
        System mesh = one_sphere(def, tiled_floor(0.05, 20), x0, v0, 2e-6);
        const double gap = trajectory_gap(analytic, mesh, 3000, 0.5);
        std::printf("landing at (%g, %g): max relative gap %.3e, contacts %zu\n", spot.x / h,
                    spot.y / h, gap, mesh.active_wall_contacts());
        EXPECT_LT(gap, 1e-9);
        EXPECT_GT(mesh.particles.velocity[0].z, 0.0) << "the sphere rebounded";
    }
}

TEST(MeshWall, SlidingAcrossManyTrianglesRollsLikeOnThePlane) {
    InteractionDef def;
    def.restitution = 0.3;
    def.friction = 0.3;
    const double v0 = 1.0;
    // Start resting at the static overlap, centred off any edge.
    const Vec3 x0{-0.08, 0.0013, kR - 4.0e-6};
    System analytic =
        one_sphere(def, Wall::plane("floor", {0, 0, 0}, {0, 0, 1}), x0, {v0, 0, 0}, 5e-6);
    System mesh = one_sphere(def, tiled_floor(0.1, 80), x0, {v0, 0, 0}, 5e-6);
    // t_roll = 2 v0 / (7 mu g) = 0.097 s; run to 0.12 s (the sphere travels
    // about 0.095 m: 38 tiles of 2.5 mm, 76 triangles).
    const int steps = static_cast<int>(0.12 / 5e-6);
    const double gap = trajectory_gap(analytic, mesh, steps, v0);
    std::printf("sliding: max relative gap %.3e, final vx %.9f (5/7 = %.9f), rebuilds %llu\n", gap,
                mesh.particles.velocity[0].x, 5.0 / 7.0,
                static_cast<unsigned long long>(mesh.rebuild_count()));
    EXPECT_LT(gap, 1e-9);
    EXPECT_NEAR(mesh.particles.velocity[0].x, 5.0 / 7.0 * v0, 5e-3 * 5.0 / 7.0 * v0);
}

TEST(MeshWall, BounceInsideTiledBoxMatchesAnalyticBox) {
    InteractionDef def;
    def.restitution = 0.7;
    def.friction = 0.3;
    const Vec3 lo{0, 0, 0}, hi{0.04, 0.03, 0.05};
    const Vec3 x0{0.02, 0.011, 0.03};
    const Vec3 v0{0.9, -0.6, 0.4};  // hits several faces, edges regions and corners
    System analytic = one_sphere(def, Wall::box("box", lo, hi), x0, v0, 2e-6);
    System mesh =
        one_sphere(def, Wall::triangle_mesh("box", tiled_box(lo, hi, 8), Mat3::identity(), Vec3{}),
                   x0, v0, 2e-6);
    const double gap = trajectory_gap(analytic, mesh, 100000, 1.0);
    std::printf("box: max relative gap %.3e\n", gap);
    EXPECT_LT(gap, 1e-9);
}

// force-laws.md 8.12: V = 2 m/s, mu = 0.5, R = 5 mm.
void expect_conveyor_result(Wall belt) {
    InteractionDef def;
    def.restitution = 0.5;
    def.friction = 0.5;
    const double belt_speed = 2.0;
    const double e_star =
        InteractionTable({kBeads, testing::rigid_material()}, std::vector<InteractionDef>(4, def))
            .get(0, 1)
            .e_star;
    const double m = testing::sphere_mass(kR, kRho);
    const double overlap = std::pow(3.0 * m * kG / (4.0 * e_star * std::sqrt(kR)), 2.0 / 3.0);
    System s = one_sphere(def, belt, Vec3{-0.04, 0.0011, kR - overlap}, {}, 5e-6);
    s.walls[0].set_conveyor_velocity(Vec3{belt_speed, 0, 0});
    const double t_end = 2.0 * belt_speed / (7.0 * 0.5 * kG);  // 0.1164992 s
    double t_reach = -1.0;
    const double target = 2.0 * belt_speed / 7.0;
    while (s.time < 1.3 * t_end) {
        ASSERT_TRUE(s.step());
        if (t_reach < 0 && s.particles.velocity[0].x >= (1.0 - 1e-3) * target) t_reach = s.time;
    }
    std::printf("%s: v %.7f (2V/7 = %.7f), spin %.4f (5V/7R = %.4f), t %.6f (%.7f)\n",
                belt.name.c_str(), s.particles.velocity[0].x, target,
                -s.particles.angular_velocity[0].y, 5.0 * belt_speed / (7.0 * kR), t_reach, t_end);
    EXPECT_NEAR(s.particles.velocity[0].x, target, 0.01 * target);
    EXPECT_NEAR(-s.particles.angular_velocity[0].y, 5.0 * belt_speed / (7.0 * kR),
                0.01 * 5.0 * belt_speed / (7.0 * kR));
    EXPECT_NEAR(t_reach, t_end, 0.01 * t_end);
}

TEST(Conveyor, SphereAtRestOnAnalyticBeltEndsAtTwoSevenths) {
    expect_conveyor_result(Wall::plane("analytic belt", {0, 0, 0}, {0, 0, 1}));
}

TEST(Conveyor, SphereAtRestOnMeshBeltEndsAtTwoSevenths) {
    expect_conveyor_result(tiled_floor(0.1, 40));
}

TEST(MeshWall, PaddleTorqueIsTheSumOfLeverTimesForce) {
    InteractionDef def;
    def.restitution = 0.5;
    def.friction = 0.5;
    System s = testing::make_system({kBeads, testing::rigid_material()}, def, 2e-6, 0.2 * kR);
    s.gravity = {0, 0, -kG};
    // A square plate (the "paddle") turning about the x axis through its
    // centre, with a few spheres resting or falling onto it.
    Wall paddle =
        Wall::triangle_mesh("paddle", tiled_square(0.03, 6), Mat3::identity(), Vec3{0, 0, 0});
    paddle.material = 1;
    paddle.motion.angular_velocity = {0.5, 0, 0};
    s.walls.push_back(paddle);
    for (int k = 0; k < 5; ++k)
        s.add_sphere({-0.02 + 0.01 * k, 0.004 * k - 0.01, 0.999 * kR}, {}, {}, kR, 0);
    s.initialize();
    for (int k = 0; k < 2000; ++k) ASSERT_TRUE(s.step());
    const MeshContacts& M = s.mesh_contacts();
    Vec3 force{}, torque{};
    int contacts = 0;
    for (std::size_t g = 0; g < M.size(); ++g)
        for (int c = 0; c < M.live[g]; ++c) {
            const std::size_t slot = g * kMeshSlots + c;
            // The reaction on the paddle at the contact point, and the couple.
            force -= M.slot_force[slot];
            torque -= cross(M.slot_point[slot] - s.walls[0].origin, M.slot_force[slot]);
            // The particle's torque about its centre is the moment of the
            // contact force about the centre: r_ic x F.
            ++contacts;
        }
    ASSERT_GT(contacts, 0);
    std::printf("paddle: %d contacts, torque %.9e %.9e %.9e vs %.9e %.9e %.9e\n", contacts,
                s.walls[0].torque.x, s.walls[0].torque.y, s.walls[0].torque.z, torque.x, torque.y,
                torque.z);
    EXPECT_LT(norm(s.walls[0].force - force), 1e-12 * norm(force));
    EXPECT_LT(norm(s.walls[0].torque - torque), 1e-12 * norm(torque) + 1e-15);
}

}  // namespace
}  // namespace grist

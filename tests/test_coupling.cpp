// Coupling validation (equipment issue): the DEM and Bullet stepped together
// through coupling::Simulation, each scene built from YAML by
// scene::build_simulation exactly as `grist run` builds it (meshes in
// tests/data/coupling/). Each test names its source and tolerance:
// 1. momentum exchange: a cluster of spheres hitting a free dynamic mesh
//    body, gravity off, once the contact has ended: linear momentum of body
//    + particles conserved to 1e-6 relative (of what was exchanged), and
//    angular momentum too for a cube (isotropic inertia); for a plate it
//    holds to first order in the rigid step (Bullet's rotation update);
//    a small plate exposes a Bullet defect (disabled test, see there);
// 2. a dynamic lid on a vertical slider resting on a settled bed: the bed
//    carries the lid's weight, time-averaged wall force = m g within 1 %,
//    lid at rest;
// 3. a hinged flap swings as a compound pendulum, period 2 pi sqrt(I/(m g d))
//    within 0.5 %, with rigid_every 1 and 5;
// 4. a kinematic paddle (Bullet kinematic body): wall torque = sum of lever x
//    force (+ couple reactions) over the live mesh contacts to round-off,
//    and Bullet's kinematic state = the prescribed pose every step (1e-12);
// 5. dynamic bodies in a bed: bitwise identical on 1 and 2 threads.
// Run times on the shared 2-core machine: 0.2 to 1.7 s each, the lid 3 to 6 s.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "build_system.hpp"
#include "scene_loader.hpp"

namespace grist::scene {
namespace {

constexpr double kPi = std::numbers::pi;

const std::string kData = std::string(GRIST_SOURCE_DIR) + "/tests/data/coupling/";
const std::string kCatalogueMeshes = std::string(GRIST_SOURCE_DIR) + "/scenes/catalogue/meshes/";

// Replaces every occurrence of `key` in `text`.
std::string with(std::string text, const std::string& key, const std::string& value) {
    for (std::size_t at = text.find(key); at != std::string::npos;
         at = text.find(key, at + value.size()))
        text.replace(at, key.size(), value);
    return text;
}

// A scene text named as a file in tests/data/coupling/ (so its mesh paths
// resolve there), built into `sim` the way the grist command builds it.
BuiltScene build(const std::string& text, coupling::Simulation& sim, const std::string& name) {
    const Scene scene = parse_scene(text, kData + name);
    return build_simulation(scene, sim);
}

std::size_t wall_index(const System& s, const std::string& name) {
    for (std::size_t k = 0; k < s.walls.size(); ++k)
        if (s.walls[k].name == name) return k;
    ADD_FAILURE() << "no wall named " << name;
    return 0;
}

const coupling::BodyLink& link_of(const coupling::Simulation& sim, const std::string& name) {
    const std::size_t wall = wall_index(sim.dem, name);
    for (const coupling::BodyLink& l : sim.links)
        if (l.wall == wall) return l;
    throw std::runtime_error("wall " + name + " has no body");
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Vec3 particle_momentum(const System& s) {
    Vec3 p{};
    for (std::size_t i = 0; i < s.particles.size(); ++i)
        p += s.particles.mass[i] * s.particles.velocity[i];
    return p;
}

// Sum of (x - o) x m v + I w over the spheres.
Vec3 particle_angular_momentum(const System& s, const Vec3& o) {
    const ParticleStore& P = s.particles;
    Vec3 l{};
    for (std::size_t i = 0; i < P.size(); ++i)
        l += cross(P.position[i] - o, P.mass[i] * P.velocity[i]) +
             (1.0 / P.inv_inertia[i]) * P.angular_velocity[i];
    return l;
}

// R I R^T w + m (x_com - o) x v of a dynamic body, from Bullet's state.
Vec3 body_angular_momentum(const coupling::Simulation& sim, coupling::BodyId id, const Vec3& o) {
    const coupling::BodySpec& spec = sim.rigid.spec(id);
    const coupling::BodyState st = sim.rigid.state(id);
    const Vec3 w_body = st.rotation.transpose_times(st.angular_velocity);
    const Vec3 l_body = spec.inertia * w_body;
    return st.rotation * l_body + cross(st.com_position - o, spec.mass * st.velocity);
}

// ---------------------------------------------------------------------------
// 1. Momentum exchange.
// Source: coupling/simulation.hpp (Bullet one step ahead: the body receives
// F(t_k) dt for every DEM time t_k, the impulse the particles receive) and
// rigid_world.hpp (the accumulated impulse applied as its time average).
// Twenty glass spheres fly at about 1 m/s into a free dynamic mesh body
// (density, no joint), gravity off, off-centre and obliquely, with friction
// and rolling friction so the body also turns. Once no contact has been
// active for 5 ms: body momentum gained = particle momentum lost, tolerance
// 1e-6 of the momentum exchanged (measured: ~1e-15). Angular momentum about
// a fixed point o (body R I R^T w + m (x_com - o) x v, spheres
// (x - o) x m v + I w), same tolerance:
// - a 2 cm cube (isotropic inertia), rigid_every 1: exact, because the wall
//   torque is about the body's position x_n at the DEM time, Bullet adds
//   m x_n x (v_{n+1} - v_n) = x_n x J and then moves x along v_{n+1},
//   which leaves m x x v unchanged; measured ~5e-15;
// - the same cube, rigid_every 5: the DEM sees the body extrapolated between
//   rigid steps (x_b + v_b (t_k - t_b)), while Bullet applies the sum of
//   the torques about x_b, so the balance is first order in the rigid step:
//   measured 1.9e-7, under the same 1e-6;
// - a 20 x 30 cm plate 5 mm thick (principal moments 5e-5..2e-4 kg m^2):
//   not achievable. Bullet turns the torque impulse into dw with the inverse
//   inertia at the start of its step and its gyroscopic correction is
//   linearised (symplectic Euler, rigid_world.hpp), so an anisotropic body
//   gains L = I w to first order in the rigid step h only: measured 5.1e-5
//   at rigid_every 1 (|w| h = 6.3e-5), 2.5e-4 at rigid_every 5 (ratio 5.0).
//   Checked: below 2 |w| h, and a ratio between 4 and 6. Its linear
//   momentum is exact (1e-15) like the cube's.
const char* kClusterScene = R"(grist: 1
name: cluster on a free body
seed: 7
gravity: [0, 0, 0]
domain: {min: [-0.3, -0.3, -0.3], max: [0.3, 0.3, 0.3]}
time: {duration: 0.2, characteristic_velocity: 1.5}
materials:
  - {name: glass, density: 2500, youngs_modulus: 1.0e7, poisson_ratio: 0.25}
  - {name: plastic, density: 1000, youngs_modulus: 1.0e8, poisson_ratio: 0.3}
interactions:
  - {materials: [glass, glass], restitution: 0.5, friction: 0.4}
  - {materials: [glass, plastic], restitution: 0.6, friction: 0.5, rolling_friction: 0.02}
walls:
  - name: body
    type: mesh
    MESH
    material: plastic
    body: {density: DENSITY, gravity: false, rigid_every: EVERY}
particles:
  - name: cluster
    material: glass
    radius: RADIUS
    velocity: [0.3, 0.1, -1.0]
    fill:
      region: {type: box, REGION}
      count: 20
)";

struct ClusterCase {
    const char* what;
    const char* mesh;     // the mesh keys of the body's wall
    const char* density;  // kg/m^3
    const char* radius;   // m
    const char* region;   // fill box above the body, off its centre
};

// A 2 cm cube centred at the origin.
const ClusterCase kCube{"2 cm cube", "file: cube.obj\n    scale: 0.02", "100", "1.0e-3",
                        "min: [-0.002, -0.007, 0.0115], max: [0.008, 0.004, 0.02]"};
// flap.obj laid flat: x in [-0.1, 0.1], y in [-0.15, 0.15], z in [-2.5, 2.5] mm.
const ClusterCase kLargePlate{"20 x 30 cm plate",
                              "file: flap.obj\n    rotate: {axis: [1, 0, 0], angle: "
                              "1.5707963267948966}\n    translate: [0, -0.15, 0]",
                              "50", "3.0e-3", "min: [0.02, -0.06, 0.006], max: [0.07, 0.02, 0.03]"};
// The same plate at 1/10 scale (principal moments 2e-8..7e-8 kg m^2).
const ClusterCase kSmallPlate{"2 x 3 cm plate",
                              "file: flap.obj\n    scale: 0.1\n    rotate: {axis: [1, 0, 0], "
                              "angle: 1.5707963267948966}\n    translate: [0.003, -0.015, 0]",
                              "2000", "1.0e-3",
                              "min: [-0.002, -0.007, 0.00135], max: [0.008, 0.004, 0.01]"};

struct ExchangeResult {
    double linear_error = 1.0;   // |P_body gained - P_particles lost| / |P lost|
    double angular_error = 1.0;  // the same for the angular momentum about o
    double spin = 0.0;           // |w| of the body at the end, rad/s
    double rigid_step = 0.0;     // s, rigid_every x dt
};

ExchangeResult run_momentum_exchange(const ClusterCase& c, int every) {
    const auto t0 = std::chrono::steady_clock::now();
    coupling::Simulation sim;
    std::string text = with(kClusterScene, "MESH", c.mesh);
    text =
        with(with(with(with(text, "DENSITY", c.density), "RADIUS", c.radius), "REGION", c.region),
             "EVERY", std::to_string(every));
    build(text, sim, "cluster.yaml");
    System& s = sim.dem;
    const coupling::BodyId body = link_of(sim, "body").body;
    const Vec3 o{0.03, -0.02, 0.05};  // fixed reference point for angular momentum
    ExchangeResult r;
    EXPECT_EQ(s.particles.size(), 20u);
    EXPECT_EQ(norm(sim.rigid.state(body).velocity), 0.0);
    const Vec3 p0 = particle_momentum(s), l0 = particle_angular_momentum(s, o);
    // Run until no sphere has touched the body (or another sphere) for 5 ms.
    const double quiet = 5e-3, limit = 0.2;
    std::uint64_t contact_steps = 0;
    double last_contact = -1.0;
    while (s.time < limit && (last_contact < 0.0 || s.time < last_contact + quiet)) {
        if (!sim.step()) {
            ADD_FAILURE() << "non-finite state";
            return r;
        }
        if (s.active_wall_contacts() > 0) ++contact_steps;
        if (s.active_wall_contacts() + s.active_pair_contacts() > 0) last_contact = s.time;
    }
    EXPECT_EQ(s.particles.size(), 20u) << "a particle left the domain";
    EXPECT_GT(contact_steps, 10u) << "the cluster missed the body";
    EXPECT_LT(s.time, limit) << "contact did not end";
    const double m = sim.rigid.spec(body).mass;
    const coupling::BodyState st = sim.rigid.state(body);
    const Vec3 lost = p0 - particle_momentum(s);
    const Vec3 gained = m * st.velocity;
    const Vec3 l_lost = l0 - particle_angular_momentum(s, o);
    const Vec3 l_gained = body_angular_momentum(sim, body, o);
    r.linear_error = norm(gained - lost) / norm(lost);
    r.angular_error = norm(l_gained - l_lost) / norm(l_lost);
    r.spin = norm(st.angular_velocity);
    r.rigid_step = every * s.dt;
    std::printf(
        "%s, rigid_every %d, dt %.3e s: %llu steps with body contact, last contact at %.4f s; body "
        "m %.4e kg, "
        "v %.6e %.6e %.6e m/s, spin %.4e rad/s\n"
        "  momentum lost by the particles %.9e %.9e %.9e, gained by the body %.9e %.9e %.9e: "
        "relative error "
        "%.3e\n"
        "  angular momentum about o lost %.9e %.9e %.9e, gained %.9e %.9e %.9e: relative error "
        "%.3e (%.2f s)\n",
        c.what, every, s.dt, static_cast<unsigned long long>(contact_steps), last_contact, m,
        st.velocity.x, st.velocity.y, st.velocity.z, r.spin, lost.x, lost.y, lost.z, gained.x,
        gained.y, gained.z, r.linear_error, l_lost.x, l_lost.y, l_lost.z, l_gained.x, l_gained.y,
        l_gained.z, r.angular_error, seconds_since(t0));
    EXPECT_GT(r.spin, 0.0) << "the impact should turn the body";
    return r;
}

TEST(Coupling, ClusterOnFreeCubeExchangesMomentumExactly) {
    const ExchangeResult r = run_momentum_exchange(kCube, 1);
    EXPECT_LT(r.linear_error, 1e-6);
    EXPECT_LT(r.angular_error, 1e-6);
}

TEST(Coupling, ClusterOnFreeCubeExchangesMomentumEveryFifthStep) {
    const ExchangeResult r = run_momentum_exchange(kCube, 5);
    EXPECT_LT(r.linear_error, 1e-6);
    EXPECT_LT(r.angular_error, 1e-6);
}

TEST(Coupling, ClusterOnFreePlateExchangesMomentumAndAngularMomentumToFirstOrder) {
    const ExchangeResult one = run_momentum_exchange(kLargePlate, 1);
    const ExchangeResult five = run_momentum_exchange(kLargePlate, 5);
    EXPECT_LT(one.linear_error, 1e-6);
    EXPECT_LT(five.linear_error, 1e-6);
    // Bullet's rotation update is first order: error ~ |w| h.
    EXPECT_LT(one.angular_error, 2.0 * one.spin * one.rigid_step);
    EXPECT_LT(five.angular_error, 2.0 * five.spin * five.rigid_step);
    const double ratio = five.angular_error / one.angular_error;
    std::printf("angular error ratio, rigid_every 5 / 1: %.3f (first order: 5)\n", ratio);
    EXPECT_GT(ratio, 4.0);
    EXPECT_LT(ratio, 6.0);
}

// Bullet defect handled in coupling/rigid_world.cpp: the implicit
// gyroscopic step solves J dw = f with btMatrix3x3::solve33, which skips the
// division when |det J| <= DBL_EPSILON, an absolute threshold in kg^3 m^6.
// For a body whose principal moments multiply to less than 2.2e-16 (all
// below ~6e-6 kg m^2, such as this 2 x 3 cm plate) the gyroscopic term
// silently vanished: the free spin w stayed constant and the angular
// momentum drifted (4.3e-3 relative here). Such bodies now use Bullet's
// explicit gyroscopic torque: 1.5e-6 measured, first order in the step like
// the larger plate's, same bound.
TEST(Coupling, ClusterOnSmallFreePlateExchangesAngularMomentum) {
    const ExchangeResult r = run_momentum_exchange(kSmallPlate, 1);
    EXPECT_LT(r.linear_error, 1e-6);
    EXPECT_LT(r.angular_error, 2.0 * r.spin * r.rigid_step);
}

// ---------------------------------------------------------------------------
// 2. A lid resting on a bed.
// Source: statics of the lid on its frictionless vertical slider: once the
// bed has settled the only vertical loads on the lid are its weight and the
// particles' contact force, so their time average over a window T obeys
// F_avg - m g = m (v_end - v_start) / T. Tolerance (issue): F_avg = m g
// within 1 %, lid speed ~0 (below 1 mm/s). Also the pot (a capped cylinder
// holding the bed) carries bed + lid, (M + m) g within 1 %.
// The catalogue's lid_disc.stl (r 49 mm, 10 mm thick, steel density 7800:
// 0.59 kg) on a slider along z, in a pot of r 50 mm, on 300 glass spheres
// of r 4 mm (diameter 8 mm > the 1 mm gap, so none slips past the lid).
const char* kLidScene = R"(grist: 1
name: lid on a bed
seed: 5
gravity: [0, 0, -9.81]
domain: {min: [-0.06, -0.06, -0.01], max: [0.06, 0.06, 0.13]}
time: {duration: 1.0, characteristic_velocity: 1.0}
materials:
  - {name: glass, density: 2500, youngs_modulus: 5.0e6, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}
interactions:
  - {materials: [glass, glass], restitution: 0.3, friction: 0.5}
  - {materials: [glass, steel], restitution: 0.3, friction: 0.3}
walls:
  - name: pot
    type: cylinder
    material: steel
    center: [0, 0, 0.06]
    axis: [0, 0, 1]
    radius: 0.05
    length: 0.12
    caps: true
  - name: lid
    type: mesh
    file: LID
    material: steel
    translate: [0, 0, 0.09]
    body:
      density: 7800
      joint: {type: slider, axis: [0, 0, 1]}
particles:
  - name: bed
    material: glass
    radius: 4.0e-3
    fill:
      region: {type: cylinder, center: [0, 0, 0.04], axis: [0, 0, 1], radius: 0.045, length: 0.07}
      count: 300
)";

TEST(Coupling, LidOnSliderRestsOnTheBedWithItsWeight) {
    const auto t0 = std::chrono::steady_clock::now();
    coupling::Simulation sim;
    build(with(kLidScene, "LID", kCatalogueMeshes + "lid_disc.stl"), sim, "lid.yaml");
    System& s = sim.dem;
    const std::size_t lid_wall = wall_index(s, "lid"), pot_wall = wall_index(s, "pot");
    const coupling::BodyId lid = link_of(sim, "lid").body;
    const double m = sim.rigid.spec(lid).mass, g = 9.81;
    double bed_mass = 0.0;
    for (double mp : s.particles.mass) bed_mass += mp;
    ASSERT_EQ(s.particles.size(), 300u);
    // The lid drops 6 cm onto the falling bed, rebounds and rings on it
    // (period ~40 ms, amplitude halving every ~80 ms): settled by 0.8 s.
    const double settle = 0.8, window = 0.2;
    double lid_force = 0.0, pot_force = 0.0, v_start = 0.0, max_speed = 0.0;
    std::uint64_t n = 0;
    while (s.time < settle + window) {
        ASSERT_TRUE(sim.step());
        const coupling::BodyState st = sim.rigid.state(lid);
        if (s.time < settle) {
            v_start = st.velocity.z;  // Bullet's velocity after the impulses so far
            continue;
        }
        lid_force += s.walls[lid_wall].force.z;
        pot_force += s.walls[pot_wall].force.z;
        max_speed = std::max(max_speed, norm(st.velocity));
        ++n;
    }
    ASSERT_EQ(s.particles.size(), 300u);
    const double span = static_cast<double>(n) * s.dt;
    lid_force /= static_cast<double>(n);
    pot_force /= static_cast<double>(n);
    const coupling::BodyState end = sim.rigid.state(lid);
    // The momentum balance of the lid over the window, which the coupling
    // makes exact: sum F_k dt = m (v_end - v_start) + m g T.
    const double balance = lid_force - m * g - m * (end.velocity.z - v_start) / span;
    const double weight_error = std::fabs(lid_force - m * g) / (m * g);
    const double pot_error = std::fabs(-pot_force - (bed_mass + m) * g) / ((bed_mass + m) * g);
    std::printf(
        "lid m %.6f kg at z %.6f m, dt %.3e s, window %.3f s (%llu steps): bed force on the lid "
        "%.6f N, "
        "m g %.6f N, relative error %.3e; max lid speed %.3e m/s; momentum balance residual %.3e "
        "N; "
        "pot load %.6f N, (M + m) g %.6f N, relative error %.3e (%.2f s)\n",
        m, end.com_position.z, s.dt, span, static_cast<unsigned long long>(n), lid_force, m * g,
        weight_error, max_speed, balance, -pot_force, (bed_mass + m) * g, pot_error,
        seconds_since(t0));
    EXPECT_LT(weight_error, 0.01);
    EXPECT_LT(max_speed, 1e-3);
    EXPECT_LT(pot_error, 0.01);
    EXPECT_LT(std::fabs(balance), 1e-9 * m * g);
    EXPECT_LT(end.com_position.z, 0.04) << "the lid should rest on the bed";
}

// ---------------------------------------------------------------------------
// 3. A hinged flap.
// Source: compound pendulum, small-amplitude period T0 = 2 pi sqrt(I_p /
// (m g d)), I_p = m (h^2 + t^2) / 12 + m d^2 about the hinge, d = h / 2;
// the finite amplitude theta0 = 0.02 rad lengthens it by theta0^2 / 16 =
// 2.5e-5 (well inside the tolerance). Tolerance (issue): 0.5 %.
// tests/data/coupling/flap.obj: 0.2 m wide, h = 0.3 m tall, t = 5 mm thick,
// closed, density 2700 (m = 0.81 kg, mass and inertia from the mesh),
// hinged about x along its top edge, started at theta0 = 0.02 rad (the
// mesh is turned about the hinge line, where the joint coordinate is 0).
// Three spheres rest on a floor far from it (a scene needs particles), so
// the flap moves under gravity and its joint only, through the full
// Simulation (Bullet one step ahead, the wall posed from Bullet each step).
// The angle is read from the wall's pose as the DEM sees it.
const char* kFlapScene = R"(grist: 1
name: hinged flap
seed: 2
gravity: [0, 0, -9.81]
domain: {min: [-0.2, -0.1, -0.4], max: [0.35, 0.1, 0.05]}
time: {duration: 3.0, characteristic_velocity: 0.5}
materials:
  - {name: glass, density: 2500, youngs_modulus: 1.0e6, poisson_ratio: 0.25}
  - {name: steel, density: 2700, youngs_modulus: 7.0e10, poisson_ratio: 0.3}
interactions:
  - {materials: [glass, glass], restitution: 0.3}
  - {materials: [glass, steel], restitution: 0.3}
walls:
  - name: floor
    type: plane
    material: steel
    point: [0, 0, -0.38]
    normal: [0, 0, 1]
  - name: flap
    type: mesh
    file: flap.obj
    material: steel
    rotate: {axis: [1, 0, 0], angle: 0.02}
    body:
      density: 2700
      rigid_every: EVERY
      joint: {type: hinge, axis: [1, 0, 0], point: [0, 0, 0]}
particles:
  - name: bystanders
    material: glass
    radius: 3.0e-3
    fill:
      region: {type: box, min: [0.22, -0.05, -0.375], max: [0.32, 0.05, -0.36]}
      count: 3
)";

// Mean period from the upward zero crossings of a sampled signal.
double mean_period(const std::vector<double>& t, const std::vector<double>& y, int* crossings_out) {
    std::vector<double> crossings;
    for (std::size_t i = 1; i < y.size(); ++i)
        if (y[i - 1] < 0.0 && y[i] >= 0.0)
            crossings.push_back(t[i - 1] + (t[i] - t[i - 1]) * (-y[i - 1]) / (y[i] - y[i - 1]));
    *crossings_out = static_cast<int>(crossings.size());
    if (crossings.size() < 2) return 0.0;
    return (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
}

void check_flap_period(int every) {
    const auto t0 = std::chrono::steady_clock::now();
    coupling::Simulation sim;
    build(with(kFlapScene, "EVERY", std::to_string(every)), sim, "flap.yaml");
    System& s = sim.dem;
    const std::size_t flap = wall_index(s, "flap");
    const coupling::BodyId body = link_of(sim, "flap").body;
    const double h = 0.3, t = 0.005, d = 0.5 * h, g = 9.81, rho = 2700.0;
    const double m = rho * 0.2 * h * t;
    const double pivot_inertia = m * (h * h + t * t) / 12.0 + m * d * d;
    const double expected = 2.0 * kPi * std::sqrt(pivot_inertia / (m * g * d));
    // Mesh files are read in single precision (assimp, binary STL): 3e-8 here.
    EXPECT_NEAR(sim.rigid.spec(body).mass, m, 1e-6 * m);
    std::vector<double> times, angles;
    double theta_max = 0.0, flap_load = 0.0, hinge_drift = 0.0;
    while (s.time < 3.0) {
        ASSERT_TRUE(sim.step());
        const Wall& w = s.walls[flap];
        const double theta = std::atan2(w.origin.y, -w.origin.z);  // the hinge line is the x axis
        times.push_back(s.time);
        angles.push_back(theta);
        theta_max = std::max(theta_max, std::fabs(theta));
        flap_load = std::max(flap_load, norm(w.force));
        // The centre of mass stays at d from the hinge line, x = 0.
        hinge_drift = std::max(
            hinge_drift, std::fabs(std::hypot(w.origin.y, w.origin.z) - d) + std::fabs(w.origin.x));
    }
    int crossings = 0;
    const double period = mean_period(times, angles, &crossings);
    const double error = std::fabs(period - expected) / expected;
    const double theta0 = 0.02, finite = expected * (1.0 + theta0 * theta0 / 16.0);
    std::printf(
        "flap, rigid_every %d, dt %.3e s: period %.7f s over %d upward crossings, expected %.7f s, "
        "relative "
        "error %.3e (%.1e against the finite-amplitude period %.7f s); amplitude %.5f rad; hinge "
        "drift %.2e m; "
        "max load from particles %.1e N (%.2f s)\n",
        every, s.dt, period, crossings, expected, error, std::fabs(period - finite) / finite,
        finite, theta_max, hinge_drift, flap_load, seconds_since(t0));
    EXPECT_GE(crossings, 3);
    EXPECT_LT(error, 5e-3);
    EXPECT_LT(theta_max, 0.021);
    EXPECT_GT(theta_max, 0.019);
    EXPECT_EQ(flap_load, 0.0) << "no particle may touch the flap";
}

TEST(Coupling, HingedFlapSwingsAsACompoundPendulum) {
    check_flap_period(1);
}

TEST(Coupling, HingedFlapSwingsAsACompoundPendulumEveryFifthStep) {
    check_flap_period(5);
}

// ---------------------------------------------------------------------------
// 4. A kinematic paddle.
// Source: the wall load definition (engine/walls.hpp, System wall loads):
// torque about the wall origin = -sum over live mesh contacts of
// ((x_c - o) x F + C), F the force on the particle at the contact point x_c
// and C the couple on the particle beyond the lever of F (the rolling
// resistance), i.e. angular-momentum balance; tolerance: round-off, 1e-12
// of the sum of |(x_c - o) x F| + |C|. And the coupling contract for
// kinematic bodies (coupling/simulation.hpp): Bullet holds the wall's
// prescribed pose and velocities one DEM step ahead, and the pose the DEM
// uses at t is the one Bullet held for t; tolerance 1e-12 (m, rad/s, m/s,
// and rotation entries).
// tests/data/coupling/paddle.obj (60 x 4 x 10 mm blade) as a kinematic body
// turning about z with a motor spin-up (speed_table, a general profile)
// through a pot of twelve 2 mm glass beads with friction and rolling
// friction.
const char* kPaddleScene = R"(grist: 1
name: kinematic paddle
seed: 11
gravity: [0, 0, -9.81]
domain: {min: [-0.05, -0.05, -0.01], max: [0.05, 0.05, 0.05]}
time: {duration: 0.3, characteristic_velocity: 0.5}
materials:
  - {name: glass, density: 2500, youngs_modulus: 1.0e7, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}
interactions:
  - {materials: [glass, glass], restitution: 0.5, friction: 0.4, rolling_friction: 0.02}
  - {materials: [glass, steel], restitution: 0.5, friction: 0.3, rolling_friction: 0.02}
walls:
  - name: pot
    type: cylinder
    material: steel
    center: [0, 0, 0.02]
    axis: [0, 0, 1]
    radius: 0.04
    length: 0.04
    caps: true
  - name: paddle
    type: mesh
    file: paddle.obj
    material: steel
    translate: [0, 0, 0.0005]
    body: {kind: kinematic}
    motion:
      rotation:
        axis: [0, 0, 1]
        point: [0, 0, 0]
        speed_table: [[0, 0], [0.05, 6.0], [10, 6.0]]
particles:
  - name: beads
    material: glass
    radius: 2.0e-3
    fill:
      region: {type: cylinder, center: [0, 0, 0.006], axis: [0, 0, 1], radius: 0.036, length: 0.008}
      count: 12
)";

double max_abs_difference(const Mat3& a, const Mat3& b) {
    double d = 0.0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) d = std::max(d, std::fabs(a.m[i][j] - b.m[i][j]));
    return d;
}

double max_pose_difference(const coupling::BodyState& b, const Mat3& r, const Vec3& x,
                           const Vec3& v, const Vec3& w) {
    return std::max({max_abs_difference(b.rotation, r), norm(b.com_position - x),
                     norm(b.velocity - v), norm(b.angular_velocity - w)});
}

TEST(Coupling, KinematicPaddleTorqueIsTheSumOfLeverTimesForceAndBulletFollowsItsPose) {
    const auto t0 = std::chrono::steady_clock::now();
    coupling::Simulation sim;
    build(kPaddleScene, sim, "paddle.yaml");
    System& s = sim.dem;
    const std::size_t paddle = wall_index(s, "paddle");
    const coupling::BodyLink& link = link_of(sim, "paddle");
    ASSERT_EQ(link.kind, coupling::BodyKind::Kinematic);
    ASSERT_EQ(s.particles.size(), 12u);
    double torque_error = 0.0, force_error = 0.0, ahead_error = 0.0, now_error = 0.0,
           time_error = 0.0;
    double couple_share = 0.0;
    int contact_steps = 0, max_contacts = 0;
    Vec3 peak_torque{};
    while (s.time < 0.3) {
        const coupling::BodyState held =
            sim.rigid.state(link.body);  // Bullet's pose for the coming DEM time
        ASSERT_TRUE(sim.step());
        const Wall& w = s.walls[paddle];
        // The DEM's pose at t is the prescribed one and the one Bullet held.
        const Wall::Pose p = w.prescribed_pose(s.time);
        now_error = std::max({now_error, max_abs_difference(w.rotation, p.rotation),
                              norm(w.origin - p.origin), norm(w.velocity_now - p.velocity),
                              norm(w.angular_velocity_now - p.angular_velocity),
                              max_pose_difference(held, w.rotation, w.origin, w.velocity_now,
                                                  w.angular_velocity_now)});
        // Bullet now holds the pose at t + dt.
        const Wall::Pose next = w.prescribed_pose(s.time + s.dt);
        ahead_error = std::max(
            ahead_error, max_pose_difference(sim.rigid.state(link.body), next.rotation, next.origin,
                                             next.velocity, next.angular_velocity));
        time_error = std::max(time_error, std::fabs(sim.rigid.state_time() - (s.time + s.dt)));
        // The paddle's load from its live mesh contacts.
        const MeshContacts& M = s.mesh_contacts();
        Vec3 force{}, torque{};
        double scale = 0.0, couples = 0.0;
        int contacts = 0;
        for (std::size_t g = 0; g < M.size(); ++g) {
            if (M.wall[g] != paddle) continue;
            const Vec3& x = s.particles.position[M.particle[g]];
            for (int c = 0; c < M.live[g]; ++c) {
                const std::size_t slot = g * kMeshSlots + static_cast<std::size_t>(c);
                const Vec3& f = M.slot_force[slot];
                const Vec3 lever = cross(M.slot_point[slot] - w.origin, f);
                const Vec3 couple = M.slot_torque[slot] - cross(M.slot_point[slot] - x, f);
                force -= f;
                torque -= lever + couple;
                scale += norm(lever) + norm(couple);
                couples += norm(couple);
                ++contacts;
            }
        }
        if (contacts == 0) {
            EXPECT_EQ(norm(w.force) + norm(w.torque), 0.0);
            continue;
        }
        ++contact_steps;
        max_contacts = std::max(max_contacts, contacts);
        torque_error = std::max(torque_error, norm(w.torque - torque) / scale);
        force_error = std::max(force_error, norm(w.force - force) / norm(force));
        couple_share = std::max(couple_share, couples / scale);
        if (norm(w.torque) > norm(peak_torque)) peak_torque = w.torque;
    }
    std::printf(
        "paddle: %d steps with contacts (up to %d at once), peak torque %.4e %.4e %.4e N m; torque "
        "vs "
        "sum (x_c - o) x F + couples: %.3e relative, force %.3e; couples up to %.1f %% of the "
        "torque terms; "
        "Bullet pose vs prescribed at t + dt %.3e, DEM pose vs prescribed and vs Bullet's at t "
        "%.3e, "
        "state time %.1e s (%.2f s)\n",
        contact_steps, max_contacts, peak_torque.x, peak_torque.y, peak_torque.z, torque_error,
        force_error, 100.0 * couple_share, ahead_error, now_error, time_error, seconds_since(t0));
    EXPECT_GT(contact_steps, 1000);
    EXPECT_GT(std::fabs(peak_torque.z), 0.0);
    EXPECT_GT(couple_share, 0.0) << "rolling friction should put couples on the paddle";
    EXPECT_LT(torque_error, 1e-12);
    EXPECT_LT(force_error, 1e-12);
    EXPECT_LT(ahead_error, 1e-12);
    EXPECT_LT(now_error, 1e-12);
    EXPECT_LT(time_error, 1e-12);
}

// ---------------------------------------------------------------------------
// 5. Determinism.
// Source: docs/architecture.md (Determinism and threads: every particle
// receives its contact terms in a fixed order whatever the thread count;
// wall loads are summed serially) and the coupling's serial exchange.
// Tolerance: bitwise. A free dynamic cube (no joint, spinning) dropped into
// a bin of 400 polydisperse beads, with a dynamic lid on a slider-spring
// pressing on them too; run 0.06 s on 1 and on 2 OpenMP threads with
// System::min_parallel_particles = 0 (so the threads really share the
// work), then compare every particle (by stable id), both bodies and all
// wall loads bit for bit.
const char* kBinScene = R"(grist: 1
name: cube into a bin
seed: 9
gravity: [0, 0, -9.81]
domain: {min: [-0.04, -0.04, -0.01], max: [0.04, 0.04, 0.1]}
time: {duration: 0.06, characteristic_velocity: 1.0}
materials:
  - {name: glass, density: 2500, youngs_modulus: 1.0e7, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}
interactions:
  - {materials: [glass, glass], restitution: 0.4, friction: 0.5, rolling_friction: 0.01}
  - {materials: [glass, steel], restitution: 0.4, friction: 0.3}
walls:
  - name: bin
    type: box
    material: steel
    min: [-0.03, -0.03, 0]
    max: [0.03, 0.03, 0.09]
  - name: cube
    type: mesh
    file: cube.obj
    scale: 0.02
    material: steel
    translate: [0.004, -0.003, 0.062]
    body: {density: 1500, velocity: [0, 0, -0.8], angular_velocity: [6, -4, 2]}
  - name: lid
    type: mesh
    file: paddle.obj
    material: steel
    rotate: {axis: [0, 0, 1], angle: 0.7853981633974483}
    translate: [0, 0, 0.036]
    body:
      density: 3000
      rigid_every: 2
      joint: {type: slider, axis: [0, 0, 1], stiffness: 20, damping: 0.05, rest: -0.01}
particles:
  - name: bed
    material: glass
    radius: {distribution: uniform, min: 1.5e-3, max: 2.5e-3}
    fill:
      region: {type: box, min: [-0.028, -0.028, 0.002], max: [0.028, 0.028, 0.034]}
      count: 400
)";

// Steps in which the cube and the lid were touched by the beads.
struct BinRun {
    std::uint64_t steps = 0, cube_steps = 0, lid_steps = 0;
};

std::vector<double> bin_state(int threads, BinRun& run) {
    omp_set_num_threads(threads);
    coupling::Simulation sim;
    sim.dem.min_parallel_particles = 0;  // thread even this small bed
    sim.dem.adaptive_threads = false;    // the team on every step
    build(kBinScene, sim, "bin.yaml");
    System& s = sim.dem;
    s.neighbor.sort_every = 1;  // re-sort at every rebuild: particle order changes often
    const std::size_t cube = wall_index(s, "cube"), lid = wall_index(s, "lid");
    while (s.time < 0.06) {
        EXPECT_TRUE(sim.step());
        run.cube_steps += norm(s.walls[cube].force) > 0.0;
        run.lid_steps += norm(s.walls[lid].force) > 0.0;
    }
    run.steps = s.step_count;
    EXPECT_GT(s.rebuild_count(), 3u);
    std::vector<double> state;
    auto push = [&](const Vec3& v) { state.insert(state.end(), {v.x, v.y, v.z}); };
    std::vector<std::size_t> by_id(s.next_id(), s.particles.size());
    for (std::size_t p = 0; p < s.particles.size(); ++p) by_id[s.particles.id[p]] = p;
    for (std::size_t q : by_id) {
        if (q == s.particles.size()) {  // removed
            state.push_back(-1.0);
            continue;
        }
        push(s.particles.position[q]);
        push(s.particles.velocity[q]);
        push(s.particles.angular_velocity[q]);
    }
    for (const coupling::BodyLink& l : sim.links) {
        const coupling::BodyState b = sim.rigid.state(l.body);
        for (const auto& row : b.rotation.m)
            state.insert(state.end(), std::begin(row), std::end(row));
        push(b.com_position);
        push(b.velocity);
        push(b.angular_velocity);
    }
    for (const Wall& w : s.walls) {
        push(w.force);
        push(w.torque);
    }
    return state;
}

TEST(Coupling, DynamicBodiesInABedAreBitwiseIdenticalOnOneAndTwoThreads) {
    const auto t0 = std::chrono::steady_clock::now();
    BinRun run1, run2;
    const std::vector<double> one = bin_state(1, run1);
    const std::vector<double> two = bin_state(2, run2);
    omp_set_num_threads(omp_get_num_procs());
    std::size_t differing = 0;
    for (std::size_t k = 0; k < std::min(one.size(), two.size()); ++k)
        differing += std::memcmp(&one[k], &two[k], sizeof(double)) != 0;
    std::printf(
        "bin: %llu steps, the cube touched in %llu, the lid in %llu; %zu state values, %zu differ "
        "(%.2f s)\n",
        static_cast<unsigned long long>(run1.steps),
        static_cast<unsigned long long>(run1.cube_steps),
        static_cast<unsigned long long>(run1.lid_steps), one.size(), differing, seconds_since(t0));
    EXPECT_EQ(run1.steps, run2.steps);
    EXPECT_GT(run1.cube_steps, 500u);
    EXPECT_GT(run1.lid_steps, 500u);
    ASSERT_EQ(one.size(), two.size());
    EXPECT_EQ(differing, 0u);
    EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(double)), 0);
}

}  // namespace
}  // namespace grist::scene

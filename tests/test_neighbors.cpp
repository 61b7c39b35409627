// Neighbour search and contact history bookkeeping:
// - the Verlet candidate list equals a brute-force search on random
//   polydisperse sets (size ratio 10), exactly;
// - tangential history survives a forced rebuild with spatial re-sort,
//   bitwise, because it is keyed by stable ids;
// - the same run gives bitwise-identical positions and velocities on 1 and
//   2 OpenMP threads.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <map>
#include <set>

#include "rng.hpp"
#include "test_support.hpp"

namespace grist {
namespace {

const Material kBeads{"beads", 2500.0, 1.0e7, 0.3};

using IdPair = std::pair<ParticleId, ParticleId>;

System random_polydisperse(int n, std::uint64_t seed, double skin) {
    InteractionDef def;
    def.restitution = 0.4;
    def.friction = 0.5;
    def.rolling_friction = 0.02;
    System s = testing::make_system({kBeads, testing::rigid_material()}, def, 1e-6, skin);
    Rng rng(seed);
    for (int k = 0; k < n; ++k) {
        const double r = rng.uniform(1e-4, 1e-3);  // ratio 10
        s.add_sphere(Vec3{rng.uniform(0, 0.02), rng.uniform(0, 0.02), rng.uniform(0, 0.02)},
                     Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)},
                     Vec3{rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-50, 50)}, r, 0);
    }
    return s;
}

TEST(NeighbourList, EqualsBruteForceOnPolydisperseSets) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
        System s = random_polydisperse(1500, seed, 2e-4);
        s.initialize();
        std::set<IdPair> listed;
        const ParticleStore& P = s.particles;
        for (std::size_t k = 0; k < s.pairs().size(); ++k) {
            const ParticleId a = P.id[s.pairs().i[k]], b = P.id[s.pairs().j[k]];
            EXPECT_LT(a, b);
            EXPECT_TRUE(listed.insert({a, b}).second) << "pair listed twice";
        }
        std::set<IdPair> brute;
        for (std::size_t i = 0; i < P.size(); ++i)
            for (std::size_t j = i + 1; j < P.size(); ++j) {
                const double reach = P.radius[i] + P.radius[j] + s.neighbor.skin;
                if (norm2(P.position[i] - P.position[j]) < reach * reach)
                    brute.insert({std::min(P.id[i], P.id[j]), std::max(P.id[i], P.id[j])});
            }
        EXPECT_EQ(listed, brute) << "seed " << seed;
        EXPECT_GT(brute.size(), 100u);
    }
}

std::map<IdPair, Vec3> history_by_id(const System& s) {
    std::map<IdPair, Vec3> h;
    for (std::size_t k = 0; k < s.pairs().size(); ++k)
        if (norm2(s.pairs().xi[k]) > 0.0)
            h[{s.particles.id[s.pairs().i[k]], s.particles.id[s.pairs().j[k]]}] = s.pairs().xi[k];
    return h;
}

TEST(ContactHistory, SurvivesForcedRebuildAndResort) {
    System s = random_polydisperse(1500, 7, 2e-4);
    s.neighbor.sort_every = 0;  // only the forced re-sort below
    s.initialize();
    for (int k = 0; k < 20; ++k) ASSERT_TRUE(s.step());
    const std::map<IdPair, Vec3> before = history_by_id(s);
    ASSERT_GT(before.size(), 50u);
    const std::vector<ParticleId> order_before = s.particles.id;
    s.force_rebuild(true);
    EXPECT_NE(s.particles.id, order_before) << "re-sort did not reorder the particles";
    const std::map<IdPair, Vec3> after = history_by_id(s);
    ASSERT_EQ(after.size(), before.size());
    for (const auto& [key, xi] : before) {
        const auto it = after.find(key);
        ASSERT_NE(it, after.end());
        EXPECT_EQ(std::memcmp(&it->second, &xi, sizeof(Vec3)), 0);
    }
}

InteractionDef drum_def() {
    InteractionDef def;
    def.restitution = 0.3;
    def.friction = 0.5;
    def.rolling_friction = 0.05;
    return def;
}

std::vector<double> run_state(int threads, const InteractionDef& def = drum_def()) {
    omp_set_num_threads(threads);
    System s = testing::make_system({kBeads, testing::rigid_material()}, def, 2e-6, 2e-4);
    s.gravity = {0, 0, -9.81};
    s.neighbor.sort_every = 1;
    s.min_parallel_particles = 0;  // thread even this small system
    s.adaptive_threads = false;    // the team on every step
    s.walls.push_back(
        Wall::cylinder("drum", Vec3{0.01, 0.01, 0.01}, Vec3{0, 1, 0}, 0.011, 0.022, true));
    s.walls.back().material = 1;
    s.walls.back().motion.angular_velocity = {0, 20.0, 0};
    s.walls.back().motion.rotation_point = {0.01, 0.01, 0.01};
    Rng rng(11);
    for (int k = 0; k < 1200; ++k) {
        const double r = rng.uniform(2e-4, 6e-4);
        s.add_sphere(
            Vec3{rng.uniform(0.003, 0.017), rng.uniform(0.003, 0.017), rng.uniform(0.003, 0.017)},
            Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)}, Vec3{}, r, 0);
    }
    s.initialize();
    for (int k = 0; k < 400; ++k) EXPECT_TRUE(s.step());
    EXPECT_GT(s.rebuild_count(), 3u);
    std::vector<double> state;
    std::vector<std::size_t> by_id(s.particles.size());
    for (std::size_t p = 0; p < s.particles.size(); ++p) by_id[s.particles.id[p]] = p;
    for (std::size_t q : by_id)
        for (const Vec3* v :
             {&s.particles.position[q], &s.particles.velocity[q], &s.particles.angular_velocity[q]})
            state.insert(state.end(), {v->x, v->y, v->z});
    for (double c :
         {s.walls[0].force.x, s.walls[0].force.z, s.walls[0].torque.y, s.kinetic_energy()})
        state.push_back(c);
    return state;
}

TEST(Determinism, OneAndTwoThreadsBitwiseIdentical) {
    const std::vector<double> one = run_state(1);
    const std::vector<double> two = run_state(2);
    ASSERT_EQ(one.size(), two.size());
    EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(double)), 0);
    omp_set_num_threads(omp_get_num_procs());
}

// The laws with extra per-contact state (force-laws.md section 5): the
// hysteretic spring's residual overlap with CDT, and EPSD's rolling spring.
TEST(Determinism, StatefulLawsOneAndTwoThreadsBitwiseIdentical) {
    InteractionDef hysteretic = drum_def();
    hysteretic.normal = NormalLaw::HystereticSpring;
    hysteretic.yield_strength = 2.0e5;
    InteractionDef epsd = drum_def();
    epsd.rolling = RollingLaw::Epsd;
    for (const InteractionDef& def : {hysteretic, epsd}) {
        const std::vector<double> one = run_state(1, def);
        const std::vector<double> two = run_state(2, def);
        ASSERT_EQ(one.size(), two.size());
        EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(double)), 0);
    }
    omp_set_num_threads(omp_get_num_procs());
}

// Rocky's static/dynamic tangential law (sliding flag in the contact state,
// force-laws.md 6.14), and the laws acting beyond contact (longer pair
// lists, negative overlaps): JKR (6.7) and Rocky linear adhesion (6.13).
TEST(Determinism, RockyTangentialJkrAndAdhesionOneAndTwoThreadsBitwiseIdentical) {
    InteractionDef rocky = drum_def();
    rocky.normal = NormalLaw::RockyHysteresis;
    rocky.tangential = TangentialLaw::RockySliding;
    rocky.dynamic_friction = 0.3;
    InteractionDef jkr = drum_def();
    jkr.normal = NormalLaw::Jkr;
    jkr.surface_energy = 0.05;
    InteractionDef adhesion = rocky;
    adhesion.rolling_friction = 0.0;
    adhesion.adhesion = RockyAdhesion::Linear;
    adhesion.adhesion_distance = 2e-6;
    adhesion.adhesion_stiffness_ratio = 0.1;
    for (const InteractionDef& def : {rocky, jkr, adhesion}) {
        const std::vector<double> one = run_state(1, def);
        const std::vector<double> two = run_state(2, def);
        ASSERT_EQ(one.size(), two.size());
        EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(double)), 0);
    }
    omp_set_num_threads(omp_get_num_procs());
}

}  // namespace
}  // namespace grist

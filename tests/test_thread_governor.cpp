// The thread governor (System::adaptive_threads, TeamGovernor in
// engine/system.hpp): it must pick the faster of the thread team and one
// thread from the steps' own timings, keep its probing cheap once the
// choice is confirmed, and never change a result. The timings here are
// synthetic (no clock, no load), so the expected choices and fractions are
// exact consequences of the governor's rule (kSample, kFirstPeriod,
// kMaxPeriod, kMargin).
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <random>

#include "system.hpp"
#include "test_support.hpp"

namespace grist {
namespace {

// Runs `steps` steps through the governor with a fixed time per step for
// the team and for one thread; returns the share of team steps.
double governed_team_share(double team_seconds, double serial_seconds, int steps) {
    TeamGovernor g;
    for (int k = 0; k < steps; ++k) g.record(g.use_team() ? team_seconds : serial_seconds);
    return g.team_fraction();
}

// A busy machine: the descheduled thread makes the team twice as slow as
// one thread (the 31.1 s against 16.2 s). The governor leaves the
// team at its first probe (step 32) and afterwards tries it for kSample
// steps per period, the period doubling to kMaxPeriod: over 10^5 steps the
// team runs 32 + 16 x (probes) steps, under 0.5 %, so the run takes at most
// 1.005 times the one-thread time.
TEST(ThreadGovernor, LeavesASlowTeamAndProbesItRarely) {
    const int steps = 100000;
    const double share = governed_team_share(2.0, 1.0, steps);
    EXPECT_LT(share, 0.005);
    EXPECT_GT(share, 0.0);  // it keeps probing
    const double time = share * steps * 2.0 + (1.0 - share) * steps * 1.0;
    EXPECT_LT(time / steps, 1.005);  // against 1.0 for one thread: >= 0.99x its speed
}

// A quiet machine: the team is 1.8 times faster. The governor keeps it and
// spends kSample one-thread steps per probe: under 0.5 % of 10^5 steps.
TEST(ThreadGovernor, KeepsAFasterTeam) {
    const double share = governed_team_share(1.0 / 1.8, 1.0, 100000);
    EXPECT_GT(share, 0.995);
    EXPECT_LT(share, 1.0);
}

// A machine that becomes busy, then quiet again: the choice follows, each
// change noticed within one probe period after the last confirmation.
TEST(ThreadGovernor, FollowsTheLoadBothWays) {
    TeamGovernor g;
    auto run = [&](int steps, double team, double serial) {
        int team_steps = 0;
        for (int k = 0; k < steps; ++k) {
            team_steps += g.use_team();
            g.record(g.use_team() ? team : serial);
        }
        return team_steps;
    };
    EXPECT_GT(run(50000, 0.5, 1.0), 49000);  // quiet: the team
    EXPECT_TRUE(g.use_team());
    // Busy: within kMaxPeriod + 2 kSample steps the team is left.
    run(TeamGovernor::kMaxPeriod + 2 * TeamGovernor::kSample, 2.0, 1.0);
    EXPECT_FALSE(g.use_team());
    EXPECT_LT(run(20000, 2.0, 1.0), 200);
    // Quiet again: back to the team.
    run(TeamGovernor::kMaxPeriod + 2 * TeamGovernor::kSample, 0.5, 1.0);
    EXPECT_TRUE(g.use_team());
    // Within kMargin: no switch on a 2 % difference.
    TeamGovernor h;
    for (int k = 0; k < 10000; ++k) h.record(h.use_team() ? 1.0 : 0.98);
    EXPECT_GT(h.team_fraction(), 0.99);
}

// Switching between the team and one thread during a run changes no bit:
// a bed run with the governor on 2 threads (it probes one thread from step
// 32 on, whatever the timings) against the same bed on one thread.
TEST(ThreadGovernor, SwitchingChangesNoBit) {
    auto run = [](bool adaptive, int threads) {
        const std::vector<Material> mats = {{"a", 2500.0, 5e6, 0.45}};
        InteractionDef d;
        d.restitution = 0.3;
        d.friction = 0.5;
        System s = testing::make_system(mats, d, 2e-5, 2e-4);
        s.gravity = Vec3{0, 0, -9.81};
        s.min_parallel_particles = 0;
        s.adaptive_threads = adaptive;
        std::mt19937_64 rng(5);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        for (std::uint32_t p = 0; p < 600; ++p)
            s.particles.add_sphere(
                p,
                {0.0015 + 0.0019 * (p % 10) + 2e-4 * u(rng),
                 0.0015 + 0.0019 * ((p / 10) % 10) + 2e-4 * u(rng), 0.0012 + 0.0019 * (p / 100)},
                {}, {}, 9e-4 + 2e-4 * u(rng), 0, 2500);
        s.walls.push_back(Wall::box("box", {0, 0, 0}, {0.0205, 0.0205, 0.1}));
        s.initialize();
        omp_set_num_threads(threads);
        for (int k = 0; k < 300; ++k) EXPECT_TRUE(s.step());
        std::vector<double> state;
        for (std::size_t p = 0; p < s.particles.size(); ++p)
            for (const Vec3* f : {&s.particles.position[p], &s.particles.velocity[p],
                                  &s.particles.angular_velocity[p]})
                state.insert(state.end(), {f->x, f->y, f->z});
        return std::pair{state, s.team_step_fraction()};
    };
    const auto [reference, unused] = run(false, 1);
    const auto [governed, team_share] = run(true, 2);
    omp_set_num_threads(omp_get_num_procs());
    ASSERT_EQ(reference.size(), governed.size());
    EXPECT_EQ(std::memcmp(reference.data(), governed.data(), reference.size() * sizeof(double)), 0);
    EXPECT_LT(team_share, 1.0);  // it did run some steps on one thread
}

}  // namespace
}  // namespace grist

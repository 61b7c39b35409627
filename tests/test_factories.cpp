// Particle factories: fills without overlap (by count and by solid
// fraction, box and cylinder regions), size distributions against their
// closed-form statistics, seeded reproducibility, and stream insertion at a
// mass rate. Statistical tolerances are 4 standard errors of the sample
// mean (N = 20000 draws), so a correct sampler fails about once in 3e4 runs,
// and the seeds are fixed, so the tests are deterministic.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "factories.hpp"
#include "test_support.hpp"

namespace grist {
namespace {

const Material kBeads{"beads", 2500.0, 1e7, 0.3};

System empty_system() {
    InteractionDef def;
    return testing::make_system({kBeads}, def, 1e-5, 1e-4);
}

bool any_overlap(const ParticleStore& P) {
    for (std::size_t i = 0; i < P.size(); ++i)
        for (std::size_t j = i + 1; j < P.size(); ++j) {
            const double reach = P.radius[i] + P.radius[j];
            if (norm2(P.position[i] - P.position[j]) < reach * reach) return true;
        }
    return false;
}

TEST(Fill, BoxByCountHasNoOverlapsAndStaysInside) {
    System s = empty_system();
    FillRequest req;
    req.region.min = {0, 0, 0};
    req.region.max = {0.02, 0.02, 0.02};
    req.size.kind = SizeKind::Uniform;
    req.size.min = 5e-4;
    req.size.max = 1e-3;
    req.count = 1500;
    Rng rng(3);
    EXPECT_EQ(fill_region(s, req, rng), 1500u);
    ASSERT_EQ(s.particles.size(), 1500u);
    EXPECT_FALSE(any_overlap(s.particles));
    for (std::size_t p = 0; p < s.particles.size(); ++p)
        for (int a = 0; a < 3; ++a) {
            EXPECT_GE(s.particles.position[p][a] - s.particles.radius[p], 0.0);
            EXPECT_LE(s.particles.position[p][a] + s.particles.radius[p], 0.02);
        }
}

TEST(Fill, CylinderBySolidFractionReachesTarget) {
    System s = empty_system();
    FillRequest req;
    req.region.kind = Region::Kind::Cylinder;
    req.region.center = {0, 0, 0};
    req.region.axis = unit_or_zero(Vec3{1, 1, 0});
    req.region.radius = 0.01;
    req.region.length = 0.03;
    req.size.value = 7e-4;
    req.solid_fraction = 0.30;
    Rng rng(5);
    fill_region(s, req, rng);
    double volume = 0.0;
    for (double r : s.particles.radius) volume += (4.0 / 3.0) * std::numbers::pi * r * r * r;
    const double fraction = volume / req.region.volume();
    // The last sphere may overshoot or undershoot by half its volume.
    const double one = (4.0 / 3.0) * std::numbers::pi * 7e-4 * 7e-4 * 7e-4 / req.region.volume();
    EXPECT_NEAR(fraction, 0.30, one);
    EXPECT_FALSE(any_overlap(s.particles));
    const Mat3 frame = frame_with_z_axis(req.region.axis);
    for (std::size_t p = 0; p < s.particles.size(); ++p) {
        const Vec3 c = frame.transpose_times(s.particles.position[p]);
        EXPECT_LE(std::hypot(c.x, c.y) + 7e-4, 0.01 * (1 + 1e-12));
        EXPECT_LE(std::fabs(c.z) + 7e-4, 0.015 * (1 + 1e-12));
    }
}

TEST(Fill, TooDenseIsRefusedWithAnExplanation) {
    System s = empty_system();
    FillRequest req;
    req.region.min = {0, 0, 0};
    req.region.max = {0.01, 0.01, 0.01};
    req.size.value = 1e-3;
    req.solid_fraction = 0.6;
    Rng rng(1);
    try {
        fill_region(s, req, rng);
        FAIL() << "a 60 % random fill should be refused";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("placed only"), std::string::npos) << e.what();
    }
}

TEST(Fill, SameSeedSameParticles) {
    auto make = [](std::uint64_t seed) {
        System s = empty_system();
        FillRequest req;
        req.region.max = {0.01, 0.01, 0.01};
        req.size.kind = SizeKind::Lognormal;
        req.size.median = 4e-4;
        req.size.sigma = 0.3;
        req.size.min = 2e-4;
        req.size.max = 8e-4;
        req.count = 300;
        Rng rng(seed);
        fill_region(s, req, rng);
        return s.particles.position;
    };
    const auto a = make(9), b = make(9), c = make(10);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(norm(a[k] - b[k]), 0.0);
    EXPECT_NE(norm(a[0] - c[0]), 0.0);
}

double mean_of(const SizeDistribution& d, int n, std::uint64_t seed, double* lo = nullptr,
               double* hi = nullptr) {
    Rng rng(seed);
    double sum = 0.0, mn = 1e300, mx = 0.0;
    for (int k = 0; k < n; ++k) {
        const double r = d.sample(rng);
        sum += r;
        mn = std::min(mn, r);
        mx = std::max(mx, r);
    }
    if (lo) *lo = mn;
    if (hi) *hi = mx;
    return sum / n;
}

TEST(SizeDistribution, UniformMeanAndBounds) {
    SizeDistribution d;
    d.kind = SizeKind::Uniform;
    d.min = 1e-3;
    d.max = 3e-3;
    double lo, hi;
    const double m = mean_of(d, 20000, 1, &lo, &hi);
    const double se = (2e-3 / std::sqrt(12.0)) / std::sqrt(20000.0);
    EXPECT_NEAR(m, 2e-3, 4 * se);
    EXPECT_GE(lo, 1e-3);
    EXPECT_LT(hi, 3e-3);
}

TEST(SizeDistribution, TruncatedNormalMeanIsTheClosedForm) {
    // Symmetric truncation keeps the mean; an asymmetric one shifts it by
    // sigma (phi(a) - phi(b)) / (Phi(b) - Phi(a)).
    SizeDistribution d;
    d.kind = SizeKind::Normal;
    d.mean = 1e-3;
    d.std_dev = 2e-4;
    d.min = 8e-4;    // a = -1
    d.max = 1.4e-3;  // b = +2
    const double phi_a = std::exp(-0.5) / std::sqrt(2 * std::numbers::pi);
    const double phi_b = std::exp(-2.0) / std::sqrt(2 * std::numbers::pi);
    const double mass = 0.5 * (std::erf(2.0 / std::sqrt(2.0)) - std::erf(-1.0 / std::sqrt(2.0)));
    const double expected = 1e-3 + 2e-4 * (phi_a - phi_b) / mass;
    double lo, hi;
    const double m = mean_of(d, 20000, 2, &lo, &hi);
    EXPECT_NEAR(m, expected, 4 * 2e-4 / std::sqrt(20000.0));
    EXPECT_GE(lo, 8e-4);
    EXPECT_LE(hi, 1.4e-3);
}

TEST(SizeDistribution, LognormalMedian) {
    SizeDistribution d;
    d.kind = SizeKind::Lognormal;
    d.median = 1e-3;
    d.sigma = 0.25;
    d.min = 1e-4;
    d.max = 1e-2;
    Rng rng(4);
    int below = 0;
    for (int k = 0; k < 20000; ++k) below += d.sample(rng) < 1e-3;
    EXPECT_NEAR(below / 20000.0, 0.5, 4 * 0.5 / std::sqrt(20000.0));
}

TEST(SizeDistribution, DiscreteHonoursMassFractions) {
    SizeDistribution d;
    d.kind = SizeKind::Discrete;
    d.values = {1e-3, 2e-3};
    d.mass_fractions = {0.5, 0.5};
    Rng rng(6);
    double mass_small = 0.0, mass_total = 0.0;
    for (int k = 0; k < 20000; ++k) {
        const double r = d.sample(rng);
        mass_total += r * r * r;
        if (r == 1e-3) mass_small += r * r * r;
    }
    // Number fraction of the small size is 8/9; its mass share should be 0.5.
    EXPECT_NEAR(mass_small / mass_total, 0.5, 0.02);
    EXPECT_EQ(d.smallest(), 1e-3);
    EXPECT_EQ(d.largest(), 2e-3);
}

TEST(Stream, InsertsAtTheRequestedMassRate) {
    System s = empty_system();
    s.gravity = {0, 0, -9.81};
    s.dt = 1e-5;
    StreamRequest req;
    req.region.min = {0, 0, 0.05};
    req.region.max = {0.05, 0.05, 0.06};
    req.size.value = 1e-3;
    req.mass_rate = 0.05;  // kg/s
    req.velocity = {0, 0, -1};
    req.start = 0.0;
    req.stop = 0.05;
    auto stream = std::make_shared<StreamInserter>(req, 1);
    s.before_step = [stream](System& sys) { (*stream)(sys); };
    s.initialize();
    while (s.time < 0.06) ASSERT_TRUE(s.step());
    double mass = 0.0;
    for (double m : s.particles.mass) mass += m;
    const double one = s.materials[0].density * (4.0 / 3.0) * std::numbers::pi * 1e-9;
    EXPECT_NEAR(mass, 0.05 * 0.05, one + 1e-12) << "inserted " << stream->inserted();
    EXPECT_EQ(stream->inserted(), s.particles.size());
    EXPECT_FALSE(any_overlap(s.particles));
}

}  // namespace
}  // namespace grist

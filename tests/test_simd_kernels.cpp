// The AVX-512 kernels (engine/simd_kernels.hpp: the laws of
// contact_law_body.hpp at width 8) against the scalar ones, for every law of
// kLawSpecs: the same forces, torques, history, overlaps and touching list, to
// the last bit (tolerance 0), on random contact sets built to reach every
// branch the scalar law takes (sliding and sticking, history off the tangent
// plane by a little and by a lot, empty history, coincident centres, two
// material pairs in one block, blocks with a scalar remainder). Then a whole
// run: the same scene with and without the AVX-512 kernels, 1 and 2
// threads, bitwise. Skipped on a CPU without AVX-512.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <random>

#include "contact_kernels.hpp"
#include "test_support.hpp"

namespace grist {
namespace {

bool same_bits(const Vec3& a, const Vec3& b) {
    return std::memcmp(&a, &b, sizeof(Vec3)) == 0;
}
bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof(double)) == 0;
}

struct RandomContacts {
    ParticleStore particles;
    InteractionTable table;
    PairContacts pairs;
};

// n particles of two materials scattered so that about half the candidate
// pairs touch; every pair within reach is a candidate.
// The scene keys that select law spec (kLawSpecs) on top of `base`: its
// normal law, rolling model, cohesion, Rocky tangential law and adhesion,
// JKR's surface energy (values in the ranges the catalogue uses).
InteractionDef def_for_law(const LawSpec& spec, InteractionDef base) {
    base.normal = spec.normal;
    base.rolling = spec.rolling == RollingLaw::None ? RollingLaw::Cdt : spec.rolling;
    base.rolling_friction = spec.rolling == RollingLaw::None ? 0.0 : 0.05;
    base.cohesion_energy_density = spec.cohesive ? 2e5 : 0.0;
    base.tangential = spec.tangential;
    base.dynamic_friction = spec.tangential == TangentialLaw::RockySliding ? 0.2 : -1.0;
    base.adhesion = spec.adhesive ? RockyAdhesion::Linear : RockyAdhesion::None;
    base.adhesion_distance = spec.adhesive ? 5e-5 : 0.0;
    base.adhesion_stiffness_ratio = spec.adhesive ? 0.1 : 0.0;
    base.surface_energy = spec.normal == NormalLaw::Jkr ? 0.5 : 0.0;
    return base;
}

RandomContacts random_contacts(std::uint32_t n, const LawSpec& spec, unsigned seed) {
    const NormalLaw normal = spec.normal;
    RandomContacts rc;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const std::vector<Material> mats = {{"a", 2500.0, 5e6, 0.45}, {"b", 7800.0, 2e8, 0.3}};
    InteractionDef d;
    d.restitution = 0.4;
    d.friction = 0.3;
    d = def_for_law(spec, d);
    std::vector<InteractionDef> defs(4, d);
    defs[1].friction = defs[2].friction = 0.6;  // a-b pairs differ from a-a and b-b
    rc.table = InteractionTable(mats, defs);
    const double box =
        1.1e-3 * std::cbrt(static_cast<double>(n));  // half width: about touching density
    for (std::uint32_t p = 0; p < n; ++p) {
        const double r = 1e-3 * (1.0 + 0.5 * u(rng));
        const Vec3 x{box * u(rng), box * u(rng), box * u(rng)};
        const Vec3 v{0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng)};
        const Vec3 w{50 * u(rng), 50 * u(rng), 50 * u(rng)};
        // Material b in a slab: blocks of 8 pairs of one material pair (the
        // kernel's broadcast) and mixed blocks at the slab's faces (its gathers).
        const bool b = x.x > 0.4 * box;
        rc.particles.add_sphere(p, x, v, w, r, static_cast<std::uint16_t>(b), b ? 7800 : 2500);
    }
    // Two particles at the same centre (the scalar law's n = (1, 0, 0) case).
    rc.particles.position[n / 2 + 1] = rc.particles.position[n / 2];
    for (auto& h : rc.particles.half_kick) h = Vec3{1e-3 * u(rng), 1e-3 * u(rng), 1e-3 * u(rng)};
    PairContacts& C = rc.pairs;
    for (std::uint32_t i = 0; i < n; ++i)
        for (std::uint32_t j = i + 1; j < n; ++j) {
            const double reach = 1.3 * (rc.particles.radius[i] + rc.particles.radius[j]);
            if (norm2(rc.particles.position[j] - rc.particles.position[i]) > reach * reach)
                continue;
            C.i.push_back(i);
            C.j.push_back(j);
            // History: none, small, in plane, far off the plane, or big enough to slide.
            const double size = std::vector<double>{0.0, 1e-7, 1e-6, 1e-5, 1e-4}[C.i.size() % 5];
            C.xi.push_back(size * Vec3{u(rng), u(rng), u(rng)});
        }
    if (normal == NormalLaw::LinearSpring)  // the per-pair k and c, as System::build_pairs
        for (std::size_t k = 0; k < C.size(); ++k) {
            const ParticleStore& P = rc.particles;
            const std::uint32_t i = C.i[k], j = C.j[k];
            const double r_eff = P.radius[i] * P.radius[j] / (P.radius[i] + P.radius[j]);
            const double m_eff = P.mass[i] * P.mass[j] / (P.mass[i] + P.mass[j]);
            C.lin.push_back(
                linear_coefficients(rc.table.get(P.material[i], P.material[j]), r_eff, m_eff));
        }
    // Hysteretic spring: residual overlaps for loading, unloading and unloaded
    // contacts. Rocky: previous forces and overlaps for loading, unloading
    // and reloading ones.
    const std::vector<double> delta0s{0.0, 2e-5, 1e-4, 1e-3};
    const std::vector<double> forces{0.0, 1e-3, 1e-2, 0.1}, overlaps{0.0, 1e-5, 1e-4};
    // Rocky's sliding flag: sticking and sliding contacts. EPSD: rolling
    // springs from none to beyond the limit, off the tangent plane.
    for (std::size_t k = 0; k < C.size(); ++k) {
        if (normal == NormalLaw::HystereticSpring)
            C.normal_state.push_back(NormalState{delta0s[k % 4] * (1.0 + u(rng)), 0.0, 0.0});
        if (normal == NormalLaw::RockyHysteresis)
            C.normal_state.push_back(NormalState{forces[k % 4] * (1.0 + u(rng)),
                                                 overlaps[k % 3] * (1.0 + u(rng)),
                                                 static_cast<double>(k % 2)});
        if (spec.rolling == RollingLaw::Epsd) {
            const double size = std::vector<double>{0.0, 1e-9, 1e-7, 1e-5}[k % 4];
            C.rolling_spring.push_back(size * Vec3{u(rng), u(rng), u(rng)});
        }
    }
    C.overlap.assign(C.size(), 0.0);
    C.touching.assign(C.size(), 0);
    C.touching_i.assign(C.size(), 0);
    C.touching_j.assign(C.size(), 0);
    C.law_begin.fill(0);
    return rc;
}

template <class Law>
void expect_simd_equals_scalar(unsigned seed, const LawSpec& spec) {
    RandomContacts scalar = random_contacts(700, spec, seed);
    RandomContacts simd = scalar;
    const std::size_t n = scalar.particles.size();
    const std::uint32_t pairs = static_cast<std::uint32_t>(scalar.pairs.size());
    ASSERT_GT(pairs, 200u);
    std::vector<Vec3> f_scalar(n), t_scalar(n), f_simd(n), t_simd(n);
    const std::vector<Wall> walls;
    const KernelContext ctx_scalar{scalar.particles, scalar.table, walls, 1e-5, false};
    const KernelContext ctx_simd{simd.particles, simd.table, walls, 1e-5, true};
    // Three ranges: one not a multiple of 8 at either end, two steps in a row
    // (the second starts from the first one's history).
    const std::uint32_t cuts[] = {0, 5, pairs / 2 + 3, pairs};
    std::uint32_t touching = 0, sliding = 0;
    for (int step = 0; step < 2; ++step)
        for (int r = 0; r < 3; ++r) {
            const RangeResult a = pair_range<Law>(ctx_scalar, scalar.pairs, cuts[r], cuts[r + 1],
                                                  f_scalar.data(), t_scalar.data());
            const RangeResult b = pair_range<Law>(ctx_simd, simd.pairs, cuts[r], cuts[r + 1],
                                                  f_simd.data(), t_simd.data());
            ASSERT_EQ(a.touching, b.touching);
            // The touching list (scratch beyond its end).
            for (std::uint32_t m = cuts[r]; m < cuts[r] + a.touching; ++m)
                ASSERT_EQ(scalar.pairs.touching[m], simd.pairs.touching[m]);
            EXPECT_TRUE(same_bits(a.overlap_ratio, b.overlap_ratio));
            touching += a.touching;
        }
    for (std::uint32_t k = 0; k < pairs; ++k) {
        ASSERT_TRUE(same_bits(scalar.pairs.xi[k], simd.pairs.xi[k])) << "history of pair " << k;
        ASSERT_TRUE(same_bits(scalar.pairs.overlap[k], simd.pairs.overlap[k]))
            << "overlap of pair " << k;
        if (!scalar.pairs.normal_state.empty()) {
            ASSERT_TRUE(same_bits(scalar.pairs.normal_state[k].a, simd.pairs.normal_state[k].a))
                << "state of pair " << k;
            ASSERT_TRUE(same_bits(scalar.pairs.normal_state[k].b, simd.pairs.normal_state[k].b))
                << "state of pair " << k;
            ASSERT_TRUE(same_bits(scalar.pairs.normal_state[k].c, simd.pairs.normal_state[k].c))
                << "state of pair " << k;
        }
        if (!scalar.pairs.rolling_spring.empty()) {
            ASSERT_TRUE(same_bits(scalar.pairs.rolling_spring[k], simd.pairs.rolling_spring[k]))
                << "rolling spring of pair " << k;
        }
        // A sliding contact's spring sits on the Coulomb limit: mu |F_n| / S_t.
        if (scalar.pairs.overlap[k] > 0.0 && norm2(scalar.pairs.xi[k]) > 1e-10) ++sliding;
    }
    for (std::size_t p = 0; p < n; ++p) {
        ASSERT_TRUE(same_bits(f_scalar[p], f_simd[p])) << "force on particle " << p;
        ASSERT_TRUE(same_bits(t_scalar[p], t_simd[p])) << "torque on particle " << p;
    }
    // The sets reach the branches they are built for.
    EXPECT_GT(touching, 2 * 64u);
    EXPECT_GT(sliding, 0u);
}

template <int... K>
void expect_every_law(std::integer_sequence<int, K...>) {
    (
        [] {
            SCOPED_TRACE(kLawSpecs[K].name);
            for (unsigned seed : {1u + 2u * K, 2u + 2u * K})
                expect_simd_equals_scalar<LawOf<K>>(seed, kLawSpecs[K]);
        }(),
        ...);
}

// Every law of kLawSpecs: its AVX-512 pair pass gives the scalar pass's bits.
TEST(SimdKernels, EveryLawEqualsScalarBitwise) {
    if (!simd_kernels_supported()) GTEST_SKIP() << "no AVX-512 on this CPU";
    expect_every_law(std::make_integer_sequence<int, kLawCount>{});
}

// A whole run: a polydisperse bed of two materials falling into a box under
// gravity, 400 steps; the particles' final state with and without the
// AVX-512 kernels, on 1 and 2 threads, for Hertz-Mindlin, the linear spring,
// the hysteretic spring and Rocky's hysteresis.
std::vector<double> run_bed(bool simd, int threads, const LawSpec& spec, int particles = 1500,
                            int steps = 400, bool mesh_floor = false) {
    const std::vector<Material> mats = {{"a", 2500.0, 5e6, 0.45}, {"b", 7800.0, 2e7, 0.3}};
    InteractionDef d;
    d.restitution = 0.3;
    d.friction = 0.5;
    d = def_for_law(spec, d);
    System s = testing::make_system(mats, d, 2e-5, 2e-4);
    s.gravity = Vec3{0, 0, -9.81};
    s.simd_kernels = simd;
    s.min_parallel_particles = 0;
    s.adaptive_threads = false;  // the team on every step
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (std::uint32_t p = 0; p < static_cast<std::uint32_t>(particles); ++p) {
        const int layer = static_cast<int>(p / 100);
        // Spacing 1.9 mm against diameters of 1.8-2.2 mm: many start in contact.
        const Vec3 x{0.0015 + 0.0019 * (p % 10) + 2e-4 * u(rng),
                     0.0015 + 0.0019 * ((p / 10) % 10) + 2e-4 * u(rng), 0.0012 + 0.0019 * layer};
        s.particles.add_sphere(p, x, {0.1 * (u(rng) - 0.5), 0.1 * (u(rng) - 0.5), 0}, {},
                               9e-4 + 2e-4 * u(rng), static_cast<std::uint16_t>(p % 2),
                               p % 2 ? 7800 : 2500);
    }
    s.walls.push_back(Wall::box("box", {0, 0, 0}, {0.0205, 0.0205, 0.1}));
    s.walls.back().material = 0;
    if (mesh_floor) {
        // A tiled mesh floor just above the box's floor, tilted a little so
        // that beads meet its faces, edges and vertices (the mesh pass).
        const Mat3 tilt = rotation_about_axis(Vec3{1, 1, 0}, 0.05);
        s.walls.push_back(Wall::triangle_mesh("floor", testing::tiled_square(0.0102, 8), tilt,
                                              Vec3{0.01025, 0.01025, 0.0011}));
        s.walls.back().material = 1;
    }
    s.initialize();
    omp_set_num_threads(threads);
    std::size_t contacts = 0;
    std::size_t mesh_contacts = 0;
    for (int k = 0; k < steps; ++k) {
        EXPECT_TRUE(s.step());
        contacts += s.active_pair_contacts();
        for (std::uint8_t live : s.mesh_contacts().live) mesh_contacts += live;
    }
    if (mesh_floor) {
        EXPECT_GT(mesh_contacts, static_cast<std::size_t>(steps) * 20);
    }
    // A bed in contact, not a free fall.
    EXPECT_GT(contacts, static_cast<std::size_t>(steps) * static_cast<std::size_t>(particles) / 5);
    std::vector<double> state;
    for (std::size_t p = 0; p < s.particles.size(); ++p)
        for (const Vec3* f :
             {&s.particles.position[p], &s.particles.velocity[p], &s.particles.angular_velocity[p]})
            state.insert(state.end(), {f->x, f->y, f->z});
    return state;
}

TEST(SimdKernels, WholeRunSameBitsWithAndWithoutSimdOnOneAndTwoThreads) {
    if (!simd_kernels_supported()) GTEST_SKIP() << "no AVX-512 on this CPU";
    for (LawId law : {law_id(NormalLaw::HertzMindlin, RollingLaw::Cdt),
                      law_id(NormalLaw::LinearSpring, RollingLaw::Cdt),
                      law_id(NormalLaw::HystereticSpring, RollingLaw::Cdt),
                      law_id(NormalLaw::RockyHysteresis, RollingLaw::Cdt)}) {
        const LawSpec& spec = law_spec(law);
        const std::vector<double> reference = run_bed(false, 1, spec);
        for (auto [simd, threads] : {std::pair{true, 1}, std::pair{true, 2}, std::pair{false, 2}}) {
            const std::vector<double> other = run_bed(simd, threads, spec);
            ASSERT_EQ(reference.size(), other.size());
            EXPECT_EQ(
                std::memcmp(reference.data(), other.data(), reference.size() * sizeof(double)), 0)
                << spec.name << ", simd " << simd << ", " << threads << " threads";
        }
    }
    omp_set_num_threads(omp_get_num_procs());
}

// Every law through the whole step (pairs, the box's walls and a mesh
// floor, history carried across neighbour rebuilds and handed over between
// triangles): a smaller bed with and without the AVX-512 kernels, bitwise.
TEST(SimdKernels, WholeRunOfEveryLawSameBitsWithAndWithoutSimd) {
    if (!simd_kernels_supported()) GTEST_SKIP() << "no AVX-512 on this CPU";
    omp_set_num_threads(1);
    for (const LawSpec& spec : kLawSpecs) {
        const std::vector<double> reference = run_bed(false, 1, spec, 400, 150, true);
        const std::vector<double> other = run_bed(true, 1, spec, 400, 150, true);
        ASSERT_EQ(reference.size(), other.size());
        EXPECT_EQ(std::memcmp(reference.data(), other.data(), reference.size() * sizeof(double)), 0)
            << spec.name;
    }
    omp_set_num_threads(omp_get_num_procs());
}

}  // namespace
}  // namespace grist

// Speed against error for every normal contact law (issue 4's report): which
// time step buys which accuracy, at what cost. For each law it runs the
// validation impacts of force-laws.md section 8 through the full engine loop
// (neighbour list, kernels, wall gather, velocity Verlet):
//
//   pair     two equal spheres head-on, relative speed 1 m/s (8.1, 8.3);
//   wall     one sphere onto a rigid plane at 1 m/s (8.2);
//   oblique  one sphere onto the plane at 1 m/s, 45 degrees from the normal,
//            friction 0.1: gross sliding throughout (8.5).
//
// over a sweep of time steps dt = t_c / N (t_c the law's converged contact
// time, N steps per contact), and reports the errors in restitution, contact
// time, peak overlap and (oblique) rebound angle against a converged
// reference run of the same law at N = 4000. Every law's converged values are
// also checked against its closed form where force-laws.md gives one
// (the "model check" table), so the errors measure the discretisation and
// the reference is known to be right.
//
// Cost: a dense lattice bed (4096 spheres, 6 neighbours each, in a box) is
// stepped with each law on one thread; its wall time per contact per step,
// divided by dt, gives the wall time one contact costs per simulated second
// at that step. The report's cost column is that figure for 1e5 contacts (a
// bed of about 30,000 particles): the wall seconds per simulated second of
// a dense bed, which is what a user pays.
//
//   build/bench/law_accuracy [--out DIR (default build/bench/accuracy)] [--quick]
//   build/bench/law_accuracy --every-law-cost   every row of kLawSpecs, scalar
//                                              against AVX-512 kernels
//
// Writes DIR/law_accuracy.csv, DIR/law_accuracy.md, DIR/law_accuracy.png
// (gnuplot) and DIR/law_cost.csv. docs/accuracy.md is written from a run of
// this program.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "contact_laws.hpp"
#include "system.hpp"
#include "timestep.hpp"

namespace {

using namespace grist;
namespace fs = std::filesystem;

// The beads of the report: a stiffness-scaled glass-like material typical of
// equipment scenes (the dense bed's size, a ten times stiffer modulus).
constexpr double kRadius = 1.5e-3;   // m
constexpr double kDensity = 2500.0;  // kg/m^3
constexpr double kYoungs = 5e7;      // Pa
constexpr double kPoisson = 0.3;
constexpr double kRestitution = 0.5;
constexpr double kFriction = 0.1;       // oblique case: gross sliding at 45 degrees (8.5)
constexpr double kSpeed = 1.0;          // m/s
constexpr double kObliqueAngle = 45.0;  // degrees from the normal
constexpr double kSurfaceEnergy = 0.5;  // J/m^2, JKR
constexpr double kReferenceSteps = 4000.0;

struct Law {
    const char* name;  // the scene-file name of the normal law
    InteractionDef def;
};

std::vector<Law> laws() {
    InteractionDef base;
    base.restitution = kRestitution;
    base.friction = kFriction;
    base.rolling_friction = 0.0;
    std::vector<Law> out;
    Law hm{"hertz_mindlin", base};
    out.push_back(hm);
    Law ls{"linear_spring", base};
    ls.def.normal = NormalLaw::LinearSpring;
    ls.def.characteristic_velocity = kSpeed;
    out.push_back(ls);
    Law hy{"hysteretic_spring", base};
    hy.def.normal = NormalLaw::HystereticSpring;  // K2 = K1 / e^2, b_n = 0: e = sqrt(K1/K2) (6.9)
    out.push_back(hy);
    Law rk{"rocky_linear_hysteresis", base};
    rk.def.normal = NormalLaw::RockyHysteresis;  // lambda = 0: e = epsilon (6.12)
    out.push_back(rk);
    Law jk{"jkr", base};
    jk.def.normal = NormalLaw::Jkr;
    jk.def.surface_energy = kSurfaceEnergy;
    out.push_back(jk);
    return out;
}

enum class Case { Pair, Wall, Oblique };
const char* case_name(Case c) {
    return c == Case::Pair ? "pair" : c == Case::Wall ? "wall" : "oblique";
}

struct Outcome {
    bool stable = true;
    double restitution = 0.0;
    double contact_time = 0.0;   // s, geometric contact (overlap > 0), crossings interpolated
    double peak_overlap = 0.0;   // m, largest overlap at a step
    double rebound_angle = 0.0;  // degrees from the normal (oblique only)
    double dt = 0.0;
    std::uint64_t steps = 0;
};

Material bead() {
    return Material{"bead", kDensity, kYoungs, kPoisson};
}
Material rigid() {
    return Material{"rigid", 7800.0, 1e40, 0.3};
}

System make_system(const InteractionDef& def, double dt) {
    System s;
    s.materials = {bead(), rigid()};
    s.table = InteractionTable(s.materials, std::vector<InteractionDef>(4, def));
    s.gravity = Vec3{};
    s.dt = dt;
    s.neighbor.skin = 0.05 * kRadius;
    s.min_parallel_particles = static_cast<std::size_t>(-1);
    return s;
}

// One impact at step dt; the run ends once the bodies are 5 % of a radius
// apart (every law's interaction range is far shorter), after which the
// velocities are constant.
// `phase` in [0, 1) shifts the start by that fraction of a step, so the
// sweep can average over where the first touch falls between two steps.
Outcome impact(const InteractionDef& def, Case c, double dt, double phase = 0.0) {
    System s = make_system(def, dt);
    const double gap = 2e-3 * kRadius + phase * kSpeed * dt;
    const double theta = (c == Case::Oblique ? kObliqueAngle : 0.0) * std::numbers::pi / 180.0;
    const Vec3 v_in{-kSpeed * std::cos(theta), kSpeed * std::sin(theta), 0.0};
    if (c == Case::Pair) {
        s.add_sphere(Vec3{-kRadius - gap / 2, 0, 0}, Vec3{kSpeed / 2, 0, 0}, Vec3{}, kRadius, 0);
        s.add_sphere(Vec3{kRadius + gap / 2, 0, 0}, Vec3{-kSpeed / 2, 0, 0}, Vec3{}, kRadius, 0);
    } else {
        s.walls.push_back(Wall::plane("plane", Vec3{0, 0, 0}, Vec3{1, 0, 0}));
        s.walls.back().material = 1;
        s.add_sphere(Vec3{kRadius + gap, 0, 0}, v_in, Vec3{}, kRadius, 0);
    }
    s.initialize();
    auto overlap = [&] {
        return c == Case::Pair
                   ? 2.0 * kRadius - norm(s.particles.position[1] - s.particles.position[0])
                   : kRadius - s.particles.position[0].x;
    };
    Outcome out;
    out.dt = dt;
    double prev = overlap(), t_start = -1.0, t_end = -1.0;
    const std::uint64_t max_steps = static_cast<std::uint64_t>(std::ceil(1.0 / dt * 1e-2)) + 100000;
    for (std::uint64_t k = 0; k < max_steps; ++k) {
        const double t0 = s.time;
        if (!s.step()) {
            out.stable = false;
            return out;
        }
        ++out.steps;
        const double now = overlap();
        out.peak_overlap = std::max(out.peak_overlap, now);
        if (prev <= 0.0 && now > 0.0 && t_start < 0.0) t_start = t0 + dt * (-prev) / (now - prev);
        if (prev > 0.0 && now <= 0.0) t_end = t0 + dt * prev / (prev - now);
        prev = now;
        if (t_start >= 0.0 && now < -0.05 * kRadius) break;
    }
    if (t_start < 0.0 || t_end < 0.0 || !(out.peak_overlap < kRadius)) {
        out.stable = false;  // never met, never left, or passed through
        return out;
    }
    out.contact_time = t_end - t_start;
    const ParticleStore& P = s.particles;
    if (c == Case::Pair) {
        out.restitution = (P.velocity[1].x - P.velocity[0].x) / kSpeed;
    } else {
        out.restitution = P.velocity[0].x / (kSpeed * std::cos(theta));
        out.rebound_angle = std::atan2(P.velocity[0].y, P.velocity[0].x) * 180.0 / std::numbers::pi;
    }
    return out;
}

// Closed forms of force-laws.md for a law's converged values, where the
// source gives one (NaN where it does not). m*, R*, the pair constants.
struct ClosedForm {
    double restitution = NAN, contact_time = NAN, peak_overlap = NAN, rebound_angle = NAN;
};

ClosedForm closed_form(const Law& law, Case c) {
    const System s = make_system(law.def, 1.0);
    const double m = kDensity * (4.0 / 3.0) * std::numbers::pi * std::pow(kRadius, 3);
    const double m_eff = c == Case::Pair ? m / 2 : m;
    const double r_eff = c == Case::Pair ? kRadius / 2 : kRadius;
    const PairParams& p = s.table.get(0, c == Case::Pair ? 0 : 1);
    const double vn =
        c == Case::Oblique ? kSpeed * std::cos(kObliqueAngle * std::numbers::pi / 180.0) : kSpeed;
    ClosedForm f;
    const double e = kRestitution;
    switch (law.def.normal) {
        case NormalLaw::HertzMindlin: {
            // 8.3: e_out = e_in; t_c / t_c,el = 1.0934 and delta_max / delta_el = 0.7875 at e = 0.5
            // (4 digits); elastic t_c = 2.94328 delta_el / v (8.1).
            const double d_el = hertz_peak_overlap(m_eff, r_eff, p.e_star, vn);
            f.restitution = e;
            f.contact_time = 1.0934 * 2.94328 * d_el / vn;
            f.peak_overlap = 0.7875 * d_el;
            break;
        }
        case NormalLaw::LinearSpring: {
            // Damped oscillator (6.11): omega_d = sqrt(k/m* - (c/2m*)^2), t_c = pi / omega_d,
            // peak at t_p = atan(omega_d / zeta_w) / omega_d with zeta_w = c / 2m*.
            const LinearCoefficients lc = linear_coefficients(p, r_eff, m_eff);
            const double zw = lc.damping / (2 * m_eff);
            const double wd = std::sqrt(lc.stiffness / m_eff - zw * zw);
            const double tp = std::atan2(wd, zw) / wd;
            f.restitution = e;
            f.contact_time = std::numbers::pi / wd;
            f.peak_overlap = vn / wd * std::exp(-zw * tp) * std::sin(wd * tp);
            break;
        }
        case NormalLaw::HystereticSpring: {
            // 6.9 with b_n = 0: loading K1 = 5 Y R*, unloading K2 = K1 / e^2.
            const double k1 = p.hyst_k1_per_radius * r_eff, k2 = p.hyst_k2_ratio * k1;
            f.restitution = std::sqrt(k1 / k2);
            f.peak_overlap = vn * std::sqrt(m_eff / k1);
            // Geometric contact lasts beyond the force-active time: after unloading the
            // overlap relaxes from delta_0 = delta_max (1 - K1/K2) at the rebound speed.
            const double d0 = f.peak_overlap * (1.0 - k1 / k2);
            f.contact_time = hysteretic_contact_time(m_eff, k1, k2) + d0 / (f.restitution * vn);
            break;
        }
        case NormalLaw::RockyHysteresis: {
            // 6.12 with lambda = 0: K_nl from the particle sizes, K_nu = K_nl / epsilon^2; the same
            // bilinear cycle as 6.9.
            const double k1 = rocky_loading_stiffness(p, kRadius, c == Case::Pair ? kRadius : 0.0);
            const double k2 = p.rocky_unload_ratio * k1;
            f.restitution = std::sqrt(k1 / k2);
            f.peak_overlap = vn * std::sqrt(m_eff / k1);
            const double d0 = f.peak_overlap * (1.0 - k1 / k2);
            f.contact_time = hysteretic_contact_time(m_eff, k1, k2) + d0 / (f.restitution * vn);
            break;
        }
        case NormalLaw::Jkr:
            break;  // no closed-form impact; the converged run is the reference
    }
    if (c == Case::Oblique && law.def.normal != NormalLaw::Jkr) {
        // 8.5, gross sliding throughout: v_t' = v_t - mu (1 + e) v_n, v_n' = e v_n.
        const double th = kObliqueAngle * std::numbers::pi / 180.0;
        const double vt = std::tan(th) - kFriction * (1 + f.restitution);
        f.rebound_angle = std::atan2(vt, f.restitution) * 180.0 / std::numbers::pi;
    }
    return f;
}

// Wall seconds per contact per step of a dense bed with this law: a jiggled
// simple-cubic lattice of 16^3 spheres at 0.2 % overlap in a box that holds
// it (6 neighbours each, 3.19 contacts per particle counting each pair and
// wall contact once), under gravity, one thread.
struct Cost {
    double ns_per_contact_step = 0.0;
    double contacts_per_particle = 0.0;
    double particle_steps_per_second = 0.0;
};

Cost bed_cost(const InteractionDef& def, double dt, int steps, bool simd = true) {
    System s = make_system(def, dt);
    s.simd_kernels = simd;
    s.gravity = Vec3{0, 0, -9.81};
    s.neighbor.skin = 0.5 * kRadius;
    constexpr int kSide = 16;
    const double spacing = 2.0 * kRadius * (1.0 - 2e-3);
    const double size = kSide * spacing + 2.0 * kRadius * 2e-3;
    s.walls.push_back(Wall::box("box", Vec3{0, 0, 0}, Vec3{size, size, size}));
    s.walls.back().material = 1;
    std::uint64_t state = 12345;
    auto jitter = [&] {  // SplitMix64 in [-1, 1)
        state += 0x9E3779B97F4A7C15ull;
        std::uint64_t z = state;
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-52 - 1.0;
    };
    for (int i = 0; i < kSide; ++i)
        for (int j = 0; j < kSide; ++j)
            for (int k = 0; k < kSide; ++k) {
                const Vec3 x{kRadius + i * spacing, kRadius + j * spacing, kRadius + k * spacing};
                const Vec3 v{0.01 * jitter(), 0.01 * jitter(), 0.01 * jitter()};
                s.add_sphere(x + Vec3{0.05, 0.05, 0.05} * (1e-3 * kRadius) * jitter(), v, Vec3{},
                             kRadius, 0);
            }
    s.initialize();
    for (int k = 0; k < 50; ++k) s.step();  // first rebuild and history outside the timing
    double contacts = 0.0;
    int samples = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < steps; ++k) {
        s.step();
        if (k % 100 == 0) {
            contacts += static_cast<double>(s.active_pair_contacts() + s.active_wall_contacts());
            ++samples;
        }
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    Cost c;
    const double mean_contacts = contacts / samples;
    c.ns_per_contact_step = 1e9 * wall / (steps * mean_contacts);
    c.contacts_per_particle = mean_contacts / static_cast<double>(s.particles.size());
    c.particle_steps_per_second = static_cast<double>(s.particles.size()) * steps / wall;
    return c;
}

double rel_error(double got, double ref) {
    return std::fabs(got - ref) / std::fabs(ref);
}

std::string fmt(double v, const char* f = "%.4g") {
    if (std::isnan(v)) return "-";
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

void write_atomic(const fs::path& path, const std::string& text) {
    const fs::path tmp = path.string() + ".tmp";
    {
        std::ofstream f(tmp, std::ios::binary);
        f << text;
        if (!f) {
            std::fprintf(stderr, "law_accuracy: cannot write %s\n", tmp.c_str());
            std::exit(1);
        }
    }
    fs::rename(tmp, path);
}

}  // namespace

// Every row of kLawSpecs on the cost bed, its scalar kernels (width 1) and
// its AVX-512 kernels (width 8) interleaved, at one dt every law is stable
// at: ns per contact-step of each, to DIR/law_cost_every_law.csv. The law's
// keys as the tests set them (rolling friction 0.05, cohesion 2e5 J/m^3,
// Rocky adhesion linear over 5e-5 m, JKR gamma as in laws()).
int every_law_cost(const fs::path& out, double dt, int rounds) {
    std::ostringstream csv;
    csv << "law,ns_per_contact_step_width1,ns_per_contact_step_width8,speedup\n";
    for (const LawSpec& spec : kLawSpecs) {
        InteractionDef d;
        d.restitution = kRestitution;
        d.friction = kFriction;
        d.normal = spec.normal;
        d.rolling = spec.rolling == RollingLaw::None ? RollingLaw::Cdt : spec.rolling;
        d.rolling_friction = spec.rolling == RollingLaw::None ? 0.0 : 0.05;
        d.cohesion_energy_density = spec.cohesive ? 2e5 : 0.0;
        d.tangential = spec.tangential;
        d.dynamic_friction =
            spec.tangential == TangentialLaw::RockySliding ? 0.8 * kFriction : -1.0;
        d.adhesion = spec.adhesive ? RockyAdhesion::Linear : RockyAdhesion::None;
        d.adhesion_distance = spec.adhesive ? 5e-5 : 0.0;
        d.adhesion_stiffness_ratio = spec.adhesive ? 0.1 : 0.0;
        d.surface_energy = spec.normal == NormalLaw::Jkr ? kSurfaceEnergy : 0.0;
        d.characteristic_velocity = kSpeed;
        double scalar = 1e300, simd = 1e300;  // fastest of the rounds
        for (int r = 0; r < rounds; ++r) {
            scalar = std::min(scalar, bed_cost(d, dt, 300, false).ns_per_contact_step);
            simd = std::min(simd, bed_cost(d, dt, 300, true).ns_per_contact_step);
        }
        std::printf("%-58s %7.1f ns scalar %7.1f ns AVX-512 (%.2fx)\n", spec.name, scalar, simd,
                    scalar / simd);
        csv << spec.name << ',' << fmt(scalar) << ',' << fmt(simd) << ',' << fmt(scalar / simd)
            << '\n';
    }
    write_atomic(out / "law_cost_every_law.csv", csv.str());
    std::printf("wrote %s/law_cost_every_law.csv\n", out.c_str());
    return 0;
}

int main(int argc, char** argv) {
    fs::path out = "build/bench/accuracy";
    bool quick = false, every_law = false;
    for (int a = 1; a < argc; ++a) {
        const std::string arg = argv[a];
        if (arg == "--out" && a + 1 < argc)
            out = argv[++a];
        else if (arg == "--quick")
            quick = true;
        else if (arg == "--every-law-cost")
            every_law = true;
        else {
            std::fprintf(stderr, "usage: law_accuracy [--out DIR] [--quick] [--every-law-cost]\n");
            return 2;
        }
    }
    fs::create_directories(out);
    omp_set_num_threads(1);
    const std::vector<double> steps_per_contact =
        quick ? std::vector<double>{10, 40, 160}
              : std::vector<double>{5, 10, 20, 40, 80, 160, 320, 640};
    const Case cases[] = {Case::Pair, Case::Wall, Case::Oblique};
    const double rayleigh = rayleigh_time(kRadius, kDensity, bead().shear_modulus(), kPoisson);

    // Costs first: a dt every law is stable at (the shortest reference contact / 50).
    std::vector<Law> all = laws();
    double dt_cost = 1e300;
    std::vector<std::vector<Outcome>> reference(all.size());
    for (std::size_t l = 0; l < all.size(); ++l) {
        for (Case c : cases) {
            // Converged reference: N = kReferenceSteps on the elastic Hertz time scale,
            // then again on the law's own measured contact time.
            const System s = make_system(all[l].def, 1.0);
            const double m = kDensity * (4.0 / 3.0) * std::numbers::pi * std::pow(kRadius, 3);
            const double guess = hertz_contact_time(
                c == Case::Pair ? m / 2 : m, c == Case::Pair ? kRadius / 2 : kRadius,
                s.table.get(0, c == Case::Pair ? 0 : 1).e_star, kSpeed);
            Outcome first = impact(all[l].def, c, guess / 200.0);
            const double tc = first.stable ? first.contact_time : guess;
            reference[l].push_back(impact(all[l].def, c, tc / kReferenceSteps));
            dt_cost = std::min(dt_cost, reference[l].back().contact_time / 50.0);
        }
    }
    if (every_law) return every_law_cost(out, dt_cost, 3);
    std::vector<Cost> cost(all.size());
    std::ostringstream cost_csv;
    cost_csv << "law,ns_per_contact_step,contacts_per_particle,particle_steps_per_second\n";
    for (std::size_t l = 0; l < all.size(); ++l) {
        cost[l] = bed_cost(all[l].def, dt_cost, quick ? 300 : 2000);
        cost_csv << all[l].name << ',' << fmt(cost[l].ns_per_contact_step) << ','
                 << fmt(cost[l].contacts_per_particle) << ','
                 << fmt(cost[l].particle_steps_per_second) << '\n';
        std::printf(
            "cost %-24s %7.1f ns per contact-step, %.2f contacts per particle, %.3g "
            "particle-steps/s\n",
            all[l].name, cost[l].ns_per_contact_step, cost[l].contacts_per_particle,
            cost[l].particle_steps_per_second);
    }
    write_atomic(out / "law_cost.csv", cost_csv.str());

    std::ostringstream csv, md;
    csv << "law,case,steps_per_contact,dt,dt_over_rayleigh,stable,restitution,contact_time,peak_"
           "overlap,"
           "rebound_angle_deg,err_restitution,err_contact_time,err_peak_overlap,err_rebound_angle,"
           "wall_s_per_sim_s_1e5_contacts\n";
    md << "| law | case | N = t_c/dt | dt/dt_R | e err | t_c err | overlap err | angle err | wall "
          "s per sim s (1e5 contacts) |\n"
       << "|---|---|---|---|---|---|---|---|---|\n";
    std::ostringstream check;
    check << "| law | case | quantity | converged (N = " << kReferenceSteps
          << ") | closed form | rel. diff |\n"
          << "|---|---|---|---|---|---|\n";
    for (std::size_t l = 0; l < all.size(); ++l) {
        for (std::size_t ci = 0; ci < 3; ++ci) {
            const Case c = cases[ci];
            const Outcome& ref = reference[l][ci];
            const ClosedForm cf = closed_form(all[l], c);
            auto add_check = [&](const char* q, double conv, double form) {
                if (std::isnan(form)) return;
                check << "| " << all[l].name << " | " << case_name(c) << " | " << q << " | "
                      << fmt(conv, "%.6g") << " | " << fmt(form, "%.6g") << " | "
                      << fmt(rel_error(conv, form), "%.1e") << " |\n";
            };
            add_check("restitution", ref.restitution, cf.restitution);
            add_check("contact time (s)", ref.contact_time, cf.contact_time);
            add_check("peak overlap (m)", ref.peak_overlap, cf.peak_overlap);
            if (c == Case::Oblique)
                add_check("rebound angle (deg)", ref.rebound_angle, cf.rebound_angle);
            for (double n : steps_per_contact) {
                const double dt = ref.contact_time / n;
                // Root mean square of the errors over kPhases start offsets; the values
                // written are those of offset 0.
                constexpr int kPhases = 4;
                const Outcome o = impact(all[l].def, c, dt);
                double e_e = 0.0, e_t = 0.0, e_d = 0.0, e_a = 0.0;
                bool stable = o.stable;
                for (int ph = 0; ph < kPhases; ++ph) {
                    const Outcome q =
                        ph == 0 ? o : impact(all[l].def, c, dt, static_cast<double>(ph) / kPhases);
                    stable = stable && q.stable;
                    e_e += std::pow(rel_error(q.restitution, ref.restitution), 2) / kPhases;
                    e_t += std::pow(rel_error(q.contact_time, ref.contact_time), 2) / kPhases;
                    e_d += std::pow(rel_error(q.peak_overlap, ref.peak_overlap), 2) / kPhases;
                    e_a += std::pow(rel_error(q.rebound_angle, ref.rebound_angle), 2) / kPhases;
                }
                e_e = std::sqrt(e_e);
                e_t = std::sqrt(e_t);
                e_d = std::sqrt(e_d);
                e_a = c == Case::Oblique ? std::sqrt(e_a) : NAN;
                const double wall_cost = cost[l].ns_per_contact_step * 1e-9 * 1e5 / dt;
                csv << all[l].name << ',' << case_name(c) << ',' << n << ',' << fmt(dt, "%.6e")
                    << ',' << fmt(dt / rayleigh) << ',' << (stable ? 1 : 0) << ',';
                if (stable)
                    csv << fmt(o.restitution, "%.8g") << ',' << fmt(o.contact_time, "%.8g") << ','
                        << fmt(o.peak_overlap, "%.8g") << ','
                        << (c == Case::Oblique ? fmt(o.rebound_angle, "%.8g") : "") << ','
                        << fmt(e_e, "%.3e") << ',' << fmt(e_t, "%.3e") << ',' << fmt(e_d, "%.3e")
                        << ',' << (c == Case::Oblique ? fmt(e_a, "%.3e") : "");
                else
                    csv << ",,,,,,,";
                csv << ',' << fmt(wall_cost, "%.4g") << '\n';
                md << "| " << all[l].name << " | " << case_name(c) << " | " << n << " | "
                   << fmt(dt / rayleigh, "%.3f") << " | ";
                if (stable)
                    md << fmt(e_e, "%.1e") << " | " << fmt(e_t, "%.1e") << " | " << fmt(e_d, "%.1e")
                       << " | " << (c == Case::Oblique ? fmt(e_a, "%.1e") : "-");
                else
                    md << "unstable | | |";
                md << " | " << fmt(wall_cost, "%.3g") << " |\n";
            }
            std::printf("done %s %s\n", all[l].name, case_name(c));
        }
    }
    write_atomic(out / "law_accuracy.csv", csv.str());
    std::ostringstream doc;
    doc << "# Speed against error per normal law (bench/law_accuracy)\n\n"
        << "Bead R = " << kRadius << " m, rho = " << kDensity << ", E = " << kYoungs
        << " Pa, nu = " << kPoisson << ", e = " << kRestitution << ", mu = " << kFriction
        << ", impact speed " << kSpeed << " m/s (oblique: " << kObliqueAngle
        << " deg); Rayleigh time dt_R = " << fmt(rayleigh, "%.4e")
        << " s. Errors are relative to the same law at N = " << kReferenceSteps
        << " steps per contact, root mean square over four offsets of the first touch within a "
           "step.\n\n## Model check (converged run against the closed form)\n\n"
        << check.str() << "\n## Per-contact cost (dense lattice bed, one thread)\n\n"
        << "| law | ns per contact-step | contacts per particle | particle-steps/s "
           "|\n|---|---|---|---|\n";
    for (std::size_t l = 0; l < all.size(); ++l)
        doc << "| " << all[l].name << " | " << fmt(cost[l].ns_per_contact_step, "%.1f") << " | "
            << fmt(cost[l].contacts_per_particle, "%.2f") << " | "
            << fmt(cost[l].particle_steps_per_second, "%.3g") << " |\n";
    doc << "\n## Errors per step\n\n" << md.str();
    write_atomic(out / "law_accuracy.md", doc.str());

    // Plot: one panel per error, x = the wall time per simulated second, one line per law.
    std::ostringstream gp;
    gp << "set terminal pngcairo size 1400,1000 font ',10' noenhanced\nset output '"
       << (out / "law_accuracy.png").string()
       << "'\nset datafile separator ','\nset logscale xy\nset key left bottom font ',8'\nset "
          "grid\n"
       << "set multiplot layout 2,2 title 'Grist contact laws: error against cost "
          "(bench/law_accuracy)'\n"
       << "set xlabel 'wall s per simulated s, 1e5 contacts, 1 thread'\n";
    const char* panels[][3] = {{"restitution error (pair)", "pair", "11"},
                               {"contact time error (wall)", "wall", "12"},
                               {"peak overlap error (pair)", "pair", "13"},
                               {"rebound angle error (oblique)", "oblique", "14"}};
    for (const auto& panel : panels) {
        gp << "set title '" << panel[0] << "'\nset ylabel 'relative error'\nplot ";
        for (std::size_t l = 0; l < all.size(); ++l) {
            gp << (l ? ", " : "") << "'" << (out / "law_accuracy.csv").string()
               << "' using (strcol(2) eq '" << panel[1] << "' && strcol(1) eq '" << all[l].name
               << "' && $" << panel[2] << " > 0 ? $15 : NaN):"
               << "(column(" << panel[2] << ")) with linespoints title '" << all[l].name << "'";
        }
        gp << "\n";
    }
    gp << "unset multiplot\n";
    write_atomic(out / "law_accuracy.gp", gp.str());
    const std::string cmd = "gnuplot '" + (out / "law_accuracy.gp").string() + "'";
    if (std::system(cmd.c_str()) != 0)
        std::fprintf(stderr, "law_accuracy: gnuplot failed; the CSV and Markdown are written\n");
    std::printf("wrote %s/law_accuracy.{csv,md,png} and law_cost.csv\n", out.c_str());
    return 0;
}

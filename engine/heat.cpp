// The conduction pass of force-laws.md 6.6 over the contact lists the force
// pass just evaluated, and the explicit temperature update of 6.6.2.
#include "heat.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include <omp.h>

#include "contact_kernels.hpp"
#include "parallel.hpp"

namespace grist {

namespace {

// F_N of 6.6.1 ("use the elastic part, clipped >= 0") for a contact of law
// Law at `g.overlap`, from the same normal slot the force kernel ran. The
// slot's state is a copy: evaluating it again at the overlap it has just seen
// returns the force of this step without advancing anything (Walton-Braun:
// same branch, same delta0; Rocky: ds = 0). Per law:
//   Hertz-Mindlin (every rolling and cohesion variant): (4/3) E* sqrt(R*) delta^(3/2),
//     no dashpot and no cohesion term (6.1.1);
//   linear spring: k delta (6.11); hysteretic spring: the Walton-Braun elastic-plastic
//     force (6.9); Rocky linear hysteresis: its spring force, adhesion excluded (6.12);
//   JKR: the repulsive part 4 E* a^3 / (3 R*) (6.7), so the bracket of 6.6.1 returns
//     the JKR contact radius a itself.
template <class Law>
double elastic_normal_force(const PairParams& p, const ContactGeometry& g,
                            const LinearCoefficients& lin, NormalState state) {
    const NormalStiffness s = NormalSlot<Law::normal_law>::eval(p, g, lin, state);
    const double f = Law::normal_law == NormalLaw::Jkr ? s.repulsive_force : s.elastic_force;
    return f > 0.0 ? f : 0.0;
}

// The contact radius a = (3 F_N R / (4 E*))^(1/3) of 6.6.1 for a contact
// of law Law whose bracket radius R is the contact's R* (walls: R_i;
// pairs: with the harmonic rule). Hertz-Mindlin laws have
// F_N = (4/3) E* sqrt(R*) delta^(3/2), so there a = sqrt(R* delta) exactly:
// the same number to round-off, without the cube root that otherwise costs
// a sixth of a heated step.
template <class Law>
double contact_radius_at_r_eff(const PairParams& p, const ContactGeometry& g,
                               const LinearCoefficients& lin, const NormalState& state) {
    if constexpr (Law::normal_law == NormalLaw::HertzMindlin)
        return std::sqrt(g.r_eff * g.overlap);
    else
        return heat_contact_radius(elastic_normal_force<Law>(p, g, lin, state), g.r_eff, p.e_star);
}

// Geometry the normal slots read (overlap, R*, m*, the sizes for Rocky's
// stiffness; r_j = 0 marks a wall as in wall_contact_geometry).
ContactGeometry normal_geometry(double overlap, double r_i, double r_j, double m_i, double m_j) {
    ContactGeometry g{};
    g.overlap = overlap;
    set_sphere_extents(g, r_i, r_j);
    g.r_eff = r_j > 0.0 ? r_i * r_j / (r_i + r_j) : r_i;
    g.m_eff = r_j > 0.0 ? m_i * m_j / (m_i + m_j) : m_i;
    return g;
}

struct PassContext {
    const ParticleStore& P;
    const InteractionTable& table;
    const std::vector<Wall>& walls;
    const HeatConduction& heat;
    double* flow;         // per particle, W
    double* conductance;  // per particle, W/K
};

// Touching pairs of law Law: the ones the force pass compacted into
// C.touching for each (law, layer) group. Run in the force pass's two
// phases of layers, each layer by one thread in list order, so each
// particle adds its terms in the order (law, phase, layer, list position)
// on any thread count.
// The radius rule is a template argument: chosen once per batch, never per
// contact.
template <class Law, HeatModel M, HeatContactRadius Rule>
void pair_pass(const PassContext& c, const PairContacts& C, int law, bool parallel) {
    const ParticleStore& P = c.P;
    const double* T = P.temperature.data();
    const double* k = c.heat.conductivity.data();
    const int layers = static_cast<int>(C.layers);
    const std::uint32_t* begin = C.layer_begin.data() + static_cast<std::size_t>(law) * C.layers;
    const std::uint32_t* count = C.layer_touching.data() + static_cast<std::size_t>(law) * C.layers;
    for (int phase = 0; phase < 2; ++phase) {
        parallel_region(parallel, [&] {
#pragma omp for schedule(dynamic, 1) nowait
            for (int layer = phase; layer < layers; layer += 2) {
                const std::uint32_t lo = begin[layer], hi = lo + count[layer];
                for (std::uint32_t m = lo; m < hi; ++m) {
                    const std::uint32_t e = C.touching[m];
                    const double overlap = C.overlap[e];
                    if (!(overlap > 0.0)) continue;  // a range law's pair at a gap
                    const std::uint32_t i = C.i[e], j = C.j[e];
                    const PairParams& pp = c.table.get(P.material[i], P.material[j]);
                    const ContactGeometry g =
                        normal_geometry(overlap, P.radius[i], P.radius[j], P.mass[i], P.mass[j]);
                    LinearCoefficients lin{};
                    if constexpr (Law::normal_law == NormalLaw::LinearSpring)
                        lin = C.lin[e - C.linear_base];
                    NormalState state{};
                    if constexpr (Law::has_normal_state)
                        state = C.normal_state[e - C.normal_state_base];
                    double a;
                    if constexpr (Rule == HeatContactRadius::Harmonic)
                        a = contact_radius_at_r_eff<Law>(pp, g, lin, state);
                    else
                        a = heat_contact_radius(elastic_normal_force<Law>(pp, g, lin, state),
                                                heat_pair_radius(Rule, P.radius[i], P.radius[j]),
                                                pp.e_star);
                    const double h =
                        conductance_for_radius<M>(k[P.material[i]], k[P.material[j]], a);
                    const double q = h * (T[j] - T[i]);  // Q_12 = h_c (T_2 - T_1), into i (6.6.1)
                    c.flow[i] += q;
                    c.flow[j] -= q;
                    c.conductance[i] += h;
                    c.conductance[j] += h;
                }
            }
        });
    }
}

// Conductance of particle p touching a wall of material wm at `overlap`
// (wall variant of 6.6.1: R* = R_i, E* of the pair, k_2 of the wall's
// material); shared by analytic walls and mesh slots.
template <class Law, HeatModel M>
double wall_conductance(const PassContext& c, std::uint32_t p, std::uint16_t wm, double overlap,
                        const LinearCoefficients& lin, const NormalState& state) {
    const ParticleStore& P = c.P;
    const PairParams& pp = c.table.get(P.material[p], wm);
    const ContactGeometry g = normal_geometry(overlap, P.radius[p], 0.0, P.mass[p], 0.0);
    const double* k = c.heat.conductivity.data();
    return conductance_for_radius<M>(k[P.material[p]], k[wm],
                                     contact_radius_at_r_eff<Law>(pp, g, lin, state));
}

// Analytic wall contacts [lo, hi) of law Law against fixed-temperature walls
// (wall variant of 6.6.1: R* = R_i, E* with the wall's material, k_2 = the
// wall material's conductivity, T_2 = T_w). One result slot per contact.
template <class Law, HeatModel M>
void wall_pass(const PassContext& c, const WallContacts& W, std::uint32_t lo, std::uint32_t hi,
               double* heat, double* conductance, bool parallel) {
    const ParticleStore& P = c.P;
    parallel_region(parallel, [&] {
#pragma omp for schedule(static) nowait
        for (std::uint32_t e = lo; e < hi; ++e) {
            heat[e] = conductance[e] = 0.0;
            const std::size_t w = W.wall[e];
            const double overlap = W.overlap[e];
            if (!(overlap > 0.0) || !c.heat.wall_fixed(w)) continue;
            const std::uint32_t p = W.particle[e];
            LinearCoefficients lin{};
            if constexpr (Law::normal_law == NormalLaw::LinearSpring)
                lin = W.lin[e - W.linear_base];
            NormalState state{};
            if constexpr (Law::has_normal_state) state = W.normal_state[e - W.normal_state_base];
            const double h =
                wall_conductance<Law, M>(c, p, c.walls[w].material, overlap, lin, state);
            heat[e] = h * (c.heat.wall_temperature[w] - P.temperature[p]);
            conductance[e] = h;
        }
    });
}

// Mesh groups [lo, hi) of law Law: each live slot conducts like an analytic
// wall contact; the group keeps the sum over its slots in slot order.
template <class Law, HeatModel M>
void mesh_pass(const PassContext& c, const MeshContacts& G, std::uint32_t lo, std::uint32_t hi,
               double* heat, double* conductance, bool parallel) {
    const ParticleStore& P = c.P;
    parallel_region(parallel, [&] {
#pragma omp for schedule(static) nowait
        for (std::uint32_t grp = lo; grp < hi; ++grp) {
            heat[grp] = conductance[grp] = 0.0;
            const std::size_t w = G.wall[grp];
            if (!c.heat.wall_fixed(w)) continue;
            const std::uint32_t p = G.particle[grp];
            const std::uint16_t wm = c.walls[w].material;
            LinearCoefficients lin{};
            if constexpr (Law::normal_law == NormalLaw::LinearSpring)
                lin = G.lin[grp - G.linear_base];
            const double t_w = c.heat.wall_temperature[w];
            double q_sum = 0.0, h_sum = 0.0;
            for (int s = 0; s < G.live[grp]; ++s) {
                const std::size_t slot = static_cast<std::size_t>(grp) * kMeshSlots + s;
                const double overlap = G.overlap[slot];
                if (!(overlap > 0.0)) continue;
                NormalState state{};
                if constexpr (Law::has_normal_state)
                    state = G.normal_state[static_cast<std::size_t>(grp - G.normal_state_base) *
                                               kMeshSlots +
                                           s];
                const double h = wall_conductance<Law, M>(c, p, wm, overlap, lin, state);
                q_sum += h * (t_w - P.temperature[p]);
                h_sum += h;
            }
            heat[grp] = q_sum;
            conductance[grp] = h_sum;
        }
    });
}

template <HeatModel M>
void all_contacts(const PassContext& c, const HeatInputs& s, bool parallel,
                  std::vector<double>& wall_heat, std::vector<double>& wall_conductance,
                  std::vector<double>& mesh_heat, std::vector<double>& mesh_conductance) {
    const PairContacts& C = s.pairs;
    for (const int l : C.laws)
        with_law(static_cast<LawId>(l), [&]<class Law>() {
            if (c.heat.radius_rule == HeatContactRadius::Harmonic)
                pair_pass<Law, M, HeatContactRadius::Harmonic>(c, C, l, parallel);
            else
                pair_pass<Law, M, HeatContactRadius::GeometricMean>(c, C, l, parallel);
        });
    const WallContacts& W = s.wall_contacts;
    wall_heat.resize(W.size());
    wall_conductance.resize(W.size());
    for (const int l : W.laws)
        with_law(static_cast<LawId>(l), [&]<class Law>() {
            wall_pass<Law, M>(c, W, W.law_begin[l], W.law_begin[l + 1], wall_heat.data(),
                              wall_conductance.data(), parallel);
        });
    const MeshContacts& G = s.mesh_contacts;
    mesh_heat.resize(G.size());
    mesh_conductance.resize(G.size());
    for (const int l : G.laws)
        with_law(static_cast<LawId>(l), [&]<class Law>() {
            mesh_pass<Law, M>(c, G, G.law_begin[l], G.law_begin[l + 1], mesh_heat.data(),
                              mesh_conductance.data(), parallel);
        });
}

}  // namespace

bool HeatConduction::conduct(const HeatInputs& s, bool parallel) {
    ParticleStore& P = s.particles;
    const std::size_t n = P.size();
    std::fill(P.heat_flow.begin(), P.heat_flow.end(), 0.0);
    conductance_sum_.assign(n, 0.0);
    const PassContext c{P, s.table, s.walls, *this, P.heat_flow.data(), conductance_sum_.data()};
    if (model == HeatModel::Chaudhuri)
        all_contacts<HeatModel::Chaudhuri>(c, s, parallel, wall_heat_, wall_conductance_,
                                           mesh_heat_, mesh_conductance_);
    else
        all_contacts<HeatModel::RockyLinear>(c, s, parallel, wall_heat_, wall_conductance_,
                                             mesh_heat_, mesh_conductance_);

    // Each particle adds its wall and mesh terms in row order, then the
    // explicit update of 6.6.2: T^(n+1) = T^n + dt Q^n / (m_p c_p).
    const WallContacts& W = s.wall_contacts;
    const MeshContacts& G = s.mesh_contacts;
    const double dt = s.dt;
    double ratio = 0.0;
    int bad = 0;
    parallel_region(parallel, [&] {
        const double step = dt;  // a copy: stores into the particle arrays could alias a reference
#pragma omp for schedule(static) reduction(max : ratio) reduction(| : bad) nowait
        for (std::size_t p = 0; p < n; ++p) {
            double q = P.heat_flow[p], h = conductance_sum_[p];
            for (std::uint32_t r = W.rows.row[p]; r < W.rows.row[p + 1]; ++r) {
                q += wall_heat_[W.rows.entry[r]];
                h += wall_conductance_[W.rows.entry[r]];
            }
            for (std::uint32_t r = G.rows.row[p]; r < G.rows.row[p + 1]; ++r) {
                q += mesh_heat_[G.rows.entry[r]];
                h += mesh_conductance_[G.rows.entry[r]];
            }
            P.heat_flow[p] = q;
            const double inv_capacity = 1.0 / (P.mass[p] * specific_heat[P.material[p]]);
            P.temperature[p] += step * q * inv_capacity;
            ratio = std::max(ratio, step * h * inv_capacity);
            bad |= !std::isfinite(P.temperature[p]);
        }
    });
    max_step_ratio_ = std::max(max_step_ratio_, ratio);

    // Heat into each wall: minus what its contacts gave the particles, in list order.
    wall_heat_flow_.assign(s.walls.size(), 0.0);
    for (std::size_t e = 0; e < W.size(); ++e) wall_heat_flow_[W.wall[e]] -= wall_heat_[e];
    for (std::size_t g = 0; g < G.size(); ++g) wall_heat_flow_[G.wall[g]] -= mesh_heat_[g];
    return !bad;
}

}  // namespace grist

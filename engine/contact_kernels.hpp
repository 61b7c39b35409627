// Batch kernels: the geometry stage of particle-particle and particle-wall
// contacts followed by one statically chosen ContactLaw, looped over a batch
// of contacts that share the law. The switch on the law happens once per
// batch or range (dispatch_*), never per contact.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "contact_laws.hpp"
#include "contacts.hpp"
#include "particles.hpp"
#include "walls.hpp"

namespace grist {

struct KernelContext {
    const ParticleStore& particles;
    const InteractionTable& table;
    const std::vector<Wall>& walls;
    double history_dt;  // dt of the tangential increment (0 = evaluate without advancing)
};

// Particle-particle contacts of the index range [lo, hi), run by one thread,
// added straight into the particles' force and torque. The caller guarantees
// that no other thread touches the same particles meanwhile (layer phases,
// see System::compute_forces). Two passes: first compact the pairs that
// touch (branch-free), then run the law over them only, so the force pass
// carries no hard-to-predict "in contact?" branch.
struct RangeResult {
    double overlap_ratio = 0.0;  // max delta / R_min
    std::uint32_t touching = 0;  // pairs in contact
};

template <class Law>
RangeResult pair_range(const KernelContext& ctx, PairContacts& C, std::uint32_t lo, std::uint32_t hi,
                  Vec3* force, Vec3* torque) {
    const ParticleStore& P = ctx.particles;
    const Vec3* x = P.position.data();
    const Vec3* v = P.velocity.data();
    const Vec3* w = P.angular_velocity.data();
    const double* rad = P.radius.data();
    const double* mass = P.mass.data();
    const std::uint16_t* mat = P.material.data();
    const PairParams* params = ctx.table.data();
    const std::size_t nmat = ctx.table.material_count();
    const double dt = ctx.history_dt;
    std::uint32_t* touching = C.touching.data();
    double ratio = 0.0;
    std::uint32_t count = lo;
    for (std::uint32_t k = lo; k < hi; ++k) {
        const std::uint32_t i = C.i[k], j = C.j[k];
        const double rsum = rad[i] + rad[j];
        const bool touch = norm2(x[j] - x[i]) < rsum * rsum;
        touching[count] = k;
        count += touch;
        C.overlap[k] = 0.0;
        const double keep = touch ? 1.0 : 0.0;
        C.xi[k] *= keep;  // a contact that ended forgets its spring
    }
    for (std::uint32_t m = lo; m < count; ++m) {
        const std::uint32_t k = touching[m];
        const std::uint32_t i = C.i[k], j = C.j[k];
        const Vec3 d = x[j] - x[i];
        const double rsum = rad[i] + rad[j];
        const double dist2 = norm2(d);
        const double dist = std::sqrt(dist2);
        const Vec3 n = dist > 0.0 ? (1.0 / dist) * d : Vec3{1, 0, 0};
        ContactGeometry g;
        g.normal = n;
        g.overlap = rsum - dist;
        g.lever_i = rad[i] - 0.5 * g.overlap;
        g.lever_j = rad[j] - 0.5 * g.overlap;
        // v_c = (v_i + w_i x r_ic) - (v_j + w_j x r_jc), r_ic = lever_i n, r_jc = -lever_j n
        g.contact_velocity = (v[i] + g.lever_i * cross(w[i], n)) - (v[j] - g.lever_j * cross(w[j], n));
        g.r_eff = rad[i] * rad[j] / rsum;
        g.m_eff = mass[i] * mass[j] / (mass[i] + mass[j]);
        g.radius_i = rad[i];
        g.radius_j = rad[j];
        g.spin_i = w[i];
        g.spin_j = w[j];
        const PairParams& pp = params[mat[i] * nmat + mat[j]];
        LinearCoefficients lin{};
        if constexpr (Law::normal_law == NormalLaw::LinearSpring) lin = C.lin[k - C.linear_base];
        const ContactResult r = Law::apply(pp, g, dt, lin, C.xi[k]);
        force[i] += r.force_i;
        force[j] -= r.force_i;
        torque[i] += r.torque_i;
        torque[j] += r.torque_j;
        C.overlap[k] = g.overlap;
        ratio = std::max(ratio, g.overlap / std::min(rad[i], rad[j]));
    }
    return {ratio, count - lo};
}

// Particle-wall batch [begin, end). The wall is rigid (R* = R_i, m* = m_i)
// and moves with its prescribed velocity field.
template <class Law>
double wall_batch(const KernelContext& ctx, WallContacts& W, std::uint32_t begin, std::uint32_t end) {
    const ParticleStore& P = ctx.particles;
    const PairParams* params = ctx.table.data();
    const std::size_t nmat = ctx.table.material_count();
    const double dt = ctx.history_dt;
    double ratio = 0.0;
#pragma omp parallel for schedule(static) reduction(max : ratio)
    for (std::uint32_t k = begin; k < end; ++k) {
        const std::uint32_t p = W.particle[k];
        const Wall& wall = ctx.walls[W.wall[k]];
        const Vec3& x = P.position[p];
        const double r = P.radius[p];
        const geometry::FeatureDistance fd = wall.feature_distance(W.feature[k], x);
        const double overlap = r - fd.distance;
        if (!(overlap > 0.0)) {
            W.xi[k] = Vec3{};
            W.force[k] = W.torque[k] = Vec3{};
            W.overlap[k] = 0.0;
            continue;
        }
        ContactGeometry g;
        g.normal = fd.normal;
        g.overlap = overlap;
        g.lever_i = r - 0.5 * overlap;
        g.lever_j = 0.0;
        const Vec3 contact_point = x + g.lever_i * fd.normal;
        g.contact_velocity =
            P.velocity[p] + g.lever_i * cross(P.angular_velocity[p], fd.normal) - wall.velocity_at(contact_point);
        g.r_eff = r;
        g.m_eff = P.mass[p];
        g.radius_i = r;
        g.radius_j = 0.0;
        // Rolling resistance acts on the rotation relative to the wall.
        g.spin_i = P.angular_velocity[p] - wall.motion.angular_velocity;
        g.spin_j = Vec3{};
        const PairParams& pp = params[P.material[p] * nmat + wall.material];
        LinearCoefficients lin{};
        if constexpr (Law::normal_law == NormalLaw::LinearSpring) lin = W.lin[k - W.linear_base];
        const ContactResult res = Law::apply(pp, g, dt, lin, W.xi[k]);
        W.force[k] = res.force_i;
        W.torque[k] = res.torque_i;
        W.overlap[k] = overlap;
        ratio = std::max(ratio, overlap / r);
    }
    return ratio;
}

using HertzMindlinLaw = ContactLaw<NormalLaw::HertzMindlin, RollingLaw::None>;
using HertzMindlinCdtLaw = ContactLaw<NormalLaw::HertzMindlin, RollingLaw::Cdt>;
using LinearSpringLaw = ContactLaw<NormalLaw::LinearSpring, RollingLaw::None>;
using LinearSpringCdtLaw = ContactLaw<NormalLaw::LinearSpring, RollingLaw::Cdt>;

inline RangeResult dispatch_pair_range(LawId law, const KernelContext& ctx, PairContacts& C,
                                       std::uint32_t lo, std::uint32_t hi, Vec3* force, Vec3* torque) {
    switch (law) {
        case LawId::HertzMindlin: return pair_range<HertzMindlinLaw>(ctx, C, lo, hi, force, torque);
        case LawId::HertzMindlinCdt: return pair_range<HertzMindlinCdtLaw>(ctx, C, lo, hi, force, torque);
        case LawId::LinearSpring: return pair_range<LinearSpringLaw>(ctx, C, lo, hi, force, torque);
        case LawId::LinearSpringCdt: return pair_range<LinearSpringCdtLaw>(ctx, C, lo, hi, force, torque);
    }
    return {};
}

inline double dispatch_wall_batch(LawId law, const KernelContext& ctx, WallContacts& W,
                                  std::uint32_t b, std::uint32_t e) {
    switch (law) {
        case LawId::HertzMindlin: return wall_batch<HertzMindlinLaw>(ctx, W, b, e);
        case LawId::HertzMindlinCdt: return wall_batch<HertzMindlinCdtLaw>(ctx, W, b, e);
        case LawId::LinearSpring: return wall_batch<LinearSpringLaw>(ctx, W, b, e);
        case LawId::LinearSpringCdt: return wall_batch<LinearSpringCdtLaw>(ctx, W, b, e);
    }
    return 0.0;
}

}  // namespace grist

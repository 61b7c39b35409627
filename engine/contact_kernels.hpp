// Batch kernels: the geometry stage of particle-particle and particle-wall
// contacts followed by one statically chosen ContactLaw, looped over a batch
// of contacts that share the law. The switch on the law happens once per
// batch or range (dispatch_*), never per contact.
#pragma once

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <utility>
#include <vector>

#include "contact_laws.hpp"
#include "contacts.hpp"
#include "particles.hpp"
#include "sphere_mesh.hpp"
#include "walls.hpp"

namespace grist {

struct KernelContext {
    const ParticleStore& particles;
    const InteractionTable& table;
    const std::vector<Wall>& walls;
    double history_dt;  // dt of the tangential increment (0 = evaluate without advancing)
    // Use the AVX-512 law passes of every law (simd_kernels.hpp;
    // same bits as the scalar ones). True only if the CPU supports them.
    bool simd = false;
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

// The extra history of contact k of a list (pairs, walls) or of mesh slot k:
// the list's arrays for the laws that keep it, a local otherwise (never
// touched, so it compiles away).
struct StateRefs {
    NormalState* normal;
    Vec3* rolling;
};

template <class Law, class List>
inline StateRefs state_refs(List& L, std::size_t normal_index, std::size_t rolling_index,
                            NormalState& local_state, Vec3& local_rolling) {
    StateRefs s{&local_state, &local_rolling};
    if constexpr (Law::has_normal_state) s.normal = &L.normal_state[normal_index];
    if constexpr (Law::has_rolling_state) s.rolling = &L.rolling_spring[rolling_index];
    return s;
}

// A contact that ended forgets its extra state (force-laws.md section 5 rule 3).
template <class Law, class List>
inline void reset_state_unless(List& L, std::size_t normal_index, std::size_t rolling_index,
                               double keep) {
    if constexpr (Law::has_normal_state) {
        NormalState& st = L.normal_state[normal_index];
        st.a *= keep;
        st.b *= keep;
        st.c *= keep;
    }
    if constexpr (Law::has_rolling_state) L.rolling_spring[rolling_index] *= keep;
}

// compact_touching's candidate test over the whole blocks of 8 of [lo, hi),
// AVX-512 (simd_kernels.cpp), for laws acting only in contact: appends
// to C.touching from `count` (updated) and returns where it stopped. The
// same bits and list as the scalar loop.
std::uint32_t compact_touching_avx512(const KernelContext& ctx, PairContacts& C, std::uint32_t lo,
                                      std::uint32_t hi, std::uint32_t& count,
                                      bool reset_normal_state, bool reset_rolling_state);

// Pass 1 of pair_range: tests every candidate of [lo, hi), writes the
// touching ones' indices to C.touching[lo, count) in list order and returns
// count; a candidate that no longer touches forgets its history (force-laws.md
// section 5 rule 3) and reads overlap 0.
template <class Law, bool Audit = false>
std::uint32_t compact_touching(const KernelContext& ctx, PairContacts& C, std::uint32_t lo,
                               std::uint32_t hi) {
    const ParticleStore& P = ctx.particles;
    const Vec3* x = P.position.data();
    const double* rad = P.radius.data();
    [[maybe_unused]] const std::uint16_t* mat = P.material.data();
    [[maybe_unused]] const PairParams* params = ctx.table.data();
    [[maybe_unused]] const std::size_t nmat = ctx.table.material_count();
    std::uint32_t* touching = C.touching.data();
    std::uint32_t count = lo;
    std::uint32_t k = lo;
    if constexpr (!Audit && !Law::has_range)
        if (ctx.simd)
            k = compact_touching_avx512(ctx, C, lo, hi, count, Law::has_normal_state,
                                        Law::has_rolling_state);
    for (; k < hi; ++k) {
        const std::uint32_t i = C.i[k], j = C.j[k];
        double rsum = rad[i] + rad[j];
        bool touch;
        if constexpr (Law::normal_law == NormalLaw::Jkr) {
            // JKR acts down to the gap -delta_c = c cbrt(R*): gap < c cbrt(R*)
            // is gap^3 < c^3 R* (also true for every overlap, gap < 0), which
            // costs a square root instead of a cube root per candidate.
            const double gap = std::sqrt(norm2(x[j] - x[i])) - rsum;
            touch = gap * gap * gap < params[mat[i] * nmat + mat[j]].jkr_range_cubed_per_radius *
                                          (rad[i] * rad[j] / rsum);
        } else {
            // Laws acting beyond contact (Rocky adhesion) reach a gap up to their range.
            if constexpr (Law::has_range)
                rsum += Law::range(params[mat[i] * nmat + mat[j]], rad[i] * rad[j] / rsum);
            touch = norm2(x[j] - x[i]) < rsum * rsum;
        }
        touching[count] = k;
        C.touching_i[count] = i;  // the AVX-512 law pass reads them in order
        C.touching_j[count] = j;
        count += touch;
        C.overlap[k] = 0.0;
        const double keep = touch ? 1.0 : 0.0;
        C.xi[k] *= keep;  // a contact that ended forgets its spring
        reset_state_unless<Law>(C, k - C.normal_state_base, k - C.rolling_base, keep);
        if constexpr (Audit) C.audit[k] = ContactAudit{};
    }
    return count;
}

// The particle fields the pair law passes read (scalar and AVX-512).
struct PairKernelFields {
    const Vec3* position;
    const Vec3* velocity;
    const Vec3* angular_velocity;
    const Vec3* half_kick;
    const double* radius;
    const double* mass;
    const std::uint16_t* material;
};
inline PairKernelFields pair_kernel_fields(const ParticleStore& P) {
    return {P.position.data(), P.velocity.data(), P.angular_velocity.data(), P.half_kick.data(),
            P.radius.data(),   P.mass.data(),     P.material.data()};
}

// Pass 2 of pair_range: the law over the touching pairs C.touching[m_lo,
// m_hi), in that order; returns the largest delta / R_min.
template <class Law, bool Audit = false>
double pair_law_pass(const KernelContext& ctx, PairContacts& C, std::uint32_t m_lo,
                     std::uint32_t m_hi, Vec3* force, Vec3* torque) {
    const auto [x, v, w, hk, rad, mass, mat] = pair_kernel_fields(ctx.particles);
    const PairParams* params = ctx.table.data();
    const std::size_t nmat = ctx.table.material_count();
    const double dt = ctx.history_dt;
    const std::uint32_t* touching = C.touching.data();
    double ratio = 0.0;
    for (std::uint32_t m = m_lo; m < m_hi; ++m) {
        const std::uint32_t k = touching[m];
        const std::uint32_t i = C.i[k], j = C.j[k];
        const ContactGeometry g = sphere_pair_geometry<Width1, Law>(
            x[i], x[j], v[i], v[j], w[i], w[j], hk[i], hk[j], rad[i], rad[j], mass[i], mass[j]);
        const PairParams& pp = params[mat[i] * nmat + mat[j]];
        LinearCoefficients lin{};
        if constexpr (Law::normal_law == NormalLaw::LinearSpring) lin = C.lin[k - C.linear_base];
        NormalState local_state;
        Vec3 local_rolling;
        const StateRefs st = state_refs<Law>(C, k - C.normal_state_base, k - C.rolling_base,
                                             local_state, local_rolling);
        [[maybe_unused]] ContactAudit* audit = nullptr;
        if constexpr (Audit) audit = &C.audit[k];
        const ContactResult r =
            Law::template apply<Audit>(pp, g, dt, lin, C.xi[k], *st.normal, *st.rolling, audit);
        force[i] += r.force_i;
        force[j] -= r.force_i;
        torque[i] += r.torque_i;
        torque[j] += r.torque_j;
        C.overlap[k] = g.overlap;
        ratio = std::max(ratio, g.overlap / std::min(rad[i], rad[j]));
    }
    return ratio;
}

// The AVX-512 passes of every law (simd_kernels.hpp: the same law source at
// width 8, the same bits), used where simd_kernels_supported(). The pair
// pass runs over the whole blocks of 8 of touching[m_lo, m_hi) and returns
// where it stopped (m_lo + 8 floor((m_hi - m_lo) / 8)); `ratio` takes the
// largest delta / R_min seen. The wall and mesh batches replace wall_batch
// and mesh_batch.
template <class Law>
std::uint32_t law_pass_avx512(const KernelContext& ctx, PairContacts& C, std::uint32_t m_lo,
                              std::uint32_t m_hi, Vec3* force, Vec3* torque, double& ratio);
template <class Law>
double wall_batch_avx512(const KernelContext& ctx, WallContacts& W, std::uint32_t begin,
                         std::uint32_t end);
template <class Law>
double mesh_batch_avx512(const KernelContext& ctx, MeshContacts& M, std::uint32_t begin,
                         std::uint32_t end);

// Audit = true (energy audit on, energy_audit.hpp) also writes each
// contact's energy terms to the list's `audit` array (sized by the caller);
// the forces are the same bits.
template <class Law, bool Audit = false>
RangeResult pair_range(const KernelContext& ctx, PairContacts& C, std::uint32_t lo,
                       std::uint32_t hi, Vec3* force, Vec3* torque) {
    const std::uint32_t count = compact_touching<Law, Audit>(ctx, C, lo, hi);
    double ratio = 0.0;
    std::uint32_t m = lo;
    if constexpr (!Audit)
        if (ctx.simd) m = law_pass_avx512<Law>(ctx, C, lo, count, force, torque, ratio);
    ratio = std::max(ratio, pair_law_pass<Law, Audit>(ctx, C, m, count, force, torque));
    return {ratio, count - lo};
}

// Geometry and kinematics of particle p against a rigid wall (R* = R_i,
// m* = m_i) along the world normal n (centre -> surface) at `overlap`: the
// contact point sits lever_i = R_i - delta/2 along n and sees the wall's
// velocity field plus its conveyor velocity; rolling resistance acts on the
// rotation relative to the wall. Shared by analytic walls and meshes.
template <class Law>
inline ContactGeometry wall_contact_geometry(const ParticleStore& P, std::uint32_t p,
                                             const Wall& wall, const Vec3& n, double overlap) {
    const double r = P.radius[p];
    ContactGeometry g;
    g.normal = n;
    g.overlap = overlap;
    set_sphere_extents(g, r, 0.0);
    const Vec3 contact_point = P.position[p] + g.lever_i * n;
    g.contact_velocity = P.velocity[p] + g.lever_i * cross(P.angular_velocity[p], n) -
                         wall.contact_velocity_at(contact_point, n);
    g.normal_rate_correction =
        dot(P.half_kick[p], n);  // the wall's velocity is already that of t + dt
    g.r_eff = r;
    g.m_eff = P.mass[p];
    g.spin_i = P.angular_velocity[p] - wall.angular_velocity_now;
    g.spin_j = Vec3{};
    if constexpr (Law::has_rolling_state) g.rolling_inertia = 1.4 * P.mass[p] * r * r;
    if constexpr (Law::adhesive) g.mass_min = P.mass[p];
    return g;
}

// Energy audit: the work of a wall on a particle over the step, F . v_wall dt
// at the contact point (the wall's velocity field with its conveyor velocity,
// wall_contact_geometry) plus the rolling part of the torque times the
// wall's rotation, (torque - lever n x F) . omega_wall dt.
inline double wall_work(const Wall& wall, const Vec3& x, const ContactGeometry& g,
                        const ContactResult& res, double dt) {
    const Vec3 point = x + g.lever_i * g.normal;
    const Vec3 rolling_torque = res.torque_i - g.lever_i * cross(g.normal, res.force_i);
    return dt * (dot(res.force_i, wall.contact_velocity_at(point, g.normal)) +
                 dot(rolling_torque, wall.angular_velocity_now));
}

// Particle-wall batch [begin, end), called by every thread of a team (or
// outside any parallel region). The wall is rigid (R* = R_i, m* = m_i)
// and moves with its prescribed velocity field.
// Audit: as pair_range, plus the wall's work on the particle,
// F . v_wall(contact point) dt + rolling torque . omega_wall dt.

template <class Law, bool Audit = false>
double wall_batch(const KernelContext& ctx, WallContacts& W, std::uint32_t begin,
                  std::uint32_t end) {
    if constexpr (!Audit)
        if (ctx.simd) return wall_batch_avx512<Law>(ctx, W, begin, end);
    const ParticleStore& P = ctx.particles;
    const PairParams* params = ctx.table.data();
    const std::size_t nmat = ctx.table.material_count();
    const double dt = ctx.history_dt;
    double ratio = 0.0;
    // Orphaned: shares the batch among the enclosing team (compute_forces)
    // and returns this thread's largest ratio; no barrier at the end.
    // (schedule(dynamic) measured slower.)
#pragma omp for schedule(static) nowait
    for (std::uint32_t k = begin; k < end; ++k) {
        const std::uint32_t p = W.particle[k];
        const Wall& wall = ctx.walls[W.wall[k]];
        const Vec3& x = P.position[p];
        const double r = P.radius[p];
        const geometry::FeatureDistance fd = wall.feature_distance(W.feature[k], x);
        const double overlap = r - fd.distance;
        const PairParams& pp = params[P.material[p] * nmat + wall.material];
        double reach = 0.0;  // the law's range beyond contact (R* = R_i)
        if constexpr (Law::has_range) reach = Law::range(pp, r);
        if (!(overlap > -reach)) {
            reset_state_unless<Law>(W, k - W.normal_state_base, k - W.rolling_base, 0.0);
            W.xi[k] = Vec3{};
            W.force[k] = W.torque[k] = Vec3{};
            W.overlap[k] = 0.0;
            if constexpr (Audit) W.audit[k] = ContactAudit{};
            continue;
        }
        const ContactGeometry g = wall_contact_geometry<Law>(P, p, wall, fd.normal, overlap);
        LinearCoefficients lin{};
        if constexpr (Law::normal_law == NormalLaw::LinearSpring) lin = W.lin[k - W.linear_base];
        NormalState local_state;
        Vec3 local_rolling;
        const StateRefs st = state_refs<Law>(W, k - W.normal_state_base, k - W.rolling_base,
                                             local_state, local_rolling);
        [[maybe_unused]] ContactAudit audit;
        const ContactResult res =
            Law::template apply<Audit>(pp, g, dt, lin, W.xi[k], *st.normal, *st.rolling, &audit);
        if constexpr (Audit) {
            audit.wall_work = wall_work(wall, P.position[p], g, res, dt);
            W.audit[k] = audit;
        }
        W.force[k] = res.force_i;
        W.torque[k] = res.torque_i;
        W.overlap[k] = overlap;
        ratio = std::max(ratio, overlap / r);
    }
    return ratio;
}

// One mesh group's contacts at this step (mesh_batch): the triangles within
// `query_radius` of the particle at `x` and, for each, the world normal and
// the previous step's spring (and the law's extra state) handed over by
// normal: the old contact closest in direction, beyond kMeshHandoverCosine,
// each old one at most once. Reads the group's old slots only.
template <class Law>
struct MeshGroupContacts {
    int count = 0;
    geometry::MeshContact found[kMeshSlots];
    Vec3 normal[kMeshSlots];
    Vec3 xi[kMeshSlots] = {};
    NormalState state[kMeshSlots] = {};
    Vec3 rolling[kMeshSlots] = {};
};

template <class Law>
inline MeshGroupContacts<Law> mesh_group_contacts(const MeshContacts& M, std::uint32_t grp,
                                                  const Wall& wall, const Vec3& x,
                                                  double query_radius) {
    MeshGroupContacts<Law> out;
    const Vec3 c_body = wall.rotation.transpose_times(x - wall.origin);
    const std::uint32_t cb = M.candidate_begin[grp];
    out.count = geometry::sphere_mesh_contacts(*wall.mesh, M.candidate.data() + cb,
                                               static_cast<int>(M.candidate_begin[grp + 1] - cb),
                                               c_body, query_radius, out.found, kMeshSlots);
    const std::size_t s0 = static_cast<std::size_t>(grp) * kMeshSlots;
    // The laws' extra state travels with the spring (slot indices of this group).
    const std::size_t ns0 = static_cast<std::size_t>(grp - M.normal_state_base) * kMeshSlots;
    const std::size_t rs0 = static_cast<std::size_t>(grp - M.rolling_base) * kMeshSlots;
    const int old_live = M.live[grp];
    bool taken[kMeshSlots] = {};
    for (int c = 0; c < out.count; ++c) {
        const Vec3 n = wall.rotation * out.found[c].normal;
        out.normal[c] = n;
        int best = -1;
        double best_dot = kMeshHandoverCosine;
        for (int s = 0; s < old_live; ++s) {
            const double d = dot(n, M.normal[s0 + s]);
            if (!taken[s] && d > best_dot) best = s, best_dot = d;
        }
        if (best >= 0) {
            taken[best] = true, out.xi[c] = M.xi[s0 + best];
            if constexpr (Law::has_normal_state) out.state[c] = M.normal_state[ns0 + best];
            if constexpr (Law::has_rolling_state) out.rolling[c] = M.rolling_spring[rs0 + best];
        }
    }
    return out;
}

// Particle-mesh groups [begin, end): each group finds its contacts among its
// candidate triangles (counted once, geometry/sphere_mesh.hpp), hands the
// springs of the previous step's contacts over by normal direction, and runs
// the law on each like a particle-wall contact (rigid wall: R* = R_i,
// m* = m_i). Results go to the group's slots; the particle adds the group
// sum later, in row order.
// Audit: as wall_batch, per slot (MeshContacts::audit).

template <class Law, bool Audit = false>
double mesh_batch(const KernelContext& ctx, MeshContacts& M, std::uint32_t begin,
                  std::uint32_t end) {
    if constexpr (!Audit)
        if (ctx.simd) return mesh_batch_avx512<Law>(ctx, M, begin, end);
    const ParticleStore& P = ctx.particles;
    const PairParams* params = ctx.table.data();
    const std::size_t nmat = ctx.table.material_count();
    const double dt = ctx.history_dt;
    double ratio = 0.0;
    // Orphaned, as wall_batch.
#pragma omp for schedule(dynamic, 64) nowait
    for (std::uint32_t grp = begin; grp < end; ++grp) {
        const std::uint32_t p = M.particle[grp];
        const Wall& wall = ctx.walls[M.wall[grp]];
        const Vec3& x = P.position[p];
        const double r = P.radius[p];
        const PairParams& pp = params[P.material[p] * nmat + wall.material];
        // Laws acting beyond contact find the triangles within r + range (R* = R_i);
        // the overlap r - distance is then negative at a gap.
        double query_radius = r;
        if constexpr (Law::has_range) query_radius = r + Law::range(pp, r);
        const MeshGroupContacts<Law> found =
            mesh_group_contacts<Law>(M, grp, wall, x, query_radius);
        const int count = found.count;
        const std::size_t s0 = static_cast<std::size_t>(grp) * kMeshSlots;
        const std::size_t ns0 = static_cast<std::size_t>(grp - M.normal_state_base) * kMeshSlots;
        const std::size_t rs0 = static_cast<std::size_t>(grp - M.rolling_base) * kMeshSlots;
        LinearCoefficients lin{};
        if constexpr (Law::normal_law == NormalLaw::LinearSpring) lin = M.lin[grp - M.linear_base];
        Vec3 f_sum{}, t_sum{};
        for (int c = 0; c < count; ++c) {
            const std::size_t slot = s0 + static_cast<std::size_t>(c);
            const Vec3& n = found.normal[c];
            Vec3 xi = found.xi[c];
            NormalState state = found.state[c];
            Vec3 rolling = found.rolling[c];
            const ContactGeometry g =
                wall_contact_geometry<Law>(P, p, wall, n, r - found.found[c].distance);
            const Vec3 contact_point = x + g.lever_i * n;
            [[maybe_unused]] ContactAudit audit;
            const ContactResult res =
                Law::template apply<Audit>(pp, g, dt, lin, xi, state, rolling, &audit);
            if constexpr (Audit) {
                audit.wall_work = wall_work(wall, x, g, res, dt);
                M.audit[slot] = audit;
            }
            if constexpr (Law::has_normal_state) M.normal_state[ns0 + c] = state;
            if constexpr (Law::has_rolling_state) M.rolling_spring[rs0 + c] = rolling;
            M.xi[slot] = xi;
            M.normal[slot] = n;
            M.overlap[slot] = g.overlap;
            M.triangle[slot] = found.found[c].triangle;
            M.slot_force[slot] = res.force_i;
            M.slot_torque[slot] = res.torque_i;
            M.slot_point[slot] = contact_point;
            f_sum += res.force_i;
            t_sum += res.torque_i;
            ratio = std::max(ratio, g.overlap / r);
        }
        for (int s = count; s < kMeshSlots; ++s) {
            M.xi[s0 + s] = Vec3{};
            M.overlap[s0 + s] = 0.0;
            if constexpr (Audit) M.audit[s0 + s] = ContactAudit{};
            if constexpr (Law::has_normal_state) M.normal_state[ns0 + s] = NormalState{};
            if constexpr (Law::has_rolling_state) M.rolling_spring[rs0 + s] = Vec3{};
        }
        M.live[grp] = static_cast<std::uint8_t>(count);
        M.force[grp] = f_sum;
        M.torque[grp] = t_sum;
    }
    return ratio;
}

// The one switch on the law of a batch or range (with_law), for the force
// pass; `audit` picks the audited kernels (energy audit on): one branch per
// batch. Defined in contact_dispatch_{pairs,walls,meshes}.cpp, one
// translation unit each, since each instantiates its kernels for every law.
RangeResult dispatch_pair_range(LawId law, const KernelContext& ctx, PairContacts& C,
                                std::uint32_t lo, std::uint32_t hi, Vec3* force, Vec3* torque,
                                bool audit = false);
double dispatch_wall_batch(LawId law, const KernelContext& ctx, WallContacts& W, std::uint32_t b,
                           std::uint32_t e, bool audit = false);
double dispatch_mesh_batch(LawId law, const KernelContext& ctx, MeshContacts& M, std::uint32_t b,
                           std::uint32_t e, bool audit = false);

}  // namespace grist

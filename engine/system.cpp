// The DEM time loop: integration, neighbour rebuilds with history carried by
// stable ids, law-batched contact kernels summed per particle in a fixed order.
#include "system.hpp"

#include <chrono>

#include <algorithm>
#include <cmath>
#include <limits>

#include <omp.h>

#include "cell_grid.hpp"
#include "contact_kernels.hpp"
#include "parallel.hpp"

namespace grist {

namespace {

// Stable counting sort of entries by law; returns the permutation and fills
// the batch ranges and the list of non-empty batches.
std::vector<std::uint32_t> partition_by_law(const std::vector<std::uint8_t>& law, LawRanges& begin,
                                            LawList& laws) {
    std::array<std::uint32_t, kLawCount + 1> count{};
    for (std::uint8_t l : law) ++count[l + 1];
    for (int l = 0; l < kLawCount; ++l) count[l + 1] += count[l];
    begin = count;
    laws.assign(begin);
    std::vector<std::uint32_t> order(law.size());
    for (std::size_t k = 0; k < law.size(); ++k)
        order[count[law[k]]++] = static_cast<std::uint32_t>(k);
    return order;
}

template <class T>
void apply_order(std::vector<T>& v, const std::vector<std::uint32_t>& order) {
    std::vector<T> tmp(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) tmp[k] = v[order[k]];
    v.swap(tmp);
}

// Index range of the batches of laws first..last (contiguous in LawId).
std::pair<std::uint32_t, std::uint32_t> law_span(const LawRanges& r, LawId first, LawId last) {
    return {r[static_cast<int>(first)], r[static_cast<int>(last) + 1]};
}

bool is_zero(const NormalState& s) {
    return s.a == 0.0 && s.b == 0.0 && s.c == 0.0;
}
bool is_zero(const Vec3& v) {
    return v.x == 0.0 && v.y == 0.0 && v.z == 0.0;
}

// Sizes a law-only history array for its batches [lo, hi) of a list.
template <class T>
void size_for_batches(std::vector<T>& values, std::uint32_t& base, const LawRanges& r, LawId first,
                      LawId last, std::size_t per_entry = 1) {
    const auto [lo, hi] = law_span(r, first, last);
    base = lo;
    values.assign(static_cast<std::size_t>(hi - lo) * per_entry, T{});
}

constexpr std::uint64_t wall_key(std::uint16_t wall, std::uint8_t feature) {
    return (static_cast<std::uint64_t>(wall) << 8) | feature;
}

// The stable key of contact k of a list: (particle id, partner id) for
// pairs, (particle id, wall and feature) for analytic-wall contacts.
using ContactKey = std::pair<std::uint64_t, std::uint64_t>;
auto pair_key(const ParticleStore& P, const PairContacts& C) {
    return [&](std::size_t k) -> ContactKey { return {P.id[C.i[k]], P.id[C.j[k]]}; };
}
auto wall_contact_key(const ParticleStore& P, const WallContacts& W) {
    return [&](std::size_t k) -> ContactKey {
        return {P.id[W.particle[k]], wall_key(W.wall[k], W.feature[k])};
    };
}

// A list's live history (LawHistory: the spring and the laws' extra state)
// saved under its contacts' stable keys before a rebuild.
struct SavedHistory {
    KeyedHistory xi;
    KeyedValues<NormalState> normal_state;
    KeyedValues<Vec3> rolling_spring;
};

// Saves the non-zero entries of values[k] (list entry base + k) under key(base + k).
template <class T, class Key>
void save_entries(KeyedValues<T>& out, std::size_t id_count, const std::vector<T>& values,
                  std::uint32_t base, const Key& key) {
    std::vector<std::uint64_t> a, b;
    std::vector<T> kept;
    for (std::size_t k = 0; k < values.size(); ++k) {
        if (is_zero(values[k])) continue;
        const ContactKey c = key(base + k);
        a.push_back(c.first);
        b.push_back(c.second);
        kept.push_back(values[k]);
    }
    out.build(id_count, a, b, kept);
}

// One routine for every list's history: saved by stable key before the
// rebuild (save_history), found again for each contact of the new list
// (carry_history); what is not found starts at zero.
template <class Key>
SavedHistory save_history(const LawHistory& L, std::size_t id_count, const Key& key) {
    SavedHistory h;
    save_entries(h.xi, id_count, L.xi, 0, key);
    if (!L.normal_state.empty())
        save_entries(h.normal_state, id_count, L.normal_state, L.normal_state_base, key);
    if (!L.rolling_spring.empty())
        save_entries(h.rolling_spring, id_count, L.rolling_spring, L.rolling_base, key);
    return h;
}
template <class T, class Key>
void carry_entries(std::vector<T>& values, std::uint32_t base, const KeyedValues<T>& saved,
                   const Key& key) {
    for (std::size_t k = 0; k < values.size(); ++k) {
        const ContactKey c = key(base + k);
        values[k] = saved.find(c.first, c.second);
    }
}
template <class Key>
void carry_history(LawHistory& L, const SavedHistory& h, const Key& key) {
    carry_entries(L.xi, 0, h.xi, key);
    carry_entries(L.normal_state, L.normal_state_base, h.normal_state, key);
    carry_entries(L.rolling_spring, L.rolling_base, h.rolling_spring, key);
}

}  // namespace

ParticleId System::add_sphere(const Vec3& x, const Vec3& v, const Vec3& omega, double radius,
                              std::uint16_t material, double temperature) {
    const ParticleId pid = next_id_++;
    particles.add_sphere(pid, x, v, omega, radius, material, materials[material].density,
                         temperature);
    particles.force.back() = particles.mass.back() * gravity;
    // Energy audit: the kinetic energy the new sphere brings in.
    if (energy_audit && audit_started_)
        audit_.exchanged += 0.5 * particles.mass.back() * norm2(v) +
                            0.5 * norm2(omega) / particles.inv_inertia.back();
    rebuild_pending_ = true;
    return pid;
}

void System::initialize() {
    for (Wall& w : walls) w.set_time(time);
    any_wear_ = any_deform_ = false;
    for (const Wall& w : walls)
        if (w.wear) {
            any_wear_ = true;
            any_deform_ |= w.wear->settings.deform;
        }
    for (ParticleId pid : particles.id) next_id_ = std::max(next_id_, pid + 1);
    rebuild(true);
    compute_forces(0.0);
    if (!bonds.empty()) bonds.apply(particles, 0.0, parallel_);
    if (energy_audit) {
        const double kinetic_before = audit_.kinetic, stored_before = audit_.stored;
        const double recoverable_before = audit_.recoverable, spring_before = audit_.spring_now;
        collect_audit(false);
        audit_.kinetic = kinetic_energy();
        if (!audit_started_) {
            audit_.kinetic_initial = audit_.kinetic;
            audit_.stored_initial = audit_.stored;
            audit_.recoverable_initial = audit_.recoverable;
            audit_.spring_initial = audit_.spring_now;
            audit_.plastic = audit_.spring_loss = 0.0;
            audit_started_ = true;
        } else {
            // Particles added or removed from outside the step loop.
            audit_.exchanged += audit_.kinetic + audit_.stored - kinetic_before - stored_before;
            audit_.recoverable_initial += audit_.recoverable - recoverable_before;
            audit_.plastic =
                audit_.plastic_work_sum - (audit_.recoverable - audit_.recoverable_initial);
            audit_.spring_initial += audit_.spring_now - spring_before;
            audit_.spring_loss =
                audit_.spring_change_sum - (audit_.spring_now - audit_.spring_initial);
        }
    }
}

void System::collect_audit(bool accumulate) {
    EnergyAudit& a = audit_;
    double stored = 0.0, recoverable = 0.0, spring = 0.0;
    auto add = [&](const std::vector<ContactAudit>& terms) {
        for (const ContactAudit& c : terms) {
            stored += c.stored;
            recoverable += c.recoverable;
            spring += c.spring;
            if (!accumulate) continue;
            a.spring_change_sum += c.spring_change;
            a.damping += c.damping;
            a.friction += c.friction;
            a.plastic_work_sum += c.plastic_work;
            a.rolling += c.rolling;
            a.wall_work += c.wall_work;
        }
    };
    add(pairs_.audit);
    add(wall_contacts_.audit);
    add(mesh_contacts_.audit);
    a.recoverable = recoverable;
    a.plastic = a.plastic_work_sum - (recoverable - a.recoverable_initial);
    a.spring_now = spring;
    a.spring_loss = a.spring_change_sum - (spring - a.spring_initial);
    a.stored = stored + bonds.stored_energy();
}

void System::force_rebuild(bool resort) {
    rebuild(resort);
}

bool System::overlaps_wall(const Vec3& x, double r) const {
    std::vector<std::uint32_t> candidates;
    for (const Wall& w : walls) {
        if (w.kind != geometry::PrimitiveKind::Mesh) {
            for (int f = 0; f < w.feature_count(); ++f)
                if (w.feature_distance(f, x).distance < r) return true;
            continue;
        }
        const Vec3 c = w.rotation.transpose_times(x - w.origin);
        const Vec3 box{r, r, r};
        candidates.clear();
        w.mesh_grid->query(c - box, c + box, candidates);
        for (std::uint32_t t : candidates)
            if (geometry::closest_feature(*w.mesh, t, c).distance2 < r * r) return true;
    }
    return false;
}

double System::domain_reach() const {
    const Vec3 span = domain.hi - domain.lo;
    const double d = norm(span);
    return std::isfinite(d) ? d : 1e300;
}

void TeamGovernor::record(double seconds) {
    count(use_team());
    if (!probing_) {
        // The reference: the current choice's last kSample steps before the probe.
        if (until_probe_ <= static_cast<std::uint64_t>(kSample)) seconds_ += seconds, ++counted_;
        if (--until_probe_ == 0) {
            reference_ = seconds_ / std::max(counted_, 1);
            seconds_ = 0.0, counted_ = 0;
            probing_ = true;
        }
        return;
    }
    seconds_ += seconds, ++counted_;
    if (counted_ < kSample) return;
    const double other = seconds_ / counted_;
    probing_ = false;
    seconds_ = 0.0, counted_ = 0;
    if (other < kMargin * reference_) {
        team_ = !team_;
        period_ = kFirstPeriod;
    } else {
        period_ = std::min(2 * period_, kMaxPeriod);
    }
    until_probe_ = period_;
}

bool System::step() {
    // The thread choice of this step (TeamGovernor); a rebuild inside the
    // step keeps it.
    // (One thread allowed: nothing to choose; the team, as before, is then
    // one thread.)
    const bool team_possible = parallel_eligible_ && omp_get_max_threads() > 1;
    if (!adaptive_threads || !team_possible) {
        parallel_ = parallel_eligible_;
        if (team_possible) governor_.count(true);
        return advance();
    }
    parallel_ = governor_.use_team();
    const std::uint64_t rebuilds_before = rebuilds_;
    const auto start = std::chrono::steady_clock::now();
    const bool ok = advance();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (rebuilds_ == rebuilds_before)
        governor_.record(seconds);
    else
        governor_.count(parallel_);
    return ok;
}

bool System::advance() {
    if (before_step) before_step(*this);
    ParticleStore& P = particles;
    const std::size_t n = P.size();
    const double half = 0.5 * dt;
    double max_d2 = 0.0;
    Vec3* x = P.position.data();
    Vec3* v = P.velocity.data();
    Vec3* w = P.angular_velocity.data();
    const Vec3* f = P.force.data();
    const Vec3* t = P.torque.data();
    Vec3* fw = P.force.data();
    Vec3* tw = P.torque.data();
    const double* im = P.inv_mass.data();
    const double* ii = P.inv_inertia.data();
    Vec3* hk = P.half_kick.data();
    const Vec3* xr = reference_position_.data();
    const bool have_ref = reference_position_.size() == n;
    // Kick (half step) and drift; track the largest displacement since the
    // last rebuild for the skin criterion.
    int bad = 0;
    parallel_region(parallel_, [&] {
        // Copies, not the captured references: a store into the particle
        // arrays could alias those, which would reload them every iteration.
        const double h = half, step = dt;
        const Vec3 g = gravity;
        const bool ref = have_ref;
#pragma omp for schedule(static) reduction(max : max_d2) reduction(| : bad) nowait
        for (std::size_t p = 0; p < n; ++p) {
            const Vec3 dv = (h * im[p]) * f[p];
            v[p] += dv;
            hk[p] = dv;
            w[p] += (h * ii[p]) * t[p];
            x[p] += step * v[p];
            bad |= !all_finite(x[p]);
            if (ref) max_d2 = std::max(max_d2, norm2(x[p] - xr[p]));
            // The force is used up: start the next one from gravity here, which
            // saves compute_forces a pass over the particles.
            fw[p] = P.mass[p] * g;
            tw[p] = Vec3{};
        }
    });
    time += dt;
    ++step_count;
    if (energy_audit) {
        // Work of gravity over the drift, m g . (x_new - x_old) = dt m g . v(t + dt/2),
        // summed in particle order.
        Vec3 momentum{};
        for (std::size_t p = 0; p < n; ++p) momentum += P.mass[p] * P.velocity[p];
        audit_.gravity_work += dt * dot(gravity, momentum);
    }
    // Checked before the rebuild, which would otherwise drop a NaN position
    // as "outside the domain".
    if (bad) return report_nonfinite();
    for (Wall& wall : walls) wall.set_time(time);
    if (any_deform_) deform_worn_meshes(/*only_due=*/true);

    const double skin = neighbor.skin;
    const double max_disp = std::sqrt(max_d2);
    // Skin guarantee: a candidate list stays valid while the particles'
    // displacement plus the boundary's stays below the skin. Primitives
    // count from the last full rebuild; meshes from their last candidate
    // rebuild, at which the particles had already moved by up to
    // mesh_reference_displacement_, so a moving mesh alone only renews the
    // mesh candidates (no pair rebuild, no re-sort).
    double primitive_motion = 0.0, mesh_motion = 0.0;
    const double elapsed = time - reference_time_;
    for (const Wall& wall : walls) {
        const double moved = wall.motion_since_rebuild(elapsed, domain_reach());
        if (wall.kind == geometry::PrimitiveKind::Mesh)
            mesh_motion = std::max(mesh_motion, moved);
        else
            primitive_motion = std::max(primitive_motion, moved);
    }
    if (rebuild_pending_ || !have_ref || 2.0 * max_disp >= skin ||
        max_disp + primitive_motion >= skin || max_disp + mesh_reference_displacement_ >= skin) {
        const bool resort = neighbor.sort_every > 0 &&
                            (rebuilds_ % static_cast<std::uint64_t>(neighbor.sort_every)) == 0;
        rebuild(resort);
    } else if (max_disp + mesh_reference_displacement_ + mesh_motion >= skin) {
        rebuild_mesh_groups(max_disp);
    }
    compute_forces(dt, /*forces_preset=*/true, /*defer_wall_gather=*/true);
    if (bonds.enabled()) {
        // Bonds made at this step's end start with zero force and take their
        // first increment next step (force-laws.md 6.5).
        bonds.apply(P, dt, parallel_, energy_audit ? &audit_.bond_breakage : nullptr);
        bonds.form_due(P, time);
    }
    // Heat conduction over the contacts just evaluated (engine/heat.hpp).
    const bool heat_ok =
        !heat ||
        heat->conduct({P, table, walls, pairs_, wall_contacts_, mesh_contacts_, dt}, parallel_);

    // Each particle adds its wall contacts in slot order (what compute_forces
    // would have done in a pass of its own), then the closing half kick.
    const std::size_t m = P.size();
    v = P.velocity.data();
    w = P.angular_velocity.data();
    fw = P.force.data();
    tw = P.torque.data();
    im = P.inv_mass.data();
    ii = P.inv_inertia.data();
    parallel_region(parallel_, [&] {
        const double h = half;  // a copy, as in the first loop
#pragma omp for schedule(static) reduction(| : bad) nowait
        for (std::size_t p = 0; p < m; ++p) {
            gather_wall_terms(p, fw[p], tw[p]);
            v[p] += (h * im[p]) * fw[p];
            w[p] += (h * ii[p]) * tw[p];
            bad |= !(all_finite(v[p]) && all_finite(w[p]));
        }
    });
    if (energy_audit) {
        collect_audit(true);
        audit_.kinetic = kinetic_energy();
    }
    // The finiteness flags ride along the integration loops; only a bad step
    // pays for the scan that names the particle.
    return bad || !heat_ok ? report_nonfinite() : true;
}

bool System::report_nonfinite() {
    const ParticleStore& P = particles;
    for (std::size_t p = 0; p < P.size(); ++p) {
        const char* field = !all_finite(P.position[p])                      ? "position"
                            : !all_finite(P.velocity[p])                    ? "velocity"
                            : !all_finite(P.angular_velocity[p])            ? "angular_velocity"
                            : P.thermal && !std::isfinite(P.temperature[p]) ? "temperature"
                                                                            : nullptr;
        if (field) {
            nonfinite_ = NonFiniteReport{P.id[p], step_count, time, field};
            return false;
        }
    }
    return true;
}

void System::rebuild(bool resort) {
    ParticleStore& P = particles;
    ++rebuilds_;
    rebuild_pending_ = false;
    parallel_eligible_ = P.size() >= min_parallel_particles;
    parallel_ = parallel_eligible_ && (!adaptive_threads || governor_.use_team());

    // 1. Save the live history under stable ids.
    const std::size_t id_count = static_cast<std::size_t>(next_id_);
    const SavedHistory pair_history = save_history(pairs_, id_count, pair_key(P, pairs_));
    const SavedHistory wall_history =
        save_history(wall_contacts_, id_count, wall_contact_key(P, wall_contacts_));
    const MeshHistory mesh_history = save_mesh_history();

    // 2. Remove particles that left the domain.
    {
        std::vector<std::uint8_t> outside(P.size(), 0);
        std::size_t count = 0;
        for (std::size_t p = 0; p < P.size(); ++p)
            if (!domain.contains(P.position[p])) outside[p] = 1, ++count;
        if (count && energy_audit && audit_started_)
            for (std::size_t p = 0; p < P.size(); ++p)
                if (outside[p])
                    audit_.exchanged -= 0.5 * P.mass[p] * norm2(P.velocity[p]) +
                                        0.5 * norm2(P.angular_velocity[p]) / P.inv_inertia[p];
        if (count) removed_ += P.remove_flagged(outside);
    }
    const std::size_t n = P.size();

    // 3. Cell grid over the particles' bounding box; cell edge 2 r_max + skin
    //    so every candidate lies in the 27 neighbouring cells.
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    double r_max = 0.0;
    for (std::size_t p = 0; p < n; ++p) {
        const Vec3& x = P.position[p];
        lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
        hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
        r_max = std::max(r_max, P.radius[p]);
    }
    if (n == 0) lo = hi = Vec3{};
    // Laws acting beyond contact (JKR down to delta_c, Rocky adhesion within
    // delta_adh) need their pairs listed while the gap is below skin + range:
    // the largest range of any material pair, at R* = r_max (a bound: the
    // JKR range grows with R*, walls have R* = R_i). 0 without such laws, so
    // every other scene builds the same lists as before.
    range_margin_ = 0.0;
    for (std::size_t a = 0; a < table.material_count(); ++a)
        for (std::size_t b = 0; b < table.material_count(); ++b) {
            const PairParams& pp =
                table.get(static_cast<std::uint16_t>(a), static_cast<std::uint16_t>(b));
            const double range = with_law(pp.law, [&]<class Law>() -> double {
                if constexpr (Law::has_range)
                    return Law::range(pp, r_max);
                else
                    return 0.0;
            });
            range_margin_ = std::max(range_margin_, range);
        }
    const double cell = coarsened_cell_size(
        lo, hi, std::max(2.0 * r_max + neighbor.skin + range_margin_, 1e-12), n);
    std::array<int, 3> dims{};
    for (int a = 0; a < 3; ++a) dims[a] = static_cast<int>(std::floor((hi[a] - lo[a]) / cell)) + 1;
    const std::size_t cells = static_cast<std::size_t>(dims[0]) * dims[1] * dims[2];
    // Cells are numbered with the longest axis varying slowest, so after a
    // re-sort each slab of cells across that axis (a force "layer", see
    // compute_forces) is one contiguous block of particles: threads working
    // on different layers then never write to the same cache lines.
    int slow = 0;
    for (int a = 1; a < 3; ++a)
        if (dims[a] > dims[slow]) slow = a;
    grid_axes_ = {(slow + 1) % 3, (slow + 2) % 3, slow};
    auto cell_of = [&](const Vec3& x) {
        std::size_t c = 0;
        for (int r = 2; r >= 0; --r) {
            const int a = grid_axes_[r];
            int k = static_cast<int>((x[a] - lo[a]) / cell);
            k = std::clamp(k, 0, dims[a] - 1);
            c = c * dims[a] + k;
        }
        return c;
    };
    std::vector<std::uint32_t> cell_start(cells + 1, 0);
    std::vector<std::uint32_t> cell_id(n);
    for (std::size_t p = 0; p < n; ++p) {
        cell_id[p] = static_cast<std::uint32_t>(cell_of(P.position[p]));
        ++cell_start[cell_id[p] + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) cell_start[c + 1] += cell_start[c];
    std::vector<std::uint32_t> cell_items(n);
    {
        std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
        for (std::size_t p = 0; p < n; ++p)
            cell_items[fill[cell_id[p]]++] = static_cast<std::uint32_t>(p);
    }
    // 4. Optional spatial re-sort: particles in cell order (x fastest), so
    //    neighbours sit close in memory.
    if (resort && n > 0) {
        P.permute(cell_items);
        for (std::size_t p = 0; p < n; ++p) cell_items[p] = static_cast<std::uint32_t>(p);
    }

    build_pairs(cell_start, cell_items, dims, lo, cell);
    build_wall_contacts();
    build_mesh_contacts();

    // 5. Carry history by stable ids.
    carry_history(pairs_, pair_history, pair_key(P, pairs_));
    carry_history(wall_contacts_, wall_history, wall_contact_key(P, wall_contacts_));

    carry_mesh_history(mesh_history);
    bonds.resolve(P);  // bonds follow their particles' new indices

    reference_position_ = P.position;
    reference_time_ = time;
    mesh_reference_displacement_ = 0.0;
    for (Wall& w : walls) {
        w.rotation_at_rebuild = w.rotation;
        w.origin_at_rebuild = w.origin;
    }
}

// Mesh groups: the whole slot set of a (particle, wall) group moves to the
// new group of the same pair, found by stable particle id.
System::MeshHistory System::save_mesh_history() {
    MeshHistory h;
    std::swap(h.groups, mesh_contacts_);
    std::vector<std::uint64_t> a, b;
    std::vector<Vec3> values;
    for (std::size_t g = 0; g < h.groups.size(); ++g) {
        if (h.groups.live[g] == 0) continue;
        a.push_back(particles.id[h.groups.particle[g]]);
        b.push_back(h.groups.wall[g]);
        values.push_back(Vec3{static_cast<double>(g) + 1.0, 0, 0});  // the old group, + 1
    }
    h.index.build(static_cast<std::size_t>(next_id_), a, b, values);
    return h;
}

void System::carry_mesh_history(const MeshHistory& h) {
    MeshContacts& M = mesh_contacts_;
    for (std::size_t g = 0; g < M.size(); ++g) {
        const double found = h.index.find(particles.id[M.particle[g]], M.wall[g]).x;
        if (found == 0.0) continue;
        const std::size_t old_g = static_cast<std::size_t>(found) - 1;
        M.live[g] = h.groups.live[old_g];
        for (int s = 0; s < kMeshSlots; ++s) {
            M.xi[g * kMeshSlots + s] = h.groups.xi[old_g * kMeshSlots + s];
            M.normal[g * kMeshSlots + s] = h.groups.normal[old_g * kMeshSlots + s];
        }
        // The laws' extra slot state, when both groups keep it (same pair, same law).
        auto carry = [&](auto& to, std::uint32_t to_base, const auto& from,
                         std::uint32_t from_base) {
            if (g < to_base || (g - to_base + 1) * kMeshSlots > to.size()) return;
            if (old_g < from_base || (old_g - from_base + 1) * kMeshSlots > from.size()) return;
            std::copy_n(from.begin() + (old_g - from_base) * kMeshSlots, kMeshSlots,
                        to.begin() + (g - to_base) * kMeshSlots);
        };
        carry(M.normal_state, M.normal_state_base, h.groups.normal_state,
              h.groups.normal_state_base);
        carry(M.rolling_spring, M.rolling_base, h.groups.rolling_spring, h.groups.rolling_base);
    }
}

// Only the moving meshes went past the skin: new candidate triangles for
// every particle, history carried, particle order and pair list untouched.
void System::rebuild_mesh_groups(double particle_displacement) {
    ++mesh_rebuilds_;
    const MeshHistory h = save_mesh_history();
    build_mesh_contacts();
    carry_mesh_history(h);
    mesh_reference_displacement_ = particle_displacement;
    for (Wall& w : walls)
        if (w.kind == geometry::PrimitiveKind::Mesh) {
            w.rotation_at_rebuild = w.rotation;
            w.origin_at_rebuild = w.origin;
        }
}

void System::build_pairs(const std::vector<std::uint32_t>& cell_start,
                         const std::vector<std::uint32_t>& cell_items,
                         const std::array<int, 3>& dims, const Vec3& grid_lo, double cell_size) {
    const ParticleStore& P = particles;
    const std::size_t n = P.size();
    const double skin = neighbor.skin + range_margin_;  // (+ 0 without range laws)
    // Count, then fill, each particle's partners with a larger stable id, in
    // cell traversal order: the list does not depend on the thread count.
    std::vector<std::uint32_t> count(n + 1, 0);
    auto visit = [&](std::size_t a, auto&& emit) {
        const Vec3& xa = P.position[a];
        int c[3];
        for (int d = 0; d < 3; ++d)
            c[d] = std::clamp(static_cast<int>((xa[d] - grid_lo[d]) / cell_size), 0, dims[d] - 1);
        const ParticleId ida = P.id[a];
        const double ra = P.radius[a] + skin;
        for (int dz = -1; dz <= 1; ++dz) {
            const int z = c[2] + dz;
            if (z < 0 || z >= dims[2]) continue;
            for (int dy = -1; dy <= 1; ++dy) {
                const int y = c[1] + dy;
                if (y < 0 || y >= dims[1]) continue;
                for (int dx = -1; dx <= 1; ++dx) {
                    const int xx = c[0] + dx;
                    if (xx < 0 || xx >= dims[0]) continue;
                    const int cc[3] = {xx, y, z};
                    const std::size_t cell =
                        (static_cast<std::size_t>(cc[grid_axes_[2]]) * dims[grid_axes_[1]] +
                         cc[grid_axes_[1]]) *
                            dims[grid_axes_[0]] +
                        cc[grid_axes_[0]];
                    for (std::uint32_t k = cell_start[cell]; k < cell_start[cell + 1]; ++k) {
                        const std::uint32_t b = cell_items[k];
                        if (P.id[b] <= ida) continue;
                        const double reach = ra + P.radius[b];
                        if (norm2(P.position[b] - xa) < reach * reach) emit(b);
                    }
                }
            }
        }
    };
    // One search per particle: each fixed chunk of particles (independent
    // of the thread count) collects its partners in its own buffer, then the
    // buffers are copied in chunk order. (A count pass and a fill pass
    // searched twice: 19 % of the rotating drum's time went to this.)
    constexpr std::size_t kChunk = 256;
    const std::size_t chunks = (n + kChunk - 1) / kChunk;
    if (pair_search_scratch_.size() < chunks) pair_search_scratch_.resize(chunks);
    parallel_region(parallel_, [&] {
#pragma omp for schedule(dynamic, 1) nowait
        for (std::size_t c = 0; c < chunks; ++c) {
            std::vector<std::uint32_t>& found = pair_search_scratch_[c];
            found.clear();
            for (std::size_t a = c * kChunk; a < std::min(n, (c + 1) * kChunk); ++a) {
                const std::size_t before = found.size();
                visit(a, [&](std::uint32_t b) { found.push_back(b); });
                count[a + 1] = static_cast<std::uint32_t>(found.size() - before);
            }
        }
    });
    for (std::size_t a = 0; a < n; ++a) count[a + 1] += count[a];
    const std::size_t total = count[n];
    std::vector<std::uint32_t> pi(total), pj(total);
    parallel_region(parallel_, [&] {
#pragma omp for schedule(static) nowait
        for (std::size_t c = 0; c < chunks; ++c) {
            const std::vector<std::uint32_t>& found = pair_search_scratch_[c];
            std::copy(found.begin(), found.end(), pj.begin() + count[c * kChunk]);
            for (std::size_t a = c * kChunk; a < std::min(n, (c + 1) * kChunk); ++a)
                std::fill(pi.begin() + count[a], pi.begin() + count[a + 1],
                          static_cast<std::uint32_t>(a));
        }
    });

    // Group by (law, layer), stable, so the generation order is kept inside
    // each group. Layers are cell slabs along the grid's longest axis; a pair
    // belongs to the lower of its two particles' layers.
    const int axis = grid_axes_[2];
    const std::uint32_t layers = static_cast<std::uint32_t>(dims[axis]);
    std::vector<std::uint32_t> key(total);
    std::vector<std::uint32_t> group_count(static_cast<std::size_t>(kLawCount) * layers + 1, 0);
    auto layer_of = [&](std::uint32_t p) {
        return std::clamp(static_cast<int>((P.position[p][axis] - grid_lo[axis]) / cell_size), 0,
                          dims[axis] - 1);
    };
    for (std::size_t k = 0; k < total; ++k) {
        const std::uint32_t a = pi[k];
        const int layer =
            std::min(layer_of(a), layer_of(pj[k]));  // the pair spans layer and layer + 1
        const auto law =
            static_cast<std::uint32_t>(table.get(P.material[a], P.material[pj[k]]).law);
        key[k] = law * layers + static_cast<std::uint32_t>(layer);
        ++group_count[key[k] + 1];
    }
    for (std::size_t g = 0; g + 1 < group_count.size(); ++g) group_count[g + 1] += group_count[g];
    pairs_.layer_begin = group_count;
    pairs_.layers = layers;
    pairs_.layer_touching.assign(group_count.size() - 1, 0);
    layer_owner_.assign(static_cast<std::size_t>(kLawCount) * layers, 0);
    for (int l = 0; l <= kLawCount; ++l)
        pairs_.law_begin[l] = group_count[static_cast<std::size_t>(l) * layers];
    pairs_.laws.assign(pairs_.law_begin);
    {
        std::vector<std::uint32_t> order(total);
        std::vector<std::uint32_t> fill(group_count.begin(), group_count.end() - 1);
        for (std::size_t k = 0; k < total; ++k)
            order[fill[key[k]]++] = static_cast<std::uint32_t>(k);
        apply_order(pi, order);
        apply_order(pj, order);
    }
    pairs_.i.swap(pi);
    pairs_.j.swap(pj);
    pairs_.xi.assign(total, Vec3{});
    pairs_.overlap.assign(total, 0.0);
    pairs_.touching.resize(total);
    pairs_.touching_i.resize(total);
    pairs_.touching_j.resize(total);

    // Linear-spring constants depend only on the pair: computed here, once.
    const auto lin_lo = pairs_.law_begin[static_cast<int>(kFirstLinearLaw)];
    const auto lin_hi = pairs_.law_begin[static_cast<int>(kLastLinearLaw) + 1];
    pairs_.linear_base = lin_lo;
    pairs_.lin.resize(lin_hi - lin_lo);
    for (std::uint32_t k = lin_lo; k < lin_hi; ++k) {
        const std::uint32_t a = pairs_.i[k], b = pairs_.j[k];
        const double r_eff = P.radius[a] * P.radius[b] / (P.radius[a] + P.radius[b]);
        const double m_eff = P.mass[a] * P.mass[b] / (P.mass[a] + P.mass[b]);
        pairs_.lin[k - lin_lo] =
            linear_coefficients(table.get(P.material[a], P.material[b]), r_eff, m_eff);
    }
    size_for_batches(pairs_.normal_state, pairs_.normal_state_base, pairs_.law_begin,
                     kFirstNormalStateLaw, kLastNormalStateLaw);
    size_for_batches(pairs_.rolling_spring, pairs_.rolling_base, pairs_.law_begin,
                     kFirstRollingStateLaw, kLastRollingStateLaw);
}

void System::build_wall_contacts() {
    const ParticleStore& P = particles;
    const std::size_t n = P.size();
    WallContacts& W = wall_contacts_;
    std::vector<std::uint32_t> particle;
    std::vector<std::uint16_t> wall;
    std::vector<std::uint8_t> feature, law;
    for (std::size_t p = 0; p < n; ++p) {
        for (std::size_t wi = 0; wi < walls.size(); ++wi) {
            const Wall& w = walls[wi];
            for (int fi = 0; fi < w.feature_count(); ++fi) {
                const double gap = w.feature_distance(fi, P.position[p]).distance - P.radius[p];
                if (gap < neighbor.skin + range_margin_) {
                    particle.push_back(static_cast<std::uint32_t>(p));
                    wall.push_back(static_cast<std::uint16_t>(wi));
                    feature.push_back(static_cast<std::uint8_t>(fi));
                    law.push_back(
                        static_cast<std::uint8_t>(table.get(P.material[p], w.material).law));
                }
            }
        }
    }
    const std::vector<std::uint32_t> order = partition_by_law(law, W.law_begin, W.laws);
    apply_order(particle, order);
    apply_order(wall, order);
    apply_order(feature, order);
    W.particle.swap(particle);
    W.wall.swap(wall);
    W.feature.swap(feature);
    const std::size_t total = W.particle.size();
    W.xi.assign(total, Vec3{});
    W.force.assign(total, Vec3{});
    W.torque.assign(total, Vec3{});
    W.overlap.assign(total, 0.0);
    const auto lin_lo = W.law_begin[static_cast<int>(kFirstLinearLaw)];
    const auto lin_hi = W.law_begin[static_cast<int>(kLastLinearLaw) + 1];
    W.linear_base = lin_lo;
    W.lin.resize(lin_hi - lin_lo);
    for (std::uint32_t k = lin_lo; k < lin_hi; ++k) {
        const std::uint32_t p = W.particle[k];
        W.lin[k - lin_lo] = linear_coefficients(table.get(P.material[p], walls[W.wall[k]].material),
                                                P.radius[p], P.mass[p]);
    }
    size_for_batches(W.normal_state, W.normal_state_base, W.law_begin, kFirstNormalStateLaw,
                     kLastNormalStateLaw);
    size_for_batches(W.rolling_spring, W.rolling_base, W.law_begin, kFirstRollingStateLaw,
                     kLastRollingStateLaw);
    ParticleRows& rows = W.rows;
    rows.row.assign(n + 1, 0);
    for (std::size_t k = 0; k < total; ++k) ++rows.row[W.particle[k] + 1];
    for (std::size_t p = 0; p < n; ++p) rows.row[p + 1] += rows.row[p];
    rows.entry.resize(total);
    std::vector<std::uint32_t> fill(rows.row.begin(), rows.row.end() - 1);
    for (std::size_t k = 0; k < total; ++k)
        rows.entry[fill[W.particle[k]]++] = static_cast<std::uint32_t>(k);
}

void System::build_mesh_contacts() {
    const ParticleStore& P = particles;
    const std::size_t n = P.size();
    MeshContacts& M = mesh_contacts_;
    M = MeshContacts{};
    const double skin = neighbor.skin + range_margin_;
    std::vector<std::uint32_t> group_count(n + 1, 0);
    std::vector<std::uint32_t> candidate_count(n + 1, 0);
    // Triangles of wall w within r + skin of particle p, ascending, into out.
    auto gather = [&](std::size_t p, const Wall& w, std::vector<std::uint32_t>& out) {
        out.clear();
        const Vec3 c = w.rotation.transpose_times(P.position[p] - w.origin);
        const double reach = P.radius[p] + skin;
        const geometry::MeshReport& rep = w.mesh->report();
        for (int a = 0; a < 3; ++a)
            if (c[a] < rep.bounds_lo[a] - reach || c[a] > rep.bounds_hi[a] + reach) return;
        const Vec3 box{reach, reach, reach};
        w.mesh_grid->query(c - box, c + box, out);
        std::size_t kept = 0;
        for (std::uint32_t t : out)
            if (geometry::closest_feature(*w.mesh, t, c).distance2 < reach * reach) out[kept++] = t;
        out.resize(kept);
    };
    bool any_mesh = false;
    for (const Wall& w : walls) any_mesh |= w.kind == geometry::PrimitiveKind::Mesh;
    if (any_mesh) {
        parallel_region(parallel_, [&] {
            std::vector<std::uint32_t> found;
#pragma omp for schedule(dynamic, 256) nowait
            for (std::size_t p = 0; p < n; ++p) {
                std::uint32_t groups = 0, candidates = 0;
                for (const Wall& w : walls) {
                    if (w.kind != geometry::PrimitiveKind::Mesh) continue;
                    gather(p, w, found);
                    groups += !found.empty();
                    candidates += static_cast<std::uint32_t>(found.size());
                }
                group_count[p + 1] = groups;
                candidate_count[p + 1] = candidates;
            }
        });
    }
    for (std::size_t p = 0; p < n; ++p) {
        group_count[p + 1] += group_count[p];
        candidate_count[p + 1] += candidate_count[p];
    }
    const std::size_t groups = group_count[n];
    // Groups in particle order first; then stably by law.
    std::vector<std::uint32_t> particle(groups), first(groups), size(groups);
    std::vector<std::uint16_t> wall(groups);
    std::vector<std::uint32_t> candidate(candidate_count[n]);
    std::vector<std::uint8_t> law(groups);
    if (groups > 0) {
        parallel_region(parallel_, [&] {
            std::vector<std::uint32_t> found;
#pragma omp for schedule(dynamic, 256) nowait
            for (std::size_t p = 0; p < n; ++p) {
                std::uint32_t g = group_count[p], at = candidate_count[p];
                for (std::size_t wi = 0; wi < walls.size(); ++wi) {
                    const Wall& w = walls[wi];
                    if (w.kind != geometry::PrimitiveKind::Mesh) continue;
                    gather(p, w, found);
                    if (found.empty()) continue;
                    particle[g] = static_cast<std::uint32_t>(p);
                    wall[g] = static_cast<std::uint16_t>(wi);
                    law[g] = static_cast<std::uint8_t>(table.get(P.material[p], w.material).law);
                    first[g] = at;
                    size[g] = static_cast<std::uint32_t>(found.size());
                    std::copy(found.begin(), found.end(), candidate.begin() + at);
                    at += size[g];
                    ++g;
                }
            }
        });
    }
    const std::vector<std::uint32_t> order = partition_by_law(law, M.law_begin, M.laws);
    M.particle.resize(groups);
    M.wall.resize(groups);
    M.candidate_begin.assign(groups + 1, 0);
    for (std::size_t k = 0; k < groups; ++k) {
        M.particle[k] = particle[order[k]];
        M.wall[k] = wall[order[k]];
        M.candidate_begin[k + 1] = M.candidate_begin[k] + size[order[k]];
    }
    M.candidate.resize(candidate.size());
    for (std::size_t k = 0; k < groups; ++k)
        std::copy_n(candidate.begin() + first[order[k]], size[order[k]],
                    M.candidate.begin() + M.candidate_begin[k]);
    const std::size_t slots = groups * kMeshSlots;
    M.live.assign(groups, 0);
    M.xi.assign(slots, Vec3{});
    M.normal.assign(slots, Vec3{});
    M.overlap.assign(slots, 0.0);
    M.triangle.assign(slots, 0);
    M.slot_force.assign(slots, Vec3{});
    M.slot_torque.assign(slots, Vec3{});
    M.slot_point.assign(slots, Vec3{});
    M.force.assign(groups, Vec3{});
    M.torque.assign(groups, Vec3{});
    const auto lin_lo = M.law_begin[static_cast<int>(kFirstLinearLaw)];
    const auto lin_hi = M.law_begin[static_cast<int>(kLastLinearLaw) + 1];
    M.linear_base = lin_lo;
    M.lin.resize(lin_hi - lin_lo);
    for (std::uint32_t k = lin_lo; k < lin_hi; ++k) {
        const std::uint32_t p = M.particle[k];
        M.lin[k - lin_lo] = linear_coefficients(table.get(P.material[p], walls[M.wall[k]].material),
                                                P.radius[p], P.mass[p]);
    }
    size_for_batches(M.normal_state, M.normal_state_base, M.law_begin, kFirstNormalStateLaw,
                     kLastNormalStateLaw, kMeshSlots);
    size_for_batches(M.rolling_spring, M.rolling_base, M.law_begin, kFirstRollingStateLaw,
                     kLastRollingStateLaw, kMeshSlots);
    ParticleRows& rows = M.rows;
    rows.row.assign(n + 1, 0);
    for (std::size_t k = 0; k < groups; ++k) ++rows.row[M.particle[k] + 1];
    for (std::size_t p = 0; p < n; ++p) rows.row[p + 1] += rows.row[p];
    rows.entry.resize(groups);
    std::vector<std::uint32_t> fill(rows.row.begin(), rows.row.end() - 1);
    for (std::size_t k = 0; k < groups; ++k)
        rows.entry[fill[M.particle[k]]++] = static_cast<std::uint32_t>(k);
}

void System::compute_forces(double history_dt, bool forces_preset, bool defer_wall_gather) {
    const KernelContext ctx{particles, table, walls, history_dt,
                            simd_kernels && simd_kernels_supported()};
    const bool audit = energy_audit;
    if (audit) {
        pairs_.audit.resize(pairs_.size());
        wall_contacts_.audit.resize(wall_contacts_.size());
        mesh_contacts_.audit.resize(mesh_contacts_.size() * kMeshSlots);
    }
    ParticleStore& P = particles;
    const std::size_t n = P.size();
    Vec3* force = P.force.data();
    Vec3* torque = P.torque.data();
    const Vec3 g = gravity;
    if (!forces_preset) {
        parallel_region(parallel_, [&] {
#pragma omp for schedule(static) nowait
            for (std::size_t p = 0; p < n; ++p) {
                force[p] = P.mass[p] * g;
                torque[p] = Vec3{};
            }
        });
    }
    // Pair contacts, added straight into the particles. A pair of layer L
    // joins particles of layers L and L + 1, so even layers share no particle
    // with each other, nor odd ones: two phases (even, odd), each layer run by
    // one thread in list order. Every particle thus receives its terms in the
    // order (law, phase, layer, list position), whatever the thread count:
    // bitwise-identical results.
    PairContacts& C = pairs_;
    const int layers = static_cast<int>(C.layers);
    // Cost of a layer: every candidate is tested, the touching ones (as
    // counted by the previous pass) also run the law, which costs about
    // kLawCostPerCandidate tests. The estimate only decides which thread
    // runs a layer, never what the layer computes.
    // Without a team (parallel_ false) the one thread runs every layer and
    // the owners are not read.
    constexpr std::uint64_t kLawCostPerCandidate = 6;
    const std::uint64_t nt = parallel_ ? static_cast<std::uint64_t>(omp_get_max_threads()) : 1;
    const int last_law = C.laws.size > 0 ? C.laws.ids[C.laws.size - 1] : -1;
    if (nt > 1)
        for (const int l : C.laws) {
            const std::uint32_t* begin =
                C.layer_begin.data() + static_cast<std::size_t>(l) * C.layers;
            const std::uint32_t* touching =
                C.layer_touching.data() + static_cast<std::size_t>(l) * C.layers;
            int* owner = layer_owner_.data() + static_cast<std::size_t>(l) * C.layers;
            auto cost = [&](int layer) {
                return std::uint64_t{begin[layer + 1] - begin[layer]} +
                       kLawCostPerCandidate * touching[layer];
            };
            for (int phase = 0; phase < 2; ++phase) {
                // Each thread takes a contiguous run of this phase's layers holding
                // about its share of the cost: balanced, and each thread keeps
                // roughly the slab of particles its static integration loops touch,
                // so the data stays in that core's cache. All owners are fixed
                // before the threads start: a phase's pass overwrites only its own
                // layers' touching counts. (Work stealing between the runs was
                // tried and was slower: performance.md.)
                std::uint64_t phase_cost = 0;
                for (int layer = phase; layer < layers; layer += 2) phase_cost += cost(layer);
                std::uint64_t before = 0;
                for (int layer = phase; layer < layers; layer += 2) {
                    const std::uint64_t size = cost(layer);
                    // The layer goes to the thread whose share holds its middle.
                    owner[layer] = static_cast<int>(
                        std::min(nt - 1, (2 * before + size) * nt / (2 * phase_cost + 1)));
                    before += size;
                }
            }
        }
    // One parallel region for all the contacts of the step (a fork and a
    // join instead of one per phase and batch): the pair phases with a
    // barrier after each but the last, then the wall and mesh batches, which
    // write only their own slots and so need no barrier before them.
    double ratio = 0.0;
    parallel_region(parallel_, [&] {
        double mine = 0.0;  // this thread's largest overlap ratio
        const int team = omp_get_num_threads();
        const int tid = omp_get_thread_num();
        for (const int l : C.laws) {
            const LawId law = static_cast<LawId>(l);
            const std::uint32_t* begin =
                C.layer_begin.data() + static_cast<std::size_t>(l) * C.layers;
            std::uint32_t* touching =
                C.layer_touching.data() + static_cast<std::size_t>(l) * C.layers;
            const int* owner = layer_owner_.data() + static_cast<std::size_t>(l) * C.layers;
            for (int phase = 0; phase < 2; ++phase) {
                for (int layer = phase; layer < layers; layer += 2) {
                    if (owner[layer] % team != tid || begin[layer + 1] == begin[layer]) continue;
                    const RangeResult r = dispatch_pair_range(
                        law, ctx, pairs_, begin[layer], begin[layer + 1], force, torque, audit);
                    mine = std::max(mine, r.overlap_ratio);
                    touching[layer] = r.touching;
                }
                if (phase == 0 || l != last_law) {
#pragma omp barrier
                }
            }
        }
        // Wall contacts: results into slots (each batch's iterations shared
        // among the team, no barrier between batches), then each particle
        // adds its own in slot order.
        for (const int l : wall_contacts_.laws)
            mine = std::max(mine, dispatch_wall_batch(static_cast<LawId>(l), ctx, wall_contacts_,
                                                      wall_contacts_.law_begin[l],
                                                      wall_contacts_.law_begin[l + 1], audit));
        for (const int l : mesh_contacts_.laws)
            mine = std::max(mine, dispatch_mesh_batch(static_cast<LawId>(l), ctx, mesh_contacts_,
                                                      mesh_contacts_.law_begin[l],
                                                      mesh_contacts_.law_begin[l + 1], audit));
#pragma omp critical(grist_overlap_ratio)
        ratio = std::max(ratio, mine);
    });
    if (!defer_wall_gather) {
        parallel_region(parallel_, [&] {
#pragma omp for schedule(static) nowait
            for (std::size_t p = 0; p < n; ++p) gather_wall_terms(p, force[p], torque[p]);
        });
    }
    current_overlap_ratio_ = ratio;
    max_overlap_ratio_ = std::max(max_overlap_ratio_, ratio);
    accumulate_wall_loads(history_dt);
}

void System::accumulate_wall_loads(double load_dt) {
    const WallContacts& W = wall_contacts_;
    // Angular momentum balance: the wall receives -F about its origin plus the
    // reaction of every couple on the particle: -(cross(x - o, F) + T).
    // Summed in chunks of a fixed size (never depending on the thread
    // count), each chunk by one thread, then the chunks in order: the same
    // bits on any number of threads.
    constexpr std::size_t kChunk = 4096;
    const std::size_t nw = walls.size();
    const std::size_t chunks = (W.size() + kChunk - 1) / kChunk;
    wall_load_chunks_.assign(2 * nw * chunks, Vec3{});
    parallel_region(parallel_ && chunks > 1, [&] {
#pragma omp for schedule(static) nowait
        for (std::size_t c = 0; c < chunks; ++c) {
            Vec3* part = wall_load_chunks_.data() + 2 * nw * c;
            const std::size_t end = std::min(W.size(), (c + 1) * kChunk);
            for (std::size_t k = c * kChunk; k < end; ++k) {
                // Not in contact: exactly 0 (a law acting beyond contact has a
                // negative overlap at a gap and still loads the wall).
                if (W.overlap[k] == 0.0) continue;
                const std::size_t wi = W.wall[k];
                const Vec3& x = particles.position[W.particle[k]];
                part[2 * wi] -= W.force[k];
                part[2 * wi + 1] -= cross(x - walls[wi].origin, W.force[k]) + W.torque[k];
            }
        }
    });
    for (std::size_t wi = 0; wi < nw; ++wi) {
        Wall& w = walls[wi];
        w.force = w.torque = Vec3{};
        for (std::size_t c = 0; c < chunks; ++c) {
            w.force += wall_load_chunks_[2 * nw * c + 2 * wi];
            w.torque += wall_load_chunks_[2 * nw * c + 2 * wi + 1];
        }
    }
    // Mesh contacts, in group order; per triangle, the magnitudes of the
    // normal and tangential parts and their time integrals.
    const MeshContacts& M = mesh_contacts_;
    for (Wall& w : walls)
        if (w.kind == geometry::PrimitiveKind::Mesh) {
            std::fill(w.triangle_normal_force.begin(), w.triangle_normal_force.end(), 0.0);
            std::fill(w.triangle_shear_force.begin(), w.triangle_shear_force.end(), 0.0);
        }
    for (std::size_t g = 0; g < M.size(); ++g) {
        Wall& w = walls[M.wall[g]];
        const Vec3& x = particles.position[M.particle[g]];
        for (int s = 0; s < M.live[g]; ++s) {
            const std::size_t slot = g * kMeshSlots + s;
            const Vec3& f = M.slot_force[slot];
            w.force -= f;
            w.torque -= cross(x - w.origin, f) + M.slot_torque[slot];
            const double fn = -dot(f, M.normal[slot]);  // > 0 when pushing the particle off
            const double ft = norm(f + fn * M.normal[slot]);
            const std::uint32_t t = M.triangle[slot];
            w.triangle_normal_force[t] += std::fabs(fn);
            w.triangle_shear_force[t] += ft;
            w.triangle_normal_impulse[t] += std::fabs(fn) * load_dt;
            w.triangle_shear_impulse[t] += ft * load_dt;
        }
    }
    if (any_wear_) accumulate_mesh_wear(load_dt);
}

void System::accumulate_mesh_wear(double load_dt) {
    if (load_dt <= 0.0) return;
    const MeshContacts& M = mesh_contacts_;
    const ParticleStore& P = particles;
    for (std::size_t g = 0; g < M.size(); ++g) {
        Wall& w = walls[M.wall[g]];
        if (!w.wear || M.live[g] == 0) continue;
        const std::uint32_t p = M.particle[g];
        for (int s = 0; s < M.live[g]; ++s) {
            const std::size_t slot = g * kMeshSlots + s;
            const Vec3& n = M.normal[slot];
            // The relative velocity the law saw (wall_contact_geometry), from
            // the slot's overlap and contact point: recomputed here rather
            // than stored, so scenes without wear keep no per-slot array.
            const double lever = sphere_lever(P.radius[p], M.overlap[slot]);
            const Vec3 vc = P.velocity[p] + lever * cross(P.angular_velocity[p], n) -
                            w.contact_velocity_at(M.slot_point[slot], n);
            add_contact_wear(*w.wear, M.triangle[slot], M.slot_force[slot], n, vc, load_dt);
        }
    }
}

int System::deform_worn_meshes(bool only_due) {
    int moved = 0;
    for (Wall& w : walls) {
        if (!w.wear || !w.wear->settings.deform) continue;
        MeshWear& wear = *w.wear;
        if (only_due) {
            // Due once the interval has passed (to round-off in the time sum)
            // and something more has worn since the last deformation.
            if (time - wear.last_deform_time < wear.settings.deform_interval * (1.0 - 1e-9))
                continue;
            const double volume = wear_totals(wear).worn_volume;
            wear.last_deform_time = time;
            if (!(volume > wear.deformed_volume)) continue;
        }
        wear.deformed_volume = wear_totals(wear).worn_volume;
        double largest = 0.0;
        const std::vector<Vec3> vertices = move_worn_vertices(wear, &largest);
        auto mesh =
            std::make_shared<const geometry::TriangleMesh>(wear.original->with_vertices(vertices));
        w.mesh_grid = std::make_shared<const geometry::TriangleGrid>(*mesh);
        double reach = 0.0;
        for (const Vec3& v : mesh->vertices()) reach = std::max(reach, norm(v));
        w.mesh_reach = reach;
        w.mesh = std::move(mesh);
        wear.last_deform_time = time;
        wear.max_vertex_move = largest;
        ++wear.deformations;
        ++moved;
    }
    // The triangles moved: new candidate lists before the next force pass.
    if (moved) rebuild_pending_ = true;
    return moved;
}

void System::gather_wall_terms(std::size_t p, Vec3& f, Vec3& t) const {
    const WallContacts& W = wall_contacts_;
    for (std::uint32_t r = W.rows.row[p]; r < W.rows.row[p + 1]; ++r) {
        f += W.force[W.rows.entry[r]];
        t += W.torque[W.rows.entry[r]];
    }
    const MeshContacts& M = mesh_contacts_;
    for (std::uint32_t r = M.rows.row[p]; r < M.rows.row[p + 1]; ++r) {
        f += M.force[M.rows.entry[r]];
        t += M.torque[M.rows.entry[r]];
    }
}

double System::kinetic_energy() const {
    const ParticleStore& P = particles;
    double e = 0.0;
    for (std::size_t p = 0; p < P.size(); ++p)
        e += 0.5 * P.mass[p] * norm2(P.velocity[p]) +
             0.5 * norm2(P.angular_velocity[p]) / P.inv_inertia[p];
    return e;
}

std::size_t System::active_pair_contacts() const {
    std::size_t c = 0;
    for (double d : pairs_.overlap) c += d > 0.0;
    return c;
}

std::size_t System::active_wall_contacts() const {
    std::size_t c = 0;
    for (double d : wall_contacts_.overlap) c += d > 0.0;
    for (std::uint8_t live : mesh_contacts_.live) c += live;
    return c;
}

void enable_heat(System& s, HeatConduction heat, double initial_temperature) {
    const std::size_t nm = s.materials.size();
    if (heat.conductivity.size() != nm || heat.specific_heat.size() != nm)
        throw std::invalid_argument(
            "heat: one conductivity and one specific heat per material are needed (" +
            std::to_string(nm) + " materials)");
    if (heat.wall_temperature.empty())
        heat.wall_temperature.assign(s.walls.size(), HeatConduction::adiabatic());
    if (heat.wall_temperature.size() != s.walls.size())
        throw std::invalid_argument("heat: one wall temperature (or adiabatic) per wall is needed");
    if (!(initial_temperature > 0.0) || !std::isfinite(initial_temperature))
        throw std::invalid_argument("heat: the initial temperature must be a finite number > 0 K");
    s.particles.enable_temperature(initial_temperature);
    s.heat.emplace(std::move(heat));
}

}  // namespace grist

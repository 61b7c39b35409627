// The bond store of bonds.hpp: formation by a cell search, resolution of
// stable ids to indices, and the per-step bond law of force-laws.md 6.5.
#include "bonds.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "cell_grid.hpp"
#include "parallel.hpp"

namespace grist {

namespace {

// Section 5 rule 2 / 6.1.4 step 1: project a stored tangential vector onto
// the plane normal to n and restore its length.
inline Vec3 to_tangent_plane(const Vec3& v, const Vec3& n) {
    const double old2 = norm2(v);
    if (old2 == 0.0) return v;
    const Vec3 t = v - dot(v, n) * n;
    const double new2 = norm2(t);
    return new2 > 0.0 ? std::sqrt(old2 / new2) * t : Vec3{};
}

template <class T>
void keep_order(std::vector<T>& v, const std::vector<std::uint32_t>& order) {
    std::vector<T> tmp(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) tmp[k] = v[order[k]];
    v.swap(tmp);
}

template <class T>
void drop(std::vector<T>& v, const std::vector<std::uint8_t>& flag) {
    std::size_t w = 0;
    for (std::size_t k = 0; k < v.size(); ++k)
        if (!flag[k]) v[w++] = v[k];
    v.resize(w);
}

}  // namespace

double bond_area(double bond_radius) {
    return std::numbers::pi * bond_radius * bond_radius;
}

double bond_polar_moment(double bond_radius) {
    const double r2 = bond_radius * bond_radius;
    return 0.5 * std::numbers::pi * r2 * r2;
}

double bond_period(const BondParams& b, double mass, double radius) {
    const double area = bond_area(b.radius_ratio * radius);
    const double omega2 = std::max(2.0 * b.normal_stiffness, 7.0 * b.shear_stiffness) * area / mass;
    return std::numbers::pi / std::sqrt(omega2);
}

void BondStore::configure(std::size_t material_count, std::vector<BondParams> params) {
    count_ = material_count;
    params_ = std::move(params);
    enabled_ = false;
    pending_times_.clear();
    for (const BondParams& b : params_) {
        if (!b.enabled) continue;
        enabled_ = true;
        pending_times_.push_back(b.formation_time);
    }
    std::sort(pending_times_.begin(), pending_times_.end());
    pending_times_.erase(std::unique(pending_times_.begin(), pending_times_.end()),
                         pending_times_.end());
}

std::size_t BondStore::form_due(const ParticleStore& P, double time) {
    if (pending_times_.empty() || pending_times_.front() > time) return 0;
    std::vector<double> due;
    while (!pending_times_.empty() && pending_times_.front() <= time) {
        due.push_back(pending_times_.front());
        pending_times_.erase(pending_times_.begin());
    }
    auto forms = [&](std::uint16_t a, std::uint16_t b) {
        const BondParams& bp = params(a, b);
        return bp.enabled && std::find(due.begin(), due.end(), bp.formation_time) != due.end();
    };
    const std::size_t n = P.size();
    if (n < 2) return 0;
    // Cell grid of edge 2 c_max r_max: every pair whose contact-radius
    // spheres overlap lies in neighbouring cells.
    double c_max = 1.0, r_max = 0.0;
    for (const BondParams& b : params_)
        if (b.enabled) c_max = std::max(c_max, b.contact_radius_ratio);
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (std::size_t p = 0; p < n; ++p) {
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], P.position[p][a]);
            hi[a] = std::max(hi[a], P.position[p][a]);
        }
        r_max = std::max(r_max, P.radius[p]);
    }
    const double cell = coarsened_cell_size(lo, hi, std::max(2.0 * c_max * r_max, 1e-12), n);
    std::array<std::int64_t, 3> dims{};
    for (int a = 0; a < 3; ++a)
        dims[a] = static_cast<std::int64_t>(std::floor((hi[a] - lo[a]) / cell)) + 1;
    auto coord = [&](const Vec3& x, int a) {
        return std::clamp(static_cast<std::int64_t>((x[a] - lo[a]) / cell), std::int64_t{0},
                          dims[a] - 1);
    };
    auto key_of = [&](std::int64_t cx, std::int64_t cy, std::int64_t cz) {
        return static_cast<std::uint64_t>((cz * dims[1] + cy) * dims[0] + cx);
    };
    std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted(n);
    for (std::size_t p = 0; p < n; ++p)
        sorted[p] = {
            key_of(coord(P.position[p], 0), coord(P.position[p], 1), coord(P.position[p], 2)),
            static_cast<std::uint32_t>(p)};
    std::sort(sorted.begin(), sorted.end());

    const std::size_t before = size();
    for (std::size_t a = 0; a < n; ++a) {
        const Vec3& xa = P.position[a];
        const std::int64_t c[3] = {coord(xa, 0), coord(xa, 1), coord(xa, 2)};
        for (std::int64_t dz = -1; dz <= 1; ++dz)
            for (std::int64_t dy = -1; dy <= 1; ++dy)
                for (std::int64_t dx = -1; dx <= 1; ++dx) {
                    const std::int64_t x = c[0] + dx, y = c[1] + dy, z = c[2] + dz;
                    if (x < 0 || y < 0 || z < 0 || x >= dims[0] || y >= dims[1] || z >= dims[2])
                        continue;
                    const std::uint64_t key = key_of(x, y, z);
                    auto it = std::lower_bound(sorted.begin(), sorted.end(),
                                               std::pair<std::uint64_t, std::uint32_t>{key, 0});
                    for (; it != sorted.end() && it->first == key; ++it) {
                        const std::uint32_t b = it->second;
                        if (P.id[b] <= P.id[a] || !forms(P.material[a], P.material[b])) continue;
                        const BondParams& bp = params(P.material[a], P.material[b]);
                        const double reach = bp.contact_radius_ratio * (P.radius[a] + P.radius[b]);
                        if (norm2(P.position[b] - xa) >= reach * reach) continue;
                        // 6.5: a new bond starts with zero force and moment.
                        id_i.push_back(P.id[a]);
                        id_j.push_back(P.id[b]);
                        i.push_back(static_cast<std::uint32_t>(a));
                        j.push_back(b);
                        radius.push_back(bp.radius_ratio * std::min(P.radius[a], P.radius[b]));
                        pair.push_back(
                            static_cast<std::uint32_t>(P.material[a] * count_ + P.material[b]));
                        normal_force.push_back(0.0);
                        shear_force.push_back(Vec3{});
                        twist_moment.push_back(0.0);
                        bending_moment.push_back(Vec3{});
                        normal_stress.push_back(0.0);
                        shear_stress.push_back(0.0);
                    }
                }
    }
    const std::size_t added = size() - before;
    formed_ += added;
    // Bond order = (id_i, id_j): fixed by the particles alone.
    std::vector<std::uint32_t> order(size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<std::uint32_t>(k);
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return id_i[a] != id_i[b] ? id_i[a] < id_i[b] : id_j[a] < id_j[b];
    });
    keep_order(id_i, order);
    keep_order(id_j, order);
    keep_order(i, order);
    keep_order(j, order);
    keep_order(radius, order);
    keep_order(pair, order);
    keep_order(normal_force, order);
    keep_order(shear_force, order);
    keep_order(twist_moment, order);
    keep_order(bending_moment, order);
    keep_order(normal_stress, order);
    keep_order(shear_stress, order);
    build_rows(n);
    return added;
}

void BondStore::resolve(const ParticleStore& P) {
    if (empty()) return;
    ParticleId id_count = 0;
    for (ParticleId id : P.id) id_count = std::max(id_count, id + 1);
    for (std::size_t k = 0; k < size(); ++k)
        id_count = std::max({id_count, id_i[k] + 1, id_j[k] + 1});
    constexpr std::uint32_t kGone = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> index_of(static_cast<std::size_t>(id_count), kGone);
    for (std::size_t p = 0; p < P.size(); ++p) index_of[P.id[p]] = static_cast<std::uint32_t>(p);
    std::vector<std::uint8_t> gone(size(), 0);
    std::size_t lost = 0;
    for (std::size_t k = 0; k < size(); ++k) {
        i[k] = index_of[id_i[k]];
        j[k] = index_of[id_j[k]];
        gone[k] = i[k] == kGone || j[k] == kGone;
        lost += gone[k];
    }
    if (lost) {
        erase_flagged(gone);
        broken_ += lost;
    }
    build_rows(P.size());
}

double BondStore::stored_energy(std::size_t k) const {
    const BondParams& bp = params_[pair[k]];
    const double area = bond_area(radius[k]);
    const double polar = bond_polar_moment(radius[k]);
    const double k_n = bp.normal_stiffness * area, k_t = bp.shear_stiffness * area;
    const double k_twist = bp.shear_stiffness * polar, k_bend = bp.normal_stiffness * 0.5 * polar;
    auto half_over = [](double f2, double stiffness) {
        return stiffness > 0.0 ? 0.5 * f2 / stiffness : 0.0;
    };
    return half_over(normal_force[k] * normal_force[k], k_n) +
           half_over(norm2(shear_force[k]), k_t) +
           half_over(twist_moment[k] * twist_moment[k], k_twist) +
           half_over(norm2(bending_moment[k]), k_bend);
}

double BondStore::stored_energy() const {
    double e = 0.0;
    for (std::size_t k = 0; k < size(); ++k) e += stored_energy(k);
    return e;
}

void BondStore::apply(ParticleStore& P, double dt, bool parallel, double* broken_energy) {
    const std::size_t nb = size();
    if (nb == 0) return;
    force_j_.resize(nb);
    torque_i_.resize(nb);
    torque_j_.resize(nb);
    broke_.assign(nb, 0);
    const Vec3* x = P.position.data();
    const Vec3* v = P.velocity.data();
    const Vec3* w = P.angular_velocity.data();
    const double* rad = P.radius.data();
    std::size_t breaks = 0;
    parallel_region(parallel, [&] {
        const double step = dt;  // a copy: stores into the bond arrays could alias a reference
#pragma omp for schedule(static) reduction(+ : breaks) nowait
        for (std::size_t k = 0; k < nb; ++k) {
            const std::uint32_t a = i[k], b = j[k];
            const BondParams& bp = params_[pair[k]];
            // Geometry (force-laws.md section 1): n from i to j, lever arms to
            // the contact point R - delta/2 (delta < 0 across a gap).
            const Vec3 d = x[b] - x[a];
            const double dist = norm(d);
            const Vec3 n = dist > 0.0 ? (1.0 / dist) * d : Vec3{1, 0, 0};
            const double delta = rad[a] + rad[b] - dist;
            const Vec3 r_ic = (rad[a] - 0.5 * delta) * n;
            const Vec3 r_jc = -(rad[b] - 0.5 * delta) * n;
            // 6.5: motion of j relative to i at the bond.
            const Vec3 v_rel = (v[b] + cross(w[b], r_jc)) - (v[a] + cross(w[a], r_ic));
            const Vec3 w_rel = w[b] - w[a];
            const double v_n = dot(v_rel, n);
            const Vec3 v_t = v_rel - v_n * n;
            const double w_n = dot(w_rel, n);
            const Vec3 w_t = w_rel - w_n * n;
            const double rb = radius[k];
            const double area = bond_area(rb);
            const double polar = bond_polar_moment(rb);
            // 6.5 incremental update; the vector parts first rotate into the
            // current tangent plane (section 5 rule 2).
            normal_force[k] += -bp.normal_stiffness * area * v_n * step;
            shear_force[k] =
                to_tangent_plane(shear_force[k], n) - (bp.shear_stiffness * area * step) * v_t;
            twist_moment[k] += -bp.shear_stiffness * polar * w_n * step;
            bending_moment[k] = to_tangent_plane(bending_moment[k], n) -
                                (bp.normal_stiffness * 0.5 * polar * step) * w_t;
            // 6.5 breakage: sigma = -f_n/A + 2 |M_t| R_B / J, tau = |F_t|/A + |m_n| R_B / J.
            const double sigma =
                -normal_force[k] / area + 2.0 * norm(bending_moment[k]) * rb / polar;
            const double tau =
                norm(shear_force[k]) / area + std::fabs(twist_moment[k]) * rb / polar;
            normal_stress[k] = sigma;
            shear_stress[k] = tau;
            const bool broken = sigma >= bp.normal_strength || tau >= bp.shear_strength;
            broke_[k] = broken;
            breaks += broken;
            // 6.5 torques: the couple of the bond force about each centre plus
            // the bond moments; j receives F and M, i the opposite.
            const Vec3 force = normal_force[k] * n + shear_force[k];
            const Vec3 moment = twist_moment[k] * n + bending_moment[k];
            force_j_[k] = force;
            torque_j_[k] = cross(r_jc, force) + moment;
            torque_i_[k] = cross(r_ic, -force) - moment;
        }
    });
    // Each particle adds its intact bonds in bond order.
    Vec3* f = P.force.data();
    Vec3* t = P.torque.data();
    const std::size_t rows = row_.size() - 1;
    parallel_region(parallel, [&] {
#pragma omp for schedule(static) nowait
        for (std::size_t p = 0; p < rows; ++p) {
            for (std::uint32_t r = row_[p]; r < row_[p + 1]; ++r) {
                const std::uint32_t e = entry_[r];
                const std::uint32_t k = e >> 1;
                if (broke_[k]) continue;
                if (e & 1u) {
                    f[p] += force_j_[k];
                    t[p] += torque_j_[k];
                } else {
                    f[p] -= force_j_[k];
                    t[p] += torque_i_[k];
                }
            }
        }
    });
    if (breaks) {
        if (broken_energy)
            for (std::size_t k = 0; k < nb; ++k)
                if (broke_[k]) *broken_energy += stored_energy(k);
        // 6.5: a broken bond is removed permanently.
        erase_flagged(broke_);
        broken_ += breaks;
        build_rows(rows);
    }
}

void BondStore::erase_flagged(const std::vector<std::uint8_t>& flag) {
    drop(id_i, flag);
    drop(id_j, flag);
    drop(i, flag);
    drop(j, flag);
    drop(radius, flag);
    drop(pair, flag);
    drop(normal_force, flag);
    drop(shear_force, flag);
    drop(twist_moment, flag);
    drop(bending_moment, flag);
    drop(normal_stress, flag);
    drop(shear_stress, flag);
}

void BondStore::build_rows(std::size_t particle_count) {
    row_.assign(particle_count + 1, 0);
    for (std::size_t k = 0; k < size(); ++k) {
        ++row_[i[k] + 1];
        ++row_[j[k] + 1];
    }
    for (std::size_t p = 0; p < particle_count; ++p) row_[p + 1] += row_[p];
    entry_.resize(2 * size());
    std::vector<std::uint32_t> fill(row_.begin(), row_.end() - 1);
    for (std::size_t k = 0; k < size(); ++k) {
        entry_[fill[i[k]]++] = static_cast<std::uint32_t>(2 * k);
        entry_[fill[j[k]]++] = static_cast<std::uint32_t>(2 * k + 1);
    }
}

}  // namespace grist

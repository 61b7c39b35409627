// Bonded particles (force-laws.md 6.5, Potyondy & Cundall 2004 in EDEM's
// form): a store of the bonds between particle pairs, formed once at each
// material pair's formation time between the particles whose "contact
// radius" spheres overlap, advanced incrementally every step, acting in
// addition to the pair's contact law, and broken for good when the normal or
// shear stress reaches the pair's strength. It lives beside the contact lists
// (contacts.hpp) because a bond is not a contact: it has no neighbour-list
// candidate, survives without overlap and never re-forms. A scene without
// bonds leaves the store empty and the step skips it with one branch.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "particles.hpp"
#include "vec3.hpp"

namespace grist {

// The bond block of one material pair (scene key interactions[].bond).
struct BondParams {
    bool enabled = false;
    double radius_ratio = 1.0;          // R_B = radius_ratio min(R_i, R_j), in (0, 1]
    double contact_radius_ratio = 1.0;  // bonded when |x_j - x_i| < ratio (R_i + R_j), >= 1
    double normal_stiffness = 0.0;      // S_n, N/m^3
    double shear_stiffness = 0.0;       // S_t, N/m^3
    double normal_strength = 0.0;       // sigma_max, Pa
    double shear_strength = 0.0;        // tau_max, Pa
    double formation_time = 0.0;        // t_bond, s
};

// Cross-section constants of a bond of radius R_B (force-laws.md 6.5):
// A = pi R_B^2, J = pi R_B^4 / 2 (bending uses I = J / 2).
double bond_area(double bond_radius);
double bond_polar_moment(double bond_radius);

// The half period pi / omega of the stiffest bond mode of two equal spheres
// of mass m and radius r bonded with R_B = radius_ratio r: the normal mode
// omega^2 = 2 S_n A / m and the shear-rotation mode omega^2 = 7 S_t A / m
// (1/m_t = 7/m, force-laws.md section 4). The time-step rules treat it like
// a contact time (build_system.cpp).
double bond_period(const BondParams& b, double mass, double radius);

class BondStore {
  public:
    // Bond parameters of every ordered material pair, params[a * count + b]
    // (symmetric). Bonds form only for the enabled pairs.
    void configure(std::size_t material_count, std::vector<BondParams> params);
    // Whether any material pair bonds: the only test a step without bonds makes.
    bool enabled() const { return enabled_; }
    const BondParams& params(std::uint16_t a, std::uint16_t b) const {
        return params_[a * count_ + b];
    }

    std::size_t size() const { return id_i.size(); }
    bool empty() const { return id_i.empty(); }
    std::uint64_t formed_count() const { return formed_; }  // bonds created so far
    std::uint64_t broken_count() const {
        return broken_;
    }  // broken by stress or by a removed particle

    // Forms the bonds of every pair whose formation time is <= time and
    // was not reached before (a cell search over the particles, no O(N^2)).
    // Indices must be current. Returns the number of new bonds.
    std::size_t form_due(const ParticleStore& P, double time);
    // Maps the stable ids to the current particle indices after a re-sort
    // or removal (System::rebuild); a bond whose particle is gone breaks.
    void resolve(const ParticleStore& P);
    // One step of every bond (force-laws.md 6.5): rotate the stored vectors
    // into the current tangent plane, add the increments over dt, test the
    // strengths, add the forces and torques of the intact bonds to the
    // particles and remove the broken bonds. Per-bond results are computed in
    // parallel into per-bond arrays, then each particle adds its bonds' terms
    // in bond order: the same bits on any thread count.
    // With `broken_energy` (energy audit) it also adds the stored energy of
    // each bond that breaks, in bond order.
    void apply(ParticleStore& P, double dt, bool parallel, double* broken_energy = nullptr);

    // Energy audit: the elastic energy bond k holds (force-laws.md 6.5, each
    // incremental spring with constant stiffness holds force^2 / (2 k)):
    // f_n^2/(2 S_n A) + |F_t|^2/(2 S_t A) + m_n^2/(2 S_t J) + |M_t|^2/(2 S_n J/2);
    // and the sum over all bonds in bond order.
    double stored_energy(std::size_t k) const;
    double stored_energy() const;

    // Per bond, sorted by (id_i, id_j), id_i < id_j. Forces and moments act
    // on j; i receives the opposite (force-laws.md 6.5).
    std::vector<ParticleId> id_i, id_j;
    std::vector<std::uint32_t> i, j;   // current particle indices
    std::vector<double> radius;        // R_B, m
    std::vector<std::uint32_t> pair;   // a * material_count + b of the pair's params
    std::vector<double> normal_force;  // f_n, N, along n (compression > 0, tension < 0)
    std::vector<Vec3> shear_force;     // F_t, N, in the tangent plane
    std::vector<double> twist_moment;  // m_n, N m, about n
    std::vector<Vec3> bending_moment;  // M_t, N m, in the tangent plane
    // Stresses of the last pass (force-laws.md 6.5 breakage criteria), Pa.
    std::vector<double> normal_stress;  // sigma = -f_n/A + 2 |M_t| R_B / J
    std::vector<double> shear_stress;   // tau = |F_t|/A + |m_n| R_B / J

  private:
    void erase_flagged(const std::vector<std::uint8_t>& flag);
    void build_rows(std::size_t particle_count);

    std::size_t count_ = 0;
    std::vector<BondParams> params_;
    bool enabled_ = false;
    std::vector<double> pending_times_;  // distinct formation times not reached yet, ascending
    std::uint64_t formed_ = 0;
    std::uint64_t broken_ = 0;
    // Scratch of apply(): per-bond results and the per-particle rows
    // (entry = 2 k + 1 when the particle is j of bond k, 2 k when it is i).
    std::vector<Vec3> force_j_, torque_i_, torque_j_;
    std::vector<std::uint8_t> broke_;
    std::vector<std::uint32_t> row_, entry_;
};

}  // namespace grist

// The particle store: one contiguous array per field (structure of arrays) so
// the force and integration loops stream through exactly the fields they use.
// Particles are identified by a stable id that never changes while the store
// is re-sorted for locality; contact history is keyed by these ids.
// Non-spherical particles will add orientation and body-frame inertia arrays
// beside these; spheres keep the scalar inverse inertia below.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "vec3.hpp"

namespace grist {

using ParticleId = std::uint64_t;

struct ParticleStore {
    std::vector<ParticleId> id;
    std::vector<Vec3> position;          // m
    std::vector<Vec3> velocity;          // m/s
    std::vector<Vec3> angular_velocity;  // rad/s
    std::vector<Vec3> force;             // N, sum of contact and body forces
    std::vector<Vec3> torque;            // N m, about the particle centre
    // (dt/2) F/m of the step's opening half kick: added to the half-step
    // velocity it predicts v(t + dt), which the dashpots use (System::step).
    std::vector<Vec3> half_kick;      // m/s
    std::vector<double> radius;       // m
    std::vector<double> mass;         // kg
    std::vector<double> inv_mass;     // 1/kg
    std::vector<double> inv_inertia;  // 1/(kg m^2), sphere: 1/((2/5) m R^2)
    std::vector<std::uint16_t> material;
    // Heat conduction only (engine/heat.hpp, force-laws.md 6.6): without it
    // `thermal` is false and both arrays stay empty (no memory, no cost).
    bool thermal = false;
    std::vector<double> temperature;  // K
    std::vector<double> heat_flow;    // W into the particle, scratch of the conduction pass

    std::size_t size() const { return id.size(); }
    bool empty() const { return id.empty(); }

    // Appends a solid sphere of the given density (kg/m^3); `initial_temperature`
    // (K) is kept only when the store is thermal.
    void add_sphere(ParticleId pid, const Vec3& x, const Vec3& v, const Vec3& omega, double r,
                    std::uint16_t mat, double density, double initial_temperature = 0.0);

    // Makes the store thermal: every particle present gets `temperature` (K).
    void enable_temperature(double temperature);

    // Reorders every field so that new index k holds old index order[k].
    void permute(const std::vector<std::uint32_t>& order);

    // Removes the particles whose flag is non-zero, keeping the order of the
    // rest. Returns how many were removed.
    std::size_t remove_flagged(const std::vector<std::uint8_t>& flag);

    void reserve(std::size_t n);
};

}  // namespace grist

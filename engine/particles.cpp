// Particle store bookkeeping: insertion, permutation for spatial sorting and
// removal of particles that left the domain.
#include "particles.hpp"

#include <numbers>

namespace grist {

void ParticleStore::add_sphere(ParticleId pid, const Vec3& x, const Vec3& v, const Vec3& omega,
                               double r, std::uint16_t mat, double density,
                               double initial_temperature) {
    const double m = density * (4.0 / 3.0) * std::numbers::pi * r * r * r;
    id.push_back(pid);
    position.push_back(x);
    velocity.push_back(v);
    angular_velocity.push_back(omega);
    force.push_back(Vec3{});
    torque.push_back(Vec3{});
    half_kick.push_back(Vec3{});
    radius.push_back(r);
    mass.push_back(m);
    inv_mass.push_back(1.0 / m);
    inv_inertia.push_back(1.0 / (0.4 * m * r * r));  // solid sphere I = (2/5) m R^2
    material.push_back(mat);
    if (thermal) {
        temperature.push_back(initial_temperature);
        heat_flow.push_back(0.0);
    }
}

void ParticleStore::enable_temperature(double t) {
    thermal = true;
    temperature.assign(size(), t);
    heat_flow.assign(size(), 0.0);
}

namespace {
template <class T>
void apply_order(std::vector<T>& field, const std::vector<std::uint32_t>& order) {
    std::vector<T> tmp(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) tmp[k] = field[order[k]];
    field.swap(tmp);
}
template <class T>
void drop_flagged(std::vector<T>& field, const std::vector<std::uint8_t>& flag) {
    std::size_t w = 0;
    for (std::size_t k = 0; k < field.size(); ++k)
        if (!flag[k]) field[w++] = field[k];
    field.resize(w);
}
}  // namespace

template <class F>
static void for_each_field(ParticleStore& s, F&& f) {
    f(s.id);
    f(s.position);
    f(s.velocity);
    f(s.angular_velocity);
    f(s.force);
    f(s.torque);
    f(s.half_kick);
    f(s.radius);
    f(s.mass);
    f(s.inv_mass);
    f(s.inv_inertia);
    f(s.material);
    if (s.thermal) {
        f(s.temperature);
        f(s.heat_flow);
    }
}

void ParticleStore::permute(const std::vector<std::uint32_t>& order) {
    for_each_field(*this, [&](auto& field) { apply_order(field, order); });
}

std::size_t ParticleStore::remove_flagged(const std::vector<std::uint8_t>& flag) {
    const std::size_t before = size();
    for_each_field(*this, [&](auto& field) { drop_flagged(field, flag); });
    return before - size();
}

void ParticleStore::reserve(std::size_t n) {
    for_each_field(*this, [&](auto& field) { field.reserve(n); });
}

}  // namespace grist

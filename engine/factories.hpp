// Particle factories: size distributions, regions, filling a region without
// overlaps (random sequential addition, largest first), and stream insertion
// at a mass rate. All are driven by a seeded Rng, so a scene and seed always
// give the same particles.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rng.hpp"
#include "vec3.hpp"

namespace grist {

class System;

enum class SizeKind { Constant, Uniform, Normal, Lognormal, Discrete };

// Radius distribution. Constant, Uniform, Normal and Lognormal are by number
// (Normal and Lognormal truncated to [min, max]); Discrete radii are drawn so
// that each size's share of the mass equals its mass fraction (number
// probability proportional to fraction / r^3).
struct SizeDistribution {
    SizeKind kind = SizeKind::Constant;
    double value = 0.0;
    double min = 0.0, max = 0.0;
    double mean = 0.0, std_dev = 0.0;  // normal
    double median = 0.0, sigma = 0.0;  // lognormal: median exp(mu), sigma of ln r
    std::vector<double> values, mass_fractions;

    double sample(Rng& rng) const;
    double smallest() const;
    double largest() const;
};

struct Region {
    enum class Kind { Box, Cylinder } kind = Kind::Box;
    Vec3 min{}, max{};
    Vec3 center{}, axis{0, 0, 1};
    double radius = 0.0, length = 0.0;

    double volume() const;
    void bounds(Vec3& lo, Vec3& hi) const;
    // A random centre for a sphere of radius r lying wholly inside; false when
    // the sphere cannot fit.
    bool sample_centre(double r, Rng& rng, Vec3& out) const;
};

struct FillRequest {
    Region region;
    SizeDistribution size;
    std::uint16_t material = 0;
    Vec3 velocity{};
    std::optional<std::uint64_t> count;
    std::optional<double> solid_fraction;
    double temperature = 0.0;  // K, initial temperature (used only when heat is on)
};

// Places the requested particles into the system without overlapping each
// other or particles already there. Throws std::runtime_error explaining how
// far it got when the region cannot take them.
std::size_t fill_region(System& system, const FillRequest& request, Rng& rng);

struct StreamRequest {
    Region region;
    SizeDistribution size;
    std::uint16_t material = 0;
    Vec3 velocity{};
    double mass_rate = 0.0;  // kg/s
    double start = 0.0, stop = 1e300;
    double temperature = 0.0;  // K, of the inserted particles (used only when heat is on)
};

// Inserts particles at a mass rate while start <= t < stop. Call once per
// step (System::before_step); placements are grouped into events at most
// every kStreamEventInterval of simulated time, so the neighbour list is not
// rebuilt every step. Mass that could not be placed because the
// region was full is carried over and reported as the backlog.
inline constexpr double kStreamEventInterval = 1e-3;  // s

class StreamInserter {
  public:
    StreamInserter(StreamRequest request, std::uint64_t seed);
    void operator()(System& system);
    std::uint64_t inserted() const { return inserted_; }
    double backlog_mass() const { return due_mass_; }
    const StreamRequest& request() const { return request_; }

  private:
    StreamRequest request_;
    Rng rng_;
    double due_mass_ = 0.0;
    double next_radius_ = 0.0;
    std::uint64_t inserted_ = 0;
    double last_event_time_ = -1e300;
};

}  // namespace grist

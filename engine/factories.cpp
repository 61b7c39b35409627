// Particle factories: sampling sizes, placing spheres without overlap with a
// uniform placement grid, and stream insertion.
#include "factories.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "system.hpp"

namespace grist {

double SizeDistribution::sample(Rng& rng) const {
    switch (kind) {
        case SizeKind::Constant:
            return value;
        case SizeKind::Uniform:
            return rng.uniform(min, max);
        case SizeKind::Normal:
            for (int k = 0; k < 10000; ++k) {
                const double r = mean + std_dev * rng.normal();
                if (r >= min && r <= max) return r;
            }
            return std::clamp(mean, min, max);
        case SizeKind::Lognormal:
            for (int k = 0; k < 10000; ++k) {
                const double r = median * std::exp(sigma * rng.normal());
                if (r >= min && r <= max) return r;
            }
            return std::clamp(median, min, max);
        case SizeKind::Discrete: {
            double total = 0.0;
            for (std::size_t k = 0; k < values.size(); ++k)
                total += mass_fractions[k] / (values[k] * values[k] * values[k]);
            double u = rng.uniform() * total;
            for (std::size_t k = 0; k < values.size(); ++k) {
                u -= mass_fractions[k] / (values[k] * values[k] * values[k]);
                if (u < 0.0) return values[k];
            }
            return values.back();
        }
    }
    return value;
}

double SizeDistribution::smallest() const {
    switch (kind) {
        case SizeKind::Constant:
            return value;
        case SizeKind::Discrete: {
            double r = 1e300;
            for (std::size_t k = 0; k < values.size(); ++k)
                if (mass_fractions[k] > 0.0) r = std::min(r, values[k]);
            return r;
        }
        default:
            return min;
    }
}

double SizeDistribution::largest() const {
    switch (kind) {
        case SizeKind::Constant:
            return value;
        case SizeKind::Discrete: {
            double r = 0.0;
            for (std::size_t k = 0; k < values.size(); ++k)
                if (mass_fractions[k] > 0.0) r = std::max(r, values[k]);
            return r;
        }
        default:
            return max;
    }
}

double Region::volume() const {
    if (kind == Kind::Box) {
        const Vec3 s = max - min;
        return s.x * s.y * s.z;
    }
    return std::numbers::pi * radius * radius * length;
}

void Region::bounds(Vec3& lo, Vec3& hi) const {
    if (kind == Kind::Box) {
        lo = min;
        hi = max;
        return;
    }
    // Bounding box of a cylinder: end-cap discs swept along the axis.
    for (int a = 0; a < 3; ++a) {
        const double spread = radius * std::sqrt(std::max(0.0, 1.0 - axis[a] * axis[a]));
        const double half = 0.5 * length * std::fabs(axis[a]);
        lo[a] = center[a] - half - spread;
        hi[a] = center[a] + half + spread;
    }
}

bool Region::sample_centre(double r, Rng& rng, Vec3& out) const {
    if (kind == Kind::Box) {
        for (int a = 0; a < 3; ++a)
            if (max[a] - min[a] < 2.0 * r) return false;
        out = {rng.uniform(min.x + r, max.x - r), rng.uniform(min.y + r, max.y - r),
               rng.uniform(min.z + r, max.z - r)};
        return true;
    }
    if (radius < r || length < 2.0 * r) return false;
    const double rho = (radius - r) * std::sqrt(rng.uniform());
    const double phi = 2.0 * std::numbers::pi * rng.uniform();
    const double z = rng.uniform(-0.5 * length + r, 0.5 * length - r);
    const Mat3 frame = frame_with_z_axis(axis);
    out = center + frame * Vec3{rho * std::cos(phi), rho * std::sin(phi), z};
    return true;
}

namespace {

// Uniform grid of sphere indices over a box, for overlap checks while
// placing particles (set-up only; not used by the time loop).
class PlacementGrid {
  public:
    PlacementGrid(const Vec3& lo, const Vec3& hi, double cell) : lo_(lo), cell_(cell) {
        for (int a = 0; a < 3; ++a)
            dims_[a] = std::max(1, static_cast<int>(std::ceil((hi[a] - lo[a]) / cell)));
        items_.resize(static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2]);
    }
    void add(const Vec3& x, double r) {
        centres_.push_back(x);
        radii_.push_back(r);
        items_[index(x)].push_back(static_cast<std::uint32_t>(centres_.size() - 1));
    }
    bool overlaps(const Vec3& x, double r) const {
        int c[3];
        coords(x, c);
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int cx = c[0] + dx, cy = c[1] + dy, cz = c[2] + dz;
                    if (cx < 0 || cy < 0 || cz < 0 || cx >= dims_[0] || cy >= dims_[1] ||
                        cz >= dims_[2])
                        continue;
                    for (std::uint32_t k :
                         items_[(static_cast<std::size_t>(cz) * dims_[1] + cy) * dims_[0] + cx]) {
                        const double reach = r + radii_[k];
                        if (norm2(centres_[k] - x) < reach * reach) return true;
                    }
                }
        return false;
    }

  private:
    void coords(const Vec3& x, int c[3]) const {
        for (int a = 0; a < 3; ++a)
            c[a] =
                std::clamp(static_cast<int>(std::floor((x[a] - lo_[a]) / cell_)), 0, dims_[a] - 1);
    }
    std::size_t index(const Vec3& x) const {
        int c[3];
        coords(x, c);
        return (static_cast<std::size_t>(c[2]) * dims_[1] + c[1]) * dims_[0] + c[0];
    }
    Vec3 lo_;
    double cell_;
    int dims_[3]{};
    std::vector<std::vector<std::uint32_t>> items_;
    std::vector<Vec3> centres_;
    std::vector<double> radii_;
};

double sphere_volume(double r) {
    return (4.0 / 3.0) * std::numbers::pi * r * r * r;
}

// A grid over the region (grown by the largest radius that can touch it)
// holding the system's particles that could overlap new ones.
PlacementGrid grid_with_existing(const System& system, const Region& region, double r_new_max) {
    Vec3 lo, hi;
    region.bounds(lo, hi);
    double r_old_max = 0.0;
    for (double r : system.particles.radius) r_old_max = std::max(r_old_max, r);
    const double grow = r_new_max + r_old_max;
    lo -= Vec3{grow, grow, grow};
    hi += Vec3{grow, grow, grow};
    PlacementGrid grid(lo, hi, std::max(2.0 * std::max(r_new_max, r_old_max), 1e-9));
    const ParticleStore& P = system.particles;
    for (std::size_t p = 0; p < P.size(); ++p) {
        const Vec3& x = P.position[p];
        if (x.x >= lo.x && x.y >= lo.y && x.z >= lo.z && x.x <= hi.x && x.y <= hi.y && x.z <= hi.z)
            grid.add(x, P.radius[p]);
    }
    return grid;
}

}  // namespace

std::size_t fill_region(System& system, const FillRequest& req, Rng& rng) {
    // Draw every radius first, then place the largest first: small spheres
    // fit in the gaps big ones leave, the reverse does not hold.
    std::vector<double> radii;
    if (req.count) {
        radii.reserve(*req.count);
        for (std::uint64_t k = 0; k < *req.count; ++k) radii.push_back(req.size.sample(rng));
    } else {
        const double target = *req.solid_fraction * req.region.volume();
        double volume = 0.0;
        while (volume < target) {
            const double r = req.size.sample(rng);
            const double v = sphere_volume(r);
            if (volume + 0.5 * v > target) break;
            radii.push_back(r);
            volume += v;
        }
    }
    std::sort(radii.begin(), radii.end(), [](double a, double b) { return a > b; });
    const double r_max = radii.empty() ? 0.0 : radii.front();
    PlacementGrid grid = grid_with_existing(system, req.region, r_max);

    const std::uint64_t budget = 1000000 + 4000 * static_cast<std::uint64_t>(radii.size());
    std::uint64_t attempts = 0;
    std::size_t placed = 0;
    for (double r : radii) {
        bool done = false;
        while (!done && attempts < budget) {
            ++attempts;
            Vec3 x;
            if (!req.region.sample_centre(r, rng, x)) break;
            if (grid.overlaps(x, r) || system.overlaps_wall(x, r)) continue;
            grid.add(x, r);
            system.add_sphere(x, req.velocity, Vec3{}, r, req.material, req.temperature);
            done = true;
        }
        if (!done) {
            std::ostringstream msg;
            msg << "placed only " << placed << " of " << radii.size()
                << " particles without overlap (radius " << r << " m did not fit after " << attempts
                << " attempts); lower the count or solid_fraction (random packing without overlap "
                   "tops out near 0.38 for equal spheres) or enlarge the region";
            throw std::runtime_error(msg.str());
        }
        ++placed;
    }
    return placed;
}

StreamInserter::StreamInserter(StreamRequest request, std::uint64_t seed)
    : request_(std::move(request)), rng_(seed) {
    next_radius_ = request_.size.sample(rng_);
}

void StreamInserter::operator()(System& system) {
    const double t = system.time;
    if (t < request_.start || t >= request_.stop) return;
    const double density = system.materials[request_.material].density;
    due_mass_ += request_.mass_rate * system.dt;
    if (due_mass_ < density * sphere_volume(next_radius_)) return;
    // Events are spaced, except that the window's last step places what is due.
    if (t - last_event_time_ < kStreamEventInterval && t + system.dt < request_.stop) return;
    last_event_time_ = t;
    PlacementGrid grid = grid_with_existing(system, request_.region, request_.size.largest());
    int failures = 0;
    while (due_mass_ >= density * sphere_volume(next_radius_) && failures < 200) {
        Vec3 x;
        if (!request_.region.sample_centre(next_radius_, rng_, x) ||
            grid.overlaps(x, next_radius_) || system.overlaps_wall(x, next_radius_)) {
            ++failures;
            continue;
        }
        grid.add(x, next_radius_);
        system.add_sphere(x, request_.velocity, Vec3{}, next_radius_, request_.material,
                          request_.temperature);
        due_mass_ -= density * sphere_volume(next_radius_);
        ++inserted_;
        next_radius_ = request_.size.sample(rng_);
    }
}

}  // namespace grist

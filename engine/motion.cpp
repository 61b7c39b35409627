// Closed-form evaluation of the prescribed-motion profiles and of their
// composition (the rule is stated in motion.hpp).
#include "motion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace grist {
namespace {

Vec3 unit_vector(const Vec3& v, const char* what) {
    const double n = norm(v);
    if (!(n > 0.0) || !std::isfinite(n))
        throw std::invalid_argument(std::string("motion: ") + what +
                                    " must be a nonzero finite vector");
    return (1.0 / n) * v;
}

void require_increasing(const std::vector<double>& times, std::size_t values, const char* what) {
    if (times.empty() || times.size() != values)
        throw std::invalid_argument(std::string("motion: ") + what +
                                    " needs one value per time and at least one entry");
    for (std::size_t i = 0; i < times.size(); ++i) {
        if (!std::isfinite(times[i]))
            throw std::invalid_argument(std::string("motion: ") + what + " times must be finite");
        if (i > 0 && !(times[i] > times[i - 1]))
            throw std::invalid_argument(std::string("motion: ") + what +
                                        " times must be strictly increasing");
    }
}

// Index i of the table segment [times[i], times[i+1]) holding tau, for
// times[0] <= tau < times.back().
std::size_t segment_of(const std::vector<double>& times, double tau) {
    const auto upper = std::upper_bound(times.begin(), times.end(), tau);
    return static_cast<std::size_t>(upper - times.begin()) - 1;
}

constexpr double kTwoPi = 2.0 * std::numbers::pi;

}  // namespace

MotionTerm MotionTerm::translation(const Vec3& velocity) {
    MotionTerm m;
    m.kind_ = Kind::Translation;
    m.vector_ = velocity;
    return m;
}

MotionTerm MotionTerm::rotation(const Vec3& axis, const Vec3& point, double angular_speed) {
    MotionTerm m;
    m.kind_ = Kind::Rotation;
    m.vector_ = unit_vector(axis, "rotation axis");
    m.point_ = point;
    m.rate_ = angular_speed;
    return m;
}

MotionTerm MotionTerm::tabulated_rotation(const Vec3& axis, const Vec3& point,
                                          std::vector<double> times,
                                          std::vector<double> angular_speeds) {
    require_increasing(times, angular_speeds.size(), "tabulated rotation");
    MotionTerm m;
    m.kind_ = Kind::TabulatedRotation;
    m.vector_ = unit_vector(axis, "rotation axis");
    m.point_ = point;
    m.times_ = std::move(times);
    m.speeds_ = std::move(angular_speeds);
    // Trapezoid rule: exact for a piecewise-linear omega.
    m.node_integrals_.assign(m.times_.size(), 0.0);
    for (std::size_t i = 1; i < m.times_.size(); ++i)
        m.node_integrals_[i] = m.node_integrals_[i - 1] + 0.5 * (m.speeds_[i - 1] + m.speeds_[i]) *
                                                              (m.times_[i] - m.times_[i - 1]);
    // The angle is measured from tau = 0, so subtract the integral up to 0.
    m.integral_to_zero_ = 0.0;
    m.integral_to_zero_ = m.angle_at(0.0);
    return m;
}

MotionTerm MotionTerm::oscillation(const Vec3& direction, double amplitude, double frequency,
                                   double phase) {
    MotionTerm m;
    m.kind_ = Kind::Oscillation;
    m.vector_ = unit_vector(direction, "oscillation direction");
    m.rate_ = amplitude;
    m.frequency_ = frequency;
    m.phase_ = phase;
    return m;
}

MotionTerm MotionTerm::angular_oscillation(const Vec3& axis, const Vec3& point, double amplitude,
                                           double frequency, double phase) {
    MotionTerm m;
    m.kind_ = Kind::AngularOscillation;
    m.vector_ = unit_vector(axis, "angular oscillation axis");
    m.point_ = point;
    m.rate_ = amplitude;
    m.frequency_ = frequency;
    m.phase_ = phase;
    return m;
}

MotionTerm MotionTerm::waypoints(std::vector<double> times, std::vector<Vec3> displacements) {
    require_increasing(times, displacements.size(), "waypoints");
    MotionTerm m;
    m.kind_ = Kind::Waypoints;
    m.times_ = std::move(times);
    m.displacements_ = std::move(displacements);
    return m;
}

MotionTerm& MotionTerm::active_between(double start, double stop) {
    if (!std::isfinite(start) || std::isnan(stop) || !(stop >= start))
        throw std::invalid_argument("motion: window needs a finite start and stop >= start");
    start_ = start;
    stop_ = stop;
    return *this;
}

bool MotionTerm::is_rotation() const {
    return kind_ == Kind::Rotation || kind_ == Kind::TabulatedRotation ||
           kind_ == Kind::AngularOscillation;
}

double MotionTerm::angle_at(double tau) const {
    switch (kind_) {
        case Kind::Rotation:
            return rate_ * tau;
        case Kind::AngularOscillation:
            return rate_ * std::sin(kTwoPi * frequency_ * tau + phase_);
        case Kind::TabulatedRotation: {
            // F(tau) = integral of omega from times_[0]; constant omega outside the table.
            double integral = 0.0;
            if (tau <= times_.front()) {
                integral = speeds_.front() * (tau - times_.front());
            } else if (tau >= times_.back()) {
                integral = node_integrals_.back() + speeds_.back() * (tau - times_.back());
            } else {
                const std::size_t i = segment_of(times_, tau);
                const double s = tau - times_[i], h = times_[i + 1] - times_[i];
                integral = node_integrals_[i] + speeds_[i] * s +
                           (speeds_[i + 1] - speeds_[i]) * (s * s / (2.0 * h));
            }
            return integral - integral_to_zero_;
        }
        default:
            return 0.0;
    }
}

double MotionTerm::angular_speed_at(double tau) const {
    switch (kind_) {
        case Kind::Rotation:
            return rate_;
        case Kind::AngularOscillation:
            return rate_ * kTwoPi * frequency_ * std::cos(kTwoPi * frequency_ * tau + phase_);
        case Kind::TabulatedRotation: {
            if (tau <= times_.front()) return speeds_.front();
            if (tau >= times_.back()) return speeds_.back();
            const std::size_t i = segment_of(times_, tau);
            return speeds_[i] + (speeds_[i + 1] - speeds_[i]) *
                                    ((tau - times_[i]) / (times_[i + 1] - times_[i]));
        }
        default:
            return 0.0;
    }
}

Vec3 MotionTerm::displacement_at(double tau) const {
    switch (kind_) {
        case Kind::Translation:
            return tau * vector_;
        case Kind::Oscillation:
            return (rate_ * std::sin(kTwoPi * frequency_ * tau + phase_)) * vector_;
        case Kind::Waypoints: {
            if (tau <= times_.front()) return displacements_.front();
            if (tau >= times_.back()) return displacements_.back();
            const std::size_t i = segment_of(times_, tau);
            const double fraction = (tau - times_[i]) / (times_[i + 1] - times_[i]);
            return displacements_[i] + fraction * (displacements_[i + 1] - displacements_[i]);
        }
        default:
            return {};
    }
}

Vec3 MotionTerm::displacement_rate_at(double tau) const {
    switch (kind_) {
        case Kind::Translation:
            return vector_;
        case Kind::Oscillation:
            return (rate_ * kTwoPi * frequency_ * std::cos(kTwoPi * frequency_ * tau + phase_)) *
                   vector_;
        case Kind::Waypoints: {
            if (tau < times_.front() || tau >= times_.back()) return {};
            const std::size_t i = segment_of(times_, tau);
            return (1.0 / (times_[i + 1] - times_[i])) *
                   (displacements_[i + 1] - displacements_[i]);
        }
        default:
            return {};
    }
}

double MotionTerm::peak_angular_speed() const {
    const double duration = stop_ - start_;
    if (!is_rotation() || !(duration > 0.0)) return 0.0;
    if (kind_ != Kind::TabulatedRotation) {
        // Rotation: the constant rate; angular oscillation: the rate at cos = 1.
        return kind_ == Kind::Rotation ? std::fabs(rate_) : std::fabs(rate_ * kTwoPi * frequency_);
    }
    // Piecewise linear in tau (constant outside the table): the extremes are
    // at the window's ends or at a node inside it. angular_speed_at(infinity)
    // is the last tabulated speed, held.
    double peak = std::max(std::fabs(angular_speed_at(0.0)), std::fabs(angular_speed_at(duration)));
    for (const double node : times_)
        if (node > 0.0 && node < duration) peak = std::max(peak, std::fabs(angular_speed_at(node)));
    return peak;
}

double MotionTerm::peak_translation_speed() const {
    const double duration = stop_ - start_;
    if (is_rotation() || !(duration > 0.0)) return 0.0;
    switch (kind_) {
        case Kind::Translation:
            return norm(vector_);
        case Kind::Oscillation:
            return std::fabs(rate_ * kTwoPi * frequency_);
        case Kind::Waypoints: {
            // The slope of segment i, [times_[i], times_[i+1]), is the rate
            // at its first node; a segment counts when it overlaps [0, duration).
            double peak = 0.0;
            for (std::size_t i = 0; i + 1 < times_.size(); ++i)
                if (times_[i + 1] > 0.0 && times_[i] < duration)
                    peak = std::max(peak, norm(displacement_rate_at(times_[i])));
            return peak;
        }
        default:
            return 0.0;
    }
}

MotionTerm::Map MotionTerm::map_at(double t) const {
    const bool running = t >= start_ && t < stop_;
    const double tau = std::clamp(t, start_, stop_) - start_;
    Map map;
    if (is_rotation()) {
        map.rotation = rotation_about_axis(vector_, angle_at(tau));
        map.point = point_;
        if (running) map.angular_velocity = angular_speed_at(tau) * vector_;
    } else {
        map.shift = displacement_at(tau);
        if (running) map.shift_velocity = displacement_rate_at(tau);
    }
    return map;
}

MotionPose Motion::pose_at(double t) const {
    MotionPose pose;
    pose.reference_start = reference_start_;
    pose.reference_position = reference_start_;
    for (const MotionTerm& term : terms_) {
        const MotionTerm::Map map = term.map_at(t);
        const Vec3 moved =
            map.point + map.rotation * (pose.reference_position - map.point) + map.shift;
        pose.velocity = map.shift_velocity +
                        cross(map.angular_velocity, moved - map.point - map.shift) +
                        map.rotation * pose.velocity;
        pose.angular_velocity = map.angular_velocity + map.rotation * pose.angular_velocity;
        pose.rotation = map.rotation * pose.rotation;
        pose.reference_position = moved;
    }
    return pose;
}

double Motion::displacement_bound(double t0, double t1, double reach) const {
    if (terms_.empty()) return 0.0;
    return displacement_bound(pose_at(t0), pose_at(t1), reach);
}

double Motion::displacement_bound(const MotionPose& p0, const MotionPose& p1, double reach) {
    double frobenius2 = 0.0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            const double d = p1.rotation.m[i][j] - p0.rotation.m[i][j];
            frobenius2 += d * d;
        }
    const double bound =
        norm(p1.reference_position - p0.reference_position) + reach * std::sqrt(0.5 * frobenius2);
    if (bound == 0.0) return 0.0;  // identical poses: every point is exactly where it was
    // Round-off margin: the positions themselves carry a few ulps of their magnitude.
    constexpr double kUlps = 16.0 * std::numeric_limits<double>::epsilon();
    return bound * (1.0 + kUlps) +
           kUlps * (norm(p0.reference_position) + norm(p1.reference_position) + 2.0 * reach);
}

}  // namespace grist

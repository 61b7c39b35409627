// Prescribed rigid motion (equipment driven by a motor, a shaker, a robot
// path), evaluated exactly, in closed form, at any DEM time. The DEM must
// see a moving boundary where it really is at each step, not where a
// rigid-body integrator put it, so every profile here is an analytic
// function of time: its pose, velocity and angular velocity carry no
// integration error and do not depend on the step size.
//
// A Motion is a list of terms. Each term is a time-dependent rigid map of
// space, either a translation (x -> x + d(t)) or a rotation about a fixed
// world axis through a fixed world point (x -> p + R(t) (x - p)).
//
// Composition rule: the terms act in list order on the body's reference
// configuration (the body as placed in the scene, before any motion), each
// about world-fixed axes and points:
//     x(t) = T_n(t)( ... T_2(t)( T_1(t)(X) ) ... ).
// Consequences:
//   - translations commute, so translation terms simply sum their
//     displacements;
//   - rotations about axes through the same point compose in order, R_n ... R_1
//     (rotations about one axis add their angles);
//   - a rotation listed BEFORE a translation turns the body about its axis
//     and the translation then carries body and axis along (a drum spinning
//     on a shaking table: rotation first, then the oscillation);
//   - a rotation listed AFTER a translation turns the already displaced body
//     about the fixed world axis (an orbit).
// Velocities follow by differentiating the composition: with y_k = T_k(y_{k-1})
// the point after k terms and u_k(y) the velocity field of term k,
//     dy_k/dt = u_k(y_k) + R_k dy_{k-1}/dt,   omega_k = w_k + R_k omega_{k-1},
// where w_k is term k's own angular velocity (0 for a translation).
//
// Time window: each term runs on its local time tau = clamp(t, start, stop)
// - start. Before `start` it holds its value at tau = 0, after `stop` its
// value at tau = stop - start; its velocity is zero outside [start, stop).
// Tables (speeds, waypoints) and the phase of oscillations are in local time.
#pragma once

#include <limits>
#include <vector>

#include "vec3.hpp"

namespace grist {

// The state of a moving body at one instant. Material point X of the
// reference configuration is at  reference_position + rotation (X - reference_start).
struct MotionPose {
    Mat3 rotation{};            // R(t): turns the reference configuration into the current one
    Vec3 reference_position{};  // m, where the body reference point is at t
    Vec3 velocity{};            // m/s, velocity of the reference point
    Vec3 angular_velocity{};    // rad/s, world frame
    Vec3 reference_start{};     // m, the reference point in the reference configuration

    // World position at t of the material point at `x0` in the reference configuration.
    Vec3 position_of(const Vec3& x0) const {
        return reference_position + rotation * (x0 - reference_start);
    }
};

// Velocity of the body material at world point x (rigid-body field v + w x r).
inline Vec3 velocity_at(const Vec3& x, const MotionPose& pose) {
    return pose.velocity + cross(pose.angular_velocity, x - pose.reference_position);
}

// One term of a Motion. Build with the named constructors; axes and
// directions may have any nonzero length (they are normalised), angular
// speeds and angles are signed, right-handed about the axis.
class MotionTerm {
  public:
    enum class Kind {
        Translation,         // d = v tau
        Rotation,            // angle = omega tau
        TabulatedRotation,   // angle = integral of a piecewise-linear omega(tau)
        Oscillation,         // d = A sin(2 pi f tau + phi) e
        AngularOscillation,  // angle = A sin(2 pi f tau + phi)
        Waypoints,           // d = piecewise-linear interpolation of a table
    };

    // Constant-velocity translation, velocity in m/s.
    static MotionTerm translation(const Vec3& velocity);
    // Rotation about `axis` through `point` at a constant angular speed (rad/s).
    static MotionTerm rotation(const Vec3& axis, const Vec3& point, double angular_speed);
    // Rotation whose angular speed (rad/s) is linear between the table nodes
    // (times in s, strictly increasing) and held at the first and last value
    // outside the table; the angle is its exact integral from tau = 0, a
    // piecewise quadratic (so at the nodes it is the trapezoid sum).
    static MotionTerm tabulated_rotation(const Vec3& axis, const Vec3& point,
                                         std::vector<double> times,
                                         std::vector<double> angular_speeds);
    // Translation A sin(2 pi f tau + phi) along `direction`: amplitude in m,
    // frequency in Hz, phase in rad.
    static MotionTerm oscillation(const Vec3& direction, double amplitude, double frequency,
                                  double phase);
    // Rotation by the angle A sin(2 pi f tau + phi) about `axis` through
    // `point`: amplitude in rad, frequency in Hz, phase in rad.
    static MotionTerm angular_oscillation(const Vec3& axis, const Vec3& point, double amplitude,
                                          double frequency, double phase);
    // Translation through displacement waypoints (times in s, strictly
    // increasing; displacements in m from the reference configuration):
    // linear between them (velocity = the segment's slope), the first
    // waypoint held before it and the last one held after it.
    static MotionTerm waypoints(std::vector<double> times, std::vector<Vec3> displacements);

    // Restricts the term to [start, stop) (see the time window above).
    MotionTerm& active_between(double start, double stop);

    Kind kind() const { return kind_; }
    double start() const { return start_; }
    double stop() const { return stop_; }
    // True for Rotation, TabulatedRotation and AngularOscillation.
    bool is_rotation() const;
    // The point on the rotation axis (m); zero for the translation kinds.
    const Vec3& point() const { return point_; }

    // Peak rates over the active window 0 <= tau < stop - start (outside it
    // the term has no velocity; an empty window gives 0), for sizing the
    // time step. They bound |angular_speed_at(tau)| (rad/s, 0 for the
    // translation kinds) and |displacement_rate_at(tau)| (m/s, 0 for the
    // rotation kinds) and are evaluated from those same functions:
    //   rotation |omega|; translation |v|;
    //   speed table: the largest |omega| at the window's two ends and at the
    //     table nodes inside it (omega is linear between nodes, held outside);
    //   angular oscillation and oscillation: 2 pi f |A|, the amplitude of the
    //     rate of A sin(2 pi f tau + phi) (reached in any window of half a
    //     period or more; shorter windows keep it as an upper bound);
    //   waypoints: the largest segment slope |d_{i+1} - d_i| / (t_{i+1} - t_i)
    //     among the segments the window overlaps.
    double peak_angular_speed() const;
    double peak_translation_speed() const;

    // The term's rigid map at time t: y -> point + rotation (y - point) + shift,
    // and its velocity field u(y) = shift_velocity + angular_velocity x (y - point - shift).
    struct Map {
        Mat3 rotation{};
        Vec3 point{};
        Vec3 shift{};
        Vec3 shift_velocity{};
        Vec3 angular_velocity{};
    };
    Map map_at(double t) const;

    // Rotation angle (rad) and its rate for the rotation kinds, displacement
    // and its rate for the translation kinds, at local time tau (no window).
    double angle_at(double tau) const;
    double angular_speed_at(double tau) const;
    Vec3 displacement_at(double tau) const;
    Vec3 displacement_rate_at(double tau) const;

  private:
    MotionTerm() = default;

    Kind kind_ = Kind::Translation;
    Vec3 vector_{};           // velocity, unit axis or unit direction
    Vec3 point_{};            // a point on the rotation axis
    double rate_ = 0.0;       // angular speed (rad/s) or amplitude (m or rad)
    double frequency_ = 0.0;  // Hz
    double phase_ = 0.0;      // rad
    std::vector<double> times_;
    std::vector<double> speeds_;          // tabulated angular speeds
    std::vector<double> node_integrals_;  // integral of omega from times_[0] to times_[i]
    double integral_to_zero_ = 0.0;       // integral of omega from times_[0] to 0
    std::vector<Vec3> displacements_;
    double start_ = 0.0;
    double stop_ = std::numeric_limits<double>::infinity();
};

// A body's prescribed motion: its reference point and the list of terms.
// No terms means the body rests in its reference configuration.
class Motion {
  public:
    Motion() = default;
    explicit Motion(const Vec3& reference_start) : reference_start_(reference_start) {}

    Motion& add(const MotionTerm& term) {
        terms_.push_back(term);
        return *this;
    }
    const std::vector<MotionTerm>& terms() const { return terms_; }
    const Vec3& reference_start() const { return reference_start_; }
    bool moving() const { return !terms_.empty(); }

    // Exact pose, velocity and angular velocity at time t (composition rule above).
    MotionPose pose_at(double t) const;

    // Upper bound (m) on |x(t1) - x(t0)| for every material point within
    // `reach` (m) of the reference point: the displacement between the two
    // instants, which is what a neighbour-list skin check compares. Exact
    // for a rigid motion: |d_ref| + reach ||R1 - R0||_2, where
    // ||R1 - R0||_2 = 2 sin(theta/2) for the relative rotation angle theta,
    // computed as the Frobenius norm over sqrt 2 (the three singular values
    // of R1 - R0 are 0 and twice 2 sin(theta/2)), plus a round-off margin.
    double displacement_bound(double t0, double t1, double reach) const;
    static double displacement_bound(const MotionPose& p0, const MotionPose& p1, double reach);

  private:
    Vec3 reference_start_{};
    std::vector<MotionTerm> terms_;
};

}  // namespace grist

// Acceleration- and jerk-bounded joint velocity commands.
//
// A position-controlled arm (KUKA FRI, libfranka) faults when its command
// accelerates a joint faster than the drives can follow. The robot's limits
// (Robot::kAccelerationLimits, Robot::kJerkLimits, from the codegen config)
// bound the commanded joint velocity qd_k of cycle k (period dt):
//   |qd_k - qd_{k-1}| <= a_max dt                               (acceleration)
//   |(qd_k - qd_{k-1}) - (qd_{k-1} - qd_{k-2})| <= j_max dt^2   (jerk)
// JointMotionLimiter is the tracking filter that keeps a command sequence
// within both; check_joint_motion is the independent test of one step (the
// simulated robot applies it to every command before contact). Nothing here
// allocates or throws; the work is O(N) per cycle.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "hitflux/linalg.hpp"

namespace hitflux {

/// Relative slack of check_joint_motion: a step that meets a bound up to
/// rounding (the filter computes v + a dt) is not a violation.
inline constexpr double kMotionLimitTolerance = 1e-9;

/// Which bound a step of the commanded joint velocity broke.
enum class MotionLimit : std::uint8_t { kNone, kAcceleration, kJerk };

/// The first joint (0-based) and bound a command step broke, with the value.
struct MotionLimitViolation {
  MotionLimit limit = MotionLimit::kNone;
  int joint = -1;
  double value = 0.0;  ///< |qdd| (rad/s^2) or |jerk| (rad/s^3) of that joint
  double bound = 0.0;  ///< its a_max or j_max
  explicit operator bool() const noexcept { return limit != MotionLimit::kNone; }
};

/// Checks the step from velocity `previous` (commanded with acceleration
/// `previous_acceleration`, N) to `next` over dt (s): the new acceleration
/// (next - previous) / dt within a_max and its change over dt within j_max.
template <int N>
MotionLimitViolation check_joint_motion(const Eigen::Matrix<double, N, 1>& previous,
                                        const Eigen::Matrix<double, N, 1>& previous_acceleration,
                                        const Eigen::Matrix<double, N, 1>& next,
                                        const Eigen::Matrix<double, N, 1>& acceleration_limit,
                                        const Eigen::Matrix<double, N, 1>& jerk_limit,
                                        double dt) noexcept {
  MotionLimitViolation v;
  for (int i = 0; i < N; ++i) {
    const double a = (next(i) - previous(i)) / dt;
    const double j = (a - previous_acceleration(i)) / dt;
    const double a_bound = acceleration_limit(i) * (1.0 + kMotionLimitTolerance);
    const double j_bound = jerk_limit(i) * (1.0 + kMotionLimitTolerance);
    if (!(std::fabs(a) <= a_bound)) {
      return {MotionLimit::kAcceleration, i, std::fabs(a), acceleration_limit(i)};
    }
    if (!(std::fabs(j) <= j_bound)) return {MotionLimit::kJerk, i, std::fabs(j), jerk_limit(i)};
  }
  return v;
}

/// Largest command speed towards a position limit `distance` (rad) away for a
/// command now at `speed` and `acceleration` (both towards the limit): its
/// acceleration first has to fall to zero at `jerk_limit`, which takes a / j
/// and adds a^2 / (2 j) of speed and v a / j + a^3 / (3 j^2) of travel; from
/// there sqrt(a_max d) of the distance left, a stop at half
/// `acceleration_limit` (the other half covers the jerk ramp of the
/// deceleration). Never below 0.
inline double braking_speed_bound(double distance, double speed, double acceleration,
                                  double acceleration_limit, double jerk_limit) noexcept {
  const double a = linalg::max_of(acceleration, 0.0);
  const double settle = std::isfinite(jerk_limit) ? a / jerk_limit : 0.0;
  const double travel = linalg::max_of(speed, 0.0) * settle + a * settle * settle / 3.0;
  return linalg::max_of(
      std::sqrt(acceleration_limit * linalg::max_of(distance - travel, 0.0)) - 0.5 * a * settle,
      0.0);
}

/// Per-joint tracking filter on a commanded joint velocity: each cycle it
/// moves the output towards the target with an acceleration that changes by at
/// most j_max dt and stays within a_max, and starts braking early enough to
/// arrive without overshoot (a jerk-limited ramp-down a^2 / (2 j_max) of the
/// remaining velocity error). State: the last output and its acceleration.
template <int N>
class JointMotionLimiter {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;

  /// Forgets the history: the next cycle starts from the state given to start().
  void reset() noexcept { started_ = false; }
  bool started() const noexcept { return started_; }
  /// Starts from velocity `velocity` (N, e.g. the measured one) at zero acceleration.
  void start(const Vector& velocity) noexcept { start(velocity, Vector::Zero()); }
  /// Starts from velocity `velocity` with acceleration `acceleration` (N each).
  void start(const Vector& velocity, const Vector& acceleration) noexcept {
    velocity_ = velocity;
    acceleration_ = acceleration;
    started_ = true;
  }
  /// The last output velocity and its acceleration (N).
  const Vector& velocity() const noexcept { return velocity_; }
  const Vector& acceleration() const noexcept { return acceleration_; }

  /// The accelerations the next cycle may take, joint by joint: within a_max
  /// and within j_max dt of the last one.
  static void acceleration_window(const Vector& acceleration, const Vector& acceleration_limit,
                                  const Vector& jerk_limit, double dt, Vector& lower,
                                  Vector& upper) noexcept {
    for (int i = 0; i < N; ++i) {
      const double step = jerk_limit(i) * dt;
      lower(i) = linalg::max_of(acceleration(i) - step, -acceleration_limit(i));
      upper(i) = linalg::min_of(acceleration(i) + step, acceleration_limit(i));
    }
  }

  /// One cycle towards `target` (N): the output in `out`; true when it
  /// differs from the target (the limits bound the step). start() first.
  bool track(const Vector& target, const Vector& acceleration_limit, const Vector& jerk_limit,
             double dt, Vector& out) noexcept {
    bool limited = false;
    for (int i = 0; i < N; ++i) {
      const double error = target(i) - velocity_(i);
      const double a_max = acceleration_limit(i);
      const double j_max = jerk_limit(i);
      // Largest acceleration towards the target from which the ramp-down to
      // zero at j_max (covering a^2 / (2 j_max) + a dt / 2 of velocity) still
      // ends at the target after this cycle's a dt: a^2 / (2 j) + 1.5 a dt = |e|.
      const double e = std::fabs(error);
      const double braking =
          std::isfinite(j_max)
              ? j_max * (std::sqrt(2.25 * dt * dt + 2.0 * e / j_max) - 1.5 * dt)
              : e / dt;
      const double magnitude = linalg::min_of(linalg::min_of(e / dt, a_max), braking);
      const double wanted = error >= 0.0 ? magnitude : -magnitude;
      const double step = j_max * dt;
      double a = linalg::clamp(wanted, acceleration_(i) - step, acceleration_(i) + step);
      a = linalg::clamp(a, -a_max, a_max);
      // Reaching the target exactly this cycle: take it as is (no rounding residue).
      const double next = a == error / dt ? target(i) : velocity_(i) + a * dt;
      limited = limited || next != target(i);
      out(i) = next;
    }
    return limited;
  }

  /// Records `out` (N) as this cycle's output (after any final clamp), so
  /// that the next cycle continues from it.
  void commit(const Vector& out, double dt) noexcept {
    acceleration_ = (out - velocity_) / dt;
    velocity_ = out;
  }

 private:
  Vector velocity_ = Vector::Zero();
  Vector acceleration_ = Vector::Zero();
  bool started_ = false;
};

}  // namespace hitflux

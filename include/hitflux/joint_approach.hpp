// A joint-space move to a ready configuration (an industrial robot's PTP "go to ready"), run
// before the hitting DS when a plan gives the start configuration (hit_plan.hpp): the Cartesian
// DS from an arbitrary start can run through the region around the base that the arm cannot
// reach, a straight line in joint space between two configurations within the limits cannot.
#pragma once

#include <cmath>

#include "hitflux/model.hpp"
#include "hitflux/status.hpp"

namespace hitflux {

/// qd = gain (q_goal - q), scaled uniformly so that no joint exceeds velocity_fraction of its
/// velocity limit: the direction stays q_goal - q, so q moves along the straight joint-space
/// segment to q_goal (inside the position limits when both ends are) and all joints arrive
/// together, exponentially at the end.
template <class Robot>
struct JointApproach {
  using JointVector = typename Robot::JointVector;
  JointVector goal = JointVector::Zero();  ///< rad, within the position limits
  double gain = 6.0;                       ///< 1/s, > 0
  double velocity_fraction = 0.6;          ///< of the velocity limits, in (0, 1]
  double position_tolerance = 1e-3;        ///< rad, max |q_goal - q| to count as arrived
  double speed_tolerance = 0.02;           ///< rad/s, max |qd| to count as arrived

  /// The joint velocity command (N, rad/s) at configuration q (N, rad) into `qd`. kOk, or
  /// kNonFiniteInput (qd left unchanged) for a non-finite q. Bounded work, no allocation.
  [[nodiscard]] Status command(const Model<Robot>& model, const JointVector& q,
                               JointVector& qd) const noexcept {
    if (!q.allFinite()) return Status::kNonFiniteInput;
    JointVector v = gain * (goal - q);
    double scale = 1.0;
    for (int i = 0; i < Robot::kDof; ++i) {
      const double cap = velocity_fraction * model.velocity_limits()(i);
      if (std::fabs(v(i)) > cap) scale = std::fmin(scale, cap / std::fabs(v(i)));
    }
    qd = scale * v;
    return Status::kOk;
  }

  /// Whether configuration q (N, rad) with velocity qd (N, rad/s) is at the goal and at rest.
  [[nodiscard]] bool arrived(const JointVector& q, const JointVector& qd) const noexcept {
    return (goal - q).cwiseAbs().maxCoeff() <= position_tolerance &&
           qd.cwiseAbs().maxCoeff() <= speed_tolerance;
  }
};

}  // namespace hitflux

// A flat striker's orientation task: its face normal n = R a (a, the normal of
// the face in the tool frame) turned onto the hitting direction h, so that the
// contact meets the middle of the face (paper Section III-A: "the orientation
// of the end effector ... allow the center of mass to be in the middle of the
// end effector"). Two rotational constraints: the components of the tool's
// angular velocity normal to n; the rotation about n stays free.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "hitflux/status.hpp"

namespace hitflux {

/// The alignment task of one state, for a task-priority solution next to the
/// position task of eq. 13.
template <int N>
struct FaceAlignmentTask {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  ///< n = R a, base frame (unit)
  /// P = [p1 p2]: an orthonormal basis of the plane normal to n (base frame).
  Eigen::Matrix<double, 3, 2> plane = Eigen::Matrix<double, 3, 2>::Zero();
  double misalignment = 0.0;  ///< angle between n and h, rad, in [0, pi]
  /// J_a = P^T J_w (2 x N): the angular velocity normal to n per joint rate;
  /// J_w, the angular rows of the tool Jacobian.
  Eigen::Matrix<double, 2, N> jacobian = Eigen::Matrix<double, 2, N>::Zero();
  /// w_a = k P^T (n x h) (2, rad/s): the angular velocity that turns n onto h
  /// at the rate k, so that dn/dt = k (h - (h.n) n).
  Eigen::Vector2d desired_rate = Eigen::Vector2d::Zero();
};

/// A right-handed orthonormal basis [p1 p2] of the plane normal to the unit
/// vector n (p1 x p2 = n; Duff et al., "Building an orthonormal basis,
/// revisited", JCGT 2017). It jumps where n_z changes sign; the plane it spans,
/// and so any least-squares solution of the task, does not.
inline Eigen::Matrix<double, 3, 2> normal_plane_basis(const Eigen::Vector3d& n) noexcept {
  const double sign = std::copysign(1.0, n.z());
  const double a = -1.0 / (sign + n.z());
  const double b = n.x() * n.y() * a;
  Eigen::Matrix<double, 3, 2> basis;
  basis.col(0) << 1.0 + sign * n.x() * n.x() * a, sign * b, -sign * n.x();
  basis.col(1) << b, sign + n.y() * n.y() * a, -n.y();
  return basis;
}

/// The alignment task at the tool rotation R (3 x 3, base frame) and tool
/// Jacobian J (6 x N, rows [linear; angular], as the generated model writes
/// it), for the face normal `face_axis` (tool frame, unit within 1e-9), the
/// unit direction h and the rate `rate_gain` k (1/s, >= 0). kNonFiniteInput or
/// kInvalidArgument (an axis or h that is not a unit vector, k < 0): `task`
/// unchanged.
template <int N>
Status face_alignment_task(const Eigen::Matrix3d& tool_rotation,
                           const Eigen::Matrix<double, 6, N>& jacobian,
                           const Eigen::Vector3d& face_axis, const Eigen::Vector3d& unit_direction,
                           double rate_gain, FaceAlignmentTask<N>& task) noexcept {
  if (!tool_rotation.allFinite() || !jacobian.allFinite() || !face_axis.allFinite() ||
      !unit_direction.allFinite() || !std::isfinite(rate_gain)) {
    return Status::kNonFiniteInput;
  }
  constexpr double kUnitTolerance = 1e-9;
  if (std::fabs(face_axis.norm() - 1.0) > kUnitTolerance ||
      std::fabs(unit_direction.norm() - 1.0) > kUnitTolerance || rate_gain < 0.0) {
    return Status::kInvalidArgument;
  }
  const Eigen::Vector3d n = (tool_rotation * face_axis).normalized();
  const Eigen::Vector3d n_cross_h = n.cross(unit_direction);
  task.normal = n;
  task.plane = normal_plane_basis(n);
  task.misalignment = std::atan2(n_cross_h.norm(), n.dot(unit_direction));
  task.jacobian.noalias() = task.plane.transpose() * jacobian.template bottomRows<3>();
  task.desired_rate.noalias() = rate_gain * (task.plane.transpose() * n_cross_h);
  return Status::kOk;
}

}  // namespace hitflux

// Task-space velocity control of a redundant arm (paper Section VI): the
// damped pseudo-inverse solution of eq. 13 and the null-space projector used
// by the inertia-shaping controllers (eqs. 17, 18, 20, 21).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>

#include "hitflux/linalg.hpp"

namespace hitflux {

/// Damped least-squares pseudo-inverse of a translational Jacobian J (3 x N):
/// J^+ = J^T (J J^T + mu^2 I)^-1 with mu^2 = max_damping^2 (1 - (s / threshold)^2)
/// when the manipulability proxy s = sqrt(det(J J^T))^(1/3) falls below
/// `threshold` (m/rad), else mu = 0 (the exact Moore-Penrose inverse of eq. 13).
/// Returns false (pinv untouched) when J J^T + mu^2 I is not invertible.
template <int N>
bool damped_pseudo_inverse(const Eigen::Matrix<double, 3, N>& J, double threshold,
                           double max_damping, Eigen::Matrix<double, N, 3>& pinv) noexcept {
  const Eigen::Matrix3d JJt = J * J.transpose();
  const double det = JJt.determinant();
  const double s = det > 0.0 ? std::cbrt(std::sqrt(det)) : 0.0;
  double mu2 = 0.0;
  if (s < threshold) {
    const double r = s / threshold;
    mu2 = max_damping * max_damping * (1.0 - r * r);
  }
  Eigen::Matrix3d inverse;
  if (linalg::spd_inverse_3(JJt + mu2 * Eigen::Matrix3d::Identity(), inverse) <= 0.0) return false;
  pinv.noalias() = J.transpose() * inverse;
  return true;
}

/// Null-space projector N = I - J^+ J (N x N) for a pseudo-inverse J^+ of J:
/// joint rates N z leave the task velocity J q_dot unchanged (exactly when J^+
/// is undamped).
template <int N>
Eigen::Matrix<double, N, N> null_space_projector(const Eigen::Matrix<double, 3, N>& J,
                                                 const Eigen::Matrix<double, N, 3>& pinv) noexcept {
  return Eigen::Matrix<double, N, N>::Identity() - pinv * J;
}

}  // namespace hitflux

// The hitting dynamical system (paper eqs. 8, 9) and its tuning bound (eq. 34).
//
// Weighting: the paper's text writes alpha = exp(-|x - x_v| / sigma), its
// appendix and its authors' code exp(-d / sigma^2). hitflux uses the latter,
// alpha = exp(-|x - x_v| / sigma^2), because the alignment bound of eq. 34 is
// derived for it: with this choice sigma_max below is exactly the paper's bound.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace hitflux {

/// The hitting DS around target x* with hitting velocity v* (3, m/s, non-zero)
/// and converging gain A (3 x 3, negative definite).
struct HittingDs {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();             ///< x*, m
  Eigen::Vector3d hitting_velocity = Eigen::Vector3d::UnitX();  ///< v*, m/s
  Eigen::Matrix3d gain = -Eigen::Matrix3d::Identity();          ///< A, 1/s
  double sigma = 0.1;                                           ///< sqrt(m)
};

/// Virtual end effector x_v = x* + <x - x*, v*> / |v*|^2 v* (eq. 9): the
/// projection of x onto the hitting line.
inline Eigen::Vector3d virtual_end_effector(const HittingDs& ds,
                                            const Eigen::Vector3d& x) noexcept {
  const Eigen::Vector3d& v = ds.hitting_velocity;
  return ds.target + (x - ds.target).dot(v) / v.squaredNorm() * v;
}

/// alpha(x) = exp(-|x - x_v| / sigma^2), in (0, 1].
inline double hitting_weight(const HittingDs& ds, const Eigen::Vector3d& x) noexcept {
  return std::exp(-(x - virtual_end_effector(ds, x)).norm() / (ds.sigma * ds.sigma));
}

/// Desired end-effector velocity f(x) = alpha v* + (1 - alpha) A (x - x_v) (eq. 8), m/s.
inline Eigen::Vector3d hitting_ds_velocity(const HittingDs& ds, const Eigen::Vector3d& x) noexcept {
  const Eigen::Vector3d xv = virtual_end_effector(ds, x);
  const double alpha = std::exp(-(x - xv).norm() / (ds.sigma * ds.sigma));
  return alpha * ds.hitting_velocity + (1.0 - alpha) * (ds.gain * (x - xv));
}

/// Largest sigma for which the DS is guaranteed to bring the end effector
/// within `tolerance` (m) of the hitting line before it covers the distance
/// `along` (m, > 0) to the target, from a perpendicular distance `across` (m),
/// at hitting speed `speed` (m/s) with converging rate k (1/s, the gain's
/// eigenvalue across the line): eq. 34,
///   sigma < sqrt(eps / ln(1 + v / (k l0) ln(d0 / eps))).
/// +inf when already within tolerance; NaN for non-positive inputs.
inline double max_sigma_for_alignment(double along, double across, double speed, double rate,
                                      double tolerance) noexcept {
  if (!(along > 0.0) || !(speed > 0.0) || !(rate > 0.0) || !(tolerance > 0.0) || !(across >= 0.0)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (across <= tolerance) return std::numeric_limits<double>::infinity();
  const double inner = 1.0 + speed / (rate * along) * std::log(across / tolerance);
  return std::sqrt(tolerance / std::log(inner));
}

/// Whether eq. 34 guarantees that the DS, started at `start`, aligns with the
/// hitting line (within `tolerance`, m) before it reaches the target. Uses the
/// slowest converging rate of the gain across the line (its eigenvalue of
/// smallest magnitude, as the bound needs the slowest dynamics).
inline bool aligns_before_target(const HittingDs& ds, const Eigen::Vector3d& start,
                                 double tolerance) noexcept {
  const Eigen::Vector3d unit = ds.hitting_velocity.normalized();
  const double along = (ds.target - start).dot(unit);
  const double across = (start - virtual_end_effector(ds, start)).norm();
  const Eigen::Matrix3d sym = 0.5 * (ds.gain + ds.gain.transpose());
  // Slowest rate across the line: smallest -u^T A u over unit u orthogonal to h.
  Eigen::Vector3d p = unit.unitOrthogonal();
  Eigen::Vector3d r = unit.cross(p);
  Eigen::Matrix2d across_gain;
  across_gain << -p.dot(sym * p), -p.dot(sym * r), -r.dot(sym * p), -r.dot(sym * r);
  const double tr = across_gain.trace();
  const double det = across_gain.determinant();
  const double rate = 0.5 * tr - std::sqrt(std::fmax(0.25 * tr * tr - det, 0.0));
  const double bound =
      max_sigma_for_alignment(along, across, ds.hitting_velocity.norm(), rate, tolerance);
  return std::isfinite(bound) ? ds.sigma < bound : bound > 0.0;
}

}  // namespace hitflux

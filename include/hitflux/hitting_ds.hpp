// The hitting dynamical system (paper eqs. 8, 9), its tuning bound (eq. 34),
// and the two plain flows around it: a stable linear DS and the post-impact DS.
//
// Weighting: the paper's text writes alpha = exp(-|x - x_v| / sigma), its
// appendix and its authors' code exp(-d / sigma^2). hitflux uses the latter,
// alpha = exp(-|x - x_v| / sigma^2), because the alignment bound of eq. 34 is
// derived for it: with this choice sigma_max below is exactly the paper's bound.
//
// Three forms of the flow:
// - kPaper, eq. 8 as printed: f = alpha v* + (1 - alpha) A (x - x_v). Near the
//   line alpha -> 1 shuts the converging flow off, so the distance d to the line
//   decays only as d' = -(1 - alpha) k d ~ -k d^2 / sigma^2, and the end effector
//   reaches the target with alpha < 1: at d = eps the speed along the line is
//   exp(-eps / sigma^2) |v*|, which eq. 34 forces below |v*| / (1 + v ln(d0/eps) / (k l0)).
//   The hit is then slower than the flux asked for (the paper's 0.579 for 0.6).
// - kExactSpeed (hitflux's default): f = alpha_eps v* + P A (x - x_v), with
//   alpha_eps = exp(-max(d - eps, 0) / sigma^2) and P = I - h h^T. The converging
//   flow is never switched off, so d decays exponentially at the gain's rate;
//   inside the tube d <= eps the speed along the line is exactly |v*| (P keeps
//   the converging flow from adding to it). The hit then has the desired speed
//   whenever the tube is reached before the target (aligns_before_target).
// - kConstantSpeed, the form of the authors' simulation code: eq. 8's output
//   rescaled to the hitting speed everywhere, f = |v*| g / |g| with
//   g = alpha v* + (1 - alpha) A (x - x_v) (f = v* where g = 0). Its stream
//   lines are eq. 8's (a positive rescaling of time), so it aligns with the line
//   exactly when eq. 8 does, but it moves at |v*| from the start and hits at
//   |v*| along g, i.e. at |v*| cos(angle to h) along h.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>

namespace hitflux {

enum class HittingDsForm : std::uint8_t {
  kPaper,          ///< eq. 8 as printed
  kExactSpeed,     ///< exact hitting speed inside a tube of radius `tube` around the line
  kConstantSpeed,  ///< eq. 8's direction at the hitting speed |v*| everywhere (authors' code)
};

/// The hitting DS around target x* with hitting velocity v* (3, m/s, non-zero)
/// and converging gain A (3 x 3, negative definite).
struct HittingDs {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();             ///< x*, m
  Eigen::Vector3d hitting_velocity = Eigen::Vector3d::UnitX();  ///< v*, m/s
  Eigen::Matrix3d gain = -Eigen::Matrix3d::Identity();          ///< A, 1/s
  double sigma = 0.1;                                           ///< sqrt(m)
  HittingDsForm form = HittingDsForm::kPaper;
  double tube = 0.001;  ///< eps, m (>= 0): radius of exact speed (kExactSpeed only)
};

/// Virtual end effector x_v = x* + <x - x*, v*> / |v*|^2 v* (eq. 9): the
/// projection of x onto the hitting line.
inline Eigen::Vector3d virtual_end_effector(const HittingDs& ds,
                                            const Eigen::Vector3d& x) noexcept {
  const Eigen::Vector3d& v = ds.hitting_velocity;
  return ds.target + (x - ds.target).dot(v) / v.squaredNorm() * v;
}

/// Distance |x - x_v| (m) from x (3) to the hitting line.
inline double distance_to_hitting_line(const HittingDs& ds, const Eigen::Vector3d& x) noexcept {
  return (x - virtual_end_effector(ds, x)).norm();
}

/// alpha(x) = exp(-|x - x_v| / sigma^2) (kPaper, kConstantSpeed) or exp(-max(|x - x_v| - eps, 0) /
/// sigma^2) (kExactSpeed), in (0, 1].
inline double hitting_weight(const HittingDs& ds, const Eigen::Vector3d& x) noexcept {
  double d = distance_to_hitting_line(ds, x);
  if (ds.form == HittingDsForm::kExactSpeed) d = std::fmax(d - ds.tube, 0.0);
  return std::exp(-d / (ds.sigma * ds.sigma));
}

/// Desired end-effector velocity f(x) (m/s) at x (3): eq. 8 (kPaper), its
/// exact-speed form or eq. 8 rescaled to |v*| (see the file comment).
inline Eigen::Vector3d hitting_ds_velocity(const HittingDs& ds, const Eigen::Vector3d& x) noexcept {
  const Eigen::Vector3d xv = virtual_end_effector(ds, x);
  const double alpha = hitting_weight(ds, x);
  const Eigen::Vector3d converging = ds.gain * (x - xv);
  if (ds.form != HittingDsForm::kExactSpeed) {
    Eigen::Vector3d eq8 = alpha * ds.hitting_velocity + (1.0 - alpha) * converging;
    if (ds.form == HittingDsForm::kPaper) return eq8;
    const double norm = eq8.norm();
    if (!(norm > 0.0)) return ds.hitting_velocity;
    return eq8 * (ds.hitting_velocity.norm() / norm);
  }
  const Eigen::Vector3d unit = ds.hitting_velocity.normalized();
  return alpha * ds.hitting_velocity + (converging - unit.dot(converging) * unit);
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

/// Slowest and fastest converging rates (1/s) of the gain A across the hitting
/// line: the eigenvalues of -sym(A) restricted to the plane orthogonal to v*.
inline Eigen::Vector2d across_line_rates(const HittingDs& ds) noexcept {
  const Eigen::Vector3d unit = ds.hitting_velocity.normalized();
  const Eigen::Matrix3d sym = 0.5 * (ds.gain + ds.gain.transpose());
  const Eigen::Vector3d p = unit.unitOrthogonal();
  const Eigen::Vector3d r = unit.cross(p);
  Eigen::Matrix2d across_gain;
  across_gain << -p.dot(sym * p), -p.dot(sym * r), -r.dot(sym * p), -r.dot(sym * r);
  const double tr = across_gain.trace();
  const double root = std::sqrt(std::fmax(0.25 * tr * tr - across_gain.determinant(), 0.0));
  return {0.5 * tr - root, 0.5 * tr + root};
}

/// Whether the DS, started at `start` (3, m), is guaranteed to come within
/// `tolerance` (m, > 0) of the hitting line before it reaches the target.
/// kPaper and kConstantSpeed (the same stream lines): sigma below the eq. 34
/// bound at the slowest across-line rate.
/// kExactSpeed: with across-line rates k_min <= k_max, d0 exp(-k_max t) <= d(t)
/// <= d0 exp(-k_min t), so the tube (radius r = min(tolerance, eps), or
/// tolerance when eps = 0) is reached by T = ln(d0 / r) / k_min, having covered
/// at most |v*| int_0^T exp(-max(d0 exp(-k_max t) - eps, 0) / sigma^2) dt of
/// the run-up l0 (the integrand rises with t, so a 256-interval right sum
/// bounds it from above): aligned if that is below l0.
inline bool aligns_before_target(const HittingDs& ds, const Eigen::Vector3d& start,
                                 double tolerance) noexcept {
  const Eigen::Vector3d unit = ds.hitting_velocity.normalized();
  const double along = (ds.target - start).dot(unit);
  const double across = distance_to_hitting_line(ds, start);
  const Eigen::Vector2d rates = across_line_rates(ds);
  if (ds.form == HittingDsForm::kExactSpeed) {
    if (!(along > 0.0) || !(rates(0) > 0.0) || !(tolerance > 0.0)) return false;
    const double radius = ds.tube > 0.0 ? std::fmin(tolerance, ds.tube) : tolerance;
    if (across <= radius) return true;
    const double time_to_tube = std::log(across / radius) / rates(0);
    constexpr int kIntervals = 256;
    const double h = time_to_tube / kIntervals;
    double covered = 0.0;
    for (int i = 1; i <= kIntervals; ++i) {
      const double d_low = across * std::exp(-rates(1) * h * i);
      covered += h * std::exp(-std::fmax(d_low - ds.tube, 0.0) / (ds.sigma * ds.sigma));
    }
    return ds.hitting_velocity.norm() * covered < along;
  }
  const double bound =
      max_sigma_for_alignment(along, across, ds.hitting_velocity.norm(), rates(0), tolerance);
  return std::isfinite(bound) ? ds.sigma < bound : bound > 0.0;
}

/// Stable linear DS x_dot = A (x - x*) with A (3 x 3) negative definite.
struct LinearDs {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();     ///< x*, m
  Eigen::Matrix3d gain = -Eigen::Matrix3d::Identity();  ///< A, 1/s
};

/// A (x - x*) (m/s) at x (3, m).
inline Eigen::Vector3d linear_ds_velocity(const LinearDs& ds, const Eigen::Vector3d& x) noexcept {
  return ds.gain * (x - ds.target);
}

/// Post-impact DS: after contact, run on along h to a stop point and stop
/// there, never faster than the end effector was at contact.
struct PostImpactDs {
  LinearDs flow;           ///< towards the stop point
  double max_speed = 0.0;  ///< m/s, the speed at contact (>= 0)
};

/// The post-impact DS for a contact at `contact_point` (3, m) with unit hitting
/// direction h (3), stopping `distance` (m, >= 0) further along h, converging at
/// `rate` (1/s, > 0) and capped at `contact_speed` (m/s).
inline PostImpactDs make_post_impact_ds(const Eigen::Vector3d& contact_point,
                                        const Eigen::Vector3d& unit_direction, double distance,
                                        double rate, double contact_speed) noexcept {
  PostImpactDs ds;
  ds.flow.target = contact_point + distance * unit_direction;
  ds.flow.gain = -rate * Eigen::Matrix3d::Identity();
  ds.max_speed = std::fmax(contact_speed, 0.0);
  return ds;
}

/// min(1, max_speed / |A (x - x_s)|) A (x - x_s) (m/s) at x (3, m).
inline Eigen::Vector3d post_impact_ds_velocity(const PostImpactDs& ds,
                                               const Eigen::Vector3d& x) noexcept {
  const Eigen::Vector3d v = linear_ds_velocity(ds.flow, x);
  const double speed = v.norm();
  return speed > ds.max_speed ? Eigen::Vector3d(v * (ds.max_speed / speed)) : v;
}

}  // namespace hitflux

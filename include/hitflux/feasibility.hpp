// Hit feasibility: can the arm hit an object of mass m at x* along h
// hard enough, and in which configuration?
//
// - max_speed_along: the largest end-effector speed along h that the joint
//   velocity bounds allow at one configuration (a small LP, solved exactly).
// - max_flux: that speed turned into the hitting flux of eq. 7 with the
//   configuration's impact inertia (lambda_h of eq. 3 or the effective mass m_h).
// - plan_feasibility: samples the self-motion manifold {q : FK(q) = x*} from
//   random seeds (position IK), refines each by null-space ascent of the impact
//   inertia and, separately, of the achievable flux, and reports the reachable range of lambda_h
//   and m_h and the largest achievable flux with the configuration and joint velocity that achieve
//   it.
// - A flat striker (FeasibilityOptions::face_axis): the same with the face normal
//   held along h, two more constraints on the manifold (solve_square_pose) and
//   on the speed at the impact (max_speed_along_square), so that the ranges
//   show what a square face costs.
//
// Allocation: max_speed_along, max_speed_along_square, max_flux, solve_position,
// solve_square_pose, refine_impact_inertia and refine_flux are noexcept and
// allocate nothing; plan_feasibility
// is set-up code (it validates its options by throwing std::invalid_argument
// and reserves the optional sample list once, before the per-seed loop).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/QR>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "hitflux/face_alignment.hpp"
#include "hitflux/flux.hpp"
#include "hitflux/hitting_controller.hpp"
#include "hitflux/model.hpp"
#include "hitflux/redundancy.hpp"
#include "hitflux/setup_error.hpp"
#include "hitflux/status.hpp"

namespace hitflux {

namespace detail {
/// a, b: an orthonormal basis of the plane normal to the unit vector u.
inline void plane_normal_to(const Eigen::Vector3d& u, Eigen::Vector3d& a,
                            Eigen::Vector3d& b) noexcept {
  int smallest = 0;
  for (int k = 1; k < 3; ++k) {
    if (std::fabs(u(k)) < std::fabs(u(smallest))) smallest = k;
  }
  a = u.cross(Eigen::Vector3d::Unit(smallest)).normalized();
  b = u.cross(a);
}

/// The checks max_speed_along and max_speed_along_square share.
template <int N>
Status check_speed_lp(const Eigen::Matrix<double, 3, N>& jacobian, const Eigen::Vector3d& h,
                      const Eigen::Matrix<double, N, 1>& lo,
                      const Eigen::Matrix<double, N, 1>& hi) noexcept {
  if (!jacobian.allFinite() || !h.allFinite() || !lo.allFinite() || !hi.allFinite()) {
    return Status::kNonFiniteInput;
  }
  if (!(h.norm() > 0.0)) return Status::kInvalidArgument;
  for (int i = 0; i < N; ++i) {
    if (lo(i) > hi(i)) return Status::kInfeasibleBounds;
  }
  for (int i = 0; i < N; ++i) {
    if (lo(i) > 0.0 || hi(i) < 0.0) return Status::kInvalidArgument;
  }
  return Status::kOk;
}
}  // namespace detail

namespace detail {

/// max_speed_along's LP in its reduced form, max c^T qd s.t. A qd = 0, lo <= qd
/// <= hi (A = [a^T J_v; b^T J_v], c = J_v^T h, a, b the plane_normal_to basis),
/// and the tolerances its solvers share.
template <int N>
struct SpeedLp {
  Eigen::Matrix<double, 2, N> A;
  Eigen::Matrix<double, N, 1> c, lo, hi;
  Eigen::Vector3d a, b;  ///< the basis of the plane normal to h
  double residual_tolerance = 0.0;
  double bound_tolerance = 0.0;
};

/// The LP for J_v (3 x N), unit h and the bounds (checked by check_speed_lp).
template <int N>
void speed_lp(const Eigen::Matrix<double, 3, N>& jacobian, const Eigen::Vector3d& unit,
              const Eigen::Matrix<double, N, 1>& lo, const Eigen::Matrix<double, N, 1>& hi,
              SpeedLp<N>& lp) noexcept {
  plane_normal_to(unit, lp.a, lp.b);
  lp.A.row(0) = lp.a.transpose() * jacobian;
  lp.A.row(1) = lp.b.transpose() * jacobian;
  lp.c = jacobian.transpose() * unit;
  lp.lo = lo;
  lp.hi = hi;
  // Tolerances relative to the problem's scale: |A| times the widest bound.
  const double bound_scale = std::fmax(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
  const double a_scale = lp.A.cwiseAbs().maxCoeff();
  lp.residual_tolerance = 1e-12 * (a_scale * bound_scale * N + 1e-300);
  lp.bound_tolerance = 1e-12 * (bound_scale + 1e-300);
}

/// Every basis of the LP (0, 1 or 2 free joints, the others at a bound): the
/// best feasible one. Exact whatever the rank of A or the degeneracy.
template <int N>
void max_speed_by_bases(const SpeedLp<N>& lp, double& best,
                        Eigen::Matrix<double, N, 1>& best_x) noexcept {
  using Vec = Eigen::Matrix<double, N, 1>;
  const auto& A = lp.A;
  best = 0.0;
  best_x.setZero();
  const auto consider = [&](const Vec& x) {
    if ((A * x).cwiseAbs().maxCoeff() > lp.residual_tolerance) return;
    const double value = lp.c.dot(x);
    if (value > best) {
      best = value;
      best_x = x;
    }
  };
  const auto within = [&](double v, int i, double& clipped) {
    if (v < lp.lo(i) - lp.bound_tolerance || v > lp.hi(i) + lp.bound_tolerance) return false;
    clipped = std::fmin(std::fmax(v, lp.lo(i)), lp.hi(i));
    return true;
  };
  // Free set {i, j}: -1 means "no joint"; {-1, -1}, {i, -1} and {i, j} with i < j.
  for (int i = -1; i < N; ++i) {
    for (int j = -1; j < N; ++j) {
      if (i < 0 && j >= 0) break;
      if (j >= 0 && j <= i) continue;
      const bool two = i >= 0 && j >= 0;
      const bool one = i >= 0 && j < 0;
      double det = 0.0;
      if (two) {
        det = A(0, i) * A(1, j) - A(0, j) * A(1, i);
        if (std::fabs(det) <= 1e-12 * A.col(i).norm() * A.col(j).norm() || det == 0.0) continue;
      }
      if (one && !(A.col(i).squaredNorm() > 0.0)) continue;
      const std::uint32_t patterns = 1u << N;
      for (std::uint32_t mask = 0; mask < patterns; ++mask) {
        // Free joints use bit value 0 only, so each basis is visited once per pattern.
        if (i >= 0 && (mask >> i & 1u)) continue;
        if (j >= 0 && (mask >> j & 1u)) continue;
        Vec x;
        for (int k = 0; k < N; ++k) x(k) = (mask >> k & 1u) ? lp.hi(k) : lp.lo(k);
        if (i >= 0) x(i) = 0.0;
        if (j >= 0) x(j) = 0.0;
        const Eigen::Vector2d r = -(A * x);
        if (two) {
          const double xi = (r(0) * A(1, j) - A(0, j) * r(1)) / det;
          const double xj = (A(0, i) * r(1) - r(0) * A(1, i)) / det;
          if (!within(xi, i, x(i)) || !within(xj, j, x(j))) continue;
        } else if (one) {
          const double xi = A.col(i).dot(r) / A.col(i).squaredNorm();
          if (!within(xi, i, x(i))) continue;
        }
        consider(x);
      }
    }
  }
}

/// Joints whose column of A is too small to move A qd beyond the residual
/// tolerance at any bound (e.g. one that moves the tool along h only, or not
/// at all): they have no kink line in the dual (r_k = c_k).
template <int N>
std::array<bool, N> negligible_columns(const SpeedLp<N>& lp) noexcept {
  std::array<bool, N> negligible{};
  for (int k = 0; k < N; ++k) {
    const double reach = std::fmax(-lp.lo(k), lp.hi(k));
    negligible[static_cast<std::size_t>(k)] =
        lp.A.col(k).cwiseAbs().maxCoeff() * reach <= lp.residual_tolerance / N;
  }
  return negligible;
}

/// An optimal dual y (2) of the LP: a minimiser of D(y) = sum_k hi_k (r_k)_+ +
/// lo_k (r_k)_-, r_k = c_k - a_k^T y, whose minimum is the LP's value (strong
/// duality). D is convex and piecewise linear; when the columns of the joints
/// that are not negligible have rank 2 its minimum lies at a crossing of two
/// kink lines r_i = r_j = 0 (a minimum set without a vertex would contain a
/// line orthogonal to every such a_k), so the C(N, 2) crossings are
/// compared; i, j: the two joints of the minimising one. False when no two of
/// those columns are independent.
template <int N>
bool dual_crossing(const SpeedLp<N>& lp, const std::array<bool, N>& negligible,
                   Eigen::Vector2d& y, int& best_i, int& best_j) noexcept {
  const auto& A = lp.A;
  double best_dual = INFINITY;
  best_i = -1;
  best_j = -1;
  for (int i = 0; i < N; ++i) {
    if (negligible[static_cast<std::size_t>(i)]) continue;
    for (int j = i + 1; j < N; ++j) {
      if (negligible[static_cast<std::size_t>(j)]) continue;
      const double det = A(0, i) * A(1, j) - A(0, j) * A(1, i);
      if (std::fabs(det) <= 1e-12 * A.col(i).norm() * A.col(j).norm() || det == 0.0) continue;
      // a_i^T y = c_i, a_j^T y = c_j.
      const Eigen::Vector2d crossing((lp.c(i) * A(1, j) - lp.c(j) * A(1, i)) / det,
                                     (A(0, i) * lp.c(j) - A(0, j) * lp.c(i)) / det);
      double dual = 0.0;
      for (int k = 0; k < N; ++k) {
        if (k == i || k == j) continue;
        const double r = lp.c(k) - A.col(k).dot(crossing);
        dual += r > 0.0 ? lp.hi(k) * r : lp.lo(k) * r;
      }
      if (dual < best_dual) {
        best_dual = dual;
        best_i = i;
        best_j = j;
        y = crossing;
      }
    }
  }
  return best_i >= 0;
}

/// The LP through its dual: at dual_crossing's y the optimal qd follows from
/// complementary slackness, the other joints at hi_k (r_k > 0) or lo_k (r_k <
/// 0), the two crossing joints solved from A qd = 0. A third line through the
/// crossing leaves one degree of freedom, set to the feasible value nearest
/// rest. False when the minimum is more degenerate (four lines through it, rank
/// A < 2, or a recovered joint outside its bounds beyond the tolerance): the
/// caller then enumerates.
template <int N>
bool max_speed_by_dual_crossings(const SpeedLp<N>& lp, double& best,
                                 Eigen::Matrix<double, N, 1>& best_x) noexcept {
  using Vec = Eigen::Matrix<double, N, 1>;
  const auto& A = lp.A;
  const std::array<bool, N> negligible = negligible_columns<N>(lp);
  Eigen::Vector2d best_y;
  int best_i = -1, best_j = -1;
  if (!dual_crossing<N>(lp, negligible, best_y, best_i, best_j)) return false;
  Vec x;
  int third = -1;  // a third line through the crossing, if any
  for (int k = 0; k < N; ++k) {
    if (k == best_i || k == best_j) {
      x(k) = 0.0;
      continue;
    }
    const double r = lp.c(k) - A.col(k).dot(best_y);
    const double tolerance =
        1e-9 * (std::fabs(lp.c(k)) + A.col(k).norm() * best_y.norm()) + 1e-300;
    if (std::fabs(r) <= tolerance) {
      x(k) = 0.0;
      // A joint that moves the tool neither along h nor across it (e.g. the last
      // joint's axis through the tool point): any value is optimal; keep it at rest.
      if (negligible[static_cast<std::size_t>(k)]) continue;
      if (third >= 0) return false;  // four lines through the crossing
      third = k;
      continue;
    }
    x(k) = r > 0.0 ? lp.hi(k) : lp.lo(k);
  }
  // Every x with the others as set and A x = 0 in the box is optimal. The two
  // crossing joints solve a_i x_i + a_j x_j = -A x - a_k t for the third joint's
  // value t: x_i = u - alpha t, x_j = w - beta t, with a_k = alpha a_i + beta a_j
  // (three shoulder axes through one point make such a triple on the iiwa).
  const int i = best_i, j = best_j;
  const double det = A(0, i) * A(1, j) - A(0, j) * A(1, i);
  const auto solve_pair = [&](const Eigen::Vector2d& v) {
    return Eigen::Vector2d((v(0) * A(1, j) - A(0, j) * v(1)) / det,
                           (A(0, i) * v(1) - v(0) * A(1, i)) / det);
  };
  const Eigen::Vector2d uw = solve_pair(-(A * x));
  double t = 0.0;
  Eigen::Vector2d alpha_beta = Eigen::Vector2d::Zero();
  if (third >= 0) {
    alpha_beta = solve_pair(A.col(third));
    double t_lo = lp.lo(third), t_hi = lp.hi(third);
    const auto restrict = [&](double base, double slope, int joint) {
      const double lo = lp.lo(joint) - lp.bound_tolerance, hi = lp.hi(joint) + lp.bound_tolerance;
      if (slope == 0.0) {
        if (base < lo || base > hi) t_hi = -INFINITY;
        return;
      }
      const double a = (base - hi) / slope, b = (base - lo) / slope;
      t_lo = std::fmax(t_lo, std::fmin(a, b));
      t_hi = std::fmin(t_hi, std::fmax(a, b));
    };
    restrict(uw(0), alpha_beta(0), i);
    restrict(uw(1), alpha_beta(1), j);
    if (!(t_lo <= t_hi)) return false;
    t = std::fmin(std::fmax(0.0, t_lo), t_hi);  // the feasible value nearest rest
    x(third) = t;
  }
  const double xi = uw(0) - alpha_beta(0) * t;
  const double xj = uw(1) - alpha_beta(1) * t;
  // Within the bounds up to the rounding of the solve (the final residual check
  // keeps what clipping moves within A's tolerance).
  const auto clip = [&](double v, double magnitude, int k, double& out) {
    const double tolerance = lp.bound_tolerance + 1e-12 * magnitude;
    if (v < lp.lo(k) - tolerance || v > lp.hi(k) + tolerance) return false;
    out = std::fmin(std::fmax(v, lp.lo(k)), lp.hi(k));
    return true;
  };
  if (!clip(xi, std::fabs(uw(0)) + std::fabs(alpha_beta(0) * t), i, x(i)) ||
      !clip(xj, std::fabs(uw(1)) + std::fabs(alpha_beta(1) * t), j, x(j))) {
    return false;
  }
  if ((A * x).cwiseAbs().maxCoeff() > lp.residual_tolerance) return false;
  const double value = lp.c.dot(x);
  if (!(value >= 0.0)) return false;
  best = value;
  best_x = x;
  return true;
}

}  // namespace detail

/// Largest speed s (m/s) along h (3, non-zero; normalised here) with
/// J_v qd = s h and lo <= qd <= hi (N each, rad/s; lo <= 0 <= hi), and the qd
/// achieving it, written to `speed` and `joint_velocity` (left untouched on failure).
///
/// Method: with a, b an orthonormal basis of the plane normal to h, the LP is
/// max c^T qd s.t. A qd = 0 (A = [a^T J_v; b^T J_v], 2 x N), lo <= qd <= hi,
/// c = J_v^T h. qd = 0 is feasible and the box is bounded, so an optimal basic
/// solution exists: its joints strictly inside their bounds have linearly
/// independent columns of A, hence at most rank(A) <= 2 of them. The solver
/// first minimises the LP's dual over the C(N, 2) crossings of its kink lines
/// and recovers the primal optimum by complementary slackness
/// (detail::max_speed_by_dual_crossings); where that optimum is degenerate, it
/// enumerates every basis (0, 1 or 2 free joints, the others at a bound: sum
/// over k <= 2 of C(N, k) 2^(N - k) candidates, 1,248 for N = 7) and keeps the
/// best feasible one (detail::max_speed_by_bases). Both are exact (no pivoting
/// rule, no cycling, rank-deficient A included) and bounded by N. Where the
/// optimum is not unique the joint rates are one optimal choice.
///
/// Status: kNonFiniteInput (NaN/Inf in any input), kInvalidArgument (zero h, or a
/// bound on the wrong side of 0), kInfeasibleBounds (lo_i > hi_i).
template <int N>
Status max_speed_along(const Eigen::Matrix<double, 3, N>& jacobian, const Eigen::Vector3d& h,
                       const Eigen::Matrix<double, N, 1>& lo, const Eigen::Matrix<double, N, 1>& hi,
                       double& speed, Eigen::Matrix<double, N, 1>& joint_velocity) noexcept {
  static_assert(N >= 1 && N <= 16, "max_speed_along enumerates 2^N bound patterns");
  using Vec = Eigen::Matrix<double, N, 1>;
  if (const Status c = detail::check_speed_lp<N>(jacobian, h, lo, hi); failed(c)) return c;
  detail::SpeedLp<N> lp;
  detail::speed_lp<N>(jacobian, h / h.norm(), lo, hi, lp);
  double best = 0.0;
  Vec best_x = Vec::Zero();
  if (!detail::max_speed_by_dual_crossings<N>(lp, best, best_x)) {
    detail::max_speed_by_bases<N>(lp, best, best_x);
  }
  speed = best;
  joint_velocity = best_x;
  return Status::kOk;
}

/// As max_speed_along, with a flat striker's face kept from turning at the
/// impact: also J_a qd = 0 for the face alignment rows J_a (2 x N,
/// FaceAlignmentTask::jacobian: the angular velocity normal to the face).
///
/// Method: the same exact basis enumeration with A = [a^T J_v; b^T J_v; J_a]
/// (4 x N): every free set of at most 4 joints with independent columns of A
/// (sum over k <= 4 of C(N, k) 2^(N - k) candidates, 2,088 for N = 7), the free
/// joints solved by a column-pivoting QR of their columns. Status as
/// max_speed_along; kNonFiniteInput also for a non-finite J_a.
template <int N>
Status max_speed_along_square(const Eigen::Matrix<double, 3, N>& jacobian,
                              const Eigen::Matrix<double, 2, N>& face_jacobian,
                              const Eigen::Vector3d& h, const Eigen::Matrix<double, N, 1>& lo,
                              const Eigen::Matrix<double, N, 1>& hi, double& speed,
                              Eigen::Matrix<double, N, 1>& joint_velocity) noexcept {
  static_assert(N >= 1 && N <= 16, "max_speed_along_square enumerates 2^N bound patterns");
  using Vec = Eigen::Matrix<double, N, 1>;
  constexpr int kRows = 4;
  if (!face_jacobian.allFinite()) return Status::kNonFiniteInput;
  if (const Status c = detail::check_speed_lp<N>(jacobian, h, lo, hi); failed(c)) return c;
  const Eigen::Vector3d unit = h.normalized();
  Eigen::Vector3d a, b;
  detail::plane_normal_to(unit, a, b);
  Eigen::Matrix<double, kRows, N> A;
  A.row(0) = a.transpose() * jacobian;
  A.row(1) = b.transpose() * jacobian;
  A.template bottomRows<2>() = face_jacobian;
  const Vec c = jacobian.transpose() * unit;
  const double bound_scale = std::fmax(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
  const double a_scale = A.cwiseAbs().maxCoeff();
  const double residual_tolerance = 1e-12 * (a_scale * bound_scale * N + 1e-300);
  const double bound_tolerance = 1e-12 * (bound_scale + 1e-300);
  using Columns = Eigen::Matrix<double, kRows, Eigen::Dynamic, 0, kRows, kRows>;
  double best = 0.0;
  Vec best_x = Vec::Zero();
  const std::uint32_t patterns = 1u << N;
  for (std::uint32_t free = 0; free < patterns; ++free) {
    int columns[kRows];
    int k = 0;
    for (int i = 0; i < N && k <= kRows; ++i) {
      if (free >> i & 1u) {
        if (k < kRows) columns[k] = i;
        ++k;
      }
    }
    if (k > kRows) continue;
    Columns AF(kRows, k);
    for (int j = 0; j < k; ++j) AF.col(j) = A.col(columns[j]);
    Eigen::ColPivHouseholderQR<Columns> qr(kRows, k);
    if (k > 0) {
      qr.setThreshold(1e-10);
      qr.compute(AF);
      if (qr.rank() < k) continue;
    }
    for (std::uint32_t mask = 0; mask < patterns; ++mask) {
      if (mask & free) continue;  // free joints take bit value 0 only
      Vec x;
      for (int i = 0; i < N; ++i) x(i) = (mask >> i & 1u) ? hi(i) : lo(i);
      for (int j = 0; j < k; ++j) x(columns[j]) = 0.0;
      bool inside = true;
      if (k > 0) {
        const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kRows, 1> xf = qr.solve(-(A * x));
        for (int j = 0; j < k && inside; ++j) {
          const int i = columns[j];
          if (xf(j) < lo(i) - bound_tolerance || xf(j) > hi(i) + bound_tolerance) inside = false;
          x(i) = std::fmin(std::fmax(xf(j), lo(i)), hi(i));
        }
      }
      if (!inside || (A * x).cwiseAbs().maxCoeff() > residual_tolerance) continue;
      const double value = c.dot(x);
      if (value > best) {
        best = value;
        best_x = x;
      }
    }
  }
  speed = best;
  joint_velocity = best_x;
  return Status::kOk;
}

/// Gradient (N, m/s per rad) over q (N, rad) of the largest speed along h (3,
/// non-zero) that lo <= qd <= hi allows (max_speed_along), from its optimal
/// joint rates `joint_velocity` at q and J (the tool Jacobian at q). By the
/// envelope theorem, with y an optimal dual of the LP and w = h - y_1 a - y_2 b
/// (a, b the basis of the plane normal to h that max_speed_along uses), d
/// speed / dq_k = w^T (dJ_v / dq_k) qd*: one pass of the generated
/// mobility_gradient and one of kinetic_energy_gradient (2 w^T dJ_v,k qd* is
/// their sum, as in manipulability_gradient). Where the LP's optimal basis
/// changes the speed is not differentiable and this is one of its one-sided
/// slopes. kSingularConfiguration when the LP has no dual vertex (J_v of rank
/// < 2 on the joints that can move).
template <class Robot>
Status max_speed_gradient(const typename Robot::JointVector& q, const typename Robot::Jacobian& J,
                          const Eigen::Vector3d& h, const typename Robot::JointVector& lo,
                          const typename Robot::JointVector& hi,
                          const typename Robot::JointVector& joint_velocity,
                          typename Robot::JointVector& gradient) noexcept {
  constexpr int N = Robot::kDof;
  using Vec = typename Robot::JointVector;
  const Eigen::Matrix<double, 3, N> Jv = J.template topRows<3>();
  if (const Status c = detail::check_speed_lp<N>(Jv, h, lo, hi); failed(c)) return c;
  if (!q.allFinite() || !joint_velocity.allFinite()) return Status::kNonFiniteInput;
  const Eigen::Vector3d unit = h.normalized();
  detail::SpeedLp<N> lp;
  detail::speed_lp<N>(Jv, unit, lo, hi, lp);
  Eigen::Vector2d y;
  int i = -1, j = -1;
  if (!detail::dual_crossing<N>(lp, detail::negligible_columns<N>(lp), y, i, j)) {
    return Status::kSingularConfiguration;
  }
  const Eigen::Vector3d w = unit - y(0) * lp.a - y(1) * lp.b;
  Vec mobility, energy;
  Robot::mobility_gradient(q, w, joint_velocity, mobility);
  Robot::kinetic_energy_gradient(q, joint_velocity, energy);
  gradient = 0.5 * mobility + energy;
  return Status::kOk;
}

/// Largest achievable flux at one configuration.
template <int N>
struct FluxCapacity {
  double directional_inertia = 0.0;  ///< lambda_h = h^T Lambda_t h (eq. 3), kg
  double effective_mass = 0.0;       ///< m_h = (h^T Lambda_t^-1 h)^-1, kg
  double impact_inertia = 0.0;       ///< the one of the two used in eq. 7, kg
  double speed = 0.0;                ///< max end-effector speed along h, m/s
  double flux = 0.0;                 ///< eq. 7 with that speed and impact inertia, m/s
  Eigen::Matrix<double, N, 1> joint_velocity = Eigen::Matrix<double, N, 1>::Zero();  ///< rad/s
};

/// Which joint velocities count as achievable when the largest speed along h is
/// computed.
enum class SpeedCapacity : std::uint8_t {
  /// Any qd within the bounds (max_speed_along): what the arm can physically do.
  kJointVelocityLp,
  /// Only the minimum-norm resolution qd = s J_v^+ h that the eq. 13 controller
  /// commands (damped pseudo-inverse as in HittingControllerConfig's defaults),
  /// scaled until a joint reaches its bound: what that controller can deliver.
  kMinimumNormResolution,
};

/// Largest s with lo <= s J_v^+ h <= hi (N each, rad/s; lo <= 0 <= hi) and the
/// speed along h it gives, (J_v s J_v^+ h) . h, written to `speed` and
/// `joint_velocity` (untouched on failure). J_v: 3 x N; h (3) unit. Fails with
/// kSingularConfiguration when J_v^+ h vanishes.
template <int N>
Status max_speed_minimum_norm(const Eigen::Matrix<double, 3, N>& Jv, const Eigen::Vector3d& h,
                              const Eigen::Matrix<double, N, 1>& lo,
                              const Eigen::Matrix<double, N, 1>& hi, double& speed,
                              Eigen::Matrix<double, N, 1>& joint_velocity) noexcept {
  Eigen::Matrix<double, N, 3> pinv;
  if (!damped_pseudo_inverse<N>(Jv, 0.02, 0.05, pinv)) return Status::kSingularConfiguration;
  const Eigen::Matrix<double, N, 1> unit_rate = pinv * h;
  double scale = INFINITY;
  for (int i = 0; i < N; ++i) {
    if (unit_rate(i) > 0.0) scale = std::fmin(scale, hi(i) / unit_rate(i));
    if (unit_rate(i) < 0.0) scale = std::fmin(scale, lo(i) / unit_rate(i));
  }
  if (!std::isfinite(scale)) return Status::kSingularConfiguration;
  joint_velocity = scale * unit_rate;
  speed = (Jv * joint_velocity).dot(h);
  return Status::kOk;
}

namespace detail {
/// max_flux at the configuration whose J, Lambda_t and M^-1 J_t^T `data` holds
/// (after compute_translational_task_inertia), for a unit h.
template <class Robot>
Status flux_capacity_from_data(Data<Robot>& data, const Eigen::Vector3d& unit, double object_mass,
                               ImpactInertia inertia, const typename Robot::JointVector& lo,
                               const typename Robot::JointVector& hi,
                               FluxCapacity<Robot::kDof>& out, SpeedCapacity capacity,
                               const Eigen::Vector3d* face_axis) noexcept {
  constexpr int N = Robot::kDof;
  FluxCapacity<N> result;
  result.directional_inertia = directional_inertia(data.translational_inertia, unit);
  result.effective_mass = effective_mass(data, unit);
  if (!(result.effective_mass > 0.0) || !(result.directional_inertia > 0.0)) {
    return Status::kSingularConfiguration;
  }
  result.impact_inertia =
      inertia == ImpactInertia::kEffectiveMass ? result.effective_mass : result.directional_inertia;
  const Eigen::Matrix<double, 3, N> Jv = data.jacobian.template topRows<3>();
  Status lp;
  if (face_axis != nullptr) {
    FaceAlignmentTask<N> face;
    lp = face_alignment_task<N>(data.tool_rotation, data.jacobian, *face_axis, unit, 0.0, face);
    if (failed(lp)) return lp;
    lp = max_speed_along_square<N>(Jv, face.jacobian, unit, lo, hi, result.speed,
                                   result.joint_velocity);
  } else {
    lp = capacity == SpeedCapacity::kJointVelocityLp
             ? max_speed_along<N>(Jv, unit, lo, hi, result.speed, result.joint_velocity)
             : max_speed_minimum_norm<N>(Jv, unit, lo, hi, result.speed, result.joint_velocity);
  }
  if (failed(lp)) return lp;
  result.flux = hitting_flux(result.impact_inertia, object_mass, result.speed);
  out = result;
  return Status::kOk;
}
}  // namespace detail

/// Eq. 7 at the largest speed along h (3, non-zero) that lo <= qd <= hi (N each,
/// rad/s) allows at q (N, rad), for an object of mass object_mass (kg, >= 0),
/// with the impact inertia `inertia`, counting the joint velocities `capacity`
/// admits. With `face_axis` (a flat striker's face normal, tool frame, unit)
/// the speed is max_speed_along_square's, the face kept from turning at the
/// impact (the joint velocity LP only; kInvalidArgument otherwise). Result in
/// `out` (untouched on failure).
template <class Robot>
Status max_flux(const Model<Robot>& model, Data<Robot>& data, const typename Robot::JointVector& q,
                const Eigen::Vector3d& h, double object_mass, ImpactInertia inertia,
                const typename Robot::JointVector& lo, const typename Robot::JointVector& hi,
                FluxCapacity<Robot::kDof>& out,
                SpeedCapacity capacity = SpeedCapacity::kJointVelocityLp,
                const Eigen::Vector3d* face_axis = nullptr) noexcept {
  if (!std::isfinite(object_mass) || !h.allFinite()) return Status::kNonFiniteInput;
  if (object_mass < 0.0 || !(h.norm() > 0.0)) return Status::kInvalidArgument;
  if (face_axis != nullptr && capacity != SpeedCapacity::kJointVelocityLp) {
    return Status::kInvalidArgument;
  }
  const Status s = compute_translational_task_inertia(model, data, q);
  if (failed(s)) return s;
  const Status f =
      detail::flux_capacity_from_data(data, h.normalized(), object_mass, inertia, lo, hi, out,
                                      capacity, face_axis);
  return failed(f) ? f : s;
}

/// How refine_flux differentiates the largest flux of a configuration.
enum class FluxGradient : std::uint8_t {
  /// max_flux_gradient (the LP's dual): one evaluation per step. With a face or
  /// the minimum-norm capacity, which it does not cover, the forward difference.
  kAnalytic,
  /// Forward differences of max_flux, step 1e-6 rad: N + 1 evaluations per step.
  kForwardDifference,
};

struct FeasibilityOptions {
  int seeds = 100;                   ///< random IK seeds, uniform within the position limits
  std::uint64_t random_seed = 1;     ///< PRNG (std::mt19937_64) seed
  int ik_iterations = 500;           ///< cap per IK solve
  double position_tolerance = 1e-6;  ///< m, |FK(q) - x*| for a configuration to count
  double limit_margin = 1e-3;        ///< rad kept from the position limits
  int refine_iterations = 300;       ///< cap on the null-space ascent per seed (0: no refinement)
  int refine_flux_iterations = 100;  ///< cap on the flux ascent per seed (0: none)
  double refine_step = 0.05;  ///< initial ascent step, rad per unit of gradient (kg/rad, or m/s per
                              ///< rad for the flux)
  double refine_trust_region = 0.05;        ///< rad, largest joint change per ascent step
  double refine_gradient_tolerance = 1e-6;  ///< kg/rad on |N grad|: stop ascending
  double velocity_fraction = 1.0;  ///< of the model's velocity limits used in the speed LP (0, 1]
  /// Impact inertia of eq. 7 and the quantity the refinement maximises.
  ImpactInertia impact_inertia = ImpactInertia::kEffectiveMass;
  /// Joint velocities counted in the largest speed (and flux) of a configuration.
  SpeedCapacity speed_capacity = SpeedCapacity::kJointVelocityLp;
  /// How the flux ascent takes its gradient.
  FluxGradient flux_gradient = FluxGradient::kAnalytic;
  bool keep_samples = false;  ///< store every evaluated configuration in the result
  /// A flat striker's face normal in the tool frame (non-zero; normalised): every configuration
  /// has it along h within face_tolerance (solve_square_pose), the refinements move in the null
  /// space of the position and the face, and the speed LP keeps the face from turning at the
  /// impact (max_speed_along_square). Empty: the tool position only (a spherical striker).
  std::optional<Eigen::Vector3d> face_axis;
  double face_tolerance = 1e-6;  ///< rad, the face angle for a configuration to count
};

template <int N>
struct FeasibilitySample {
  Eigen::Matrix<double, N, 1> q = Eigen::Matrix<double, N, 1>::Zero();  ///< rad
  FluxCapacity<N> capacity;
  /// How q was found: straight from IK, or after the ascent of the impact
  /// inertia or of the flux.
  enum class Origin : std::uint8_t { kIk, kInertiaAscent, kFluxAscent } origin = Origin::kIk;
};

template <int N>
struct FeasibilityResult {
  int seeds = 0;
  int reached = 0;  ///< seeds whose IK met the position tolerance
  /// Reachable range over every evaluated configuration, kg.
  double min_directional_inertia = 0.0, max_directional_inertia = 0.0;
  double min_effective_mass = 0.0, max_effective_mass = 0.0;
  Eigen::Matrix<double, N, 1> max_directional_inertia_q = Eigen::Matrix<double, N, 1>::Zero();
  Eigen::Matrix<double, N, 1> max_effective_mass_q = Eigen::Matrix<double, N, 1>::Zero();
  /// The configuration with the largest flux for the object mass, and its capacity.
  Eigen::Matrix<double, N, 1> best_flux_q = Eigen::Matrix<double, N, 1>::Zero();
  FluxCapacity<N> best_flux;
  std::vector<FeasibilitySample<N>> samples;  ///< when options.keep_samples
};

namespace detail {
/// lo, hi: the position limits shrunk by `margin` (rad); q (N) clamped into them.
template <class Robot>
void clamp_into_limits(const Model<Robot>& model, double margin, typename Robot::JointVector& lo,
                       typename Robot::JointVector& hi, typename Robot::JointVector& q) noexcept {
  lo = model.lower_limits().array() + margin;
  hi = model.upper_limits().array() - margin;
  q = q.cwiseMax(lo).cwiseMin(hi);
}
}  // namespace detail

namespace detail {
/// The damped least-squares position IK of solve_position, for a finite q
/// (N, rad, updated in place) and x* (3, m). With `hold_clamped`, a joint that
/// a step clamps at the position limits (shrunk by `margin`) is held there and
/// the next steps are solved with the others, so that near x* the error keeps
/// its Newton-like decrease instead of losing that joint's share every step;
/// the joints `held` marks are held from the start. Returns as solve_position.
template <class Robot>
Status position_ik(const Model<Robot>& model, const Eigen::Vector3d& target, int iterations,
                   double tolerance, double margin, std::array<bool, Robot::kDof> held,
                   bool hold_clamped, typename Robot::JointVector& q) noexcept {
  constexpr int N = Robot::kDof;
  using Vec = typename Robot::JointVector;
  Vec lo, hi;
  clamp_into_limits(model, margin, lo, hi, q);
  Eigen::Matrix3d R;
  Eigen::Vector3d x;
  typename Robot::Jacobian J;
  Eigen::Matrix<double, N, 3> pinv;
  for (int k = 0; k < iterations; ++k) {
    Robot::tool_pose_and_jacobian(q, R, x, J);
    const Eigen::Vector3d error = target - x;
    if (error.norm() < tolerance) return Status::kOk;
    Eigen::Matrix<double, 3, N> Jv = J.template topRows<3>();
    for (int i = 0; i < N; ++i) {
      if (held[static_cast<std::size_t>(i)]) Jv.col(i).setZero();
    }
    if (!damped_pseudo_inverse<N>(Jv, 0.02, 0.05, pinv)) return Status::kSingularConfiguration;
    const Eigen::Vector3d step =
        error.norm() > 0.05 ? Eigen::Vector3d(0.05 * error.normalized()) : error;
    q += pinv * step;
    for (int i = 0; i < N && hold_clamped; ++i) {
      if (q(i) <= lo(i) || q(i) >= hi(i)) held[static_cast<std::size_t>(i)] = true;
    }
    q = q.cwiseMax(lo).cwiseMin(hi);
  }
  Robot::tool_pose_and_jacobian(q, R, x, J);
  return (target - x).norm() < tolerance ? Status::kOk : Status::kIterationLimit;
}
}  // namespace detail

/// Damped least-squares position IK from q (N, rad, updated in place) to x* (3,
/// m), each step clamped into the position limits shrunk by `margin` (rad);
/// the tool moves at most 0.05 m per step toward x*. kOk when |FK(q) - x*| <
/// tolerance (m) within `iterations`, kIterationLimit otherwise.
template <class Robot>
Status solve_position(const Model<Robot>& model, const Eigen::Vector3d& target, int iterations,
                      double tolerance, double margin, typename Robot::JointVector& q) noexcept {
  if (!q.allFinite() || !target.allFinite()) return Status::kNonFiniteInput;
  return detail::position_ik(model, target, iterations, tolerance, margin, {}, false, q);
}

/// A flat striker's face to hold square to the hit direction.
struct SquareFace {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();       ///< face normal a, tool frame, unit
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< h, base frame, unit
};

/// Damped least-squares IK of the tool position and the face: from q (N, rad,
/// updated in place) to FK(q) = x* (3, m) with the face normal R a along h,
/// each step clamped into the position limits shrunk by `margin` (rad); per
/// step the tool moves at most 0.05 m and the face turns at most 0.3 rad. kOk
/// when |FK(q) - x*| < tolerance (m) and the face angle < angle_tolerance (rad)
/// within `iterations`, kIterationLimit otherwise.
template <class Robot>
Status solve_square_pose(const Model<Robot>& model, const Eigen::Vector3d& target,
                         const SquareFace& face, int iterations, double tolerance,
                         double angle_tolerance, double margin,
                         typename Robot::JointVector& q) noexcept {
  constexpr int N = Robot::kDof;
  using Vec = typename Robot::JointVector;
  if (!q.allFinite() || !target.allFinite()) return Status::kNonFiniteInput;
  Vec lo, hi;
  detail::clamp_into_limits(model, margin, lo, hi, q);
  Eigen::Matrix3d R;
  Eigen::Vector3d x;
  typename Robot::Jacobian J;
  FaceAlignmentTask<N> task;
  const auto evaluate = [&]() noexcept {
    Robot::tool_pose_and_jacobian(q, R, x, J);
    return face_alignment_task<N>(R, J, face.axis, face.direction, 1.0, task);
  };
  for (int k = 0; k < iterations; ++k) {
    if (const Status s = evaluate(); failed(s)) return s;
    const Eigen::Vector3d error = target - x;
    if (error.norm() < tolerance && task.misalignment < angle_tolerance) return Status::kOk;
    // The turn about n x h by the face angle (the task's rate at gain 1 has
    // magnitude sin theta), any turn within the plane when n is opposite h.
    Eigen::Vector2d turn = task.desired_rate;
    const double sine = turn.norm();
    if (sine > 1e-9) {
      turn *= task.misalignment / sine;
    } else if (task.misalignment > 1.0) {
      turn = Eigen::Vector2d(task.misalignment, 0.0);
    }
    if (turn.norm() > 0.3) turn *= 0.3 / turn.norm();
    Eigen::Matrix<double, 5, 1> step;
    step << (error.norm() > 0.05 ? Eigen::Vector3d(0.05 * error.normalized()) : error), turn;
    Eigen::Matrix<double, 5, N> A;
    A.template topRows<3>() = J.template topRows<3>();
    A.template bottomRows<2>() = task.jacobian;
    const Eigen::LLT<Eigen::Matrix<double, 5, 5>> llt(A * A.transpose() +
                                                      1e-4 * Eigen::Matrix<double, 5, 5>::Identity());
    if (llt.info() != Eigen::Success) return Status::kSingularConfiguration;
    q += A.transpose() * llt.solve(step);
    q = q.cwiseMax(lo).cwiseMin(hi);
  }
  if (const Status s = evaluate(); failed(s)) return s;
  return (target - x).norm() < tolerance && task.misalignment < angle_tolerance
             ? Status::kOk
             : Status::kIterationLimit;
}

namespace detail {
/// The face of options.face_axis for direction h (3, non-zero), or false
/// when the options hold none.
inline bool square_face(const FeasibilityOptions& options, const Eigen::Vector3d& h,
                        SquareFace& face) noexcept {
  if (!options.face_axis) return false;
  face.axis = options.face_axis->normalized();
  face.direction = h.normalized();
  return true;
}

/// `gradient` (N) projected onto the null space of the position and face rows
/// A (5 x N) with the `locked` joints' columns removed and their components
/// zeroed (lightly damped: a reduced A may lose rank). False when the solve
/// fails.
template <int N>
bool locked_square_null_space_gradient(const Eigen::Matrix<double, 5, N>& A,
                                       const Eigen::Matrix<double, N, 1>& gradient,
                                       const std::array<bool, N>& locked,
                                       Eigen::Matrix<double, N, 1>& null_gradient) noexcept {
  Eigen::Matrix<double, 5, N> reduced = A;
  Eigen::Matrix<double, N, 1> g = gradient;
  for (int i = 0; i < N; ++i) {
    if (locked[static_cast<std::size_t>(i)]) {
      reduced.col(i).setZero();
      g(i) = 0.0;
    }
  }
  const Eigen::LLT<Eigen::Matrix<double, 5, 5>> llt(
      reduced * reduced.transpose() + 1e-8 * Eigen::Matrix<double, 5, 5>::Identity());
  if (llt.info() != Eigen::Success) return false;
  const Eigen::Matrix<double, 5, 1> task = reduced * g;
  null_gradient = g - reduced.transpose() * llt.solve(task);
  for (int i = 0; i < N; ++i) {
    if (locked[static_cast<std::size_t>(i)]) null_gradient(i) = 0.0;
  }
  return null_gradient.allFinite();
}

template <class Robot>
Status impact_inertia_gradient(const Model<Robot>& model, Data<Robot>& data,
                               const typename Robot::JointVector& q, const Eigen::Vector3d& unit,
                               ImpactInertia inertia, double& value,
                               typename Robot::JointVector& gradient) noexcept {
  if (inertia == ImpactInertia::kEffectiveMass) {
    const Status s = compute_effective_mass_gradient(model, data, q, unit);
    if (failed(s)) return s;
    value = data.effective_mass;
    gradient = data.effective_mass_gradient;
    return s;
  }
  const Status s = compute_directional_inertia_gradient(model, data, q, unit);
  if (failed(s)) return s;
  value = data.directional_inertia;
  gradient = data.directional_inertia_gradient;
  return s;
}
}  // namespace detail

/// max_flux (joint velocity LP, no face) and its gradient over q (N, m/s per
/// rad): phi = I / (I + m_o) s (eq. 7, I the impact inertia, s the LP speed)
/// gives d phi = m_o s / (I + m_o)^2 dI + I / (I + m_o) ds, dI from the
/// analytic inertia gradients (model.hpp) and ds from max_speed_gradient.
/// Results in `out` and `gradient` (untouched on failure); statuses as
/// max_flux and max_speed_gradient.
template <class Robot>
Status max_flux_gradient(const Model<Robot>& model, Data<Robot>& data,
                         const typename Robot::JointVector& q, const Eigen::Vector3d& h,
                         double object_mass, ImpactInertia inertia,
                         const typename Robot::JointVector& lo,
                         const typename Robot::JointVector& hi, FluxCapacity<Robot::kDof>& out,
                         typename Robot::JointVector& gradient) noexcept {
  using Vec = typename Robot::JointVector;
  if (!std::isfinite(object_mass) || !h.allFinite()) return Status::kNonFiniteInput;
  if (object_mass < 0.0 || !(h.norm() > 0.0)) return Status::kInvalidArgument;
  const Eigen::Vector3d unit = h.normalized();
  // The inertia gradient evaluates Lambda_t at q, which the capacity then reads.
  double value = 0.0;
  Vec inertia_gradient;
  const Status s =
      detail::impact_inertia_gradient(model, data, q, unit, inertia, value, inertia_gradient);
  if (failed(s)) return s;
  FluxCapacity<Robot::kDof> capacity;
  if (const Status f = detail::flux_capacity_from_data(data, unit, object_mass, inertia, lo, hi,
                                                       capacity, SpeedCapacity::kJointVelocityLp,
                                                       nullptr);
      failed(f)) {
    return f;
  }
  Vec speed_gradient;
  if (const Status d = max_speed_gradient<Robot>(q, data.jacobian, unit, lo, hi,
                                                 capacity.joint_velocity, speed_gradient);
      failed(d)) {
    return d;
  }
  const double total = capacity.impact_inertia + object_mass;
  gradient = (capacity.impact_inertia / total) * speed_gradient +
             (object_mass * capacity.speed / (total * total)) * inertia_gradient;
  out = capacity;
  return s;
}

namespace detail {
/// Monotone projected ascent of objective(q, value, gradient) -> Status along
/// the self-motion manifold at x* (3, m), from q (N, rad) with FK(q) = x*:
/// each step is the gradient projected into the null space of J_v (joints held
/// at a limit are locked), cut to the per-joint trust region, followed by
/// position IK back to x* (position_ik, holding the locked joints and the ones
/// a step clamps); with options.face_axis, the null space of J_v and the face
/// rows and solve_square_pose back, for the hit direction `direction` (3,
/// non-zero); it is taken only when the objective rises (the step size then
/// grows by 1.5) and halves otherwise. q is replaced by the final
/// configuration. kOk when it stops on the gradient tolerance or a vanishing
/// step, kIterationLimit when the cap stops it (q still improved).
template <class Robot, class Objective>
Status ascend_self_motion(const Model<Robot>& model, const Eigen::Vector3d& target,
                          const Eigen::Vector3d& direction,
                          const FeasibilityOptions& options, int iterations, Objective&& objective,
                          typename Robot::JointVector& q) noexcept {
  constexpr int N = Robot::kDof;
  using Vec = typename Robot::JointVector;
  if (!q.allFinite() || !target.allFinite()) return Status::kNonFiniteInput;
  const Vec lo = model.lower_limits().array() + options.limit_margin;
  const Vec hi = model.upper_limits().array() - options.limit_margin;
  Vec current = q;
  double value = 0.0;
  Vec gradient;
  if (const Status s = objective(current, value, gradient); failed(s)) return s;
  double step_size = options.refine_step;
  Eigen::Matrix3d R;
  Eigen::Vector3d x;
  typename Robot::Jacobian J;
  Eigen::Matrix<double, N, 3> pinv;
  Status outcome = Status::kIterationLimit;
  SquareFace face;
  const bool square = square_face(options, direction, face);
  Eigen::Matrix<double, 5, N> square_rows;
  for (int iteration = 0; iteration < iterations; ++iteration) {
    Robot::tool_pose_and_jacobian(current, R, x, J);
    if (square) {
      FaceAlignmentTask<N> task;
      if (const Status s = face_alignment_task<N>(R, J, face.axis, face.direction, 0.0, task);
          failed(s)) {
        return s;
      }
      square_rows.template topRows<3>() = J.template topRows<3>();
      square_rows.template bottomRows<2>() = task.jacobian;
    }
    std::array<bool, N> locked{};
    Vec null_gradient = Vec::Zero();
    for (int pass = 0; pass < N; ++pass) {
      const bool projected =
          square ? locked_square_null_space_gradient<N>(square_rows, gradient, locked,
                                                        null_gradient)
                 : locked_null_space_gradient<N>(J.template topRows<3>(), gradient, locked, 1e-3,
                                                 1e-2, pinv, null_gradient);
      if (!projected) return Status::kSingularConfiguration;
      bool changed = false;
      for (int i = 0; i < N; ++i) {
        const bool pushes_lower = current(i) <= lo(i) && null_gradient(i) < 0.0;
        const bool pushes_upper = current(i) >= hi(i) && null_gradient(i) > 0.0;
        if ((pushes_lower || pushes_upper) && !locked[static_cast<std::size_t>(i)]) {
          locked[static_cast<std::size_t>(i)] = true;
          changed = true;
        }
      }
      if (!changed) break;
    }
    Vec step = step_size * null_gradient;
    const double largest = step.cwiseAbs().maxCoeff();
    if (null_gradient.norm() <= options.refine_gradient_tolerance || largest < 1e-12) {
      outcome = Status::kOk;
      break;
    }
    if (largest > options.refine_trust_region) step *= options.refine_trust_region / largest;
    Vec candidate = (current + step).cwiseMax(lo).cwiseMin(hi);
    double candidate_value = 0.0;
    Vec candidate_gradient;
    const Status back =
        square ? solve_square_pose(model, target, face, 50, options.position_tolerance,
                                   options.face_tolerance, options.limit_margin, candidate)
               : position_ik(model, target, 50, options.position_tolerance,
                             options.limit_margin, locked, true, candidate);
    if (back == Status::kOk &&
        succeeded(objective(candidate, candidate_value, candidate_gradient)) &&
        candidate_value > value) {
      current = candidate;
      value = candidate_value;
      gradient = candidate_gradient;
      step_size *= 1.5;
    } else {
      step_size *= 0.5;
    }
  }
  q = current;
  return outcome;
}
}  // namespace detail

/// Local maximisation of the impact inertia (options.impact_inertia: lambda_h
/// or m_h) along the self-motion manifold at x* (3, m) for direction h (3,
/// non-zero), from q (N, rad) with FK(q) = x*, by detail::ascend_self_motion
/// on the analytic gradient (model.hpp). The inertia never decreases.
template <class Robot>
Status refine_impact_inertia(const Model<Robot>& model, Data<Robot>& data,
                             const Eigen::Vector3d& target, const Eigen::Vector3d& h,
                             const FeasibilityOptions& options,
                             typename Robot::JointVector& q) noexcept {
  if (!h.allFinite()) return Status::kNonFiniteInput;
  if (!(h.norm() > 0.0)) return Status::kInvalidArgument;
  const Eigen::Vector3d unit = h.normalized();
  return detail::ascend_self_motion(
      model, target, unit, options, options.refine_iterations,
      [&](const typename Robot::JointVector& at, double& value,
          typename Robot::JointVector& gradient) noexcept {
        return detail::impact_inertia_gradient(model, data, at, unit, options.impact_inertia, value,
                                               gradient);
      },
      q);
}

/// Local maximisation of the achievable flux (max_flux for object_mass, kg,
/// with +-velocity_fraction times the velocity limits) along the self-motion
/// manifold, like refine_impact_inertia. The gradient (options.flux_gradient)
/// is max_flux_gradient's (analytic: the envelope theorem for the LP speed) for
/// the joint velocity LP without a face; with a face, the minimum-norm capacity
/// or kForwardDifference it is a forward difference (step 1e-6 rad, N + 1
/// evaluations of Lambda_t and the LP). The LP optimum is only piecewise
/// smooth in q (its basis changes); the monotone acceptance keeps the flux
/// from decreasing across a basis change.
template <class Robot>
Status refine_flux(const Model<Robot>& model, Data<Robot>& data, const Eigen::Vector3d& target,
                   const Eigen::Vector3d& h, double object_mass, const FeasibilityOptions& options,
                   typename Robot::JointVector& q) noexcept {
  using Vec = typename Robot::JointVector;
  if (!h.allFinite()) return Status::kNonFiniteInput;
  if (!(h.norm() > 0.0)) return Status::kInvalidArgument;
  const Vec hi = options.velocity_fraction * model.velocity_limits();
  const Vec lo = -hi;
  SquareFace face;
  const bool square = detail::square_face(options, h, face);
  const Eigen::Vector3d* face_axis = square ? &face.axis : nullptr;
  return detail::ascend_self_motion(
      model, target, h, options, options.refine_flux_iterations,
      [&](const Vec& at, double& value, Vec& gradient) noexcept {
        FluxCapacity<Robot::kDof> capacity;
        if (options.flux_gradient == FluxGradient::kAnalytic && !square &&
            options.speed_capacity == SpeedCapacity::kJointVelocityLp) {
          const Status s = max_flux_gradient(model, data, at, h, object_mass,
                                             options.impact_inertia, lo, hi, capacity, gradient);
          value = capacity.flux;
          return s;
        }
        const Status s = max_flux(model, data, at, h, object_mass, options.impact_inertia, lo, hi,
                                  capacity, options.speed_capacity, face_axis);
        if (failed(s)) return s;
        value = capacity.flux;
        constexpr double kStep = 1e-6;
        for (int k = 0; k < Robot::kDof; ++k) {
          Vec shifted = at;
          shifted(k) += kStep;
          if (const Status sk =
                  max_flux(model, data, shifted, h, object_mass, options.impact_inertia, lo, hi,
                           capacity, options.speed_capacity, face_axis);
              failed(sk)) {
            return sk;
          }
          gradient(k) = (capacity.flux - value) / kStep;
        }
        return s;
      },
      q);
}

namespace detail {
inline void require(bool condition, const std::string& field, double value,
                    const char* requirement) {
  if (!condition) {
    std::ostringstream text;
    text << "FeasibilityOptions." << field << " = " << value << ": " << requirement;
    throw_invalid_argument(text.str());
  }
}
}  // namespace detail

/// Samples the self-motion manifold at hit point x* (3, m) for hit direction h
/// (3, non-zero) and object mass object_mass (kg, >= 0): options.seeds random
/// configurations within the position limits, position IK to x* (with
/// options.face_axis: solve_square_pose, the face along h), then the
/// null-space refinements of the impact inertia and of the flux; the IK
/// solution and both refined ones are evaluated (max_flux with +-velocity_fraction times the
/// velocity limits). Throws std::invalid_argument naming a bad option or input.
/// Returns kIterationLimit (result.reached == 0) when no seed reached x*.
template <class Robot>
Status plan_feasibility(const Model<Robot>& model, const Eigen::Vector3d& target,
                        const Eigen::Vector3d& h, double object_mass,
                        const FeasibilityOptions& options, FeasibilityResult<Robot::kDof>& result) {
  constexpr int N = Robot::kDof;
  using Vec = typename Robot::JointVector;
  detail::require(options.seeds > 0, "seeds", options.seeds, "must be positive");
  detail::require(options.ik_iterations > 0, "ik_iterations", options.ik_iterations,
                  "must be positive");
  detail::require(options.refine_iterations >= 0, "refine_iterations", options.refine_iterations,
                  "must be >= 0");
  detail::require(options.position_tolerance > 0.0, "position_tolerance",
                  options.position_tolerance, "must be positive (m)");
  detail::require(options.limit_margin >= 0.0, "limit_margin", options.limit_margin,
                  "must be >= 0 (rad)");
  detail::require(options.refine_flux_iterations >= 0, "refine_flux_iterations",
                  options.refine_flux_iterations, "must be >= 0");
  detail::require(options.refine_step > 0.0, "refine_step", options.refine_step,
                  "must be positive (rad per kg/rad)");
  detail::require(options.refine_trust_region > 0.0, "refine_trust_region",
                  options.refine_trust_region, "must be positive (rad)");
  detail::require(options.refine_gradient_tolerance >= 0.0, "refine_gradient_tolerance",
                  options.refine_gradient_tolerance, "must be >= 0 (kg/rad)");
  detail::require(options.velocity_fraction > 0.0 && options.velocity_fraction <= 1.0,
                  "velocity_fraction", options.velocity_fraction, "must be in (0, 1]");
  if (options.face_axis) {
    const Eigen::Vector3d& a = *options.face_axis;
    for (int k = 0; k < 3; ++k) detail::require(std::isfinite(a(k)), "face_axis", a(k), "not finite");
    detail::require(a.norm() > 1e-9, "face_axis", a.norm(), "must be non-zero (the value: its norm)");
    detail::require(options.speed_capacity == SpeedCapacity::kJointVelocityLp, "speed_capacity",
                    static_cast<double>(options.speed_capacity),
                    "must be the joint velocity LP with face_axis");
  }
  detail::require(options.face_tolerance > 0.0, "face_tolerance", options.face_tolerance,
                  "must be positive (rad)");
  if (!target.allFinite()) throw_invalid_argument("plan_feasibility: hit point is not finite");
  if (!h.allFinite() || !(h.norm() > 0.0)) {
    throw_invalid_argument("plan_feasibility: hit direction must be finite and non-zero");
  }
  if (!std::isfinite(object_mass) || object_mass < 0.0) {
    std::ostringstream text;
    text << "plan_feasibility: object mass " << object_mass << " kg must be finite and >= 0";
    throw_invalid_argument(text.str());
  }
  for (int i = 0; i < N; ++i) {
    if (!std::isfinite(model.lower_limits()(i)) || !std::isfinite(model.upper_limits()(i))) {
      throw_invalid_argument("plan_feasibility: joint " + std::to_string(i) +
                             " has no finite position limits to sample within");
    }
  }

  FeasibilityResult<N> out;
  out.seeds = options.seeds;
  if (options.keep_samples) out.samples.reserve(3 * static_cast<std::size_t>(options.seeds));
  const Vec hi_velocity = options.velocity_fraction * model.velocity_limits();
  const Vec lo_velocity = -hi_velocity;
  Data<Robot> data(model);
  std::mt19937_64 generator(options.random_seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  bool any = false;
  SquareFace face;
  const bool square = detail::square_face(options, h, face);
  const auto record = [&](const Vec& q, typename FeasibilitySample<N>::Origin origin) {
    FluxCapacity<N> capacity;
    if (failed(max_flux(model, data, q, h, object_mass, options.impact_inertia, lo_velocity,
                        hi_velocity, capacity, options.speed_capacity,
                        square ? &face.axis : nullptr))) {
      return;
    }
    if (!any || capacity.directional_inertia < out.min_directional_inertia) {
      out.min_directional_inertia = capacity.directional_inertia;
    }
    if (!any || capacity.directional_inertia > out.max_directional_inertia) {
      out.max_directional_inertia = capacity.directional_inertia;
      out.max_directional_inertia_q = q;
    }
    if (!any || capacity.effective_mass < out.min_effective_mass) {
      out.min_effective_mass = capacity.effective_mass;
    }
    if (!any || capacity.effective_mass > out.max_effective_mass) {
      out.max_effective_mass = capacity.effective_mass;
      out.max_effective_mass_q = q;
    }
    if (!any || capacity.flux > out.best_flux.flux) {
      out.best_flux = capacity;
      out.best_flux_q = q;
    }
    any = true;
    if (options.keep_samples) out.samples.push_back({q, capacity, origin});
  };
  for (int seed = 0; seed < options.seeds; ++seed) {
    Vec q;
    for (int i = 0; i < N; ++i) {
      const double lo = model.lower_limits()(i) + options.limit_margin;
      const double hi = model.upper_limits()(i) - options.limit_margin;
      q(i) = lo + (hi - lo) * uniform(generator);
    }
    const Status ik =
        square ? solve_square_pose(model, target, face, options.ik_iterations,
                                   options.position_tolerance, options.face_tolerance,
                                   options.limit_margin, q)
               : solve_position(model, target, options.ik_iterations, options.position_tolerance,
                                options.limit_margin, q);
    if (ik != Status::kOk) continue;
    ++out.reached;
    record(q, FeasibilitySample<N>::Origin::kIk);
    using Origin = typename FeasibilitySample<N>::Origin;
    if (options.refine_iterations > 0) {
      Vec refined = q;
      const Status r = refine_impact_inertia(model, data, target, h, options, refined);
      if (r == Status::kOk || r == Status::kIterationLimit) record(refined, Origin::kInertiaAscent);
    }
    if (options.refine_flux_iterations > 0) {
      Vec refined = q;
      const Status r = refine_flux(model, data, target, h, object_mass, options, refined);
      if (r == Status::kOk || r == Status::kIterationLimit) record(refined, Origin::kFluxAscent);
    }
  }
  result = std::move(out);
  return any ? Status::kOk : Status::kIterationLimit;
}

}  // namespace hitflux

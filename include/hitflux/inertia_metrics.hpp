// Distances between task-space inertias (paper Section VII): the Stein
// divergence (eq. 23) to a desired symmetric positive definite inertia and its
// joint-space gradient (eq. 36), plus the SPD validation that a desired inertia
// must pass and an explicit, opt-in nearest-SPD projection.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>

#include "hitflux/model.hpp"
#include "hitflux/setup_error.hpp"

namespace hitflux {

/// The first violation of "symmetric (to 1e-12 relative), finite and positive
/// definite" in A (3 x 3), without allocating: its kind, the entry (row, col)
/// and its value, with the transposed entry (kNotSymmetric) or the eigenvalues
/// in ascending order (kNotPositiveDefinite; value is the smallest).
struct SpdCheck {
  enum class Kind : std::uint8_t { kSpd, kNotFinite, kNotSymmetric, kNotPositiveDefinite };
  Kind kind = Kind::kSpd;
  int row = 0, col = 0;
  double value = 0.0, other = 0.0;
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();
};

inline SpdCheck check_spd(const Eigen::Matrix3d& A) noexcept {
  SpdCheck out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(A(r, c))) {
        out.kind = SpdCheck::Kind::kNotFinite;
        out.row = r;
        out.col = c;
        out.value = A(r, c);
        return out;
      }
    }
  }
  const double scale = std::fmax(A.cwiseAbs().maxCoeff(), 1e-300);
  for (int r = 0; r < 3; ++r) {
    for (int c = r + 1; c < 3; ++c) {
      if (std::abs(A(r, c) - A(c, r)) > 1e-12 * scale) {
        out.kind = SpdCheck::Kind::kNotSymmetric;
        out.row = r;
        out.col = c;
        out.value = A(r, c);
        out.other = A(c, r);
        return out;
      }
    }
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(A);
  out.eigenvalues = eig.eigenvalues();
  if (!(out.eigenvalues(0) > 0.0)) {
    out.kind = SpdCheck::Kind::kNotPositiveDefinite;
    out.value = out.eigenvalues(0);
  }
  return out;
}

/// Why A (3 x 3) is not a valid desired inertia, or nullopt when it is symmetric
/// (to 1e-12 relative), finite and positive definite. Setup code only (allocates).
inline std::optional<std::string> spd_violation(const Eigen::Matrix3d& A) {
  const SpdCheck c = check_spd(A);
  const std::string r = std::to_string(c.row), k = std::to_string(c.col);
  switch (c.kind) {
    case SpdCheck::Kind::kNotFinite:
      return "entry (" + r + ", " + k + ") is not finite";
    case SpdCheck::Kind::kNotSymmetric:
      return "not symmetric: entry (" + r + ", " + k + ") = " + std::to_string(c.value) + " but (" +
             k + ", " + r + ") = " + std::to_string(c.other);
    case SpdCheck::Kind::kNotPositiveDefinite: {
      char buf[160];
      std::snprintf(buf, sizeof buf, "not positive definite: eigenvalues %.6g, %.6g, %.6g",
                    c.eigenvalues(0), c.eigenvalues(1), c.eigenvalues(2));
      return std::string(buf);
    }
    case SpdCheck::Kind::kSpd:
      break;
  }
  return std::nullopt;
}

/// A validated desired translational inertia (kg), with what the divergence
/// needs precomputed. Construct in setup code; using it never fails.
class SpdInertia {
 public:
  /// Throws std::invalid_argument naming the violation when A is not SPD
  /// (setup_error.hpp); construct from a matrix check_spd accepted to never fail.
  explicit SpdInertia(const Eigen::Matrix3d& A) : value_(A) {
    if (const auto why = spd_violation(A))
      throw_invalid_argument("desired inertia rejected: " + *why);
    set(A);
  }
  /// From a matrix check_spd accepted (the caller checked it): no check, no allocation, no throw.
  static SpdInertia from_checked(const Eigen::Matrix3d& A) noexcept {
    SpdInertia target;
    target.set(A);
    return target;
  }
  const Eigen::Matrix3d& value() const noexcept { return value_; }
  double log_det() const noexcept { return log_det_; }

 private:
  SpdInertia() noexcept = default;
  void set(const Eigen::Matrix3d& A) noexcept {
    value_ = 0.5 * (A + A.transpose());
    log_det_ = std::log(value_.determinant());
  }
  Eigen::Matrix3d value_ = Eigen::Matrix3d::Identity();
  double log_det_ = 0.0;
};

/// Nearest symmetric positive definite matrix to A in the Frobenius norm with
/// eigenvalues >= min_eigenvalue (> 0): the symmetric part with its eigenvalues
/// raised to min_eigenvalue (Higham 1988). Opt-in: callers decide to accept it.
inline Eigen::Matrix3d nearest_spd(const Eigen::Matrix3d& A, double min_eigenvalue) {
  if (!(min_eigenvalue > 0.0)) throw_invalid_argument("nearest_spd: min_eigenvalue must be > 0");
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(0.5 * (A + A.transpose()));
  const Eigen::Vector3d clipped = eig.eigenvalues().cwiseMax(min_eigenvalue);
  return eig.eigenvectors() * clipped.asDiagonal() * eig.eigenvectors().transpose();
}

/// Stein divergence S(A, B) = log det((A + B) / 2) - 1/2 log det(A B) (eq. 23;
/// Sra 2012), >= 0 and 0 only at A = B, for SPD A (validated target) and B.
/// Returns NaN when B is not positive definite.
inline double stein_divergence(const SpdInertia& target, const Eigen::Matrix3d& inertia) noexcept {
  const double det_mean = (0.5 * (target.value() + inertia)).determinant();
  const double det_b = inertia.determinant();
  if (!(det_mean > 0.0) || !(det_b > 0.0)) return NAN;
  return std::log(det_mean) - 0.5 * (target.log_det() + std::log(det_b));
}

/// Stein divergence g(q) between the target and Lambda_t(q) (eq. 23) and its
/// gradient dg/dq (N, eq. 36), for data that already holds Lambda_t, J, the
/// joint trig and X_t = M^-1 J_t^T at q (from compute_translational_task_inertia).
/// With G = (Lambda* + Lambda)^-1 - 1/2 Lambda^-1, dg/dq_k = tr(G dLambda_k) =
/// -tr(P dA_k) for P = Lambda G Lambda = Lambda (Lambda* + Lambda)^-1 Lambda -
/// Lambda / 2 and the mobility A = Lambda^-1: one pass of the generated
/// mobility_trace_gradient, never the full dLambda/dq.
template <class Robot>
Status stein_divergence_gradient_at_current_inertia(
    const Data<Robot>& data, const typename Data<Robot>::JointVector& q, const SpdInertia& target,
    double& divergence, typename Data<Robot>::JointVector& gradient) noexcept {
  const Eigen::Matrix3d& Lambda = data.translational_inertia;
  Eigen::Matrix3d sum_inverse = Eigen::Matrix3d::Zero();
  if (linalg::spd_inverse_3(target.value() + Lambda, sum_inverse) <= 0.0) {
    return Status::kSingularConfiguration;
  }
  const double g = stein_divergence(target, Lambda);
  if (!std::isfinite(g)) return Status::kSingularConfiguration;
  Eigen::Matrix3d P;
  P.noalias() = Lambda * sum_inverse * Lambda;
  P -= 0.5 * Lambda;
  typename Data<Robot>::JointVector trace;
  Robot::mobility_trace_gradient(q, data.joint_trig, data.jacobian,
                                 data.translational_mobility_solve, P, trace);
  divergence = g;
  gradient = -trace;
  return Status::kOk;
}

/// As stein_divergence_gradient_at_current_inertia, evaluating Lambda_t at q
/// (N) first (result also in data.translational_inertia).
template <class Robot>
Status compute_stein_divergence_gradient(const Model<Robot>& model, Data<Robot>& data,
                                         const typename Data<Robot>::JointVector& q,
                                         const SpdInertia& target, double& divergence,
                                         typename Data<Robot>::JointVector& gradient) noexcept {
  const Status s = compute_translational_task_inertia(model, data, q);
  if (failed(s)) return s;
  return stein_divergence_gradient_at_current_inertia(data, q, target, divergence, gradient);
}

}  // namespace hitflux

// The inertia QP (paper eq. 24): track a task velocity f while moving the
// translational task inertia towards a desired SPD inertia under the Stein
// divergence, within joint velocity limits and with q + qd dt inside the
// position limits:
//
//   min_qd 1/2 |f - J_v qd|^2 + k1 dg/dq . qd + k2 |qd|^2
//   s.t.   max(-qd_max, (q_min - q)/dt) <= qd <= min(qd_max, (q_max - q)/dt)
//
// solved by the static-memory box QP.
//
// Task priority (hitflux's default, `task_priority`): as printed, the linear
// term k1 dg/dq can cancel the tracking term, so the QP settles where the two
// balance and the end effector stalls short of the target (seen in 9 of 20
// closed-loop hitting runs of the controller benchmark), and k2 |qd|^2 shrinks
// the tracked task velocity by s^2 / (s^2 + 2 k2) along each singular value s
// of J_v. With task priority the divergence acts through the null-space
// projector Z = I - J_v^T (J_v J_v^T)^-1 J_v only, and so does k2 (plus
// 1e-3 k2 on the whole qd, to keep the Hessian well conditioned):
//
//   min_qd 1/2 |f - J_v qd|^2 + k1 (Z dg/dq) . qd + k2 qd^T (Z + 1e-3 I) qd,
//
// which tracks f exactly whenever no bound is active.
//
// A flat striker (face_alignment.hpp): Z becomes the null space of the
// position and the face rows, [J_v; J_a], so that the divergence and k2 do not
// turn the face, and the tracking term stays the position's. The controller
// then adds the face's rate by priority in the position task's null space,
// scaled into the bounds the QP left (saturated_second_task, as in the eq. 13
// modes). Not a second weighted tracking term: where the joint bounds bind, a
// weighted term trades the position against the face, and the face's demand at
// a large angle (k sin theta, up to k rad/s) takes the joints from the
// position: with a weight of 0.1 m^2/rad^2 the tool moved at 0.84 m/s off its
// task velocity and crossed x* 0.11 m off the hitting line.
#pragma once

#include <Eigen/Cholesky>

#include "hitflux/box_qp.hpp"
#include "hitflux/face_alignment.hpp"
#include "hitflux/inertia_metrics.hpp"
#include "hitflux/model.hpp"

namespace hitflux {

struct InertiaQpWeights {
  double stein = 0.01;        ///< k1 (>= 0); with task priority k1 / (2 k2) is the null-space gain
  double velocity = 1e-3;     ///< k2 (> 0), weight of |qd|^2
  bool task_priority = true;  ///< false: eq. 24 as printed (see the file comment)
};

template <int N>
struct InertiaQpStep {
  Eigen::Matrix<double, N, 1> joint_velocity = Eigen::Matrix<double, N, 1>::Zero();  ///< qd, rad/s
  double stein_divergence = 0.0;  ///< g(q) before the step
  int qp_iterations = 0;
};

namespace detail {

/// Admissible joint velocities (rad/s) at q (N) for period dt: within the
/// velocity limits, and keeping q + qd dt within the position limits (eq. 24's
/// constraints).
template <class Robot>
void joint_velocity_bounds(const Model<Robot>& model, const typename Model<Robot>::JointVector& q,
                           double dt, typename Model<Robot>::JointVector& lower,
                           typename Model<Robot>::JointVector& upper) noexcept {
  for (int i = 0; i < Robot::kDof; ++i) {
    const double v = model.velocity_limits()(i);
    const double lo = (model.lower_limits()(i) - q(i)) / dt;
    const double hi = (model.upper_limits()(i) - q(i)) / dt;
    lower(i) = lo > -v ? lo : -v;
    upper(i) = hi < v ? hi : v;
  }
}

/// The box QP of eq. 24 tracking J_v qd = f (J_v 3 x N), with the Stein
/// gradient and k2 acting in the null space of the R rows of `kept` (task
/// priority; R = 3: J_v itself, R = 5: J_v and a flat striker's face rows) or
/// as printed.
template <int N, int R>
Status tracked_inertia_qp(const Eigen::Matrix<double, 3, N>& Jv,
                          const Eigen::Matrix<double, R, N>& kept, const Eigen::Vector3d& f,
                          const Eigen::Matrix<double, N, 1>& gradient,
                          const InertiaQpWeights& weights, const Eigen::Matrix<double, N, 1>& lower,
                          const Eigen::Matrix<double, N, 1>& upper,
                          const Eigen::Matrix<double, N, 1>& warm_start, BoxQpResult<N>& qp,
                          int budget) noexcept {
  using Vec = Eigen::Matrix<double, N, 1>;
  // H = J_v^T J_v - 2 k2 K^T C K + c I and the linear term, with (task
  // priority) Z = I - K^T C K, C = (K K^T)^-1, K = `kept`, c = 2 k2 (1 + 1e-3);
  // (as printed) no K term, c = 2 k2.
  double c = 2.0 * weights.velocity;
  Vec linear = -(Jv.transpose() * f);
  Eigen::Matrix<double, N, N> H;
  if constexpr (R == 3) {
    // K = J_v: H = J_v^T B J_v + c I, B = I - 2 k2 C (as printed: B = I).
    Eigen::Matrix3d B = Eigen::Matrix3d::Identity();
    if (weights.task_priority) {
      Eigen::Matrix3d C;
      if (linalg::spd_inverse_3(kept * kept.transpose(), C) <= 0.0) {
        return Status::kSingularConfiguration;
      }
      B -= (2.0 * weights.velocity) * C;
      c *= 1.0 + 1e-3;
      const Eigen::Vector3d task_part = C * (kept * gradient);
      linear += weights.stein * (gradient - kept.transpose() * task_part);
    } else {
      linear += weights.stein * gradient;
    }
    const Eigen::Matrix<double, 3, N> BJ = B * Jv;
    for (int j = 0; j < N; ++j) {
      for (int i = j; i < N; ++i) {
        H(i, j) = Jv.col(i).dot(BJ.col(j));
        H(j, i) = H(i, j);
      }
      H(j, j) += c;
    }
  } else {
    using Square = Eigen::Matrix<double, R, R>;
    Eigen::Matrix<double, R, N> CK = Eigen::Matrix<double, R, N>::Zero();
    if (weights.task_priority) {
      const Eigen::LLT<Square> llt(kept * kept.transpose());
      if (llt.info() != Eigen::Success) return Status::kSingularConfiguration;
      const Square C = llt.solve(Square::Identity());
      if (!C.allFinite()) return Status::kSingularConfiguration;
      c *= 1.0 + 1e-3;
      const Eigen::Matrix<double, R, 1> task_part = C * (kept * gradient);
      linear += weights.stein * (gradient - kept.transpose() * task_part);
      CK = (2.0 * weights.velocity) * (C * kept);
    } else {
      linear += weights.stein * gradient;
    }
    for (int j = 0; j < N; ++j) {
      for (int i = j; i < N; ++i) {
        H(i, j) = Jv.col(i).dot(Jv.col(j)) - kept.col(i).dot(CK.col(j));
        H(j, i) = H(i, j);
      }
      H(j, j) += c;
    }
  }
  return solve_box_qp<N>(H, linear, lower, upper, warm_start, qp, budget);
}

/// inertia_qp_step_at_current_inertia within bounds from joint_velocity_bounds, the box QP
/// limited to `budget` iterations (>= 1; kInvalidArgument otherwise). With `face` (a flat
/// striker's alignment task at q) the Stein gradient and k2 act in the null space of the
/// position and the face rows (task priority), so that they do not turn the face; the face's
/// own rate is the caller's (after the QP, by priority: see the file comment).
template <class Robot>
Status inertia_qp_step_within(const Data<Robot>& data, const typename Data<Robot>::JointVector& q,
                              const Eigen::Vector3d& f, const SpdInertia& target,
                              const InertiaQpWeights& weights,
                              const typename Data<Robot>::JointVector& lower,
                              const typename Data<Robot>::JointVector& upper,
                              const typename Data<Robot>::JointVector& warm_start,
                              InertiaQpStep<Robot::kDof>& step,
                              int budget = box_qp_default_budget<Robot::kDof>(),
                              const FaceAlignmentTask<Robot::kDof>* face = nullptr) noexcept {
  constexpr int N = Robot::kDof;
  using Vec = Eigen::Matrix<double, N, 1>;
  if (!(weights.stein >= 0.0) || !(weights.velocity > 0.0)) return Status::kInvalidArgument;
  if (!all_finite(f)) return Status::kNonFiniteInput;
  double g = 0.0;
  Vec gradient;
  const Status s = stein_divergence_gradient_at_current_inertia(data, q, target, g, gradient);
  if (failed(s)) return s;
  BoxQpResult<N> qp;
  const Eigen::Matrix<double, 3, N> Jv = data.jacobian.template topRows<3>();
  Status qs;
  if (face == nullptr) {
    qs = tracked_inertia_qp<N, 3>(Jv, Jv, f, gradient, weights, lower, upper, warm_start, qp,
                                  budget);
  } else {
    Eigen::Matrix<double, 5, N> kept;
    kept.template topRows<3>() = Jv;
    kept.template bottomRows<2>() = face->jacobian;
    qs = tracked_inertia_qp<N, 5>(Jv, kept, f, gradient, weights, lower, upper, warm_start, qp,
                                  budget);
  }
  if (failed(qs)) return qs;
  step.joint_velocity = qp.x;
  step.stein_divergence = g;
  step.qp_iterations = qp.iterations;
  return qs;  // kOk, or kQpBudgetExhausted with the best feasible iterate
}

}  // namespace detail

/// One step of eq. 24 at q (N) for task velocity f (3, m/s) and control period
/// dt (s, > 0), for data that already holds J, Lambda_t and X_t at q (from
/// compute_translational_task_inertia). `warm_start` (N) seeds the QP (the
/// previous step's qd). kQpBudgetExhausted (degraded): the box QP ran out of
/// its default iteration budget and qd is its best feasible iterate. On a
/// failed status `step` is left unchanged;
/// kInfeasibleBounds when q lies so far outside its limits that no admissible
/// qd brings it back within one step.
template <class Robot>
Status inertia_qp_step_at_current_inertia(const Model<Robot>& model, const Data<Robot>& data,
                                          const typename Data<Robot>::JointVector& q,
                                          const Eigen::Vector3d& f, const SpdInertia& target,
                                          const InertiaQpWeights& weights, double dt,
                                          const typename Data<Robot>::JointVector& warm_start,
                                          InertiaQpStep<Robot::kDof>& step) noexcept {
  if (!(dt > 0.0) || !std::isfinite(dt)) return Status::kInvalidArgument;
  typename Data<Robot>::JointVector lower, upper;
  detail::joint_velocity_bounds(model, q, dt, lower, upper);
  return detail::inertia_qp_step_within(data, q, f, target, weights, lower, upper, warm_start,
                                        step);
}

/// As inertia_qp_step_at_current_inertia, evaluating J and Lambda_t at q first.
template <class Robot>
Status compute_inertia_qp_step(const Model<Robot>& model, Data<Robot>& data,
                               const typename Data<Robot>::JointVector& q, const Eigen::Vector3d& f,
                               const SpdInertia& target, const InertiaQpWeights& weights, double dt,
                               const typename Data<Robot>::JointVector& warm_start,
                               InertiaQpStep<Robot::kDof>& step) noexcept {
  if (!(dt > 0.0) || !std::isfinite(dt)) return Status::kInvalidArgument;
  if (!detail::all_finite(f)) return Status::kNonFiniteInput;
  const Status s = compute_translational_task_inertia(model, data, q);
  if (failed(s)) return s;
  return inertia_qp_step_at_current_inertia(model, data, q, f, target, weights, dt, warm_start,
                                            step);
}

}  // namespace hitflux

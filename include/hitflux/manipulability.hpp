// The manipulability-maximising configuration q_m (paper eq. 14):
//
//   q_m = argmax_q |J_v(q)^T h|^2   s.t.  FK(q) = x*,  q_lower <= q <= q_upper,
//
// by a static-memory, bounded-work iteration: a damped Gauss-Newton correction
// of the position error plus gradient ascent of m(q) in the null space of the
// task, clipped to the joint limits. It is meant to run before the hit (its
// cost is a fixed maximum number of model evaluations), and allocates nothing.
#pragma once

#include <array>

#include "hitflux/model.hpp"
#include "hitflux/redundancy.hpp"

namespace hitflux {

struct ManipulabilityOptions {
  int max_iterations = 5000;         ///< bound on the work: each costs ~2 model evaluations
  double position_tolerance = 1e-9;  ///< m
  double gradient_tolerance = 1e-7;  ///< on |N grad m|, m^2/rad^3
  double ascent_step =
      1.0;  ///< rad per unit of null-space gradient, before the 0.1 rad trust region
  double limit_margin = 1e-3;  ///< rad kept from the position limits
};

template <int N>
struct ManipulabilityResult {
  Eigen::Matrix<double, N, 1> q = Eigen::Matrix<double, N, 1>::Zero();
  double manipulability = 0.0;      ///< |J_v^T h|^2, m^2/rad^2
  double position_error = 0.0;      ///< m
  double projected_gradient = 0.0;  ///< |N grad m| at q, m^2/rad^3
  int iterations = 0;
};

/// Gradient (N) of the directional velocity manipulability m(q) = |J_v(q)^T h|^2
/// at q: with w = J_v^T h, dm/dq_k = 2 h^T dJ_v,k w = mobility_gradient(q, h, w)
/// + 2 kinetic_energy_gradient(q, w) (the mass terms of the two cancel).
template <class Robot>
void manipulability_gradient(const typename Robot::JointVector& q, const Eigen::Vector3d& h,
                             const typename Robot::Jacobian& J,
                             typename Robot::JointVector& gradient) noexcept {
  const typename Robot::JointVector w = J.template topRows<3>().transpose() * h;
  typename Robot::JointVector mobility, energy;
  Robot::mobility_gradient(q, h, w, mobility);
  Robot::kinetic_energy_gradient(q, w, energy);
  gradient = mobility + 2.0 * energy;
}

/// Solves eq. 14 from `start` (N) for hit point x* (3, m) and unit direction h
/// (3). kIterationLimit when the position or gradient tolerance is not met
/// within max_iterations (result still holds the last iterate: it is usable
/// but not converged); kSingularConfiguration when the task Jacobian loses rank.
template <class Robot>
Status maximise_manipulability(const Model<Robot>& model, const typename Robot::JointVector& start,
                               const Eigen::Vector3d& target, const Eigen::Vector3d& h,
                               const ManipulabilityOptions& options,
                               ManipulabilityResult<Robot::kDof>& result) noexcept {
  constexpr int N = Robot::kDof;
  using Vec = typename Robot::JointVector;
  if (!detail::all_finite(start) || !detail::all_finite(target) || !detail::all_finite(h)) {
    return Status::kNonFiniteInput;
  }
  if (!(h.norm() > 0.0) || options.max_iterations <= 0) return Status::kInvalidArgument;
  const Eigen::Vector3d unit = h.normalized();
  Vec q = start;
  const auto clamp = [&](Vec& v) {
    for (int i = 0; i < N; ++i) {
      v(i) = std::fmin(std::fmax(v(i), model.lower_limits()(i) + options.limit_margin),
                       model.upper_limits()(i) - options.limit_margin);
    }
  };
  clamp(q);
  typename Robot::Jacobian J;
  Eigen::Matrix3d R;
  Eigen::Vector3d x;
  Vec gradient;
  Eigen::Matrix<double, N, 3> pinv;
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    Robot::tool_pose_and_jacobian(q, R, x, J);
    manipulability_gradient<Robot>(q, unit, J, gradient);
    const Eigen::Vector3d error = target - x;
    // Joints held at a limit by the ascent are locked: their column leaves the
    // task Jacobian and their gradient component is dropped (projected gradient).
    std::array<bool, N> locked{};
    Vec step = Vec::Zero();
    Vec null_gradient = Vec::Zero();
    for (int pass = 0; pass < 2; ++pass) {
      if (!locked_null_space_gradient<N>(J.template topRows<3>(), gradient, locked, 1e-3, 1e-2,
                                         pinv, null_gradient)) {
        return Status::kSingularConfiguration;
      }
      step = pinv * error + options.ascent_step * null_gradient;
      bool changed = false;
      for (int i = 0; i < N; ++i) {
        const bool at_lower =
            q(i) <= model.lower_limits()(i) + options.limit_margin && step(i) < 0.0;
        const bool at_upper =
            q(i) >= model.upper_limits()(i) - options.limit_margin && step(i) > 0.0;
        if ((at_lower || at_upper) && !locked[static_cast<std::size_t>(i)]) {
          locked[static_cast<std::size_t>(i)] = true;
          changed = true;
        }
      }
      if (!changed) break;
    }
    result.q = q;
    result.manipulability = (J.template topRows<3>().transpose() * unit).squaredNorm();
    result.position_error = error.norm();
    result.projected_gradient = null_gradient.norm();
    result.iterations = iteration;
    if (error.norm() < options.position_tolerance &&
        null_gradient.norm() < options.gradient_tolerance) {
      return Status::kOk;
    }
    const double largest = step.cwiseAbs().maxCoeff();
    if (largest > 0.1) step *= 0.1 / largest;  // trust region: at most 0.1 rad per joint
    q += step;
    clamp(q);
  }
  return Status::kIterationLimit;
}

}  // namespace hitflux

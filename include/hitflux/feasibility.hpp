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
//
// Allocation: max_speed_along, max_flux, solve_position, refine_impact_inertia
// and refine_flux are noexcept and allocate nothing; plan_feasibility
// is set-up code (it validates its options by throwing std::invalid_argument
// and reserves the optional sample list once, before the per-seed loop).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "hitflux/flux.hpp"
#include "hitflux/hitting_controller.hpp"
#include "hitflux/model.hpp"
#include "hitflux/redundancy.hpp"
#include "hitflux/setup_error.hpp"
#include "hitflux/status.hpp"

namespace hitflux {

/// Largest speed s (m/s) along h (3, non-zero; normalised here) with
/// J_v qd = s h and lo <= qd <= hi (N each, rad/s; lo <= 0 <= hi), and the qd
/// achieving it, written to `speed` and `joint_velocity` (left untouched on failure).
///
/// Method: with a, b an orthonormal basis of the plane normal to h, the LP is
/// max c^T qd s.t. A qd = 0 (A = [a^T J_v; b^T J_v], 2 x N), lo <= qd <= hi,
/// c = J_v^T h. qd = 0 is feasible and the box is bounded, so an optimal basic
/// solution exists: its joints strictly inside their bounds have linearly
/// independent columns of A, hence at most rank(A) <= 2 of them. The solver
/// enumerates every such basis (0, 1 or 2 free joints, the others at a bound:
/// sum over k <= 2 of C(N, k) 2^(N - k) candidates, 1,248 for N = 7), solves for the
/// free joints and keeps the best feasible one. This is exact (no pivoting
/// rule, no cycling on degenerate problems, rank-deficient A included) and its
/// work is fixed by N, which a simplex method's is not.
///
/// Status: kNonFiniteInput (NaN/Inf in any input), kInvalidArgument (zero h, or a
/// bound on the wrong side of 0), kInfeasibleBounds (lo_i > hi_i).
template <int N>
Status max_speed_along(const Eigen::Matrix<double, 3, N>& jacobian, const Eigen::Vector3d& h,
                       const Eigen::Matrix<double, N, 1>& lo, const Eigen::Matrix<double, N, 1>& hi,
                       double& speed, Eigen::Matrix<double, N, 1>& joint_velocity) noexcept {
  static_assert(N >= 1 && N <= 16, "max_speed_along enumerates 2^N bound patterns");
  using Vec = Eigen::Matrix<double, N, 1>;
  if (!jacobian.allFinite() || !h.allFinite() || !lo.allFinite() || !hi.allFinite()) {
    return Status::kNonFiniteInput;
  }
  const double h_norm = h.norm();
  if (!(h_norm > 0.0)) return Status::kInvalidArgument;
  for (int i = 0; i < N; ++i) {
    if (lo(i) > hi(i)) return Status::kInfeasibleBounds;
  }
  for (int i = 0; i < N; ++i) {
    if (lo(i) > 0.0 || hi(i) < 0.0) return Status::kInvalidArgument;
  }
  const Eigen::Vector3d unit = h / h_norm;
  int smallest = 0;
  for (int k = 1; k < 3; ++k) {
    if (std::fabs(unit(k)) < std::fabs(unit(smallest))) smallest = k;
  }
  const Eigen::Vector3d a = unit.cross(Eigen::Vector3d::Unit(smallest)).normalized();
  const Eigen::Vector3d b = unit.cross(a);
  Eigen::Matrix<double, 2, N> A;
  A.row(0) = a.transpose() * jacobian;
  A.row(1) = b.transpose() * jacobian;
  const Vec c = jacobian.transpose() * unit;

  // Tolerances relative to the problem's scale: |A| times the widest bound.
  const double bound_scale = std::fmax(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
  const double a_scale = A.cwiseAbs().maxCoeff();
  const double residual_tolerance = 1e-12 * (a_scale * bound_scale * N + 1e-300);
  const double bound_tolerance = 1e-12 * (bound_scale + 1e-300);

  double best = 0.0;
  Vec best_x = Vec::Zero();
  const auto consider = [&](const Vec& x) {
    if ((A * x).cwiseAbs().maxCoeff() > residual_tolerance) return;
    const double value = c.dot(x);
    if (value > best) {
      best = value;
      best_x = x;
    }
  };
  const auto within = [&](double v, int i, double& clipped) {
    if (v < lo(i) - bound_tolerance || v > hi(i) + bound_tolerance) return false;
    clipped = std::fmin(std::fmax(v, lo(i)), hi(i));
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
        for (int k = 0; k < N; ++k) x(k) = (mask >> k & 1u) ? hi(k) : lo(k);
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
  speed = best;
  joint_velocity = best_x;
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

/// Eq. 7 at the largest speed along h (3, non-zero) that lo <= qd <= hi (N each,
/// rad/s) allows at q (N, rad), for an object of mass object_mass (kg, >= 0),
/// with the impact inertia `inertia`, counting the joint velocities `capacity`
/// admits. Result in `out` (untouched on failure).
template <class Robot>
Status max_flux(const Model<Robot>& model, Data<Robot>& data, const typename Robot::JointVector& q,
                const Eigen::Vector3d& h, double object_mass, ImpactInertia inertia,
                const typename Robot::JointVector& lo, const typename Robot::JointVector& hi,
                FluxCapacity<Robot::kDof>& out,
                SpeedCapacity capacity = SpeedCapacity::kJointVelocityLp) noexcept {
  constexpr int N = Robot::kDof;
  if (!std::isfinite(object_mass) || !h.allFinite()) return Status::kNonFiniteInput;
  if (object_mass < 0.0 || !(h.norm() > 0.0)) return Status::kInvalidArgument;
  const Eigen::Vector3d unit = h.normalized();
  const Status s = compute_translational_task_inertia(model, data, q);
  if (failed(s)) return s;
  FluxCapacity<N> result;
  result.directional_inertia = directional_inertia(data.translational_inertia, unit);
  result.effective_mass = effective_mass(data, unit);
  if (!(result.effective_mass > 0.0) || !(result.directional_inertia > 0.0)) {
    return Status::kSingularConfiguration;
  }
  result.impact_inertia =
      inertia == ImpactInertia::kEffectiveMass ? result.effective_mass : result.directional_inertia;
  const Eigen::Matrix<double, 3, N> Jv = data.jacobian.template topRows<3>();
  const Status lp =
      capacity == SpeedCapacity::kJointVelocityLp
          ? max_speed_along<N>(Jv, unit, lo, hi, result.speed, result.joint_velocity)
          : max_speed_minimum_norm<N>(Jv, unit, lo, hi, result.speed, result.joint_velocity);
  if (failed(lp)) return lp;
  result.flux = hitting_flux(result.impact_inertia, object_mass, result.speed);
  out = result;
  return s;
}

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
  bool keep_samples = false;  ///< store every evaluated configuration in the result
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

/// Damped least-squares position IK from q (N, rad, updated in place) to x* (3,
/// m), each step clamped into the position limits shrunk by `margin` (rad);
/// the tool moves at most 0.05 m per step toward x*. kOk when |FK(q) - x*| <
/// tolerance (m) within `iterations`, kIterationLimit otherwise.
template <class Robot>
Status solve_position(const Model<Robot>& model, const Eigen::Vector3d& target, int iterations,
                      double tolerance, double margin, typename Robot::JointVector& q) noexcept {
  constexpr int N = Robot::kDof;
  using Vec = typename Robot::JointVector;
  if (!q.allFinite() || !target.allFinite()) return Status::kNonFiniteInput;
  const Vec lo = model.lower_limits().array() + margin;
  const Vec hi = model.upper_limits().array() - margin;
  q = q.cwiseMax(lo).cwiseMin(hi);
  Eigen::Matrix3d R;
  Eigen::Vector3d x;
  typename Robot::Jacobian J;
  Eigen::Matrix<double, N, 3> pinv;
  for (int k = 0; k < iterations; ++k) {
    Robot::tool_pose_and_jacobian(q, R, x, J);
    const Eigen::Vector3d error = target - x;
    if (error.norm() < tolerance) return Status::kOk;
    const Eigen::Matrix<double, 3, N> Jv = J.template topRows<3>();
    if (!damped_pseudo_inverse<N>(Jv, 0.02, 0.05, pinv)) return Status::kSingularConfiguration;
    const Eigen::Vector3d step =
        error.norm() > 0.05 ? Eigen::Vector3d(0.05 * error.normalized()) : error;
    q += pinv * step;
    q = q.cwiseMax(lo).cwiseMin(hi);
  }
  Robot::tool_pose_and_jacobian(q, R, x, J);
  return (target - x).norm() < tolerance ? Status::kOk : Status::kIterationLimit;
}

namespace detail {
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

namespace detail {
/// Monotone projected ascent of objective(q, value, gradient) -> Status along
/// the self-motion manifold at x* (3, m), from q (N, rad) with FK(q) = x*:
/// each step is the gradient projected into the null space of J_v (joints held
/// at a limit are locked), cut to the per-joint trust region, followed by
/// position IK back to x*; it is taken only when the objective rises (the step
/// size then grows by 1.5) and halves otherwise. q is replaced by the final
/// configuration. kOk when it stops on the gradient tolerance or a vanishing
/// step, kIterationLimit when the cap stops it (q still improved).
template <class Robot, class Objective>
Status ascend_self_motion(const Model<Robot>& model, const Eigen::Vector3d& target,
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
  for (int iteration = 0; iteration < iterations; ++iteration) {
    Robot::tool_pose_and_jacobian(current, R, x, J);
    std::array<bool, N> locked{};
    Vec null_gradient = Vec::Zero();
    for (int pass = 0; pass < N; ++pass) {
      if (!locked_null_space_gradient<N>(J.template topRows<3>(), gradient, locked, 1e-3, 1e-2,
                                         pinv, null_gradient)) {
        return Status::kSingularConfiguration;
      }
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
    if (solve_position(model, target, 50, options.position_tolerance, options.limit_margin,
                       candidate) == Status::kOk &&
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
      model, target, options, options.refine_iterations,
      [&](const typename Robot::JointVector& at, double& value,
          typename Robot::JointVector& gradient) noexcept {
        return detail::impact_inertia_gradient(model, data, at, unit, options.impact_inertia, value,
                                               gradient);
      },
      q);
}

/// Local maximisation of the achievable flux (max_flux for object_mass, kg,
/// with +-velocity_fraction times the velocity limits) along the self-motion
/// manifold, like refine_impact_inertia. The LP optimum is only piecewise
/// smooth in q (its basis changes), so the gradient is a forward difference
/// (step 1e-6 rad, N + 1 evaluations of Lambda_t and the LP); the monotone
/// acceptance keeps the flux from decreasing across a basis change.
template <class Robot>
Status refine_flux(const Model<Robot>& model, Data<Robot>& data, const Eigen::Vector3d& target,
                   const Eigen::Vector3d& h, double object_mass, const FeasibilityOptions& options,
                   typename Robot::JointVector& q) noexcept {
  using Vec = typename Robot::JointVector;
  const Vec hi = options.velocity_fraction * model.velocity_limits();
  const Vec lo = -hi;
  return detail::ascend_self_motion(
      model, target, options, options.refine_flux_iterations,
      [&](const Vec& at, double& value, Vec& gradient) noexcept {
        FluxCapacity<Robot::kDof> capacity;
        const Status s = max_flux(model, data, at, h, object_mass, options.impact_inertia, lo, hi,
                                  capacity, options.speed_capacity);
        if (failed(s)) return s;
        value = capacity.flux;
        constexpr double kStep = 1e-6;
        for (int k = 0; k < Robot::kDof; ++k) {
          Vec shifted = at;
          shifted(k) += kStep;
          if (const Status sk =
                  max_flux(model, data, shifted, h, object_mass, options.impact_inertia, lo, hi,
                           capacity, options.speed_capacity);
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
/// configurations within the position limits, position IK to x*, then the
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
  const auto record = [&](const Vec& q, typename FeasibilitySample<N>::Origin origin) {
    FluxCapacity<N> capacity;
    if (failed(max_flux(model, data, q, h, object_mass, options.impact_inertia, lo_velocity,
                        hi_velocity, capacity, options.speed_capacity))) {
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
    if (solve_position(model, target, options.ik_iterations, options.position_tolerance,
                       options.limit_margin, q) != Status::kOk) {
      continue;
    }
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

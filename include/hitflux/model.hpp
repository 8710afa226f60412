// Runtime model layer over a generated robot (generated/<robot>/<robot>.hpp):
// an immutable Model, a Data workspace built once from it, and free functions
// for the task-space inertia (paper eqs. 11, 12), the directional inertia
// lambda_h = h^T Lambda h (eq. 3) and their gradients in q. All sizes are
// compile-time (Robot::kDof); nothing here allocates or throws.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>

#include "hitflux/chain_model.hpp"
#include "hitflux/linalg.hpp"
#include "hitflux/status.hpp"

namespace hitflux {

/// Immutable description of one robot type. Robot is a generated traits struct
/// (e.g. hitflux::robots::iiwa7::Robot).
template <class Robot>
class Model {
 public:
  static constexpr int kDof = Robot::kDof;
  using JointVector = Eigen::Matrix<double, kDof, 1>;

  Model() noexcept {
    for (int i = 0; i < kDof; ++i) {
      const JointData& j = chain().joints[static_cast<std::size_t>(i)];
      lower_(i) = j.lower;
      upper_(i) = j.upper;
      velocity_(i) = j.velocity;
      effort_(i) = j.effort;
      acceleration_(i) = Robot::kAccelerationLimits[static_cast<std::size_t>(i)];
      jerk_(i) = Robot::kJerkLimits[static_cast<std::size_t>(i)];
    }
  }
  static constexpr const ChainModel<kDof>& chain() noexcept { return Robot::chain(); }
  /// Position limits (N), rad or m; +-inf for continuous joints.
  const JointVector& lower_limits() const noexcept { return lower_; }
  const JointVector& upper_limits() const noexcept { return upper_; }
  /// Speed limits |qd| (N), rad/s or m/s.
  const JointVector& velocity_limits() const noexcept { return velocity_; }
  /// Effort limits |tau| (N), N m or N.
  const JointVector& effort_limits() const noexcept { return effort_; }
  /// Bounds on the commanded joint acceleration |qdd| (N), rad/s^2 or m/s^2,
  /// and jerk (N), rad/s^3 or m/s^3 (codegen config; +inf where none is given).
  const JointVector& acceleration_limits() const noexcept { return acceleration_; }
  const JointVector& jerk_limits() const noexcept { return jerk_; }

 private:
  JointVector lower_, upper_, velocity_, effort_, acceleration_, jerk_;
};

/// Workspace for one Model: every buffer the algorithms below need, sized at
/// compile time. Build it once, outside the control loop.
template <class Robot>
struct Data {
  static constexpr int kDof = Robot::kDof;
  using JointVector = Eigen::Matrix<double, kDof, 1>;
  using Jacobian = Eigen::Matrix<double, 6, kDof>;
  using MassMatrix = Eigen::Matrix<double, kDof, kDof>;
  using Matrix6 = Eigen::Matrix<double, 6, 6>;

  explicit Data(const Model<Robot>& /*model*/) noexcept {}

  // Results; each is written only when the function that computes it returns a
  // non-failed status.
  Eigen::Matrix3d translational_inertia = Eigen::Matrix3d::Zero();  ///< Lambda_t (eq. 12), kg
  Matrix6 task_inertia = Matrix6::Zero();                           ///< Lambda (eq. 11)
  double directional_inertia = 0.0;                                 ///< lambda_h, kg
  JointVector directional_inertia_gradient = JointVector::Zero();   ///< d lambda_h / dq, kg/rad
  double effective_mass = 0.0;                                ///< m_h = (h^T Lambda_t^-1 h)^-1, kg
  JointVector effective_mass_gradient = JointVector::Zero();  ///< d m_h / dq, kg/rad
  std::array<Eigen::Matrix3d, kDof> translational_inertia_gradient{};  ///< d Lambda_t / dq_k
  std::array<Matrix6, kDof> task_inertia_gradient{};                   ///< d Lambda / dq_k
  /// X_t = M^-1 J_t^T (N x 3), kept with translational_inertia for the gradients.
  Eigen::Matrix<double, kDof, 3> translational_mobility_solve =
      Eigen::Matrix<double, kDof, 3>::Zero();

  // Intermediates of the last evaluation at a finite q (the finite-difference
  // gradient leaves J and M at its last shifted configuration, the rest at q).
  Jacobian jacobian = Jacobian::Zero();
  MassMatrix mass = MassMatrix::Zero();
  Eigen::Matrix3d tool_rotation = Eigen::Matrix3d::Identity();  ///< tool frame in the base frame
  Eigen::Vector3d tool_position = Eigen::Vector3d::Zero();       ///< tool point, m
  /// [cos q, sin q] of the revolute joints ((1, 0) for prismatic ones), for the
  /// generated O(N) derivative terms that take it instead of q.
  Eigen::Matrix<double, kDof, 2> joint_trig = Eigen::Matrix<double, kDof, 2>::Zero();
  linalg::LdltFactor<kDof> mass_factor{};  ///< M = L D L^T
  std::array<MassMatrix, kDof> dmass{};
  std::array<Jacobian, kDof> djacobian{};
};

namespace detail {

template <class V>
bool all_finite(const Eigen::MatrixBase<V>& v) noexcept {
  for (int i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v(i))) return false;
  }
  return true;
}

/// Smallest pivot ratio of the task-space mobility below which it is treated
/// as singular (Lambda would exceed ~1e12 times its largest entry).
inline constexpr double kSingularPivotRatio = 1e-12;

/// Tool pose, J, M and the joint trig at q into data (one generated pass).
template <class Robot>
void evaluate_terms(Data<Robot>& data, const typename Data<Robot>::JointVector& q) noexcept {
  Robot::pose_jacobian_mass_matrix_and_trig(q, data.tool_rotation, data.tool_position,
                                            data.jacobian, data.mass, data.joint_trig);
}

/// Lambda_t and X_t = M^-1 J_t^T at q, from data.jacobian / data.mass already
/// evaluated at q. Writes only `inertia` and `solve`.
template <class Robot>
Status translational_inertia_from_terms(Data<Robot>& data, Eigen::Matrix3d& inertia,
                                        Eigen::Matrix<double, Robot::kDof, 3>& solve) noexcept {
  constexpr int N = Robot::kDof;
  if (linalg::ldlt<N>(data.mass, data.mass_factor) < 0.0) return Status::kMassMatrixNotPositive;
  // Y = L^-1 J_t^T, so that J_t M^-1 J_t^T = Y^T D^-1 Y.
  Eigen::Matrix<double, N, 3> Y = data.jacobian.template topRows<3>().transpose();
  linalg::solve_unit_lower<N, 3>(data.mass_factor, Y);
  const Eigen::Matrix<double, N, 3> DY = data.mass_factor.inverse_pivots.asDiagonal() * Y;
  const Eigen::Matrix3d mobility = Y.transpose() * DY;
  if (linalg::spd_inverse_3(mobility, inertia) < kSingularPivotRatio)
    return Status::kSingularConfiguration;
  solve = DY;
  linalg::solve_unit_upper<N, 3>(data.mass_factor, solve);
  return Status::kOk;
}

}  // namespace detail

/// Translational task-space inertia Lambda_t(q) = (J_t M^-1 J_t^T)^-1 (eq. 12,
/// 3 x 3, kg) at q (N) via an LDL^T factor of M (no explicit M^-1). Result in
/// data.translational_inertia (and data.translational_mobility_solve).
template <class Robot>
Status compute_translational_task_inertia(const Model<Robot>& /*model*/, Data<Robot>& data,
                                          const typename Data<Robot>::JointVector& q) noexcept {
  if (!detail::all_finite(q)) return Status::kNonFiniteInput;
  detail::evaluate_terms(data, q);
  Eigen::Matrix3d inertia;
  Eigen::Matrix<double, Robot::kDof, 3> solve;
  const Status s = detail::translational_inertia_from_terms(data, inertia, solve);
  if (failed(s)) return s;
  data.translational_inertia = inertia;
  data.translational_mobility_solve = solve;
  return s;
}

/// Full task-space inertia Lambda(q) = (J M^-1 J^T)^-1 (eq. 11, 6 x 6, rows and
/// columns [linear; angular]) at q (N). Result in data.task_inertia.
template <class Robot>
Status compute_task_inertia(const Model<Robot>& /*model*/, Data<Robot>& data,
                            const typename Data<Robot>::JointVector& q) noexcept {
  constexpr int N = Robot::kDof;
  if (!detail::all_finite(q)) return Status::kNonFiniteInput;
  detail::evaluate_terms(data, q);
  if (linalg::ldlt<N>(data.mass, data.mass_factor) < 0.0) return Status::kMassMatrixNotPositive;
  Eigen::Matrix<double, N, 6> Y = data.jacobian.transpose();
  linalg::solve_unit_lower<N, 6>(data.mass_factor, Y);
  const Eigen::Matrix<double, N, 6> DY = data.mass_factor.inverse_pivots.asDiagonal() * Y;
  const Eigen::Matrix<double, 6, 6> mobility = Y.transpose() * DY;
  linalg::LdltFactor<6> factor;
  if (linalg::ldlt<6>(mobility, factor) < detail::kSingularPivotRatio)
    return Status::kSingularConfiguration;
  linalg::inverse<6>(factor, data.task_inertia);
  return Status::kOk;
}

namespace detail {
/// h / |h| into `unit`; kNonFiniteInput or kInvalidArgument (zero h) otherwise.
inline Status unit_direction(const Eigen::Vector3d& h, Eigen::Vector3d& unit) noexcept {
  if (!all_finite(h)) return Status::kNonFiniteInput;
  const double norm = h.norm();
  if (!(norm > 0.0)) return Status::kInvalidArgument;
  unit = h / norm;
  return Status::kOk;
}
}  // namespace detail

/// lambda_h = h^T Lambda_t h (eq. 3) for a unit direction h (3).
inline double directional_inertia(const Eigen::Matrix3d& translational_inertia,
                                  const Eigen::Vector3d& unit_direction) noexcept {
  return unit_direction.dot(translational_inertia * unit_direction);
}

/// Directional inertia lambda_h (kg) along direction h (3, any non-zero length;
/// normalised here) at q (N). Result in data.directional_inertia, and
/// data.translational_inertia as a by-product.
template <class Robot>
Status compute_directional_inertia(const Model<Robot>& model, Data<Robot>& data,
                                   const typename Data<Robot>::JointVector& q,
                                   const Eigen::Vector3d& h) noexcept {
  Eigen::Vector3d unit = Eigen::Vector3d::Zero();
  if (const Status d = detail::unit_direction(h, unit); failed(d)) return d;
  const Status s = compute_translational_task_inertia(model, data, q);
  if (failed(s)) return s;
  data.directional_inertia = directional_inertia(data.translational_inertia, unit);
  return s;
}

/// Analytic gradient d lambda_h / dq (N, kg/rad) of the directional inertia
/// along h (3, non-zero) at q (N): with u = Lambda_t h and w = M^-1 J_t^T u,
/// d lambda_h / dq_k = -(2 u^T dJ_t,k w - w^T dM_k w), one O(N) pass of the
/// generated mobility_gradient_from_trig on the Jacobian and trig of this
/// evaluation. Result in data.directional_inertia_gradient
/// (and data.directional_inertia, data.translational_inertia).
template <class Robot>
Status compute_directional_inertia_gradient(const Model<Robot>& model, Data<Robot>& data,
                                            const typename Data<Robot>::JointVector& q,
                                            const Eigen::Vector3d& h) noexcept {
  const Status s = compute_directional_inertia(model, data, q, h);
  if (failed(s)) return s;
  const Eigen::Vector3d unit = h.normalized();
  const Eigen::Vector3d u = data.translational_inertia * unit;
  const typename Data<Robot>::JointVector w = data.translational_mobility_solve * u;
  typename Data<Robot>::JointVector g;
  Robot::mobility_gradient_from_trig(q, data.joint_trig, data.jacobian, u, w, g);
  data.directional_inertia_gradient = -g;
  return s;
}

namespace detail {
/// m_h = (h^T J_t X_t h)^-1 (kg) for a unit direction h (3), from the J and
/// X_t = M^-1 J_t^T that data holds (after compute_translational_task_inertia),
/// with `solve` = X_t h (N); 0 when h^T J_t X_t h is not positive.
template <class Robot>
double effective_mass_and_solve(const Data<Robot>& data, const Eigen::Vector3d& unit_direction,
                                typename Data<Robot>::JointVector& solve) noexcept {
  solve.noalias() = data.translational_mobility_solve * unit_direction;
  const double mobility = unit_direction.dot(data.jacobian.template topRows<3>() * solve);
  return mobility > 0.0 ? 1.0 / mobility : 0.0;
}

/// compute_effective_mass, with the unit direction and X_t h it used.
template <class Robot>
Status compute_effective_mass(const Model<Robot>& model, Data<Robot>& data,
                              const typename Data<Robot>::JointVector& q, const Eigen::Vector3d& h,
                              Eigen::Vector3d& unit,
                              typename Data<Robot>::JointVector& solve) noexcept {
  if (const Status d = unit_direction(h, unit); failed(d)) return d;
  const Status s = compute_translational_task_inertia(model, data, q);
  if (failed(s)) return s;
  const double m_h = effective_mass_and_solve(data, unit, solve);
  if (!(m_h > 0.0)) return Status::kSingularConfiguration;
  data.effective_mass = m_h;
  return s;
}
}  // namespace detail

/// m_h = (h^T J_t X_t h)^-1 (kg) for a unit direction h (3), from the J and
/// X_t = M^-1 J_t^T that data holds (after compute_translational_task_inertia);
/// 0 when h^T J_t X_t h is not positive.
template <class Robot>
double effective_mass(const Data<Robot>& data, const Eigen::Vector3d& unit_direction) noexcept {
  typename Data<Robot>::JointVector solve;
  return detail::effective_mass_and_solve(data, unit_direction, solve);
}

/// Effective mass m_h = (h^T Lambda_t^-1 h)^-1 = (h^T J_t M^-1 J_t^T h)^-1 (kg)
/// along h (3, non-zero; normalised here) at q (N): the mass the arm opposes to
/// an impulse along h. In a frictionless impact the impulse lies along the
/// contact normal h, so it is m_h, not lambda_h = h^T Lambda_t h, that sets the
/// momentum exchange of eq. 6; m_h <= lambda_h, with equality when h is an
/// eigenvector of Lambda_t. Result in data.effective_mass (and
/// data.translational_inertia).
template <class Robot>
Status compute_effective_mass(const Model<Robot>& model, Data<Robot>& data,
                              const typename Data<Robot>::JointVector& q,
                              const Eigen::Vector3d& h) noexcept {
  Eigen::Vector3d unit;
  typename Data<Robot>::JointVector solve;
  return detail::compute_effective_mass(model, data, q, h, unit, solve);
}

/// Analytic gradient d m_h / dq (N, kg/rad) of the effective mass along h (3,
/// non-zero) at q (N): with w = M^-1 J_t^T h, h^T dA_k h = 2 h^T dJ_t,k w -
/// w^T dM_k w (one pass of the generated mobility_gradient_from_trig) and
/// d m_h / dq_k = -m_h^2 h^T dA_k h. Result in data.effective_mass_gradient (and
/// data.effective_mass, data.translational_inertia).
template <class Robot>
Status compute_effective_mass_gradient(const Model<Robot>& model, Data<Robot>& data,
                                       const typename Data<Robot>::JointVector& q,
                                       const Eigen::Vector3d& h) noexcept {
  Eigen::Vector3d unit;
  typename Data<Robot>::JointVector w;
  const Status s = detail::compute_effective_mass(model, data, q, h, unit, w);
  if (failed(s)) return s;
  typename Data<Robot>::JointVector g;
  Robot::mobility_gradient_from_trig(q, data.joint_trig, data.jacobian, unit, w, g);
  data.effective_mass_gradient = -(data.effective_mass * data.effective_mass) * g;
  return s;
}

/// Analytic gradient of Lambda_t (N matrices 3 x 3, kg/rad) at q (N): with
/// X = M^-1 J_t^T, dA_k = dJ_k X + X^T dJ_k^T - X^T dM_k X and
/// dLambda_k = -Lambda dA_k Lambda = W^T dM_k W - E - E^T, E = Lambda dJ_k W,
/// W = X Lambda, evaluated in O(N) without forming dJ/dq or dM/dq (the
/// generated translational_inertia_gradient reuses the Jacobian and joint sines
/// and cosines of this evaluation of Lambda_t). Result in
/// data.translational_inertia_gradient (and data.translational_inertia,
/// data.translational_mobility_solve).
template <class Robot>
Status compute_translational_task_inertia_gradient(
    const Model<Robot>& /*model*/, Data<Robot>& data,
    const typename Data<Robot>::JointVector& q) noexcept {
  constexpr int N = Robot::kDof;
  if (!detail::all_finite(q)) return Status::kNonFiniteInput;
  detail::evaluate_terms(data, q);
  Eigen::Matrix3d inertia;
  Eigen::Matrix<double, N, 3> solve;
  const Status s = detail::translational_inertia_from_terms(data, inertia, solve);
  if (failed(s)) return s;
  data.translational_inertia = inertia;
  data.translational_mobility_solve = solve;
  const Eigen::Matrix<double, N, 3> W = solve * inertia;
  Robot::translational_inertia_gradient(q, data.joint_trig, data.jacobian, W, inertia,
                                        data.translational_inertia_gradient);
  return s;
}

/// Analytic gradient of the full Lambda (N matrices 6 x 6) at q (N), same
/// formula with the full Jacobian. Result in data.task_inertia_gradient (and
/// data.task_inertia).
template <class Robot>
Status compute_task_inertia_gradient(const Model<Robot>& model, Data<Robot>& data,
                                     const typename Data<Robot>::JointVector& q) noexcept {
  constexpr int N = Robot::kDof;
  const Status s = compute_task_inertia(model, data, q);
  if (failed(s)) return s;
  Robot::jacobian_derivatives(q, data.djacobian);
  Robot::mass_matrix_derivatives(q, data.dmass);
  Eigen::Matrix<double, N, 6> X = data.jacobian.transpose();
  linalg::solve<N, 6>(data.mass_factor, X);
  const typename Data<Robot>::Matrix6& Lambda = data.task_inertia;
  const Eigen::Matrix<double, N, 6> W = X * Lambda;
  for (std::size_t k = 0; k < static_cast<std::size_t>(N); ++k) {
    Eigen::Matrix<double, 6, 6> E;
    E.noalias() = Lambda * (data.djacobian[k] * W);
    Eigen::Matrix<double, N, 6> Z;
    Z.noalias() = data.dmass[k] * W;
    typename Data<Robot>::Matrix6& out = data.task_inertia_gradient[k];
    out.noalias() = W.transpose() * Z;
    out -= E + E.transpose();
  }
  return s;
}

/// The paper's Algorithm 1: forward-difference gradient of Lambda_t with step
/// (rad, > 0; the paper uses 1e-3), N + 1 evaluations of J, M and Lambda_t.
/// (Algorithm 1 prints (Lambda(q) - Lambda(q + dq)) / dq, the negative of the
/// gradient; this returns the gradient.) Result in `gradient`;
/// data.translational_inertia holds Lambda_t(q) afterwards.
template <class Robot>
Status translational_task_inertia_gradient_fd(
    const Model<Robot>& model, Data<Robot>& data, const typename Data<Robot>::JointVector& q,
    double step, std::array<Eigen::Matrix3d, Robot::kDof>& gradient) noexcept {
  constexpr int N = Robot::kDof;
  if (!(step > 0.0) || !std::isfinite(step)) return Status::kInvalidArgument;
  const Status s = compute_translational_task_inertia(model, data, q);
  if (failed(s)) return s;
  std::array<Eigen::Matrix3d, N> out;
  Eigen::Matrix<double, N, 3> solve;
  for (int k = 0; k < N; ++k) {
    typename Data<Robot>::JointVector qk = q;
    qk(k) += step;
    Robot::jacobian_and_mass_matrix(qk, data.jacobian, data.mass);
    Eigen::Matrix3d shifted;
    const Status sk = detail::translational_inertia_from_terms(data, shifted, solve);
    if (failed(sk)) return sk;
    out[static_cast<std::size_t>(k)] = (shifted - data.translational_inertia) / step;
  }
  gradient = out;
  return s;
}

}  // namespace hitflux

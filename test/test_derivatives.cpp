// Generated derivatives and the model layer's inertia gradients against
// central finite differences of the generated functions; structural checks of
// M and Lambda; the templated double algorithms against the generated code.
#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>

#include "hitflux/algorithms/crba.hpp"
#include "hitflux/algorithms/kinematics.hpp"
#include "hitflux/algorithms/rnea.hpp"
#include "hitflux/model.hpp"
#include "support/robots.hpp"

namespace {

using namespace hitflux::test;

/// Central-difference step: truncation ~h^2 |f'''| ~ 1e-10, rounding ~eps |f| / h ~ 1e-11.
constexpr double kStep = 1e-5;
/// Required agreement, relative to max(||finite difference||_F, 1e-2 ||f||_F); the
/// floor keeps structurally zero derivatives (dM/dq_0 = 0) from dividing by zero.
constexpr double kTolerance = 1e-6;

template <class Robot, class F>
auto central_difference(const typename Robot::JointVector& q, int k, F&& f) {
  typename Robot::JointVector qp = q, qm = q;
  qp(k) += kStep;
  qm(k) -= kStep;
  return ((f(qp) - f(qm)) / (2 * kStep)).eval();
}

template <class Robot>
typename Robot::MassMatrix mass(const typename Robot::JointVector& q) {
  typename Robot::MassMatrix M;
  Robot::mass_matrix(q, M);
  return M;
}

template <class Robot>
typename Robot::Jacobian jacobian(const typename Robot::JointVector& q) {
  typename Robot::Jacobian J;
  Robot::tool_jacobian(q, J);
  return J;
}

/// The Jacobian and the joints' cos/sin of one pose_jacobian_mass_matrix_and_trig
/// evaluation at q, which the O(N) gradients take as input.
template <class Robot>
struct JacobianAndTrig {
  typename Robot::Jacobian jacobian;
  Eigen::Matrix<double, Robot::kDof, 2> trig;

  explicit JacobianAndTrig(const typename Robot::JointVector& q) {
    Eigen::Matrix3d R;
    Eigen::Vector3d x;
    typename Robot::MassMatrix M;
    Robot::pose_jacobian_mass_matrix_and_trig(q, R, x, jacobian, M, trig);
  }
};

template <class A, class B, class C>
double derivative_error(const A& analytic, const B& fd, const C& value) {
  return (analytic - fd).norm() / std::max(fd.norm(), 1e-2 * value.norm());
}

}  // namespace

TEST_CASE_TEMPLATE("dM/dq and dJ/dq match central differences", Robot, HITFLUX_ALL_ROBOTS) {
  constexpr int N = Robot::kDof;
  double worst_dm = 0, worst_dj = 0;
  for (const auto& q : configurations<Robot>(11, 300)) {
    std::array<typename Robot::MassMatrix, N> dM;
    std::array<typename Robot::Jacobian, N> dJ;
    Robot::mass_matrix_derivatives(q, dM);
    Robot::jacobian_derivatives(q, dJ);
    const auto M = mass<Robot>(q);
    const auto J = jacobian<Robot>(q);
    for (int k = 0; k < N; ++k) {
      const auto fd_m = central_difference<Robot>(q, k, mass<Robot>);
      const auto fd_j = central_difference<Robot>(q, k, jacobian<Robot>);
      worst_dm = std::max(worst_dm, derivative_error(dM[static_cast<std::size_t>(k)], fd_m, M));
      worst_dj = std::max(worst_dj, derivative_error(dJ[static_cast<std::size_t>(k)], fd_j, J));
    }
  }
  MESSAGE(Robot::kName << ": worst relative error dM/dq " << worst_dm << ", dJ/dq " << worst_dj);
  CHECK(worst_dm < kTolerance);
  CHECK(worst_dj < kTolerance);
}

TEST_CASE_TEMPLATE("M(q) is symmetric positive definite and Lambda is SPD", Robot,
                   HITFLUX_ALL_ROBOTS) {
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  int singular = 0;
  for (const auto& q : configurations<Robot>(12, 1000)) {
    const auto M = mass<Robot>(q);
    REQUIRE((M - M.transpose()).norm() <= 1e-14 * M.norm());
    const Eigen::SelfAdjointEigenSolver<typename Robot::MassMatrix> eig(M);
    REQUIRE(eig.eigenvalues().minCoeff() > 0.0);

    const hitflux::Status s3 = hitflux::compute_translational_task_inertia(model, data, q);
    const hitflux::Status s6 = hitflux::compute_task_inertia(model, data, q);
    if (s3 == hitflux::Status::kSingularConfiguration ||
        s6 == hitflux::Status::kSingularConfiguration) {
      ++singular;
      continue;
    }
    REQUIRE(s3 == hitflux::Status::kOk);
    REQUIRE(s6 == hitflux::Status::kOk);
    const Eigen::Matrix3d& L3 = data.translational_inertia;
    REQUIRE((L3 - L3.transpose()).norm() <= 1e-9 * L3.norm());
    REQUIRE(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(L3).eigenvalues().minCoeff() > 0.0);
    const Eigen::Matrix<double, 6, 6>& L6 = data.task_inertia;
    REQUIRE((L6 - L6.transpose()).norm() <= 1e-8 * L6.norm());
    REQUIRE(
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>(L6).eigenvalues().minCoeff() >
        0.0);
    // Cross-check the factorisation path against a plain inverse.
    const typename Robot::Jacobian J = jacobian<Robot>(q);
    const Eigen::Matrix3d direct =
        (J.template topRows<3>() * M.inverse() * J.template topRows<3>().transpose()).inverse();
    REQUIRE(relative_error(L3, direct) < 1e-8);
  }
  MESSAGE(Robot::kName << ": " << singular << " of 1000 random configurations reported singular");
  CHECK(singular < 10);
}

TEST_CASE_TEMPLATE("analytic task-inertia gradients match central differences", Robot,
                   HITFLUX_ALL_ROBOTS) {
  constexpr int N = Robot::kDof;
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  const Eigen::Vector3d direction = Eigen::Vector3d(1.0, -0.5, 0.25).normalized();
  auto lambda3 = [&](const typename Robot::JointVector& q) {
    hitflux::Data<Robot> d(model);
    REQUIRE(hitflux::compute_translational_task_inertia(model, d, q) == hitflux::Status::kOk);
    return d.translational_inertia;
  };
  auto lambda6 = [&](const typename Robot::JointVector& q) {
    hitflux::Data<Robot> d(model);
    REQUIRE(hitflux::compute_task_inertia(model, d, q) == hitflux::Status::kOk);
    return d.task_inertia;
  };
  double worst3 = 0, worst6 = 0, worst_h = 0, worst_alg1 = 0;
  int tested = 0;
  for (const auto& q : configurations<Robot>(13, 200)) {
    // Finite differences of an unbounded quantity are meaningless next to a
    // singularity: keep configurations whose translational mobility is well
    // conditioned (condition number below 1e4).
    REQUIRE(hitflux::compute_translational_task_inertia(model, data, q) == hitflux::Status::kOk);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(data.translational_inertia);
    if (eig.eigenvalues().maxCoeff() > 1e4 * eig.eigenvalues().minCoeff()) continue;
    if (hitflux::failed(hitflux::compute_task_inertia(model, data, q))) continue;
    // The full Lambda mixes kg and kg m^2: its condition number is ~3e4 (median
    // over random configurations) even far from singularities, so its bound is wider.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig6(data.task_inertia);
    if (eig6.eigenvalues().maxCoeff() > 1e5 * eig6.eigenvalues().minCoeff()) continue;
    ++tested;
    REQUIRE(hitflux::compute_translational_task_inertia_gradient(model, data, q) ==
            hitflux::Status::kOk);
    REQUIRE(hitflux::compute_task_inertia_gradient(model, data, q) == hitflux::Status::kOk);
    REQUIRE(hitflux::compute_directional_inertia_gradient(model, data, q, direction) ==
            hitflux::Status::kOk);
    std::array<Eigen::Matrix3d, N> algorithm1;
    REQUIRE(hitflux::translational_task_inertia_gradient_fd(model, data, q, 1e-7, algorithm1) ==
            hitflux::Status::kOk);
    const Eigen::Matrix3d L3 = lambda3(q);
    const auto L6 = lambda6(q);
    for (int k = 0; k < N; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      const Eigen::Matrix3d fd3 = fourth_order_difference<Robot>(q, k, lambda3);
      const auto fd6 = fourth_order_difference<Robot>(q, k, lambda6);
      worst3 = std::max(worst3, derivative_error(data.translational_inertia_gradient[ks], fd3, L3));
      worst6 = std::max(worst6, derivative_error(data.task_inertia_gradient[ks], fd6, L6));
      const double fd_h = direction.dot(fd3 * direction);
      worst_h =
          std::max(worst_h, std::abs(data.directional_inertia_gradient(k) - fd_h) /
                                std::max(std::abs(fd_h), 1e-2 * direction.dot(L3 * direction)));
      worst_alg1 = std::max(worst_alg1, derivative_error(algorithm1[ks], fd3, L3));
    }
  }
  MESSAGE(Robot::kName << ": " << tested << " configurations; worst relative error dLambda_t/dq "
                       << worst3 << ", dLambda/dq " << worst6 << ", dlambda_h/dq " << worst_h
                       << ", Algorithm 1 (step 1e-7) " << worst_alg1);
  CHECK(tested >= 100);
  CHECK(worst3 < kTolerance);
  CHECK(worst6 < kTolerance);
  CHECK(worst_h < kTolerance);
  // Forward differences are first-order accurate: error ~ step * |f''|.
  CHECK(worst_alg1 < 1e-4);
}

TEST_CASE_TEMPLATE("contracted gradients equal contractions of dM/dq and dJ/dq", Robot,
                   HITFLUX_ALL_ROBOTS) {
  constexpr int N = Robot::kDof;
  const auto qs = configurations<Robot>(14, 200);
  const auto ws = configurations<Robot>(15, 200);
  double worst_energy = 0, worst_mobility = 0, worst_from_trig = 0;
  for (std::size_t t = 0; t < qs.size(); ++t) {
    const auto& q = qs[t];
    const auto& w = ws[t];
    const Eigen::Vector3d u(0.3 - 0.001 * static_cast<double>(t), 1.1, -0.7);
    std::array<typename Robot::MassMatrix, N> dM;
    std::array<typename Robot::Jacobian, N> dJ;
    Robot::mass_matrix_derivatives(q, dM);
    Robot::jacobian_derivatives(q, dJ);
    typename Robot::JointVector energy, mobility, from_trig;
    Robot::kinetic_energy_gradient(q, w, energy);
    Robot::mobility_gradient(q, u, w, mobility);
    const JacobianAndTrig<Robot> at(q);
    Robot::mobility_gradient_from_trig(q, at.trig, at.jacobian, u, w, from_trig);
    for (int k = 0; k < N; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      const double e = 0.5 * w.dot(dM[ks] * w);
      const double m = 2.0 * u.dot(dJ[ks].template topRows<3>() * w) - w.dot(dM[ks] * w);
      const double scale = 1.0 + w.squaredNorm() * mass<Robot>(q).norm();
      worst_energy = std::max(worst_energy, std::abs(energy(k) - e) / scale);
      worst_mobility = std::max(worst_mobility, std::abs(mobility(k) - m) / scale);
      worst_from_trig = std::max(worst_from_trig, std::abs(from_trig(k) - m) / scale);
    }
  }
  CHECK(worst_energy < 1e-12);
  CHECK(worst_mobility < 1e-12);
  CHECK(worst_from_trig < 1e-12);
}

TEST_CASE_TEMPLATE("O(N) mobility derivative terms equal W^T dM/dq_k W and dJ_v/dq_k W", Robot,
                   HITFLUX_ALL_ROBOTS) {
  constexpr int N = Robot::kDof;
  const auto qs = configurations<Robot>(17, 200);
  double worst_jacobian = 0, worst_mass = 0;
  for (std::size_t t = 0; t < qs.size(); ++t) {
    const auto& q = qs[t];
    Eigen::Matrix<double, N, 3> W;
    for (int c = 0; c < 3; ++c) W.col(c) = qs[(t + 1 + static_cast<std::size_t>(c)) % qs.size()];
    std::array<typename Robot::MassMatrix, N> dM;
    std::array<typename Robot::Jacobian, N> dJ;
    Robot::mass_matrix_derivatives(q, dM);
    Robot::jacobian_derivatives(q, dJ);
    std::array<Eigen::Matrix3d, N> jacobian_term, mass_term;
    Robot::translational_mobility_derivative_terms(q, W, jacobian_term, mass_term);
    for (std::size_t k = 0; k < static_cast<std::size_t>(N); ++k) {
      const Eigen::Matrix3d dj = dJ[k].template topRows<3>() * W;
      const Eigen::Matrix3d dm = W.transpose() * dM[k] * W;
      const double scale = 1.0 + W.squaredNorm() * (1.0 + mass<Robot>(q).norm());
      worst_jacobian = std::max(worst_jacobian, (jacobian_term[k] - dj).norm() / scale);
      worst_mass = std::max(worst_mass, (mass_term[k] - dm).norm() / scale);
    }
  }
  MESSAGE(Robot::kName << ": closed-form terms vs contracted dJ/dq, dM/dq: " << worst_jacobian
                       << ", " << worst_mass);
  CHECK(worst_jacobian < 1e-12);
  CHECK(worst_mass < 1e-12);
}

TEST_CASE_TEMPLATE("O(N) mobility trace gradient equals tr(P dA/dq_k) from dM/dq and dJ/dq", Robot,
                   HITFLUX_ALL_ROBOTS) {
  constexpr int N = Robot::kDof;
  const auto qs = configurations<Robot>(18, 200);
  double worst = 0;
  for (std::size_t t = 0; t < qs.size(); ++t) {
    const auto& q = qs[t];
    // Any X and symmetric, indefinite P: the identity holds for every X.
    Eigen::Matrix<double, N, 3> X;
    for (int c = 0; c < 3; ++c) X.col(c) = qs[(t + 1 + static_cast<std::size_t>(c)) % qs.size()];
    Eigen::Matrix3d P;
    P << 1.5, -0.4, 0.2, -0.4, -0.8, 0.7, 0.2, 0.7, 0.1 * static_cast<double>(t % 7);
    std::array<typename Robot::MassMatrix, N> dM;
    std::array<typename Robot::Jacobian, N> dJ;
    Robot::mass_matrix_derivatives(q, dM);
    Robot::jacobian_derivatives(q, dJ);
    const JacobianAndTrig<Robot> at(q);
    typename Robot::JointVector trace;
    Robot::mobility_trace_gradient(q, at.trig, at.jacobian, X, P, trace);
    for (std::size_t k = 0; k < static_cast<std::size_t>(N); ++k) {
      const Eigen::Matrix3d dj = dJ[k].template topRows<3>() * X;
      const Eigen::Matrix3d dA = dj + dj.transpose() - X.transpose() * dM[k] * X;
      const double expected = (P * dA).trace();
      const double scale = 1.0 + P.norm() * X.squaredNorm() * (1.0 + mass<Robot>(q).norm());
      worst = std::max(worst, std::abs(trace(static_cast<int>(k)) - expected) / scale);
    }
  }
  MESSAGE(Robot::kName << ": trace gradient vs contracted dJ/dq, dM/dq: " << worst);
  CHECK(worst < 1e-12);
}

TEST_CASE_TEMPLATE("the one-pass pose, J, M and trig equal the separate functions", Robot,
                   HITFLUX_ALL_ROBOTS) {
  constexpr int N = Robot::kDof;
  for (const auto& q : configurations<Robot>(19, 50)) {
    Eigen::Matrix3d R, R_ref;
    Eigen::Vector3d x, x_ref;
    typename Robot::Jacobian J, J_ref;
    typename Robot::MassMatrix M, M_ref;
    Eigen::Matrix<double, N, 2> trig, trig_ref;
    Robot::pose_jacobian_mass_matrix_and_trig(q, R, x, J, M, trig);
    Robot::tool_pose(q, R_ref, x_ref);
    Robot::jacobian_mass_matrix_and_trig(q, J_ref, M_ref, trig_ref);
    CHECK(relative_error(R, R_ref) < 1e-15);
    CHECK(relative_error(x, x_ref) < 1e-15);
    CHECK(J == J_ref);
    CHECK(M == M_ref);
    CHECK(trig == trig_ref);
  }
}

TEST_CASE_TEMPLATE("generated code equals the templated algorithms run on double", Robot,
                   HITFLUX_ALL_ROBOTS) {
  namespace alg = hitflux::algorithms;
  constexpr int N = Robot::kDof;
  double worst = 0;
  const auto qs = configurations<Robot>(16, 200);
  for (std::size_t t = 0; t < qs.size(); ++t) {
    const auto& q = qs[t];
    const auto& qd = qs[(t + 1) % qs.size()];
    const auto& qdd = qs[(t + 2) % qs.size()];
    alg::JointTransforms<double, N> X;
    alg::joint_transforms(Robot::chain(), q, X);
    alg::ChainPoses<double, N> P;
    alg::forward_kinematics(Robot::chain(), X, P);
    Eigen::Matrix<double, 6, N> Jt;
    alg::tool_jacobian(Robot::chain(), P, Jt);
    Eigen::Matrix<double, N, N> Mt;
    alg::mass_matrix(Robot::chain(), X, Mt);
    Eigen::Matrix<double, N, 1> taut;
    alg::inverse_dynamics(Robot::chain(), X, qd, qdd, taut);
    typename Robot::JointVector tau;
    Robot::inverse_dynamics(q, qd, qdd, tau);
    worst = std::max({worst, relative_error(jacobian<Robot>(q), Jt),
                      relative_error(mass<Robot>(q), Mt), relative_error(tau, taut)});
  }
  CHECK(worst < 1e-12);
}

// Damped pseudo-inverse (eq. 13) and the null-space projector, and the
// increasing- and specific-directional-inertia controllers (eqs. 18, 21) run on
// the paper's iiwa14_pybullet model in a kinematic simulation.
#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <random>

#include "hitflux/face_alignment.hpp"
#include "hitflux/model.hpp"
#include "hitflux/redundancy.hpp"
#include "support/robots.hpp"

using namespace hitflux::test;

TEST_CASE_TEMPLATE("undamped pseudo-inverse solves the task exactly; the projector keeps it", Robot,
                   HITFLUX_ALL_ROBOTS) {
  constexpr int N = Robot::kDof;
  for (const auto& q : configurations<Robot>(41, 200)) {
    typename Robot::Jacobian J;
    Robot::tool_jacobian(q, J);
    const Eigen::Matrix<double, 3, N> Jv = J.template topRows<3>();
    if (std::sqrt((Jv * Jv.transpose()).determinant()) < 1e-3) continue;
    Eigen::Matrix<double, N, 3> pinv;
    REQUIRE(hitflux::damped_pseudo_inverse<N>(Jv, 1e-6, 0.05, pinv));
    const Eigen::Vector3d f(0.3, -0.2, 0.5);
    CHECK((Jv * (pinv * f) - f).norm() < 1e-10);
    // Moore-Penrose: the minimum-norm solution, equal to J^T (J J^T)^-1 f.
    const Eigen::Matrix<double, N, 1> reference =
        Jv.transpose() * (Jv * Jv.transpose()).inverse() * f;
    CHECK((pinv * f - reference).norm() < 1e-10 * (1.0 + reference.norm()));
    const Eigen::Matrix<double, N, N> P = hitflux::null_space_projector<N>(Jv, pinv);
    CHECK((Jv * P).norm() < 1e-10);
    CHECK((P * P - P).norm() < 1e-10);
  }
}

TEST_CASE_TEMPLATE("two tasks by priority: the lexicographic least-squares solution", Robot,
                   HITFLUX_ALL_ROBOTS) {
  // Reference, independent of the recursion: qd = J1^+ v1 + Q1 y with Q1 an orthonormal
  // basis of null(J1) from a full SVD and y the minimum-norm least-squares solution of
  // (J2 Q1) y = v2 - J2 J1^+ v1 (also an SVD): the secondary task as well as the primary
  // one allows, then the least joint speed.
  constexpr int N = Robot::kDof;
  int compared = 0;
  for (const auto& q : configurations<Robot>(43, 200)) {
    Eigen::Matrix3d R;
    Eigen::Vector3d x;
    typename Robot::Jacobian J;
    Robot::tool_pose_and_jacobian(q, R, x, J);
    const Eigen::Matrix<double, 3, N> J1 = J.template topRows<3>();
    if (std::sqrt((J1 * J1.transpose()).determinant()) < 1e-3) continue;
    hitflux::FaceAlignmentTask<N> face;
    REQUIRE(hitflux::face_alignment_task<N>(R, J, Eigen::Vector3d::UnitZ(),
                                            Eigen::Vector3d(0.6, 0.0, -0.8), 3.0,
                                            face) == hitflux::Status::kOk);
    const Eigen::Vector3d v1(0.3, -0.2, 0.5);
    const Eigen::Vector2d v2 = face.desired_rate;
    typename Robot::JointVector qd;
    Eigen::Matrix<double, N, N> both_null;
    REQUIRE(hitflux::prioritized_two_task_velocity<N>(J1, v1, face.jacobian, v2, 1e-6, 0.05, qd,
                                                      both_null));

    const Eigen::MatrixXd J1d = J1;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd1(J1d, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::MatrixXd Q1 = svd1.matrixV().rightCols(N - 3);
    const Eigen::VectorXd primary = svd1.solve(Eigen::VectorXd(v1));
    const Eigen::MatrixXd J2Q1 = face.jacobian * Q1;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd2(J2Q1, Eigen::ComputeThinU | Eigen::ComputeThinV);
    if (svd2.singularValues().minCoeff() < 1e-3) continue;  // secondary singular: damped
    const Eigen::VectorXd reference =
        primary + Q1 * svd2.solve(Eigen::VectorXd(v2 - face.jacobian * primary));
    CHECK((qd - reference).norm() < 1e-9 * (1.0 + reference.norm()));
    CHECK((J1 * qd - v1).norm() < 1e-9 * (1.0 + qd.norm()));
    // N12 keeps both tasks and is an orthogonal projector.
    CHECK((J1 * both_null).cwiseAbs().maxCoeff() < 1e-10);
    CHECK((face.jacobian * both_null).cwiseAbs().maxCoeff() < 1e-10);
    CHECK((both_null * both_null - both_null).cwiseAbs().maxCoeff() < 1e-10);
    CHECK((both_null - both_null.transpose()).cwiseAbs().maxCoeff() < 1e-10);
    CHECK(both_null.trace() == doctest::Approx(N - 5).epsilon(1e-9));
    ++compared;
  }
  MESSAGE(Robot::kName << ": " << compared << " configurations compared with the SVD reference");
  CHECK(compared >= 100);
}

TEST_CASE_TEMPLATE("the saturated second task: within the bounds, the first task kept, no worse "
                   "than one scale or none", Robot, HITFLUX_ALL_ROBOTS) {
  constexpr int N = Robot::kDof;
  using Vec = Eigen::Matrix<double, N, 1>;
  std::mt19937 rng(44);
  std::uniform_real_distribution<double> room(0.0, 1.5);
  int compared = 0, held = 0;
  for (const auto& q : configurations<Robot>(45, 300)) {
    Eigen::Matrix3d R;
    Eigen::Vector3d x;
    typename Robot::Jacobian J;
    Robot::tool_pose_and_jacobian(q, R, x, J);
    const Eigen::Matrix<double, 3, N> J1 = J.template topRows<3>();
    if (std::sqrt((J1 * J1.transpose()).determinant()) < 1e-3) continue;
    hitflux::FaceAlignmentTask<N> face;
    REQUIRE(hitflux::face_alignment_task<N>(R, J, Eigen::Vector3d::UnitZ(),
                                            Eigen::Vector3d(0.6, 0.0, -0.8), 3.0,
                                            face) == hitflux::Status::kOk);
    Eigen::Matrix<double, N, 3> pinv;
    REQUIRE(hitflux::damped_pseudo_inverse<N>(J1, 1e-6, 0.05, pinv));
    const Vec primary = pinv * Eigen::Vector3d(0.3, -0.2, 0.5);
    // Bounds around the first task's rates with random room on either side.
    Vec lo, hi;
    for (int i = 0; i < N; ++i) {
      lo(i) = primary(i) - room(rng);
      hi(i) = primary(i) + room(rng);
    }
    Vec correction;
    Eigen::Matrix<double, N, N> both_null;
    const double scale = hitflux::saturated_second_task<N>(
        J1, Vec::Ones(), face.jacobian, face.desired_rate, primary, lo, hi, 1e-6, 0.05, correction,
        both_null);
    REQUIRE(scale >= 0.0);
    CHECK(scale <= 1.0);
    // The first task's velocity is unchanged and every joint stays within its bounds.
    CHECK((J1 * correction).norm() < 1e-9 * (1.0 + correction.norm()));
    CHECK(((primary + correction).array() <= hi.array() + 1e-12).all());
    CHECK(((primary + correction).array() >= lo.array() - 1e-12).all());
    // The projector keeps both tasks.
    CHECK((J1 * both_null).cwiseAbs().maxCoeff() < 1e-9);
    // No worse than scaling the unsaturated solution into the bounds.
    Vec plain;
    Eigen::Matrix<double, N, N> plain_null;
    REQUIRE(hitflux::second_task_in_null_space<N>(face.jacobian, face.desired_rate,
                                                  hitflux::null_space_projector<N>(J1, pinv),
                                                  primary, 1e-6, 0.05, plain, plain_null));
    double fit = 1.0;
    for (int i = 0; i < N; ++i) {
      if (plain(i) == 0.0) continue;
      const double r = (plain(i) > 0.0 ? hi(i) : lo(i)) - primary(i);
      fit = std::fmin(fit, std::fmax(r / plain(i), 0.0));
    }
    const auto error = [&](const Vec& c) {
      return (face.desired_rate - face.jacobian * (primary + c)).norm();
    };
    const double kept = error(correction);
    const double scaled = std::fmin(error(fit * plain), error(Vec::Zero()));
    CHECK(kept <= scaled + 1e-12 * (1.0 + scaled));
    if (fit == 1.0) {
      // Nothing binds: the unsaturated solution itself.
      CHECK((correction - plain).norm() < 1e-12 * (1.0 + plain.norm()));
    }
    held += kept < scaled - 1e-9 ? 1 : 0;
    ++compared;
  }
  MESSAGE(compared << " states; " << held << " where holding a joint tracked the face task better");
  CHECK(compared > 100);
  CHECK(held > 0);
}

TEST_CASE("the saturated second task with three free joints leaves the first task alone") {
  // Three free joints solve the first task and leave no null space for the
  // second: no correction, and the projector is the first task's own.
  using Robot = Iiwa7;
  constexpr int N = Robot::kDof;
  using Vec = Eigen::Matrix<double, N, 1>;
  Vec q;
  q << 0.3, 0.7, -0.2, -1.4, 0.4, 0.9, 0.1;
  Eigen::Matrix3d R;
  Eigen::Vector3d x;
  Robot::Jacobian J;
  Robot::tool_pose_and_jacobian(q, R, x, J);
  const Eigen::Matrix<double, 3, N> J1 = J.topRows<3>();
  hitflux::FaceAlignmentTask<N> face;
  REQUIRE(hitflux::face_alignment_task<N>(R, J, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(),
                                          3.0, face) == hitflux::Status::kOk);
  Vec free_joints;
  free_joints << 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0;
  const Eigen::Matrix<double, 3, N> Jw = J1 * free_joints.asDiagonal();
  Eigen::Matrix<double, N, 3> pinv;
  REQUIRE(hitflux::damped_pseudo_inverse<N>(Jw, 1e-6, 0.05, pinv));
  const Vec primary = pinv * Eigen::Vector3d(0.1, 0.0, 0.1);
  Vec correction = Vec::Constant(9.0);
  Eigen::Matrix<double, N, N> both_null;
  CHECK(hitflux::saturated_second_task<N>(J1, free_joints, face.jacobian, face.desired_rate,
                                          primary, -Vec::Constant(2.0), Vec::Constant(2.0), 1e-6,
                                          0.05, correction, both_null) == 0.0);
  CHECK(correction == Vec::Zero());
  const Eigen::Matrix<double, N, N> first_null =
      hitflux::null_space_projector<N>(Jw, pinv) * free_joints.asDiagonal();
  CHECK((both_null - first_null).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("a Jacobian holding a NaN fails the pseudo-inverse, which is then zero") {
  Eigen::Matrix<double, 3, 7> Jv = Eigen::Matrix<double, 3, 7>::Identity();
  Jv(1, 4) = std::nan("");
  Eigen::Matrix<double, 7, 3> pinv = Eigen::Matrix<double, 7, 3>::Constant(2.5);
  CHECK_FALSE(hitflux::damped_pseudo_inverse<7>(Jv, 0.05, 0.05, pinv));
  CHECK(pinv == Eigen::Matrix<double, 7, 3>::Zero());
  Eigen::Matrix3d inverse = Eigen::Matrix3d::Constant(2.5);
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  A(2, 2) = std::nan("");
  CHECK(hitflux::linalg::spd_inverse_3(A, inverse) <= 0.0);
  CHECK(inverse == Eigen::Matrix3d::Constant(2.5));
}

TEST_CASE("the cube root is within a few ulp of std::cbrt across the normal doubles") {
  std::mt19937_64 rng(20261225);
  std::uniform_real_distribution<double> mantissa(1.0, 2.0);
  double worst_ulps = 0.0;
  for (int exponent = -1021; exponent <= 1023; ++exponent) {
    for (int k = 0; k < 200; ++k) {
      const double x = std::ldexp(mantissa(rng), exponent);
      const double expected = std::cbrt(x);
      const double ulp = std::nextafter(expected, INFINITY) - expected;
      worst_ulps = std::max(worst_ulps, std::abs(hitflux::linalg::cube_root(x) - expected) / ulp);
    }
  }
  MESSAGE("cube root against std::cbrt: worst " << worst_ulps << " ulp");
  CHECK(worst_ulps <= 8.0);
  CHECK(hitflux::linalg::cube_root(27.0) == 3.0);
  CHECK(hitflux::linalg::cube_root(0.001) == doctest::Approx(0.1).epsilon(1e-15));
}

TEST_CASE("min_of, max_of and clamp give what std::fmin and std::fmax give, a NaN included") {
  const double nan = std::nan("");
  const double values[] = {-2.5, -0.0, 0.0, 1e-300, 0.75, 3.0, INFINITY, -INFINITY, nan};
  for (const double x : values) {
    for (const double b : {-1.0, 0.0, 0.5, 2.0}) {
      CAPTURE(x);
      CAPTURE(b);
      // Value-equal (a zero's sign may differ, as std::fmin's may).
      CHECK(hitflux::linalg::min_of(x, b) == std::fmin(x, b));
      CHECK(hitflux::linalg::max_of(x, b) == std::fmax(x, b));
      for (const double hi : {2.0, 4.0}) {
        if (b > hi) continue;
        CHECK(hitflux::linalg::clamp(x, b, hi) == std::fmin(std::fmax(x, b), hi));
      }
    }
  }
}

TEST_CASE("the damped Gram inverse inverts G + mu^2 I, mu from the manipulability proxy") {
  // Gram matrices J J^T of random 3 x 7 Jacobians scaled from well conditioned
  // to singular, so that both the undamped and the damped branch run; the
  // reference takes mu from its definition with the C library's cube root and
  // inverts with Eigen.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double threshold = 0.05, max_damping = 0.04;
  int damped = 0, undamped = 0;
  double worst = 0.0;
  for (int t = 0; t < 2000; ++t) {
    Eigen::Matrix<double, 3, 7> J;
    for (int i = 0; i < J.size(); ++i) J(i) = normal(rng);
    // Shrink one direction of the task space towards rank 2.
    const double shrink = std::pow(10.0, -6.0 * static_cast<double>(t % 100) / 99.0);
    J.row(2) = shrink * J.row(2) + (1.0 - shrink) * J.row(1);
    J *= 0.3;
    // Symmetric to the last bit (the product's two triangles may round apart).
    const Eigen::Matrix3d JJt = J * J.transpose();
    const Eigen::Matrix3d G = 0.5 * (JJt + JJt.transpose());
    const double s = std::cbrt(std::sqrt(std::max(G.determinant(), 0.0)));
    const double r = s / threshold;
    const double mu2 = s < threshold ? max_damping * max_damping * (1.0 - r * r) : 0.0;
    const Eigen::Matrix3d D = G + mu2 * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d eigenvalues =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(D).eigenvalues();
    Eigen::Matrix3d inverse = Eigen::Matrix3d::Zero();
    REQUIRE(hitflux::damped_gram_inverse(G, threshold, max_damping, inverse));
    // Compared where D has a condition number below 1e5: closer to rank 2 two
    // floating-point inversions part by the rounding of the cofactors, while
    // a damping off by any factor parts them by O(1).
    if (eigenvalues(2) > 1e5 * eigenvalues(0)) continue;
    (mu2 > 0.0 ? damped : undamped) += 1;
    const Eigen::Matrix3d expected = D.inverse();
    worst = std::max(worst, (inverse - expected).norm() / expected.norm());
  }
  MESSAGE("damped Gram inverse, condition number below 1e5: "
          << damped << " damped, " << undamped << " undamped, worst relative difference " << worst);
  CHECK(worst < 1e-9);
  CHECK(damped > 200);
  CHECK(undamped > 200);
}

TEST_CASE("damping bounds the joint rates at a singularity") {
  using Robot = Iiwa7;
  // Stretched straight up: J_v has rank 1.
  const Robot::JointVector q = Robot::JointVector::Zero();
  Robot::Jacobian J;
  Robot::tool_jacobian(q, J);
  const Eigen::Matrix<double, 3, 7> Jv = J.topRows<3>();
  Eigen::Matrix<double, 7, 3> pinv;
  REQUIRE(hitflux::damped_pseudo_inverse<7>(Jv, 0.05, 0.05, pinv));
  const Eigen::Vector3d f(0.0, 0.0, 1.0);  // along the arm: not achievable
  CHECK((pinv * f).norm() < 1.0 / 0.05);
  CHECK(std::isfinite((pinv * f).norm()));
}

namespace {

/// Kinematic simulation of eq. 18 / eq. 21 with a stable linear DS
/// f(x) = -k (x - x*), Euler steps of dt, from q0. Returns the final lambda_h
/// and the largest relative deviation from `lambda_target` (specific mode)
/// seen after the first `settle` seconds.
template <class Robot>
struct Run {
  double final_lambda = 0.0;
  double final_error = 0.0;  // |x - x*|
  double max_deviation = 0.0;
};

enum class Mode { kIk, kIncreasing, kSpecific };

template <class Robot>
Run<Robot> simulate(Mode mode, const typename Robot::JointVector& q0, const Eigen::Vector3d& target,
                    const Eigen::Vector3d& h, double lambda_target, double beta, double settle) {
  constexpr int N = Robot::kDof;
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  typename Robot::JointVector q = q0;
  const double dt = 1e-3;
  Run<Robot> run;
  for (int step = 0; step < 8000; ++step) {
    REQUIRE(hitflux::compute_directional_inertia_gradient(model, data, q, h) ==
            hitflux::Status::kOk);
    Eigen::Matrix3d R;
    Eigen::Vector3d x;
    Robot::tool_pose(q, R, x);
    const Eigen::Vector3d f = -2.0 * (x - target);
    const Eigen::Matrix<double, 3, N> Jv = data.jacobian.template topRows<3>();
    Eigen::Matrix<double, N, 3> pinv;
    REQUIRE(hitflux::damped_pseudo_inverse<N>(Jv, 0.02, 0.05, pinv));
    typename Robot::JointVector qd = pinv * f;
    const auto P = hitflux::null_space_projector<N>(Jv, pinv);
    const double lambda = data.directional_inertia;
    if (mode == Mode::kIncreasing)
      qd += P * (beta * data.directional_inertia_gradient);  // eq. 17, 18
    if (mode == Mode::kSpecific) {
      qd +=
          P * (-beta * (lambda - lambda_target) * data.directional_inertia_gradient);  // eq. 20, 21
    }
    for (int i = 0; i < N; ++i) {
      const double limit = model.velocity_limits()(i);
      qd(i) = std::fmax(-limit, std::fmin(limit, qd(i)));
    }
    q += dt * qd;
    for (int i = 0; i < N; ++i) {
      q(i) = std::fmax(model.lower_limits()(i), std::fmin(model.upper_limits()(i), q(i)));
    }
    if (mode == Mode::kSpecific && step * dt >= settle) {
      run.max_deviation =
          std::max(run.max_deviation, std::abs(lambda - lambda_target) / lambda_target);
    }
    run.final_lambda = lambda;
    run.final_error = (x - target).norm();
  }
  return run;
}

}  // namespace

TEST_CASE(
    "Table I setting on iiwa14_pybullet: increasing inertia beats IK, specific inertia holds 6 "
    "kg") {
  using Robot = Iiwa14Pybullet;
  Robot::JointVector q0;
  q0 << 0.0, 0.6, 0.0, -1.4, 0.0, 0.9, 0.0;
  const Eigen::Vector3d target(0.5, 0.5, 0.5);
  const Eigen::Vector3d h = Eigen::Vector3d::UnitX();
  const auto ik = simulate<Robot>(Mode::kIk, q0, target, h, 0.0, 0.0, 0.0);
  const auto increasing = simulate<Robot>(Mode::kIncreasing, q0, target, h, 0.0, 2.0, 0.0);
  const auto specific = simulate<Robot>(Mode::kSpecific, q0, target, h, 6.0, 2.0, 2.0);
  MESSAGE("lambda_h at x* (kg): IK "
          << ik.final_lambda << ", increasing " << increasing.final_lambda << ", specific "
          << specific.final_lambda << " (max deviation after 2 s " << specific.max_deviation
          << "); position errors " << ik.final_error << ", " << increasing.final_error << ", "
          << specific.final_error);
  CHECK(ik.final_error < 1e-3);
  CHECK(increasing.final_error < 1e-3);
  CHECK(specific.final_error < 1e-3);
  CHECK(increasing.final_lambda > ik.final_lambda);
  CHECK(std::abs(specific.final_lambda - 6.0) < 0.02 * 6.0);
}

TEST_CASE_TEMPLATE(
    "saturation in the null space: bounds held, the task kept when the free joints can", Robot,
    HITFLUX_ALL_ROBOTS) {
  constexpr int N = Robot::kDof;
  using Vec = Eigen::Matrix<double, N, 1>;
  int saturated_cases = 0, exact_cases = 0;
  for (const auto& q : configurations<Robot>(73, 300)) {
    typename Robot::Jacobian J;
    Robot::tool_jacobian(q, J);
    const Eigen::Matrix<double, 3, N> Jv = J.template topRows<3>();
    // A task fast enough that the eq. 13 solution leaves the (asymmetric) bounds.
    const Eigen::Vector3d f(0.9, -0.4, 0.3);
    Vec lo = Vec::Constant(-1.0), hi = Vec::Constant(1.0);
    lo(0) = -0.1;
    hi(N - 1) = 0.05;
    Vec qd, free_joints;
    Eigen::Matrix<double, N, 3> pinv;
    const int held =
        hitflux::saturated_task_velocity<N>(Jv, f, lo, hi, 1e-3, 1e-3, qd, pinv, free_joints);
    REQUIRE(held >= 0);
    REQUIRE(held < N);
    CHECK(held == N - static_cast<int>(free_joints.sum()));
    const bool within =
        (qd.array() >= lo.array() - 1e-12).all() && (qd.array() <= hi.array() + 1e-12).all();
    // Held joints sit exactly on a bound.
    for (int i = 0; i < N; ++i) {
      if (free_joints(i) == 0.0) CHECK((qd(i) == lo(i) || qd(i) == hi(i)));
    }
    if (held > 0) ++saturated_cases;
    // Within the bounds and with free joints that span the task space, the
    // task is realised (undamped above a manipulability of 1e-3).
    const Eigen::Matrix<double, 3, N> Jw = Jv * free_joints.asDiagonal();
    const double det = (Jw * Jw.transpose()).determinant();
    if (within && det > 0.0 && std::cbrt(std::sqrt(det)) > 1e-2) {
      CHECK((Jv * qd - f).norm() < 1e-9);
      ++exact_cases;
    }
    if (det > 0.0 && std::cbrt(std::sqrt(det)) > 1e-2) {
      // Against the Moore-Penrose inverse of the free columns from a complete
      // orthogonal decomposition: pinv, and qd = held + J_w^+ (f - J held).
      const Eigen::Matrix<double, 3, Eigen::Dynamic> Jw_dynamic = Jw;
      const Eigen::Matrix<double, Eigen::Dynamic, 3> reference =
          Jw_dynamic.completeOrthogonalDecomposition().pseudoInverse();
      CHECK((pinv - reference).cwiseAbs().maxCoeff() < 1e-10 * (1.0 + reference.norm()));
      const Vec held_rates = (Vec::Ones() - free_joints).cwiseProduct(qd);
      const Vec expected = held_rates + reference * (f - Jv * held_rates);
      CHECK((qd - expected).cwiseAbs().maxCoeff() < 1e-10 * (1.0 + expected.norm()));
    }
  }
  MESSAGE(saturated_cases << " of 300 needed held joints; " << exact_cases
                          << " realised the task within the bounds");
  CHECK(saturated_cases > 0);
  CHECK(exact_cases > 0);
}

TEST_CASE("saturation in the null space: release when the free joints cannot be inverted") {
  // Joints 0 and 1 drive x and y, joints 2 and 3 both drive z; undamped, so the
  // pseudo-inverse of a rank-deficient Jacobian fails.
  Eigen::Matrix<double, 3, 4> J;
  J << 1, 0, 0, 0,  //
      0, 1, 0, 0,   //
      0, 0, 1, 1;
  const Eigen::Vector4d lo = Eigen::Vector4d::Constant(-1.0), hi = Eigen::Vector4d::Constant(1.0);
  Eigen::Vector4d qd, free_joints;
  Eigen::Matrix<double, 4, 3> pinv;
  // z = 3 m/s: eq. 13 splits it 1.5 / 1.5; joint 2 is held at 1 (the first of
  // the tie), joint 3 then asks for 2 and is held at 1, which leaves no joint
  // for z: joint 3 is released and the previous solution returned.
  const int held = hitflux::saturated_task_velocity<4>(J, Eigen::Vector3d(0.5, 0.2, 3.0), lo, hi,
                                                       1e-6, 0.0, qd, pinv, free_joints);
  CHECK(held == 1);
  CHECK(free_joints == Eigen::Vector4d(1, 1, 0, 1));
  CHECK((qd - Eigen::Vector4d(0.5, 0.2, 1.0, 2.0)).norm() < 1e-12);
  // Within the bounds nothing is held.
  CHECK(hitflux::saturated_task_velocity<4>(J, Eigen::Vector3d(0.5, 0.2, 1.0), lo, hi, 1e-6, 0.0,
                                            qd, pinv, free_joints) == 0);
  CHECK(free_joints == Eigen::Vector4d::Ones());
  CHECK((qd - Eigen::Vector4d(0.5, 0.2, 0.5, 0.5)).norm() < 1e-12);
  // A Jacobian that cannot be inverted at all.
  Eigen::Matrix<double, 3, 4> flat = J;
  flat.row(2).setZero();
  CHECK(hitflux::saturated_task_velocity<4>(flat, Eigen::Vector3d(0.5, 0.2, 1.0), lo, hi, 1e-6, 0.0,
                                            qd, pinv, free_joints) == -1);
}

// The inertia QP (eq. 24) against IK on the same path: it must end closer to
// the desired inertia (Stein divergence), and every command must respect the
// joint velocity and position limits; with a flat striker its solution
// satisfies the KKT conditions of the cost written out independently.
#include <doctest/doctest.h>

#include <Eigen/QR>
#include <algorithm>
#include <limits>
#include <random>

#include "hitflux/hitting_controller.hpp"
#include "hitflux/inertia_qp.hpp"
#include "hitflux/redundancy.hpp"
#include "support/robots.hpp"

using namespace hitflux::test;

namespace {

template <class Robot>
struct PathResult {
  double initial_divergence = 0.0;
  double final_divergence = 0.0;
  double final_error = 0.0;
  bool within_limits = true;
};

template <class Robot>
PathResult<Robot> follow(bool use_qp, const typename Robot::JointVector& q0,
                         const Eigen::Vector3d& goal, const hitflux::SpdInertia& target) {
  constexpr int N = Robot::kDof;
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  typename Robot::JointVector q = q0;
  typename Robot::JointVector qd = Robot::JointVector::Zero();
  const double dt = 1e-3;
  PathResult<Robot> out;
  for (int step = 0; step < 6000; ++step) {
    Eigen::Matrix3d R;
    Eigen::Vector3d x;
    Robot::tool_pose(q, R, x);
    const Eigen::Vector3d f = -2.0 * (x - goal);
    if (use_qp) {
      hitflux::InertiaQpStep<N> s;
      REQUIRE(hitflux::compute_inertia_qp_step(model, data, q, f, target, {0.5, 1e-4}, dt, qd, s) ==
              hitflux::Status::kOk);
      qd = s.joint_velocity;
    } else {
      REQUIRE(hitflux::compute_translational_task_inertia(model, data, q) == hitflux::Status::kOk);
      Eigen::Matrix<double, N, 3> pinv;
      REQUIRE(
          hitflux::damped_pseudo_inverse<N>(data.jacobian.template topRows<3>(), 0.02, 0.05, pinv));
      qd = pinv * f;
    }
    REQUIRE(hitflux::compute_translational_task_inertia(model, data, q) == hitflux::Status::kOk);
    const double g = hitflux::stein_divergence(target, data.translational_inertia);
    if (step == 0) out.initial_divergence = g;
    out.final_divergence = g;
    for (int i = 0; i < N; ++i) {
      if (use_qp && std::abs(qd(i)) > model.velocity_limits()(i) * (1 + 1e-12))
        out.within_limits = false;
    }
    q += dt * qd;
    for (int i = 0; i < N; ++i) {
      if (use_qp &&
          (q(i) < model.lower_limits()(i) - 1e-12 || q(i) > model.upper_limits()(i) + 1e-12)) {
        out.within_limits = false;
      }
    }
    out.final_error = (x - goal).norm();
  }
  return out;
}

/// Plain IK (5 s at 1 kHz, gain 5 / s) from q to the tool position x_goal.
template <class Robot>
typename Robot::JointVector settle(typename Robot::JointVector q, const Eigen::Vector3d& x_goal) {
  constexpr int N = Robot::kDof;
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  for (int k = 0; k < 5000; ++k) {
    REQUIRE(hitflux::compute_translational_task_inertia(model, data, q) == hitflux::Status::kOk);
    Eigen::Matrix3d R;
    Eigen::Vector3d x;
    Robot::tool_pose(q, R, x);
    Eigen::Matrix<double, N, 3> pinv;
    REQUIRE(
        hitflux::damped_pseudo_inverse<N>(data.jacobian.template topRows<3>(), 0.02, 0.05, pinv));
    q += 1e-3 * (pinv * (-5.0 * (x - x_goal)));
  }
  return q;
}

}  // namespace

TEST_CASE("inertia QP ends nearer the desired inertia than IK on the paper's Section IX-C path") {
  using Robot = Iiwa14Pybullet;
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  // Desired inertia: what the arm has at a different configuration reaching the
  // goal (so it is feasible there), found by IK from another seed.
  const Eigen::Vector3d start(0.3, -0.2, 0.5), goal(0.3, 0.3, 0.5);
  Robot::JointVector seed_a, seed_b;
  seed_a << -0.5, 0.8, 0.0, -1.2, 0.0, 0.9, 0.0;
  seed_b << 1.2, 0.5, -1.0, -1.6, 0.8, 1.1, 0.3;
  // Bring seed_a to the start and seed_b to the goal with plain IK.
  const Robot::JointVector q_start = settle<Robot>(seed_a, start);
  const Robot::JointVector q_goal_other = settle<Robot>(seed_b, goal);
  REQUIRE(hitflux::compute_translational_task_inertia(model, data, q_goal_other) ==
          hitflux::Status::kOk);
  const hitflux::SpdInertia target(data.translational_inertia);

  const auto ik = follow<Robot>(false, q_start, goal, target);
  const auto qp = follow<Robot>(true, q_start, goal, target);
  MESSAGE("Stein divergence: IK " << ik.initial_divergence << " -> " << ik.final_divergence
                                  << ", QP " << qp.initial_divergence << " -> "
                                  << qp.final_divergence << "; final position errors "
                                  << ik.final_error << ", " << qp.final_error);
  CHECK(qp.within_limits);
  CHECK(qp.final_error < 5e-3);
  CHECK(qp.final_divergence < ik.final_divergence);
  CHECK(qp.final_divergence < qp.initial_divergence);
}

TEST_CASE(
    "on the Section IX-C path the inertia QP decreases the divergence where IK increases it") {
  using Robot = Iiwa14Pybullet;
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  const Eigen::Vector3d start(0.3, -0.2, 0.5), goal(0.3, 0.3, 0.5);
  Robot::JointVector seed_start, seed_goal;
  seed_start << -0.5, 0.8, 0.0, -1.2, 0.0, 0.9, 0.0;
  // A configuration at the goal whose inertia IK moves away from.
  seed_goal << 0.495, 0.298, 0.0, -1.010, -0.680, 0.425, -0.202;
  const Robot::JointVector q_start = settle<Robot>(seed_start, start);
  const Robot::JointVector q_goal = settle<Robot>(seed_goal, goal);
  REQUIRE(hitflux::compute_translational_task_inertia(model, data, q_goal) == hitflux::Status::kOk);
  const hitflux::SpdInertia target(data.translational_inertia);
  const auto ik = follow<Robot>(false, q_start, goal, target);
  const auto qp = follow<Robot>(true, q_start, goal, target);
  MESSAGE("Stein divergence: IK " << ik.initial_divergence << " -> " << ik.final_divergence
                                  << ", QP " << qp.initial_divergence << " -> "
                                  << qp.final_divergence << "; final position errors "
                                  << ik.final_error << ", " << qp.final_error);
  CHECK(ik.final_divergence > ik.initial_divergence);
  CHECK(qp.final_divergence < qp.initial_divergence);
  CHECK(qp.final_divergence < 0.01 * ik.final_divergence);
  CHECK(qp.within_limits);
  CHECK(qp.final_error < 5e-3);
}

TEST_CASE("inertia QP rejects bad arguments and reports unrecoverable positions") {
  using Robot = Iiwa7;
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  Robot::JointVector q;
  q << 0.1, 0.6, -0.2, -1.3, 0.3, 0.9, 0.0;
  const hitflux::SpdInertia target(Eigen::Vector3d(3.0, 3.0, 3.0).asDiagonal());
  hitflux::InertiaQpStep<7> step;
  step.joint_velocity.setConstant(9.0);
  CHECK(hitflux::compute_inertia_qp_step(model, data, q, Eigen::Vector3d::Zero(), target, {}, 0.0,
                                         Robot::JointVector::Zero(),
                                         step) == hitflux::Status::kInvalidArgument);
  CHECK(hitflux::compute_inertia_qp_step(model, data, q, Eigen::Vector3d(NAN, 0, 0), target, {},
                                         1e-3, Robot::JointVector::Zero(),
                                         step) == hitflux::Status::kNonFiniteInput);
  Robot::JointVector outside = q;
  outside(3) = model.upper_limits()(3) + 0.1;  // 0.1 rad past the limit, 1 ms to fix it
  CHECK(hitflux::compute_inertia_qp_step(model, data, outside, Eigen::Vector3d::Zero(), target, {},
                                         1e-3, Robot::JointVector::Zero(),
                                         step) == hitflux::Status::kInfeasibleBounds);
  CHECK(step.joint_velocity == Robot::JointVector::Constant(9.0));
}

TEST_CASE("inertia QP solves within the box QP's default budget on random and closed-loop states") {
  using Robot = Iiwa7;
  constexpr int N = Robot::kDof;
  using JointVector = Robot::JointVector;
  constexpr double kDt = 1e-3;
  const hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  const auto config = sample_controller_config(hitflux::ControlMode::kInertiaQp);
  const hitflux::SpdInertia target(*config.desired_inertia_matrix);
  hitflux::HittingController<Robot> controller(model);
  REQUIRE(controller.configure(config).succeeded());
  hitflux::JointCommand<Robot> command;
  hitflux::InertiaQpStep<N> step;
  const auto restart = [&controller] {
    static_cast<void>(controller.deactivate());  // kNotActive on the first run: nothing to stop
    REQUIRE(controller.activate() == hitflux::Status::kOk);
  };
  int most_random = 0, most_loop = 0, random = 0, loop = 0;
  // 1,000 random states, cold, with the task velocity the controller asks there.
  for (const JointVector& q : configurations<Robot>(20261217, 1000)) {
    hitflux::RobotState<Robot> state;
    state.q = q;
    restart();
    if (hitflux::failed(controller.step(state, kDt, command))) continue;
    const hitflux::Status s =
        hitflux::compute_inertia_qp_step(model, data, q, command.task_velocity, target,
                                         config.qp_weights, kDt, JointVector::Zero(), step);
    if (s == hitflux::Status::kSingularConfiguration) continue;
    REQUIRE(s == hitflux::Status::kOk);
    most_random = std::max(most_random, step.qp_iterations);
    ++random;
  }
  // 1,000 states along a closed-loop hitting run (q += qd dt), warm-started as in the controller.
  restart();
  hitflux::RobotState<Robot> state;
  state.q << 0.6, 0.3, 0.0, -1.8, 0.0, 1.0, 0.0;
  JointVector warm = JointVector::Zero();
  for (int t = 0; t < 1000; ++t) {
    REQUIRE(hitflux::succeeded(controller.step(state, kDt, command)));
    REQUIRE(hitflux::compute_inertia_qp_step(model, data, state.q, command.task_velocity, target,
                                             config.qp_weights, kDt, warm, step) ==
            hitflux::Status::kOk);
    warm = step.joint_velocity;
    most_loop = std::max(most_loop, step.qp_iterations);
    ++loop;
    state.q += kDt * command.velocity;
  }
  MESSAGE("inertia QP: most iterations " << most_random << " over " << random
                                         << " random states, " << most_loop << " over " << loop
                                         << " closed-loop states; budget "
                                         << hitflux::box_qp_default_budget<N>());
  CHECK(random > 900);
  CHECK(std::max(most_random, most_loop) <= hitflux::box_qp_default_budget<N>());
}

TEST_CASE("with a flat striker the inertia QP's own terms act in the null space of both tasks") {
  // The QP's solution against the KKT conditions of the cost written out here
  // with dynamic matrices: 1/2 |f - J_v qd|^2 + k1 (Z dg/dq) . qd
  // + k2 qd^T (Z + 1e-3 I) qd, Z = I - K^+ K for K = [J_v; J_a] (the face rows),
  // dg/dq by central differences of the Stein divergence; and, with no bound
  // active, the Stein term's share of qd moves neither the tool nor the face.
  using Robot = Iiwa7;
  constexpr int N = Robot::kDof;
  using JointVector = Robot::JointVector;
  const hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  const hitflux::SpdInertia target(Eigen::Vector3d(4.0, 3.0, 2.0).asDiagonal());
  hitflux::InertiaQpWeights weights;
  weights.stein = 0.5;
  hitflux::InertiaQpWeights no_stein = weights;
  no_stein.stein = 0.0;
  std::mt19937 rng(20261224);
  std::normal_distribution<double> normal;
  const auto divergence = [&](const JointVector& q) {
    REQUIRE(hitflux::compute_translational_task_inertia(model, data, q) == hitflux::Status::kOk);
    return hitflux::stein_divergence(target, data.translational_inertia);
  };
  double worst_kkt = 0.0, worst_leak = 0.0, largest_stein = 0.0;
  int active = 0, tested = 0;
  for (const JointVector& q : configurations<Robot>(41, 200)) {
    for (const double bound : {std::numeric_limits<double>::infinity(), 0.3}) {
      const Eigen::Vector3d f(normal(rng), normal(rng), normal(rng));
      const Eigen::Vector3d axis =
          Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
      const Eigen::Vector3d h = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
      JointVector gradient;
      for (int i = 0; i < N; ++i) {
        constexpr double kStep = 1e-6;
        JointVector plus = q, minus = q;
        plus(i) += kStep;
        minus(i) -= kStep;
        gradient(i) = (divergence(plus) - divergence(minus)) / (2.0 * kStep);
      }
      if (hitflux::compute_translational_task_inertia(model, data, q) != hitflux::Status::kOk)
        continue;
      hitflux::FaceAlignmentTask<N> face;
      REQUIRE(hitflux::face_alignment_task<N>(data.tool_rotation, data.jacobian, axis, h, 2.0,
                                              face) == hitflux::Status::kOk);
      const JointVector upper = JointVector::Constant(bound), lower = -upper;
      hitflux::InertiaQpStep<N> step, plain;
      const hitflux::Status s = hitflux::detail::inertia_qp_step_within(
          data, q, f, target, weights, lower, upper, JointVector::Zero(), step,
          hitflux::box_qp_default_budget<N>(), &face);
      if (s == hitflux::Status::kSingularConfiguration) continue;
      REQUIRE(s == hitflux::Status::kOk);
      Eigen::MatrixXd K(5, N);
      K.topRows(3) = data.jacobian.topRows<3>();
      K.bottomRows(2) = face.jacobian;
      const Eigen::MatrixXd Jv = K.topRows(3);
      const Eigen::MatrixXd Z = Eigen::MatrixXd::Identity(N, N) -
                                K.completeOrthogonalDecomposition().pseudoInverse() * K;
      const Eigen::MatrixXd H =
          Jv.transpose() * Jv +
          2.0 * weights.velocity * (Z + 1e-3 * Eigen::MatrixXd::Identity(N, N));
      const Eigen::VectorXd linear = -Jv.transpose() * f + weights.stein * (Z * gradient);
      const Eigen::VectorXd x = step.joint_velocity;
      const Eigen::VectorXd grad = H * x + linear;
      const double scale = 1.0 + H.cwiseAbs().maxCoeff() * (1.0 + x.cwiseAbs().maxCoeff()) +
                           linear.cwiseAbs().maxCoeff();
      bool any_active = false;
      for (int i = 0; i < N; ++i) {
        CHECK(x(i) >= lower(i));
        CHECK(x(i) <= upper(i));
        const bool at_lower = x(i) <= lower(i) + 1e-12;
        const bool at_upper = x(i) >= upper(i) - 1e-12;
        any_active = any_active || at_lower || at_upper;
        const double r = at_lower ? -grad(i) : at_upper ? grad(i) : std::fabs(grad(i));
        worst_kkt = std::max(worst_kkt, r / scale);
      }
      if (any_active) ++active;
      if (!std::isfinite(bound)) {
        REQUIRE(hitflux::detail::inertia_qp_step_within(
                    data, q, f, target, no_stein, lower, upper, JointVector::Zero(), plain,
                    hitflux::box_qp_default_budget<N>(), &face) == hitflux::Status::kOk);
        const Eigen::VectorXd stein_share = step.joint_velocity - plain.joint_velocity;
        largest_stein = std::max(largest_stein, stein_share.norm());
        worst_leak = std::max(worst_leak, (K * stein_share).norm() / (1.0 + stein_share.norm()));
      }
      ++tested;
    }
  }
  MESSAGE("flat-striker inertia QP: " << tested << " problems (" << active
                                      << " with a bound active), worst KKT residual " << worst_kkt
                                      << "; the Stein term's share of qd up to " << largest_stein
                                      << " rad/s moves the tool and the face by at most "
                                      << worst_leak << " (relative)");
  CHECK(tested > 350);
  CHECK(active > 50);
  CHECK(worst_kkt < 1e-7);
  CHECK(largest_stein > 0.1);
  CHECK(worst_leak < 1e-3);
}

// Repeatable cost figures: runs one model-layer quantity `calls` times on the
// iiwa7 (1,000 random configurations, cycled) so that callgrind's instruction
// count per call can be read off. Driven by instruction_counts.sh.
//   hitflux-instruction-counts QUANTITY CALLS
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <utility>
#include <vector>

#include "hitflux/hitting_controller.hpp"
#include "hitflux/inertia_metrics.hpp"
#include "hitflux/model.hpp"
#include "support/robots.hpp"

int main(int argc, char** argv) {
  using Robot = hitflux::test::Iiwa7;
  if (argc != 3) {
    std::fprintf(stderr,
                 "usage: %s QUANTITY CALLS\n  QUANTITY: none jacobian_mass mass lambda lambda6 "
                 "gradient gradient6 gradient_fd directional mass_gradient stein step_ik step_qp "
                 "step_qp_cold step_ik_loop step_qp_loop\n",
                 argv[0]);
    return 2;
  }
  const std::string quantity = argv[1];
  const long calls = std::atol(argv[2]);
  const auto qs = hitflux::test::configurations<Robot>(20261214, 1000);
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  std::array<Eigen::Matrix3d, Robot::kDof> fd;
  const Eigen::Vector3d h = Eigen::Vector3d::UnitX();
  double sink = 0.0;
  int failures = 0;
  // step_ik, step_qp: one controller step per random state, each warm-started
  // from the previous state's command, as in bench_model; step_qp_cold: after
  // activate() (cold start), as on the random states of bench_controller;
  // step_*_loop: along a closed-loop kinematic run (q += qd dt) from the test
  // suite's start configuration, contact notified when the tool crosses the
  // plane through the hit point normal to h, restarted every 2,500 steps.
  const bool loop = quantity == "step_ik_loop" || quantity == "step_qp_loop";
  const bool cold = quantity == "step_qp_cold";
  const bool step = loop || cold || quantity == "step_ik" || quantity == "step_qp";
  const auto mode = quantity.rfind("step_qp", 0) == 0 ? hitflux::ControlMode::kInertiaQp
                                                      : hitflux::ControlMode::kInverseKinematics;
  const auto config = hitflux::test::sample_controller_config(mode);
  const hitflux::SpdInertia target(*config.desired_inertia_matrix);
  hitflux::HittingController<Robot> controller(model);
  if (step) hitflux::test::start_controller(controller, config);
  hitflux::RobotState<Robot> state;
  hitflux::JointCommand<Robot> command;
  // The run is recorded here, outside the per-call count (it does not scale with
  // CALLS), and replayed below.
  constexpr long kLoopSteps = 2500;
  std::vector<hitflux::RobotState<Robot>> loop_states;
  std::size_t contact_step = kLoopSteps;
  Eigen::Vector3d contact_point = Eigen::Vector3d::Zero();
  if (loop) {
    hitflux::RobotState<Robot> s;
    s.q << 0.6, 0.3, 0.0, -1.8, 0.0, 1.0, 0.0;
    for (std::size_t t = 0; t < static_cast<std::size_t>(kLoopSteps); ++t) {
      if (t == contact_step) controller.notify_contact(contact_point);
      loop_states.push_back(s);
      failures += hitflux::failed(controller.step(s, 1e-3, command));
      Eigen::Matrix3d R;
      Eigen::Vector3d before, after;
      Robot::tool_pose(s.q, R, before);
      s.q += 1e-3 * command.velocity;
      Robot::tool_pose(s.q, R, after);
      if (contact_step == static_cast<std::size_t>(kLoopSteps) &&
          (before - config.hit_point).dot(config.direction) < 0.0 &&
          (after - config.hit_point).dot(config.direction) >= 0.0) {
        contact_step = t + 1;
        contact_point = after;
      }
    }
  }
  // The quantity is looked up once, so that the loop's own cost per call is a
  // few instructions (a string comparison per call would count as the model's).
  enum class Quantity {
    kNone, kJacobianMass, kMass, kLambda, kLambda6, kGradient, kGradient6, kGradientFd,
    kDirectional, kMassGradient, kStein, kLoop, kStep
  };
  Quantity which = Quantity::kNone;
  if (loop) {
    which = Quantity::kLoop;
  } else if (step) {
    which = Quantity::kStep;
  } else {
    const std::pair<const char*, Quantity> names[] = {
        {"none", Quantity::kNone},           {"jacobian_mass", Quantity::kJacobianMass},
        {"mass", Quantity::kMass},           {"lambda", Quantity::kLambda},
        {"lambda6", Quantity::kLambda6},     {"gradient", Quantity::kGradient},
        {"gradient6", Quantity::kGradient6}, {"gradient_fd", Quantity::kGradientFd},
        {"directional", Quantity::kDirectional}, {"mass_gradient", Quantity::kMassGradient},
        {"stein", Quantity::kStein}};
    bool known = false;
    for (const auto& [name, q] : names) {
      if (quantity == name) {
        which = q;
        known = true;
      }
    }
    if (!known) {
      std::fprintf(stderr, "unknown quantity '%s'\n", quantity.c_str());
      return 2;
    }
  }
  Robot::JointVector stein_gradient;
  for (long i = 0; i < calls; ++i) {
    const auto& q = qs[static_cast<std::size_t>(i % 1000)];
    switch (which) {
      case Quantity::kNone:
        break;
      case Quantity::kJacobianMass:
        Robot::jacobian_and_mass_matrix(q, data.jacobian, data.mass);
        sink += data.mass(0, 1);
        break;
      case Quantity::kMass:
        Robot::mass_matrix(q, data.mass);
        sink += data.mass(0, 1);
        break;
      case Quantity::kLambda:
        failures += hitflux::failed(hitflux::compute_translational_task_inertia(model, data, q));
        sink += data.translational_inertia(0, 1);
        break;
      case Quantity::kLambda6:
        failures += hitflux::failed(hitflux::compute_task_inertia(model, data, q));
        sink += data.task_inertia(0, 1);
        break;
      case Quantity::kGradient:
        failures +=
            hitflux::failed(hitflux::compute_translational_task_inertia_gradient(model, data, q));
        sink += data.translational_inertia_gradient[1](0, 1);
        break;
      case Quantity::kGradient6:
        failures += hitflux::failed(hitflux::compute_task_inertia_gradient(model, data, q));
        sink += data.task_inertia_gradient[1](0, 1);
        break;
      case Quantity::kGradientFd:
        failures += hitflux::failed(
            hitflux::translational_task_inertia_gradient_fd(model, data, q, 1e-3, fd));
        sink += fd[1](0, 1);
        break;
      case Quantity::kDirectional:
        failures +=
            hitflux::failed(hitflux::compute_directional_inertia_gradient(model, data, q, h));
        sink += data.directional_inertia_gradient(1);
        break;
      case Quantity::kMassGradient:
        failures += hitflux::failed(hitflux::compute_effective_mass_gradient(model, data, q, h));
        sink += data.effective_mass_gradient(1);
        break;
      case Quantity::kStein: {
        double divergence = 0.0;
        failures += hitflux::failed(hitflux::compute_stein_divergence_gradient(
            model, data, q, target, divergence, stein_gradient));
        sink += stein_gradient(1);
        break;
      }
      case Quantity::kLoop: {
        const std::size_t t = static_cast<std::size_t>(i % kLoopSteps);
        if (t == 0) static_cast<void>(hitflux::test::restart_controller(controller));
        if (t == contact_step) controller.notify_contact(contact_point);
        failures += hitflux::failed(controller.step(loop_states[t], 1e-3, command));
        sink += command.velocity(1);
        break;
      }
      case Quantity::kStep:
        state.q = q;
        if (cold) static_cast<void>(hitflux::test::restart_controller(controller));
        failures += hitflux::failed(controller.step(state, 1e-3, command));
        sink += command.velocity(1);
        break;
    }
  }
  std::printf("%s: %ld calls, %d failed, checksum %.6g\n", quantity.c_str(), calls, failures, sink);
  return 0;
}

// The hitting controller on hoop7: a kinematic closed loop (q += qd dt, the arm follows the
// commanded joint velocity exactly) from rest to the crossing of the hit point, in the
// increasing-inertia mode (eq. 18) with the exact-speed hitting DS. Checks that every command
// is within the velocity limits and keeps the arm within its position limits, and that the tool
// passes the hit point on the line along h at the desired hitting flux (eq. 22). Exits non-zero
// otherwise.
#include <cmath>
#include <cstdio>

#include <hitflux/flux.hpp>
#include <hitflux/hitting_controller.hpp>
#include <hitflux/robots/hoop7.hpp>

#include "hoop7_hit_config.hpp"

namespace {

using Robot = hitflux::robots::hoop7::Robot;
constexpr int kN = Robot::kDof;
using JointVector = Robot::JointVector;

using hoop7_example::hit_config;

}  // namespace

int main() {
  const hitflux::Model<Robot> model;
  hitflux::HittingController<Robot> controller(model);
  const hitflux::HittingControllerConfig<Robot> config = hit_config();
  if (const hitflux::ConfigureResult r = controller.configure(config); !r.succeeded()) {
    std::fprintf(stderr, "%s\n", r.message());
    return 1;
  }
  if (const hitflux::Status s = controller.activate(); hitflux::failed(s)) {
    std::fprintf(stderr, "activate: %s\n", hitflux::message(s).data());
    return 1;
  }

  hitflux::RobotState<Robot> state;
  state.q << -0.3, 0.2, 0.0, -2.2, 0.0, 2.2, 0.0;  // rad, at rest
  Eigen::Matrix3d rotation;
  Eigen::Vector3d x;
  Robot::tool_pose(state.q, rotation, x);
  std::printf("hoop7: start at (%.3f, %.3f, %.3f) m, hit point (%.3f, %.3f, %.3f) m along +x\n",
              x.x(), x.y(), x.z(), config.hit_point.x(), config.hit_point.y(),
              config.hit_point.z());

  constexpr double kDt = 1e-3;  // s
  hitflux::JointCommand<Robot> command;
  for (int step = 0; step < 10000; ++step) {
    const hitflux::Status s = controller.step(state, kDt, command);
    if (hitflux::failed(s)) {
      const std::string_view why = hitflux::message(s);
      std::fprintf(stderr, "step %d: %.*s\n", step, static_cast<int>(why.size()), why.data());
      return 1;
    }
    for (int i = 0; i < kN; ++i) {
      const double q_next = state.q(i) + kDt * command.velocity(i);
      if (std::fabs(command.velocity(i)) > model.velocity_limits()(i) ||
          q_next < model.lower_limits()(i) || q_next > model.upper_limits()(i)) {
        std::fprintf(stderr, "step %d: joint %d outside its limits (q %.4f rad, qd %.4f rad/s)\n",
                     step, i + 1, q_next, command.velocity(i));
        return 1;
      }
    }
    Robot::Jacobian jacobian;
    Robot::tool_jacobian(state.q, jacobian);
    const Eigen::Vector3d velocity = jacobian.topRows<3>() * command.velocity;
    const Eigen::Vector3d before = x;
    state.q += kDt * command.velocity;
    state.qd = command.velocity;
    Robot::tool_pose(state.q, rotation, x);
    if (before.x() < config.hit_point.x() && x.x() >= config.hit_point.x()) {
      const double speed = velocity.dot(config.direction);
      const double offset = (x - config.hit_point).norm();
      const double flux = hitflux::hitting_flux(command.impact_inertia, config.object_mass, speed);
      std::printf("hit after %.3f s: %.2f m/s along h, %.2f kg, flux %.4f m/s (desired %.2f), "
                  "%.2f mm from the hit point\n",
                  (step + 1) * kDt, speed, command.impact_inertia, flux, config.desired_flux,
                  1e3 * offset);
      const bool on_line = offset < config.ds_tube + 1e-3;
      const bool flux_met = std::fabs(flux - config.desired_flux) < 0.01 * config.desired_flux;
      if (!on_line) std::fprintf(stderr, "the tool missed the hit point\n");
      if (!flux_met) std::fprintf(stderr, "the flux is not within 1 %% of the desired one\n");
      return on_line && flux_met ? 0 : 1;
    }
  }
  std::fprintf(stderr, "the tool never reached the hit point (now at %.3f, %.3f, %.3f m)\n", x.x(),
               x.y(), x.z());
  return 1;
}

// hoop7's hitting controller as the RT box runs it: every 1 ms sample of the robot goes through
// the controller cycle (the controller, then the safety guard) and back as a position command
// (q_c = IPO + qd Ts), here against the robot-link emulator over the deterministic virtual link,
// with a kinematic plant (the arm is where it was commanded). Checks that the session reaches
// COMMANDING_ACTIVE, that the robot never aborts and the guard never latches, and that the tool
// passes the hit point along h at the desired flux. Exits non-zero otherwise.
#include <cmath>
#include <cstdio>

#include <hitflux/flux.hpp>
#include <hitflux/hitting_controller.hpp>
#include <hitflux/port/controller_cycle.hpp>
#include <hitflux/port/emulator.hpp>
#include <hitflux/port/virtual_link.hpp>
#include <hitflux/robots/hoop7.hpp>

#include "hoop7_hit_config.hpp"

namespace {

using Robot = hitflux::robots::hoop7::Robot;
constexpr int kN = Robot::kDof;
using JointVector = Robot::JointVector;
using hitflux::port::SessionState;

constexpr double kTs = 0.001;  // s, the robot's send period

#if defined(__aarch64__)
constexpr const char* kMachine = "aarch64";
#elif defined(__x86_64__)
constexpr const char* kMachine = "x86-64";
#else
constexpr const char* kMachine = "this machine";
#endif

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
  hitflux::port::ControllerCycle<Robot> cycle(
      controller,
      hitflux::port::guard_config_from(model, kTs, hitflux::port::ClientCommandMode::kPosition));

  hitflux::port::KinematicPlant<kN> plant;
  hitflux::port::RobotEmulator<kN> robot(plant);
  hitflux::port::EmulatorConfig<kN> robot_config;
  robot_config.command_mode = hitflux::port::ClientCommandMode::kPosition;
  robot_config.initial_position << -0.3, 0.2, 0.0, -2.2, 0.0, 2.2, 0.0;  // rad
  robot_config.position_min = model.lower_limits();
  robot_config.position_max = model.upper_limits();
  robot_config.acceleration_limit = model.acceleration_limits();  // rad/s^2, checked per command
  robot_config.jerk_limit = model.jerk_limits();                  // rad/s^3
  robot.configure(robot_config);
  hitflux::port::VirtualSession<kN> session(robot, cycle);

  int active_from = -1;
  int clamped_cycles = 0;  // cycles in which the guard cut the controller's command
  Eigen::Matrix3d rotation;
  Eigen::Vector3d x;
  Robot::tool_pose(robot.ipo_position(), rotation, x);
  for (int k = 0; k < 6000; ++k) {
    session.run(1);
    if (robot.abort_reason() != hitflux::port::AbortReason::kNone || cycle.guard().latched()) {
      std::fprintf(stderr, "cycle %d: the robot aborted (reason %d) or the guard latched (%d)\n", k,
                   static_cast<int>(robot.abort_reason()), cycle.guard().latched() ? 1 : 0);
      return 1;
    }
    if (robot.state() != SessionState::kCommandingActive) {
      if (active_from >= 0) {
        std::fprintf(stderr, "cycle %d: the session left COMMANDING_ACTIVE\n", k);
        return 1;
      }
      continue;
    }
    if (active_from < 0) active_from = k;
    const hitflux::port::GuardReport& guard = cycle.last_record().guard;
    clamped_cycles +=
        guard.position_clamped + guard.step_clamped + guard.motion_limited > 0 || guard.held ? 1 : 0;
    const Eigen::Vector3d before = x;
    Robot::tool_pose(robot.ipo_position(), rotation, x);
    if (before.x() < config.hit_point.x() && x.x() >= config.hit_point.x()) {
      const double speed = (x - before).dot(config.direction) / kTs;
      const double offset = (x - config.hit_point).norm();
      const double inertia = cycle.last_record().impact_inertia;
      const double flux = hitflux::hitting_flux(inertia, config.object_mass, speed);
      std::printf("hoop7 on the port layer (%s): commanding from cycle %d, hit at cycle %d: "
                  "%.2f m/s along h, %.2f kg, flux %.4f m/s (desired %.2f), %.2f mm from the hit "
                  "point; %d cycles clamped by the guard\n",
                  kMachine, active_from, k, speed, inertia, flux, config.desired_flux,
                  1e3 * offset, clamped_cycles);
      const bool on_line = offset < config.ds_tube + 2e-3;
      const bool flux_met = std::fabs(flux - config.desired_flux) < 0.02 * config.desired_flux;
      if (!on_line) std::fprintf(stderr, "the tool missed the hit point\n");
      if (!flux_met) std::fprintf(stderr, "the flux is not within 2 %% of the desired one\n");
      return on_line && flux_met ? 0 : 1;
    }
  }
  std::fprintf(stderr, "the tool never reached the hit point (session %d, tool at %.3f %.3f %.3f)\n",
               static_cast<int>(robot.state()), x.x(), x.y(), x.z());
  return 1;
}

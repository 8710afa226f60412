// Instruction count of one controller cycle (HittingController<iiwa7>::step) per state, under
// callgrind: each step runs alone in a counted region and is dumped on its own, so the dumps
// give one count per state (instruction_counts.sh prints min, median, max, max/min). Outside
// valgrind the client requests do nothing; with --print the program writes every state's
// command in hexadecimal floating point instead, to compare the outputs of two builds bitwise.
//   hitflux-cycle-spread MODE [STATES] [--print]
//   MODE: ik increasing specific qp baseline; STATES (default 1000, a multiple of 1000):
//   0.4 STATES random configurations within the joint limits, 0.1 STATES configurations within
//   0.3 rad of the manipulability configuration q_m of the hit (both after activate(), i.e.
//   cold), and 0.5 STATES states along closed-loop hitting runs (every 5th step of 2,500-step
//   runs, each step warm-started from the previous one, contact notified when the tool crosses
//   the plane through the hit point normal to h).
#include <valgrind/callgrind.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

#include "hitflux/hitting_controller.hpp"
#include "support/robots.hpp"

namespace {

using Robot = hitflux::test::Iiwa7;
constexpr int kLoopSteps = 2500;
constexpr int kLoopStride = 5;

struct Run {
  hitflux::HittingController<Robot>& controller;
  bool print = false;
  long index = 0;
  int failures = 0;

  void cycle(const hitflux::RobotState<Robot>& state, hitflux::JointCommand<Robot>& command) {
    CALLGRIND_TOGGLE_COLLECT;
    const hitflux::Status s = controller.step(state, 1e-3, command);
    CALLGRIND_TOGGLE_COLLECT;
    CALLGRIND_DUMP_STATS;
    failures += hitflux::failed(s);
    if (print) {
      std::printf("%ld %d %d", index, static_cast<int>(s), command.saturated_joints);
      for (int i = 0; i < Robot::kDof; ++i) std::printf(" %a", command.velocity(i));
      for (int i = 0; i < 3; ++i) std::printf(" %a", command.task_velocity(i));
      std::printf(" %a %a %a %a\n", command.directional_inertia, command.effective_mass,
                  command.impact_inertia, command.hitting_speed);
    }
    ++index;
  }
};

}  // namespace

int main(int argc, char** argv) {
  const char* modes[] = {"ik", "increasing", "specific", "qp", "baseline"};
  const hitflux::ControlMode values[] = {
      hitflux::ControlMode::kInverseKinematics, hitflux::ControlMode::kIncreasingInertia,
      hitflux::ControlMode::kSpecificInertia, hitflux::ControlMode::kInertiaQp,
      hitflux::ControlMode::kHighSpeedBaseline};
  int mode = -1;
  for (int m = 0; m < 5 && argc >= 2; ++m) {
    if (std::strcmp(argv[1], modes[m]) == 0) mode = m;
  }
  const long states = argc >= 3 ? std::atol(argv[2]) : 1000;
  const bool print = argc >= 4 && std::strcmp(argv[3], "--print") == 0;
  if (mode < 0 || states <= 0 || states % 1000 != 0 || argc > 4) {
    std::fprintf(stderr,
                 "usage: %s MODE [STATES] [--print]\n  MODE: ik increasing specific qp baseline; "
                 "STATES a multiple of 1000 (default 1000)\n",
                 argv[0]);
    return 2;
  }
  const auto config = hitflux::test::sample_controller_config(values[mode]);
  hitflux::Model<Robot> model;
  hitflux::HittingController<Robot> controller(model);
  hitflux::test::start_controller(controller, config);
  Run run{controller, print};
  hitflux::RobotState<Robot> state;
  hitflux::JointCommand<Robot> command;

  for (const auto& q : hitflux::test::configurations<Robot>(20261215, states * 4 / 10)) {
    state.q = q;
    static_cast<void>(hitflux::test::restart_controller(controller));
    run.cycle(state, command);
  }
  const auto lower = hitflux::test::sampling_lower<Robot>();
  const auto upper = hitflux::test::sampling_upper<Robot>();
  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> offset(-0.3, 0.3);
  for (long k = 0; k < states / 10; ++k) {
    for (int i = 0; i < Robot::kDof; ++i) {
      const auto j = static_cast<std::size_t>(i);
      state.q(i) = std::clamp(controller.manipulability_configuration()(i) + offset(rng), lower[j],
                              upper[j]);
    }
    static_cast<void>(hitflux::test::restart_controller(controller));
    run.cycle(state, command);
  }
  // Closed-loop runs (q += qd dt), the first from the test suite's start configuration, the
  // others from it moved by up to 0.3 rad per joint.
  const long runs = states / 2 / (kLoopSteps / kLoopStride);
  for (long r = 0; r < runs; ++r) {
    hitflux::RobotState<Robot> s;
    s.q << 0.6, 0.3, 0.0, -1.8, 0.0, 1.0, 0.0;
    if (r > 0) {
      for (int i = 0; i < Robot::kDof; ++i) s.q(i) += offset(rng);
    }
    static_cast<void>(hitflux::test::restart_controller(controller));
    bool contact = false;
    for (int t = 0; t < kLoopSteps; ++t) {
      if (t % kLoopStride == 0) {
        run.cycle(s, command);
      } else {
        run.failures += hitflux::failed(controller.step(s, 1e-3, command));
      }
      Eigen::Matrix3d R;
      Eigen::Vector3d before, after;
      Robot::tool_pose(s.q, R, before);
      s.q += 1e-3 * command.velocity;
      Robot::tool_pose(s.q, R, after);
      if (!contact && (before - config.hit_point).dot(config.direction) < 0.0 &&
          (after - config.hit_point).dot(config.direction) >= 0.0) {
        contact = true;
        controller.notify_contact(after);
      }
    }
  }
  std::fprintf(print ? stderr : stdout, "%s: %ld states counted, %d steps failed\n", modes[mode],
               run.index, run.failures);
  return 0;
}

// One controller step (HittingController<Robot>::step) per state, for any generated robot, in
// two ways:
//   ROBOT-timing-step MODE STATES     each step in its own counted region and callgrind dump
//                                     (run under valgrind --tool=callgrind --collect-atstart=no
//                                     --combine-dumps=yes; outside valgrind the requests do
//                                     nothing)
//   ROBOT-timing-step --wall STATES   every mode, each step timed with steady_clock: p50 and p99
// MODE: ik increasing specific qp baseline; STATES a multiple of 10. The states
// (timing_states.hpp): 0.4 STATES random configurations within the joint limits, 0.1 STATES near
// the hit's manipulability configuration q_m, 0.5 STATES along closed-loop runs. The hit: x* at
// the tool point of hit_configuration() (below), h = +x, q_m seeded there, Lambda* =
// diag(4, 3, 2) kg for the QP mode; the runs start below that configuration.
#include <valgrind/callgrind.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "hitflux/hitting_controller.hpp"
#include "timing_states.hpp"
#include HITFLUX_TIMING_ROBOT_HEADER

namespace {

using Robot = HITFLUX_TIMING_ROBOT;
using hitflux::timing::StateSet;
using JointVector = typename Robot::JointVector;
constexpr int N = Robot::kDof;
constexpr const char* kModes[] = {"ik", "increasing", "specific", "qp", "baseline"};
constexpr hitflux::ControlMode kModeValues[] = {
    hitflux::ControlMode::kInverseKinematics, hitflux::ControlMode::kIncreasingInertia,
    hitflux::ControlMode::kSpecificInertia, hitflux::ControlMode::kInertiaQp,
    hitflux::ControlMode::kHighSpeedBaseline};

/// The hit's configuration: the first of a fixed sequence of random configurations within the
/// limits whose tool point lies between 0.4 and 0.8 of the arm's reach (the joint offsets' and
/// the tool offset's lengths) from the first joint, so that x* is reachable and away from the
/// boundary of the workspace.
JointVector hit_configuration() {
  const auto& chain = Robot::chain();
  const auto vec = [](const std::array<double, 3>& a) { return Eigen::Vector3d(a[0], a[1], a[2]); };
  double reach = vec(chain.tool.translation).norm();
  for (const auto& j : chain.joints) reach += vec(j.origin.translation).norm();
  const Eigen::Vector3d shoulder = vec(chain.joints[0].origin.translation);
  std::mt19937_64 rng(20261214);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < 100000; ++k) {
    JointVector q;
    for (int i = 0; i < N; ++i) {
      const double lo = hitflux::timing::sampling_lower<Robot>(i);
      q(i) = lo + (hitflux::timing::sampling_upper<Robot>(i) - lo) * unit(rng);
    }
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    Robot::tool_pose(q, R, p);
    const double d = (p - shoulder).norm();
    if (d > 0.4 * reach && d < 0.8 * reach) return q;
  }
  throw std::runtime_error("no configuration puts the tool between 0.4 and 0.8 of the reach");
}

const JointVector& hit_q() {
  static const JointVector q = hit_configuration();
  return q;
}

hitflux::HittingControllerConfig<Robot> hit_config(hitflux::ControlMode mode) {
  hitflux::HittingControllerConfig<Robot> config;
  config.mode = mode;
  config.q_m_seed = hit_q();
  Eigen::Matrix3d R;
  Robot::tool_pose(config.q_m_seed, R, config.hit_point);
  config.desired_inertia_matrix = Eigen::Matrix3d(Eigen::Vector3d(4.0, 3.0, 2.0).asDiagonal());
  return config;
}

/// configure, or a std::runtime_error with the refusal's message.
void configure(hitflux::HittingController<Robot>& controller,
               const hitflux::HittingControllerConfig<Robot>& config) {
  const hitflux::ConfigureResult r = controller.configure(config);
  if (!r.succeeded()) throw std::runtime_error(r.message());
}

/// 0.4 STATES random, 0.1 STATES near q_m, 0.5 STATES closed loop.
hitflux::timing::StateCounts counts_for(long states) {
  return {states * 4 / 10, states / 10, states - states * 4 / 10 - states / 10};
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size()))) - 1;
  return v[std::min(k, v.size() - 1)];
}

}  // namespace

int main(int argc, char** argv) {
  const bool wall = argc == 3 && std::strcmp(argv[1], "--wall") == 0;
  int mode = -1;
  for (int m = 0; m < 5 && argc == 3 && !wall; ++m) {
    if (std::strcmp(argv[1], kModes[m]) == 0) mode = m;
  }
  const long states = argc == 3 ? std::atol(argv[2]) : 0;
  if ((!wall && mode < 0) || states <= 0 || states % 10 != 0) {
    std::fprintf(stderr,
                 "usage: %s MODE STATES | --wall STATES\n  MODE: ik increasing specific qp "
                 "baseline; STATES a multiple of 10\n",
                 argv[0]);
    return 2;
  }
  try {
    const hitflux::Model<Robot> model;
    if (!wall) {
      const auto config = hit_config(kModeValues[mode]);
      hitflux::HittingController<Robot> controller(model);
      configure(controller, config);
      long counted = 0;
      const int failures = hitflux::timing::visit_states(
          controller, config, hit_q(), counts_for(states),
          [&](const hitflux::RobotState<Robot>& s, hitflux::JointCommand<Robot>& c, StateSet set) {
            if (set == StateSet::kUncounted) return controller.step(s, 1e-3, c);
            CALLGRIND_TOGGLE_COLLECT;
            const hitflux::Status status = controller.step(s, 1e-3, c);
            CALLGRIND_TOGGLE_COLLECT;
            CALLGRIND_DUMP_STATS;
            ++counted;
            return status;
          });
      std::printf("%s: %s, %ld states counted, %d steps failed\n", kModes[mode],
                  std::string(Robot::kName).c_str(), counted, failures);
      return 0;
    }
    std::printf("%-11s %10s %10s  (%s: wall time per controller step over %ld states, us)\n",
                "mode", "p50", "p99", std::string(Robot::kName).c_str(), states);
    for (int m = 0; m < 5; ++m) {
      const auto config = hit_config(kModeValues[m]);
      hitflux::HittingController<Robot> controller(model);
      configure(controller, config);
      std::vector<double> times;
      times.reserve(static_cast<std::size_t>(states));
      hitflux::timing::visit_states(
          controller, config, hit_q(), counts_for(states),
          [&](const hitflux::RobotState<Robot>& s, hitflux::JointCommand<Robot>& c, StateSet set) {
            const auto start = std::chrono::steady_clock::now();
            const hitflux::Status status = controller.step(s, 1e-3, c);
            const auto end = std::chrono::steady_clock::now();
            if (set != StateSet::kUncounted)
              times.push_back(std::chrono::duration<double, std::micro>(end - start).count());
            return status;
          });
      std::printf("%-11s %10.2f %10.2f\n", kModes[m], percentile(times, 0.5),
                  percentile(times, 0.99));
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 1;
  }
}

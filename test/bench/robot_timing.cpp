// One controller step (HittingController<Robot>::step) per state, for any generated robot, in
// two ways:
//   ROBOT-timing-step MODE STATES     each step in its own counted region and callgrind dump
//                                     (run under valgrind --tool=callgrind --collect-atstart=no
//                                     --combine-dumps=yes; outside valgrind the requests do
//                                     nothing)
//   ROBOT-timing-step --wall STATES   every mode, each step timed with steady_clock: p50 and p99
// MODE: ik increasing specific qp baseline; STATES a multiple of 10. The states: 0.4 STATES
// random configurations within the joint limits and 0.1 STATES within 0.3 rad (0.3 of the range
// for prismatic joints) of the hit's manipulability configuration q_m, both after activate()
// (cold); 0.5 STATES along closed-loop runs (q += qd dt, each step warm-started from the
// previous one, contact notified when the tool crosses the plane through the hit point normal
// to h). The hit: x* at the tool point of hit_configuration() (below), h = +x, q_m seeded
// there, Lambda* = diag(4, 3, 2) kg for the QP mode; the runs start 0.3 rad (or 0.3 of the
// range; up to 1.2 times that for later runs) below that configuration on every joint.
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
#include HITFLUX_TIMING_ROBOT_HEADER

namespace {

using Robot = HITFLUX_TIMING_ROBOT;
using JointVector = typename Robot::JointVector;
constexpr int N = Robot::kDof;
constexpr int kRunSteps = 2500;
constexpr const char* kModes[] = {"ik", "increasing", "specific", "qp", "baseline"};
constexpr hitflux::ControlMode kModeValues[] = {
    hitflux::ControlMode::kInverseKinematics, hitflux::ControlMode::kIncreasingInertia,
    hitflux::ControlMode::kSpecificInertia, hitflux::ControlMode::kInertiaQp,
    hitflux::ControlMode::kHighSpeedBaseline};

/// Sampling range of joint i: its limits, [-pi, pi] where a limit is infinite.
double lower(int i) {
  const double l = Robot::chain().joints[static_cast<std::size_t>(i)].lower;
  return std::isfinite(l) ? l : -std::numbers::pi;
}
double upper(int i) {
  const double u = Robot::chain().joints[static_cast<std::size_t>(i)].upper;
  return std::isfinite(u) ? u : std::numbers::pi;
}
/// 0.3 rad for a revolute joint, 0.3 of the range for a prismatic one.
double offset_scale(int i) {
  return Robot::chain().joints[static_cast<std::size_t>(i)].type == hitflux::JointType::kRevolute
             ? 0.3
             : 0.3 * (upper(i) - lower(i));
}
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
    for (int i = 0; i < N; ++i) q(i) = lower(i) + (upper(i) - lower(i)) * unit(rng);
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

/// A new run: deactivate (refused when inactive: nothing to stop), then activate.
void restart(hitflux::HittingController<Robot>& controller) {
  static_cast<void>(controller.deactivate());
  if (hitflux::failed(controller.activate())) throw std::runtime_error("activate refused");
}

/// configure, or a std::runtime_error with the refusal's message.
void configure(hitflux::HittingController<Robot>& controller,
               const hitflux::HittingControllerConfig<Robot>& config) {
  const hitflux::ConfigureResult r = controller.configure(config);
  if (!r.succeeded()) throw std::runtime_error(r.message());
}

/// Calls step(state, counted) for each of `states` states (counted: a state of the table).
template <class Step>
int visit_states(hitflux::HittingController<Robot>& controller,
                 const hitflux::HittingControllerConfig<Robot>& config, long states, Step step) {
  int failures = 0;
  hitflux::RobotState<Robot> state;
  hitflux::JointCommand<Robot> command;
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (long k = 0; k < states * 4 / 10; ++k) {
    for (int i = 0; i < N; ++i) state.q(i) = lower(i) + (upper(i) - lower(i)) * unit(rng);
    restart(controller);
    failures += hitflux::failed(step(state, command, true));
  }
  for (long k = 0; k < states / 10; ++k) {
    for (int i = 0; i < N; ++i) {
      state.q(i) = std::clamp(
          controller.manipulability_configuration()(i) + offset_scale(i) * (2.0 * unit(rng) - 1.0),
          lower(i), upper(i));
    }
    restart(controller);
    failures += hitflux::failed(step(state, command, true));
  }
  // Closed-loop runs of kRunSteps steps, one per 1,000 states, their counted steps evenly spaced.
  const long runs = std::max(1L, states / 1000);
  const long counted_per_run = states / 2 / runs;
  const long stride = std::max(1L, kRunSteps / std::max(1L, counted_per_run));
  for (long r = 0; r < runs; ++r) {
    hitflux::RobotState<Robot> s;
    for (int i = 0; i < N; ++i) {
      s.q(i) =
          std::clamp(hit_q()(i) - offset_scale(i) * (1.0 + 0.2 * r / runs), lower(i), upper(i));
    }
    restart(controller);
    bool contact = false;
    long counted = 0;
    for (int t = 0; t < kRunSteps; ++t) {
      const bool count = t % stride == 0 && counted < counted_per_run;
      counted += count;
      failures += hitflux::failed(step(s, command, count));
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
  return failures;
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
      const int failures = visit_states(
          controller, config, states,
          [&](const hitflux::RobotState<Robot>& s, hitflux::JointCommand<Robot>& c, bool count) {
            if (!count) return controller.step(s, 1e-3, c);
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
      visit_states(
          controller, config, states,
          [&](const hitflux::RobotState<Robot>& s, hitflux::JointCommand<Robot>& c, bool count) {
            const auto start = std::chrono::steady_clock::now();
            const hitflux::Status status = controller.step(s, 1e-3, c);
            const auto end = std::chrono::steady_clock::now();
            if (count)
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

// The state sets on which the timing tools count one controller step
// (HittingController<Robot>::step), for any generated robot: robot_timing.cpp (installed with
// this header, any robot) and cycle_spread.cpp (iiwa7, with the fuzz corpus as a further set).
//  - random: configurations drawn uniformly within the joint limits ([-pi, pi] where a limit is
//    infinite), each stepped after activate() (cold);
//  - near q_m: within 0.3 rad (0.3 of the range for a prismatic joint) of the manipulability
//    configuration q_m of the hit, clamped to the limits, cold;
//  - closed loop: along hitting runs of 2,500 steps (q += qd dt, each step warm-started from the
//    previous one, contact notified when the tool crosses the plane through the hit point normal
//    to h), the counted steps evenly spaced, at most 500 per run; run r of R starts
//    0.3 (1 + 0.2 r / R) rad (or of the range) below a given configuration on every joint.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <stdexcept>

#include "hitflux/hitting_controller.hpp"

namespace hitflux::timing {

/// Which set a counted step belongs to (kUncounted: a closed-loop step between counted ones).
enum class StateSet : std::uint8_t { kUncounted, kRandom, kNearQm, kClosedLoop, kFuzzCorpus };

constexpr const char* set_name(StateSet set) noexcept {
  switch (set) {
    case StateSet::kRandom:
      return "random";
    case StateSet::kNearQm:
      return "near-q_m";
    case StateSet::kClosedLoop:
      return "closed-loop";
    case StateSet::kFuzzCorpus:
      return "fuzz-corpus";
    default:
      return "uncounted";
  }
}

/// How many steps each set counts.
struct StateCounts {
  long random = 400;
  long near_q_m = 100;
  long closed_loop = 500;
};

/// Sampling range of joint i: its limits, [-pi, pi] where a limit is infinite.
template <class Robot>
double sampling_lower(int i) {
  const double l = Robot::chain().joints[static_cast<std::size_t>(i)].lower;
  return std::isfinite(l) ? l : -std::numbers::pi;
}
template <class Robot>
double sampling_upper(int i) {
  const double u = Robot::chain().joints[static_cast<std::size_t>(i)].upper;
  return std::isfinite(u) ? u : std::numbers::pi;
}
/// 0.3 rad for a revolute joint, 0.3 of the range for a prismatic one.
template <class Robot>
double offset_scale(int i) {
  return Robot::chain().joints[static_cast<std::size_t>(i)].type == hitflux::JointType::kRevolute
             ? 0.3
             : 0.3 * (sampling_upper<Robot>(i) - sampling_lower<Robot>(i));
}

/// A new run: deactivate (refused when inactive: nothing to stop), then activate.
template <class Robot>
void restart(hitflux::HittingController<Robot>& controller) {
  static_cast<void>(controller.deactivate());
  if (hitflux::failed(controller.activate())) throw std::runtime_error("activate refused");
}

/// Calls step(state, command, set) for the states of the three sets, in the order random,
/// near q_m, closed loop; `run_start` is the configuration the closed-loop runs start below.
/// The number of failed steps.
template <class Robot, class Step>
int visit_states(hitflux::HittingController<Robot>& controller,
                 const hitflux::HittingControllerConfig<Robot>& config,
                 const typename Robot::JointVector& run_start, const StateCounts& counts,
                 Step step) {
  constexpr int N = Robot::kDof;
  constexpr long kRunSteps = 2500;
  constexpr long kCountedPerRun = 500;
  int failures = 0;
  hitflux::RobotState<Robot> state;
  hitflux::JointCommand<Robot> command;
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto lower = [](int i) { return sampling_lower<Robot>(i); };
  const auto upper = [](int i) { return sampling_upper<Robot>(i); };
  for (long k = 0; k < counts.random; ++k) {
    for (int i = 0; i < N; ++i) state.q(i) = lower(i) + (upper(i) - lower(i)) * unit(rng);
    restart(controller);
    failures += hitflux::failed(step(state, command, StateSet::kRandom));
  }
  for (long k = 0; k < counts.near_q_m; ++k) {
    for (int i = 0; i < N; ++i) {
      state.q(i) = std::clamp(controller.manipulability_configuration()(i) +
                                  offset_scale<Robot>(i) * (2.0 * unit(rng) - 1.0),
                              lower(i), upper(i));
    }
    restart(controller);
    failures += hitflux::failed(step(state, command, StateSet::kNearQm));
  }
  const long runs = (counts.closed_loop + kCountedPerRun - 1) / kCountedPerRun;
  for (long r = 0; r < runs; ++r) {
    const long counted_per_run =
        std::min(kCountedPerRun, counts.closed_loop - r * kCountedPerRun);
    const long stride = std::max(1L, kRunSteps / counted_per_run);
    hitflux::RobotState<Robot> s;
    for (int i = 0; i < N; ++i) {
      s.q(i) = std::clamp(run_start(i) - offset_scale<Robot>(i) * (1.0 + 0.2 * r / runs), lower(i),
                          upper(i));
    }
    restart(controller);
    bool contact = false;
    long counted = 0;
    for (long t = 0; t < kRunSteps; ++t) {
      const bool count = t % stride == 0 && counted < counted_per_run;
      counted += count;
      failures += hitflux::failed(
          step(s, command, count ? StateSet::kClosedLoop : StateSet::kUncounted));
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

}  // namespace hitflux::timing

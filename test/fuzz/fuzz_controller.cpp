// Fuzz target: the hitting controller's configure and per-cycle update, alone
// and behind the port's safety guard (ControllerCycle), on two generated robots
// (iiwa7; testarm6 with a prismatic and a continuous joint).
//
// Input: a robot selector, a configuration (every field, hostile values
// included; limit_motion from bit 7 of the input's last byte), then up to 255 controller steps and up to 255 robot-link cycles,
// mostly closed loop, with states, periods and samples drawn from the bytes now
// and then (NaN, Inf, huge values, random dt, stale or reordered sequence
// numbers, session changes, contacts).
// Properties:
//  - configure either succeeds or returns a refusal naming the field (in its
//    message too); a configuration with a non-finite field is refused, and after a
//    refused configure the controller steps exactly as before;
//  - step never allocates, its command is always finite, zero on a failed
//    status, within each joint's velocity limit, and q + qd dt stays inside the
//    position limits for every joint whose q is inside them;
//  - through the guard, every reply is finite, allocation-free, its torques are
//    within the effort limits and its positions within the position limits.
// The number of controller updates run is printed at exit (README figures).
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>

#include "controller_input.hpp"
#include "fuzz_support.hpp"
#include "hitflux/hitting_controller.hpp"
#include "hitflux/port/controller_cycle.hpp"
#include "hitflux/robots/iiwa7.hpp"
#include "support/allocation_counter.hpp"
#include "hitflux/robots/testarm6.hpp"

namespace {

using hitflux::fuzz::FuzzInput;
using hitflux::fuzz::model;
using hitflux::fuzz::sampling_lower;
using hitflux::fuzz::sampling_upper;

struct UpdateCounter {
  long controller_steps = 0;
  long link_cycles = 0;
  ~UpdateCounter() {
    std::printf(
        "hitflux fuzz_controller: %ld controller updates (%ld direct, %ld through the "
        "robot-link guard)\n",
        controller_steps, controller_steps - link_cycles, link_cycles);
  }
};
UpdateCounter g_updates;

template <class Robot>
void check_step(const hitflux::RobotState<Robot>& state, double dt, hitflux::Status status,
                const hitflux::JointCommand<Robot>& command) {
  const auto& m = model<Robot>();
  const auto& v = command.velocity;
  HITFLUX_FUZZ_CHECK(v.allFinite(), "non-finite velocity command (status '%s')",
                     hitflux::message(status).data());
  if (hitflux::failed(status)) {
    HITFLUX_FUZZ_CHECK(v.isZero(0.0), "failed status '%s' with a non-zero command",
                       hitflux::message(status).data());
    return;
  }
  for (int i = 0; i < Robot::kDof; ++i) {
    HITFLUX_FUZZ_CHECK(std::fabs(v(i)) <= m.velocity_limits()(i),
                       "joint %d: |qd| = %.17g above its limit %.17g", i + 1, std::fabs(v(i)),
                       m.velocity_limits()(i));
    const double q = state.q(i), lo = m.lower_limits()(i), hi = m.upper_limits()(i);
    if (q >= lo && q <= hi) {
      const double next = q + v(i) * dt;
      const double slack = 1e-12 * (1.0 + std::fabs(q));
      HITFLUX_FUZZ_CHECK(next >= lo - slack && next <= hi + slack,
                         "joint %d: q + qd dt = %.17g leaves [%.17g, %.17g] (q %.17g, dt %g)",
                         i + 1, next, lo, hi, q, dt);
    }
  }
}

template <class Robot>
hitflux::port::RobotSample<Robot::kDof> fuzzed_sample(
    FuzzInput& in, const hitflux::port::RobotSample<Robot::kDof>& last,
    hitflux::port::ClientCommandMode mode) {
  using namespace hitflux::port;
  constexpr int N = Robot::kDof;
  RobotSample<N> s = last;
  const int what = in.below(16);
  s.session = what == 0 ? static_cast<SessionState>(in.below(5))
                        : (last.session == SessionState::kCommandingWait && what < 4
                               ? SessionState::kCommandingActive
                               : last.session);
  s.quality = static_cast<ConnectionQuality>(in.below(4));
  s.command_mode = in.below(16) == 0 ? static_cast<ClientCommandMode>(in.below(5)) : mode;
  s.receive_multiplier = static_cast<std::uint8_t>(1 + in.below(in.below(8) == 0 ? 255 : 3));
  s.sequence = in.below(8) == 0 ? in.u32() : last.sequence + 1;
  s.robot_time_ns =
      in.below(8) == 0 ? static_cast<std::int64_t>(in.u64()) : last.robot_time_ns + 1000000;
  s.sample_time = in.below(16) == 0 ? in.hostile(0.0, 0.01) : last.sample_time;
  const bool wild_position = in.below(32) == 0, wild_ipo = in.below(32) == 0;
  for (int i = 0; i < N; ++i) {
    const double step = model<Robot>().velocity_limits()(i) * 0.001;
    s.measured_position(i) =
        wild_position ? in.hostile(sampling_lower<Robot>(i) - 0.2, sampling_upper<Robot>(i) + 0.2)
                      : last.measured_position(i) + in.in_range(-step, step);
    s.ipo_position(i) = wild_ipo ? in.hostile(-3.0, 3.0) : s.measured_position(i);
    s.measured_torque(i) = in.hostile(-100.0, 100.0);
    s.external_torque(i) = in.below(4) == 0 ? in.hostile(-20.0, 20.0) : 0.0;
  }
  s.ipo_valid = in.below(4) != 0;
  return s;
}

template <class Robot>
void run(FuzzInput& in) {
  constexpr int N = Robot::kDof;
  const auto& m = model<Robot>();
  hitflux::HittingController<Robot> controller(m);
  const typename Robot::JointVector middle = hitflux::fuzz::run_controller_steps(
      in, controller,
      [&](const hitflux::RobotState<Robot>& state, double dt,
          hitflux::JointCommand<Robot>& command) {
        const long allocations = hitflux::test::allocation_count();
        const hitflux::Status status = controller.step(state, dt, command);
        HITFLUX_FUZZ_CHECK(hitflux::test::allocation_count() == allocations, "step allocated");
        ++g_updates.controller_steps;
        check_step(state, dt, status, command);
        return status;
      });

  // The same controller behind the guard, on a robot link.
  using namespace hitflux::port;
  const ClientCommandMode mode =
      in.flag() ? ClientCommandMode::kTorque : ClientCommandMode::kPosition;
  GuardConfig<N> guard =
      guard_config_from(m, in.below(8) == 0 ? in.hostile(0.0, 0.01) : 1e-3, mode);
  guard.stale_limit = in.below(6);
  ControllerCycleConfig cycle_config;
  cycle_config.velocity_gain = in.below(8) == 0 ? in.hostile(1.0, 100.0) : 40.0;
  cycle_config.contact_torque = in.hostile(-1.0, 20.0);
  std::optional<ControllerCycle<Robot>> cycle;
  try {
    cycle.emplace(controller, guard, cycle_config);
  } catch (const std::invalid_argument& refused) {
    HITFLUX_FUZZ_CHECK(std::strlen(refused.what()) > 0, "guard refused without a message");
    return;
  }
  RobotSample<N> sample;
  sample.session = SessionState::kCommandingWait;
  sample.command_mode = mode;
  sample.measured_position = middle;
  sample.ipo_position = middle;
  sample.ipo_valid = true;
  // Up to 255 cycles: mostly a robot that follows the position sent (and advances its sequence
  // and clock), now and then a sample from the bytes.
  const int cycles = in.below(256);
  RobotCommand<N> last_reply;
  bool have_reply = false;
  for (int k = 0; k < cycles; ++k) {
    if (!have_reply || in.below(8) == 0) {
      sample = fuzzed_sample<Robot>(in, sample, mode);
    } else {
      if (sample.session == SessionState::kCommandingWait && in.below(4) == 0)
        sample.session = SessionState::kCommandingActive;
      sample.measured_position = last_reply.position;
      sample.ipo_position = last_reply.position;
      sample.ipo_valid = true;
      sample.external_torque.setZero();
      ++sample.sequence;
      sample.robot_time_ns += 1000000;
    }
    if (in.below(64) == 0) cycle->reset();
    RobotCommand<N> reply;
    const long allocations = hitflux::test::allocation_count();
    const CycleStatus status = cycle->on_cycle(sample, reply);
    HITFLUX_FUZZ_CHECK(hitflux::test::allocation_count() == allocations, "on_cycle allocated");
    if (cycle->last_record().controller_ran) {
      ++g_updates.controller_steps;
      ++g_updates.link_cycles;
    }
    last_reply = reply;
    have_reply = true;
    HITFLUX_FUZZ_CHECK(reply.position.allFinite() && reply.torque.allFinite(),
                       "non-finite reply (cycle status %d)", static_cast<int>(status));
    for (int i = 0; i < N; ++i) {
      HITFLUX_FUZZ_CHECK(std::fabs(reply.torque(i)) <= m.effort_limits()(i),
                         "joint %d: torque %.17g beyond its limit %g", i + 1, reply.torque(i),
                         m.effort_limits()(i));
      HITFLUX_FUZZ_CHECK(
          reply.position(i) >= m.lower_limits()(i) && reply.position(i) <= m.upper_limits()(i),
          "joint %d: position command %.17g outside [%g, %g] (cycle status %d, "
          "measured %.17g)",
          i + 1, reply.position(i), m.lower_limits()(i), m.upper_limits()(i),
          static_cast<int>(status), sample.measured_position(i));
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzInput in(data, size);
  if (in.flag()) {
    run<hitflux::robots::testarm6::Robot>(in);
  } else {
    run<hitflux::robots::iiwa7::Robot>(in);
  }
  return 0;
}

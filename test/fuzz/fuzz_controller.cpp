// Fuzz target: the hitting controller's configure and per-cycle update, alone
// and behind the port's safety guard (ControllerCycle), on two generated robots
// (iiwa7; testarm6 with a prismatic and a continuous joint).
//
// Input: a robot selector, a configuration (every field, hostile values
// included), then up to 255 controller steps and up to 255 robot-link cycles,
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
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>

#include "fuzz_support.hpp"
#include "hitflux/hitting_controller.hpp"
#include "hitflux/port/controller_cycle.hpp"
#include "hitflux/robots/iiwa7.hpp"
#include "support/allocation_counter.hpp"
#include "hitflux/robots/testarm6.hpp"

namespace {

using hitflux::fuzz::FuzzInput;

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
const hitflux::Model<Robot>& model() {
  static const hitflux::Model<Robot> m;
  return m;
}

template <class Robot>
double sampling_lower(int i) {
  const double l = model<Robot>().lower_limits()(i);
  return std::isfinite(l) ? l : -4.0;
}
template <class Robot>
double sampling_upper(int i) {
  const double u = model<Robot>().upper_limits()(i);
  return std::isfinite(u) ? u : 4.0;
}

template <class Robot>
typename Robot::JointVector posture(FuzzInput& in, bool hostile) {
  typename Robot::JointVector q;
  for (int i = 0; i < Robot::kDof; ++i) {
    const double lo = sampling_lower<Robot>(i), hi = sampling_upper<Robot>(i);
    q(i) = hostile ? in.hostile(lo - 0.2, hi + 0.2) : in.in_range(lo, hi);
  }
  return q;
}

template <class Robot>
hitflux::HittingControllerConfig<Robot> fuzzed_config(FuzzInput& in) {
  hitflux::HittingControllerConfig<Robot> c;
  c.mode = static_cast<hitflux::ControlMode>(in.below(5));
  c.motion = static_cast<hitflux::TaskMotion>(in.below(2));
  c.impact_inertia = static_cast<hitflux::ImpactInertia>(in.below(2));
  c.ds_form = static_cast<hitflux::HittingDsForm>(in.below(3));
  const bool search_q_m = in.below(32) == 0;  // the eq. 14 search costs ~100 steps
  const typename Robot::JointVector q = posture<Robot>(in, in.below(8) == 0);
  if (search_q_m) {
    c.q_m_seed = q;
  } else {
    c.null_space_posture = q;
  }
  Eigen::Matrix3d rotation;
  Eigen::Vector3d tool;
  Robot::tool_pose(q.allFinite() ? q : Robot::JointVector::Zero().eval(), rotation, tool);
  for (int k = 0; k < 3; ++k) c.hit_point(k) = tool(k) + in.hostile(-0.05, 0.05);
  for (int k = 0; k < 3; ++k) c.direction(k) = in.hostile(-1.0, 1.0);
  c.object_mass = in.hostile(0.05, 5.0);
  c.desired_flux = in.hostile(0.05, 2.0);
  c.baseline_speed = in.hostile(0.05, 2.0);
  c.desired_inertia = in.hostile(0.5, 20.0);
  if (c.mode == hitflux::ControlMode::kInertiaQp || in.below(4) == 0) {
    Eigen::Matrix3d A;
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) A(r, k) = in.hostile(-3.0, 3.0);
    c.desired_inertia_matrix =
        in.below(4) == 0 ? A
                         : Eigen::Matrix3d(A * A.transpose() + 0.1 * Eigen::Matrix3d::Identity());
  }
  c.ds_rate = in.hostile(0.5, 20.0);
  c.sigma = in.hostile(0.001, 0.5);
  c.ds_tube = in.hostile(0.0, 0.02);
  c.beta1 = in.hostile(0.0, 5.0);
  c.beta2 = in.hostile(0.0, 5.0);
  c.qp_weights.stein = in.hostile(0.0, 0.1);
  c.qp_weights.velocity = in.hostile(1e-5, 1e-2);
  c.qp_weights.task_priority = in.flag();
  c.singular_threshold = in.hostile(0.0, 0.1);
  c.max_damping = in.hostile(0.0, 0.2);
  c.post_impact_distance = in.hostile(0.0, 0.2);
  return c;
}

template <class Robot>
hitflux::RobotState<Robot> fuzzed_state(FuzzInput& in) {
  hitflux::RobotState<Robot> s;
  s.q = posture<Robot>(in, true);
  for (int i = 0; i < Robot::kDof; ++i) {
    const double v = model<Robot>().velocity_limits()(i);
    s.qd(i) = in.hostile(-2.0 * v, 2.0 * v);
  }
  return s;
}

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

  // A known-good configuration first, to show that a refused one changes nothing.
  hitflux::HittingControllerConfig<Robot> good;
  typename Robot::JointVector middle;
  for (int i = 0; i < N; ++i)
    middle(i) = 0.5 * (sampling_lower<Robot>(i) + sampling_upper<Robot>(i)) + 0.1;
  good.null_space_posture = middle;
  Eigen::Matrix3d rotation;
  Robot::tool_pose(middle, rotation, good.hit_point);
  HITFLUX_FUZZ_CHECK(controller.configure(good).succeeded(), "the good configuration refused");
  HITFLUX_FUZZ_CHECK(controller.activate() == hitflux::Status::kOk, "activate refused");
  hitflux::RobotState<Robot> probe;
  probe.q = middle;
  hitflux::JointCommand<Robot> before, after;
  const hitflux::Status status_before = controller.step(probe, 1e-3, before);
  HITFLUX_FUZZ_CHECK(controller.deactivate() == hitflux::Status::kOk, "deactivate refused");

  const hitflux::HittingControllerConfig<Robot> config = fuzzed_config<Robot>(in);
  const double scalars[] = {config.object_mass,
                            config.desired_flux,
                            config.baseline_speed,
                            config.desired_inertia,
                            config.ds_rate,
                            config.sigma,
                            config.ds_tube,
                            config.beta1,
                            config.beta2,
                            config.qp_weights.stein,
                            config.qp_weights.velocity,
                            config.singular_threshold,
                            config.max_damping,
                            config.post_impact_distance};
  bool non_finite = !config.hit_point.allFinite() || !config.direction.allFinite() ||
                    (config.null_space_posture && !config.null_space_posture->allFinite()) ||
                    (!config.null_space_posture && !config.q_m_seed.allFinite()) ||
                    (config.mode == hitflux::ControlMode::kInertiaQp &&
                     !config.desired_inertia_matrix->allFinite());
  for (const double v : scalars) non_finite = non_finite || !std::isfinite(v);
  const hitflux::ConfigureResult refused = controller.configure(config);
  if (refused.succeeded()) {
    HITFLUX_FUZZ_CHECK(!non_finite, "configure accepted a configuration with a NaN or Inf");
    HITFLUX_FUZZ_CHECK(controller.activate() == hitflux::Status::kOk, "activate refused");
  } else {
    const std::string text = refused.message();
    HITFLUX_FUZZ_CHECK(text.rfind("HittingController::configure: ", 0) == 0 &&
                           *refused.field != '\0' && text.find(refused.field) != std::string::npos,
                       "configure refused without naming itself and the field: %s", text.c_str());
    HITFLUX_FUZZ_CHECK(controller.activate() == hitflux::Status::kOk, "activate refused");
    const hitflux::Status status_after = controller.step(probe, 1e-3, after);
    HITFLUX_FUZZ_CHECK(status_after == status_before && after.velocity == before.velocity,
                       "a refused configure (%s) changed the controller", text.c_str());
  }

  // Up to 255 steps: mostly closed loop (the state integrates the last command), now and then
  // a fresh state from the bytes (hostile values included), a contact, a reset.
  const int steps = in.below(256);
  hitflux::RobotState<Robot> state = fuzzed_state<Robot>(in);
  hitflux::JointCommand<Robot> command;
  for (int k = 0; k < steps; ++k) {
    const std::uint8_t event = in.byte();
    const double dt = event % 16 == 1 ? in.hostile(0.0, 0.1) : 1e-3;
    if (event % 16 == 0) {
      state = fuzzed_state<Robot>(in);
    } else {
      state.q += command.velocity * 1e-3;
      state.qd = command.velocity;
    }
    switch (event / 16) {
      case 0: {
        Eigen::Vector3d contact;
        for (int j = 0; j < 3; ++j) contact(j) = in.hostile(-1.0, 1.0);
        controller.notify_contact(contact);
        break;
      }
      case 1: {
        const bool was_active = controller.active();
        const hitflux::Status s = controller.activate();
        HITFLUX_FUZZ_CHECK(s == (was_active ? hitflux::Status::kActive : hitflux::Status::kOk),
                           "activate: '%s'", hitflux::message(s).data());
        break;
      }
      case 2: {
        const bool was_active = controller.active();
        const hitflux::Status s = controller.deactivate();
        HITFLUX_FUZZ_CHECK(s == (was_active ? hitflux::Status::kOk : hitflux::Status::kNotActive),
                           "deactivate: '%s'", hitflux::message(s).data());
        break;
      }
      case 3: {
        // A moving target between two cycles; a refused one changes nothing.
        const hitflux::HittingControllerConfig<Robot> was = controller.config();
        Eigen::Vector3d point, direction;
        for (int j = 0; j < 3; ++j) point(j) = was.hit_point(j) + in.hostile(-0.05, 0.05);
        for (int j = 0; j < 3; ++j) direction(j) = in.hostile(-1.0, 1.0);
        const double flux = in.hostile(0.05, 2.0);
        const hitflux::ConfigureResult r = controller.set_target(point, direction, flux);
        const auto& now = controller.config();
        if (r.succeeded()) {
          HITFLUX_FUZZ_CHECK(point.allFinite() && direction.allFinite() && std::isfinite(flux),
                             "set_target accepted a NaN or Inf");
        } else {
          // Bitwise: a refused call must not even rewrite a value with an equal one.
          const auto same_bits = [](const double* a, const double* b, int n) {
            for (int k = 0; k < n; ++k) {
              if (std::bit_cast<std::uint64_t>(a[k]) != std::bit_cast<std::uint64_t>(b[k])) {
                return false;
              }
            }
            return true;
          };
          HITFLUX_FUZZ_CHECK(same_bits(now.hit_point.data(), was.hit_point.data(), 3) &&
                                 same_bits(now.direction.data(), was.direction.data(), 3) &&
                                 same_bits(&now.desired_flux, &was.desired_flux, 1),
                             "a refused set_target (%s) changed the target", r.message());
        }
        break;
      }
      default:
        break;
    }
    const long allocations = hitflux::test::allocation_count();
    const hitflux::Status status = controller.step(state, dt, command);
    HITFLUX_FUZZ_CHECK(hitflux::test::allocation_count() == allocations, "step allocated");
    ++g_updates.controller_steps;
    check_step(state, dt, status, command);
  }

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

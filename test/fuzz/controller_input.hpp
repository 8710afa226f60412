// The input format of fuzz_controller (fuzz_controller.cpp): decoders of a configuration, a
// robot state and the controller's step sequence from the fuzzer's bytes, shared by the fuzz
// target and by the timing tool that replays the corpus (test/bench/cycle_spread.cpp).
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "hitflux/hitting_controller.hpp"

namespace hitflux::fuzz {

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
  c.limit_motion = in.trailing_flag();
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

/// Decodes the controller part of an input into `controller` (fresh, unconfigured) and runs
/// it: a known-good configuration and a probe step, the input's configuration (a refused one
/// leaves the good one in use, which is checked), then up to 255 steps, each through
/// step(state, dt, command) -> Status, between events drawn from the bytes (contacts, lifecycle
/// calls, set_target). Returns the good configuration's posture (the guard part's start).
template <class Robot, class Step>
typename Robot::JointVector run_controller_steps(FuzzInput& in,
                                                 hitflux::HittingController<Robot>& controller,
                                                 Step step) {
  constexpr int N = Robot::kDof;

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
    static_cast<void>(step(state, dt, command));
  }
  return middle;
}

}  // namespace hitflux::fuzz

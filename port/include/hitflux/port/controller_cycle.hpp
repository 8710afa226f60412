// The cycle handler that runs hitflux::HittingController on a robot link:
// one received sample -> the guard's freshness check -> the controller's joint
// velocity (eq. 13 / 18 / 21 / 24 / 25) -> a position command q_c + qd Ts
// (position mode) or the torque of a velocity-tracking loop (torque mode) ->
// the guard's clamps and latch -> the reply. Contact is detected from the
// robot's external-torque estimate and switches the controller to its
// post-impact DS. Bounded, noexcept and allocation-free after construction.
#pragma once

#include "hitflux/hitting_controller.hpp"
#include "hitflux/port/cycle_handler.hpp"
#include "hitflux/port/safety_guard.hpp"
#include "hitflux/setup_error.hpp"

namespace hitflux::port {

/// The guard's limits taken from the model (position, velocity and effort
/// limits of every joint) for send period `sample_time` (s) and `mode`.
template <class Robot>
GuardConfig<Robot::kDof> guard_config_from(const Model<Robot>& model, double sample_time,
                                           ClientCommandMode mode) {
  GuardConfig<Robot::kDof> c;
  c.lower = model.lower_limits();
  c.upper = model.upper_limits();
  c.velocity_limit = model.velocity_limits();
  c.torque_limit = model.effort_limits();
  c.acceleration_limit = model.acceleration_limits();
  c.jerk_limit = model.jerk_limits();
  c.sample_time = sample_time;
  c.command_mode = mode;
  return c;
}

struct ControllerCycleConfig {
  /// 1/s, gain of the torque-mode velocity loop tau = M Kv (qd_c - qd) + C qd
  /// (the robot compensates gravity itself).
  double velocity_gain = 40.0;
  /// N m; contact when any |external torque| exceeds it (<= 0: never).
  double contact_torque = 8.0;
};

/// Per-cycle figures of the last on_cycle (for logs and tests).
template <int N>
struct CycleRecord {
  Status controller_status = Status::kOk;
  bool controller_ran = false;
  SampleCheck check = SampleCheck::kFirst;
  GuardReport guard{};
  Eigen::Matrix<double, N, 1> joint_velocity =
      Eigen::Matrix<double, N, 1>::Zero();  ///< rad/s asked
  double impact_inertia = 0.0;              ///< kg, the controller's lambda at this state
};

template <class Robot>
class ControllerCycle final : public CycleHandler<Robot::kDof> {
 public:
  static constexpr int N = Robot::kDof;
  using JointVector = typename Robot::JointVector;

  /// `controller` must be configured and outlive this handler; it is activated
  /// here when inactive. Throws (via the guard) on invalid limits.
  ControllerCycle(HittingController<Robot>& controller, const GuardConfig<N>& guard,
                  const ControllerCycleConfig& config = {})
      : controller_(controller), config_(config) {
    if (!controller.configured()) {
      throw_invalid_argument("ControllerCycle: the controller is not configured");
    }
    if (!(std::isfinite(config.velocity_gain) && config.velocity_gain > 0.0)) {
      throw_invalid_argument("ControllerCycle: velocity_gain must be > 0 1/s, got " +
                             std::to_string(config.velocity_gain));
    }
    guard_.configure(guard);
    if (!controller_.active()) static_cast<void>(controller_.activate());
  }

  /// The operator's restart: clears the guard's latch and the controller's run state.
  void reset() noexcept {
    guard_.reset();
    static_cast<void>(controller_.deactivate());
    static_cast<void>(controller_.activate());
    have_velocity_reference_ = false;
  }

  void on_session_change(SessionState from, SessionState to) noexcept override {
    static_cast<void>(from);
    if (to == SessionState::kCommandingWait) have_velocity_reference_ = false;
  }

  CycleStatus on_cycle(const RobotSample<N>& sample, RobotCommand<N>& command) noexcept override {
    CycleRecord<N> rec;
    const std::uint32_t previous_sequence = guard_.last_sequence();
    const JointVector previous_measured = guard_.last_measured_position();
    rec.check = guard_.check_sample(sample);
    const bool usable = rec.check == SampleCheck::kFresh || rec.check == SampleCheck::kFirst;
    // Joint velocity from consecutive fresh samples (FRI sends no velocity).
    if (usable) {
      if (rec.check == SampleCheck::kFresh && have_velocity_reference_) {
        const double elapsed =
            static_cast<double>(sample.sequence - previous_sequence) * guard_.config().sample_time;
        velocity_ = (sample.measured_position - previous_measured) / elapsed;
      } else {
        velocity_.setZero();
      }
      have_velocity_reference_ = true;
    }
    const bool commanding = sample.session == SessionState::kCommandingActive;
    JointVector position, torque;
    const JointVector* desired_position = nullptr;
    const JointVector* desired_torque = nullptr;
    if (commanding && usable && !guard_.latched()) {
      RobotState<Robot> state;
      state.q = sample.measured_position;
      state.qd = velocity_;
      if (config_.contact_torque > 0.0 && !controller_.in_contact() &&
          sample.external_torque.cwiseAbs().maxCoeff() > config_.contact_torque) {
        Eigen::Matrix3d rotation;
        Eigen::Vector3d tool;
        Robot::tool_pose(state.q, rotation, tool);
        controller_.notify_contact(tool);
      }
      rec.controller_status = controller_.step(state, guard_.config().sample_time, command_);
      rec.controller_ran = true;
      if (succeeded(rec.controller_status)) {
        rec.joint_velocity = command_.velocity;
        rec.impact_inertia = command_.impact_inertia;
        position = guard_.step_base(sample) +
                   command_.velocity * (guard_.config().sample_time * guard_.step_periods(sample));
        desired_position = &position;
        if (guard_.config().command_mode == ClientCommandMode::kTorque) {
          torque = tracking_torque(state.q, state.qd, command_.velocity);
          desired_torque = &torque;
        }
      }
    }
    const CycleStatus s =
        guard_.filter(sample, rec.check, desired_position, desired_torque, command, rec.guard);
    last_ = rec;
    return s;
  }

  const SafetyGuard<N>& guard() const noexcept { return guard_; }
  const CycleRecord<N>& last_record() const noexcept { return last_; }
  /// The controller's last command (task velocity, inertias, speeds).
  const JointCommand<Robot>& last_controller_command() const noexcept { return command_; }

 private:
  /// tau = M(q) Kv (qd_c - qd) + C(q, qd) qd, i.e. inverse dynamics minus gravity.
  JointVector tracking_torque(const JointVector& q, const JointVector& qd,
                              const JointVector& qd_command) const noexcept {
    JointVector tau, gravity;
    Robot::inverse_dynamics(q, qd, config_.velocity_gain * (qd_command - qd), tau);
    Robot::gravity_torques(q, gravity);
    return tau - gravity;
  }

  HittingController<Robot>& controller_;
  ControllerCycleConfig config_;
  SafetyGuard<N> guard_;
  JointCommand<Robot> command_{};
  CycleRecord<N> last_{};
  JointVector velocity_ = JointVector::Zero();
  bool have_velocity_reference_ = false;
};

}  // namespace hitflux::port

// The safety guard between a controller and any robot link. Every command that
// leaves the client passes through it, whatever the controller did:
//  - positions clamped to the joint limits minus a margin, and each cycle's
//    step from the robot's IPO position (the last command it accepted; m
//    periods of v_max Ts with receive multiplier m) or, without one, from the
//    last command, to at most v_max Ts per period (so the velocity the robot
//    executes is within the limits, also after late, lost or ignored replies);
//  - torques clamped to the effort limits (iiwa 7: 176, 176, 110, 110, 110, 40,
//    40 N m), NaN/Inf commands replaced by a hold;
//  - position mode: the commanded position sequence keeps its second and third
//    differences over the step time dt within a_max and j_max per joint
//    (|v_k - v_{k-1}| <= a_max dt, |a_k - a_{k-1}| <= j_max dt, v_k the step
//    over dt), in every path: the controller's commands are tracked by a
//    jerk-limited velocity filter (as JointMotionLimiter, including its
//    braking term; the wish's own velocity fed forward, a jump approached at
//    a_max / 2) that also brakes in time for the position-limit band (each
//    step's acceleration is the nearest from which a jerk-limited stop, ramp,
//    a_max, ramp, still ends inside the band); the first active command
//    starts at rest from the IPO position; the stale ramp decelerates at min(a_max, v_max /
//    stop_time) with jerk-limited ends; a latch, a rejected or missing controller command brake the
//    arm to rest within the limits instead of stopping it dead; reset() keeps the commanded motion,
//    so a reset while the robot accepts commands does not step them. The position and step (v_max
//    Ts) limits stay hard: where a joint cannot stop before its limit within a_max, the position
//    limit wins and the cycle reports motion_limit_overridden. While the robot is not commanding
//    (it ignores commands and stops itself) the command mirrors it and the motion restarts at rest.
//    Torque mode sends no position motion of its own (it follows the measured one);
//  - a freshness watchdog on the robot's sequence number and timestamp:
//    duplicated, reordered or non-advancing samples and samples with NaN/Inf
//    are not used; after stale_limit such cycles in a row the command holds
//    position, the last velocity ramped to zero at v_max / stop_time (position
//    mode: at most a_max, see above);
//  - in COMMANDING_WAIT (and while monitoring) the command mirrors the IPO
//    position (the measured one when the IPO is not valid), so the first
//    command in COMMANDING_ACTIVE equals the robot's position;
//  - a latch: once the session leaves COMMANDING_ACTIVE, or the robot's command
//    mode differs from the configured one, or the measured position jumps by
//    more than the velocity limits allow, or the robot reports a position more
//    than one step (v_max Ts) outside the position limits, motion stays stopped
//    (the command mirrors the robot, position mode: after braking to rest)
//    until reset() is called; it never resumes
//    by itself. After a jump or such a position no sample is trusted (used)
//    until reset();
//  - every position sent lies within the hard position limits: where the
//    command mirrors the robot, the robot's position is clamped into them;
//  - in torque mode the position sent follows the measured one, at most
//    v_max Ts per cycle (a small jump in the state is not passed on).
// configure() validates and throws; everything else is noexcept, bounded and
// allocation-free.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "hitflux/motion_limits.hpp"
#include "hitflux/port/cycle_handler.hpp"
#include "hitflux/port/session.hpp"
#include "hitflux/setup_error.hpp"

namespace hitflux::port {

/// rad: a clamp by at most this much is rounding (the controller asked for the
/// limit itself) and is applied but not reported as kCommandClamped.
inline constexpr double kClampReportTolerance = 1e-9;

/// s: the longest robot sample period the guard accepts.
inline constexpr double kMaxSampleTime = 1.0;

template <int N>
struct GuardConfig {
  using JointVector = Eigen::Matrix<double, N, 1>;
  JointVector lower = JointVector::Constant(-1.0);                ///< rad, hard position limits
  JointVector upper = JointVector::Constant(1.0);                 ///< rad
  JointVector velocity_limit = JointVector::Constant(1.0);        ///< rad/s (> 0)
  JointVector torque_limit = JointVector::Constant(1.0);          ///< N m (> 0)
  double position_margin = 1.0 * 3.14159265358979323846 / 180.0;  ///< rad kept from each limit
  double sample_time = 0.001;  ///< s, the robot's send period Ts (> 0)
  ClientCommandMode command_mode = ClientCommandMode::kPosition;  ///< kPosition or kTorque
  int stale_limit = 3;      ///< stale cycles in a row still moving at the last velocity (>= 0)
  double stop_time = 0.05;  ///< s, v_max ramps to zero in this time when stale (> 0)
  /// rad, tolerance on the measured position's change between two samples
  /// beyond v_max Ts per elapsed period (a larger change latches).
  double jump_tolerance = 0.02;
  /// rad/s^2 and rad/s^3 (> 0, may be +inf), position mode: bounds on the
  /// commanded position's second and third differences over the step time.
  /// No default: NaN until filled (guard_config_from takes the model's
  /// Model::acceleration_limits() and Model::jerk_limits()), so configure()
  /// refuses a config that forgot them.
  JointVector acceleration_limit = JointVector::Constant(std::numeric_limits<double>::quiet_NaN());
  JointVector jerk_limit = JointVector::Constant(std::numeric_limits<double>::quiet_NaN());
};

/// What check_sample found in a received sample.
enum class SampleCheck : std::uint8_t {
  kFresh,      ///< newer than the last used one, finite, consistent
  kStale,      ///< duplicate, reordered (older sequence) or a timestamp that did not advance
  kNonFinite,  ///< NaN/Inf in a measured quantity or in a valid IPO position
  kJump,       ///< measured position moved faster than the velocity limits allow
  kFirst,      ///< the first sample since reset (nothing to compare with)
  /// a measured (or valid IPO) position more than v_max Ts outside the
  /// position limits, where a robot that respects them cannot be
  kOutOfLimits,
};

/// Per-cycle report of what the guard changed (for logs and tests).
struct GuardReport {
  int position_clamped = 0;  ///< joints moved back inside [lower + margin, upper - margin]
  int step_clamped = 0;      ///< joints whose step was cut to v_max Ts
  int torque_clamped = 0;    ///< joints whose torque was cut to the effort limit
  bool held = false;         ///< the controller's command was not used this cycle
  /// joints whose position-mode step the acceleration or jerk limit changed
  int motion_limited = 0;
  /// joints whose step a hard position or velocity limit cut beyond the
  /// acceleration/jerk bound (the hard limit wins; see the header comment)
  int motion_limit_overridden = 0;
};

template <int N>
class SafetyGuard {
 public:
  using JointVector = Eigen::Matrix<double, N, 1>;

  /// Validates `config` (throws std::invalid_argument naming the joint and
  /// value; the guard is unchanged then) and resets.
  void configure(const GuardConfig<N>& config) {
    auto fail = [](const std::string& what) {
      throw_invalid_argument("SafetyGuard::configure: " + what);
    };
    auto positive = [&](double v, const char* field, const char* unit) {
      if (!(std::isfinite(v) && v > 0.0)) {
        fail(std::string(field) + " must be > 0 " + unit + ", got " + std::to_string(v));
      }
    };
    positive(config.sample_time, "sample_time", "s");
    // FRI's sample periods are whole milliseconds; a step of several periods
    // at more than a second each would leave every position bound meaningless.
    if (config.sample_time > kMaxSampleTime) {
      fail("sample_time must be <= " + std::to_string(kMaxSampleTime) + " s, got " +
           std::to_string(config.sample_time));
    }
    positive(config.stop_time, "stop_time", "s");
    if (!(std::isfinite(config.position_margin) && config.position_margin >= 0.0)) {
      fail("position_margin must be >= 0 rad, got " + std::to_string(config.position_margin));
    }
    if (!(std::isfinite(config.jump_tolerance) && config.jump_tolerance >= 0.0)) {
      fail("jump_tolerance must be >= 0 rad, got " + std::to_string(config.jump_tolerance));
    }
    if (config.stale_limit < 0)
      fail("stale_limit must be >= 0, got " + std::to_string(config.stale_limit));
    if (config.command_mode != ClientCommandMode::kPosition &&
        config.command_mode != ClientCommandMode::kTorque) {
      fail("command_mode must be POSITION or TORQUE, got " +
           std::string(name(config.command_mode)));
    }
    for (int i = 0; i < N; ++i) {
      const std::string joint = "joint " + std::to_string(i + 1) + ": ";
      const double lo = config.lower(i) + config.position_margin;
      const double hi = config.upper(i) - config.position_margin;
      // Continuous joints may have infinite limits; NaN never passes.
      if (!(lo < hi)) {
        fail(joint + "position limits [" + std::to_string(config.lower(i)) + ", " +
             std::to_string(config.upper(i)) + "] rad leave no room inside a margin of " +
             std::to_string(config.position_margin) + " rad");
      }
      positive(config.velocity_limit(i), (joint + "velocity_limit").c_str(), "rad/s");
      positive(config.torque_limit(i), (joint + "torque_limit").c_str(), "N m");
      const auto positive_or_inf = [&](double v, const char* field, const char* unit) {
        if (!(v > 0.0)) {
          fail(joint + field + " must be > 0 " + unit + " (fill it from the robot model), got " +
               std::to_string(v));
        }
      };
      positive_or_inf(config.acceleration_limit(i), "acceleration_limit", "rad/s^2");
      positive_or_inf(config.jerk_limit(i), "jerk_limit", "rad/s^3");
    }
    config_ = config;
    have_command_ = false;
    last_command_.setZero();
    at_rest();
    reset();
  }

  /// Clears the latch and forgets the sample history (the operator's restart).
  /// The commanded motion (last command, its velocity and acceleration) is
  /// kept: a robot still accepting commands sees no step in them.
  void reset() noexcept {
    latched_ = false;
    jump_latched_ = false;
    mode_mismatch_ = false;
    was_active_ = false;
    have_sample_ = false;
    have_newest_ = false;
    newest_ = false;
    stale_cycles_ = 0;
  }

  /// Classifies `sample` against the last used one and, when it is fresh (or
  /// the first), takes it as the new reference. A jump latches.
  SampleCheck check_sample(const RobotSample<N>& sample) noexcept {
    const bool finite = sample.measured_position.allFinite() &&
                        sample.measured_torque.allFinite() && sample.external_torque.allFinite() &&
                        (!sample.ipo_valid || sample.ipo_position.allFinite()) &&
                        std::isfinite(sample.sample_time);
    newest_ = false;
    if (!finite) return SampleCheck::kNonFinite;
    // The newest sample so far, trusted or not: its IPO position is the
    // robot's current command (braking continues from it after a latch).
    const std::uint32_t ahead = sample.sequence - newest_sequence_;
    if (!have_newest_ || (ahead != 0 && ahead < 0x80000000u)) {
      newest_ = true;
      have_newest_ = true;
      newest_sequence_ = sample.sequence;
    }
    if (jump_latched_) return distrust_reason_;
    for (int i = 0; i < N; ++i) {
      const double step = config_.velocity_limit(i) * config_.sample_time;
      const auto outside = [&](double q) {
        return q < config_.lower(i) - step || q > config_.upper(i) + step;
      };
      if (outside(sample.measured_position(i)) ||
          (sample.ipo_valid && outside(sample.ipo_position(i)))) {
        latched_ = true;
        jump_latched_ = true;
        distrust_reason_ = SampleCheck::kOutOfLimits;
        return SampleCheck::kOutOfLimits;
      }
    }
    if (!have_sample_) {
      accept(sample);
      return SampleCheck::kFirst;
    }
    // Sequence numbers wrap: newer means a forward distance below 2^31.
    const std::uint32_t forward = sample.sequence - last_sequence_;
    if (forward == 0 || forward >= 0x80000000u || sample.robot_time_ns <= last_robot_time_ns_) {
      return SampleCheck::kStale;
    }
    const double periods = static_cast<double>(forward);
    for (int i = 0; i < N; ++i) {
      const double moved = std::fabs(sample.measured_position(i) - last_measured_(i));
      if (moved >
          config_.velocity_limit(i) * config_.sample_time * periods + config_.jump_tolerance) {
        latched_ = true;
        jump_latched_ = true;
        distrust_reason_ = SampleCheck::kJump;
        return SampleCheck::kJump;
      }
    }
    accept(sample);
    return SampleCheck::kFresh;
  }

  /// The command to send for `sample` (classified by check_sample this cycle).
  /// `desired_position` (N, rad) and `desired_torque` (N, N m; kTorque) are the
  /// controller's wishes, nullptr when it has none this cycle (then: hold).
  CycleStatus filter(const RobotSample<N>& sample, SampleCheck check,
                     const JointVector* desired_position, const JointVector* desired_torque,
                     RobotCommand<N>& out, GuardReport& report) noexcept {
    report = GuardReport{};
    out.has_torque = config_.command_mode == ClientCommandMode::kTorque;
    out.torque.setZero();
    const bool usable = check == SampleCheck::kFresh || check == SampleCheck::kFirst;
    const bool active = sample.session == SessionState::kCommandingActive;
    if (!active) {
      if (was_active_) latched_ = true;
      // Mirror the robot (IPO when valid) so the first active command equals it;
      // after a jump the IPO (the robot's own command) is still mirrored.
      const bool distrusted = check == SampleCheck::kJump || check == SampleCheck::kOutOfLimits;
      if (usable || (distrusted && sample.ipo_valid)) {
        const JointVector& robot =
            sample.ipo_valid ? sample.ipo_position : sample.measured_position;
        set_command(robot);
      } else if (!have_command_) {
        out.position = into_limits(JointVector::Zero());
        report.held = true;
        return CycleStatus::kRejectedState;
      }
      at_rest();  // the robot ignores commands and stops itself
      remember_motion();
      stale_cycles_ = 0;
      out.position = last_command_;
      report.held = true;
      return latched_ ? CycleStatus::kLatched : CycleStatus::kNotCommanding;
    }
    was_active_ = true;
    if (!have_command_) {
      // Entered COMMANDING_ACTIVE without a COMMANDING_WAIT sample: start from the robot.
      if (!usable) {
        out.position = into_limits(JointVector::Zero());
        report.held = true;
        return CycleStatus::kRejectedState;
      }
      set_command(sample.ipo_valid ? sample.ipo_position : sample.measured_position);
      at_rest();
      remember_motion();
    }
    if (sample.command_mode != config_.command_mode) {
      latched_ = true;
      mode_mismatch_ = true;
    }
    if (latched_) {
      hold(sample, usable, out, report, newest_);
      return mode_mismatch_ ? CycleStatus::kCommandModeMismatch : CycleStatus::kLatched;
    }
    if (!usable) {
      ++stale_cycles_;
      if (out.has_torque) {
        // Torque mode: no torque on a state we cannot use; the position sent
        // stays the last measured one.
        hold(sample, false, out, report);
      } else {
        coast(out, report);
      }
      return check == SampleCheck::kStale ? CycleStatus::kStaleState : CycleStatus::kRejectedState;
    }
    stale_cycles_ = 0;
    const bool torque_mode = out.has_torque;
    if (!torque_mode) follow_robot(sample);
    if (desired_position == nullptr || !desired_position->allFinite() ||
        (torque_mode && (desired_torque == nullptr || !desired_torque->allFinite()))) {
      const bool missing =
          desired_position == nullptr || (torque_mode && desired_torque == nullptr);
      hold(sample, true, out, report);
      return missing ? CycleStatus::kControllerFailed : CycleStatus::kRejectedCommand;
    }
    if (torque_mode) {
      for (int i = 0; i < N; ++i) {
        const double t = (*desired_torque)(i);
        const double limit = config_.torque_limit(i);
        double clamped = std::fmin(std::fmax(t, -limit), limit);
        // Inside the margin band no torque may push further towards the limit.
        const double q = sample.measured_position(i);
        if ((q <= config_.lower(i) + config_.position_margin && clamped < 0.0) ||
            (q >= config_.upper(i) - config_.position_margin && clamped > 0.0)) {
          clamped = 0.0;
        }
        report.torque_clamped += clamped != t ? 1 : 0;
        out.torque(i) = clamped;
      }
      const JointVector previous = last_command_;
      set_command(follow(sample.measured_position));
      last_velocity_ = (last_command_ - previous) / config_.sample_time;
      out.position = last_command_;
    } else {
      const JointVector base = step_base(sample);
      const double dt = config_.sample_time * step_periods(sample);
      const JointVector wish = clamp_position(*desired_position, report);
      JointVector next = wish;
      JointVector wanted;
      for (int i = 0; i < N; ++i) {
        const double allowed = config_.velocity_limit(i) * dt;
        const double step = next(i) - base(i);
        if (std::fabs(step) > allowed) {
          report.step_clamped += std::fabs(step) - allowed > kClampReportTolerance ? 1 : 0;
          next(i) = base(i) + std::copysign(allowed, step);
        }
        // The wish's own velocity fed forward, plus the speed that stops at
        // it from where this step would leave the joint: a smooth command is
        // followed as it is, a jump is approached without overshoot.
        const double wish_velocity =
            have_wish_
                ? std::fmin(std::fmax((wish(i) - last_wish_(i)) / dt, -config_.velocity_limit(i)),
                            config_.velocity_limit(i))
                : 0.0;
        const double behind = wish(i) - base(i) - wish_velocity * dt;
        wanted(i) =
            std::isfinite(config_.acceleration_limit(i))
                ? wish_velocity + std::copysign(std::fmin(stopping_speed(i, std::fabs(behind), dt),
                                                          std::fabs(behind) / dt),
                                                behind)
                : (next(i) - base(i)) / dt;
      }
      last_wish_ = wish;
      have_wish_ = true;
      JointVector shaped;
      move(base, dt, wanted, config_.acceleration_limit, shaped, report, &next);
      for (int i = 0; i < N; ++i) {
        report.motion_limited += std::fabs(shaped(i) - next(i)) > kClampReportTolerance ? 1 : 0;
      }
      set_command(shaped);
      remember_motion();
      out.position = shaped;
    }
    const bool clamped = report.position_clamped + report.step_clamped + report.torque_clamped +
                             report.motion_limited + report.motion_limit_overridden >
                         0;
    return clamped ? CycleStatus::kCommandClamped : CycleStatus::kOk;
  }

  /// What the next position step is measured from: the robot's IPO position
  /// (the last command it accepted) while commanding, else the last command
  /// sent, or, before any command, the robot's position filter() will start
  /// from. After a lost or late reply the robot is a step behind the client;
  /// stepping from the IPO keeps every step the robot executes within v_max Ts.
  /// A controller computes its wish from this before filter() is called, so the
  /// first active command is the robot's position plus the controller's step.
  JointVector step_base(const RobotSample<N>& sample) const noexcept {
    if (steps_from_ipo(sample)) return sample.ipo_position;
    if (!have_command_) return into_limits(sample.measured_position);
    return last_command_;
  }
  /// Periods the next step may span from step_base: the receive multiplier m
  /// from the IPO position (it moves every m-th period), else 1.
  int step_periods(const RobotSample<N>& sample) const noexcept {
    return steps_from_ipo(sample) && sample.receive_multiplier > 1 ? sample.receive_multiplier : 1;
  }

  bool latched() const noexcept { return latched_; }
  bool command_mode_mismatch() const noexcept { return mode_mismatch_; }
  int stale_cycles() const noexcept { return stale_cycles_; }
  /// The last position sent (N, rad): the base of the next step.
  const JointVector& last_position_command() const noexcept { return last_command_; }
  /// rad/s, the velocity of the last commanded step.
  const JointVector& last_velocity() const noexcept { return last_velocity_; }
  /// rad/s^2, the change of that velocity over the last step (position mode).
  const JointVector& last_acceleration() const noexcept { return last_acceleration_; }
  /// The last fresh sample's measured position (N, rad), sequence and robot time.
  const JointVector& last_measured_position() const noexcept { return last_measured_; }
  std::uint32_t last_sequence() const noexcept { return last_sequence_; }
  const GuardConfig<N>& config() const noexcept { return config_; }

 private:
  bool steps_from_ipo(const RobotSample<N>& sample) const noexcept {
    return sample.ipo_valid && sample.session == SessionState::kCommandingActive &&
           sample.ipo_position.allFinite();
  }

  void accept(const RobotSample<N>& sample) noexcept {
    have_sample_ = true;
    last_sequence_ = sample.sequence;
    last_robot_time_ns_ = sample.robot_time_ns;
    last_measured_ = sample.measured_position;
  }

  void set_command(const JointVector& q) noexcept {
    last_command_ = into_limits(q);
    have_command_ = true;
  }

  /// q (N, rad) clamped into the hard position limits (NaN to the lower one).
  JointVector into_limits(const JointVector& q) const noexcept {
    JointVector out;
    for (int i = 0; i < N; ++i)
      out(i) = std::fmin(std::fmax(q(i), config_.lower(i)), config_.upper(i));
    return out;
  }

  /// Into [lower + margin, upper - margin]; from a start inside the margin band
  /// the clamp itself is still step-limited (the caller limits the step).
  JointVector clamp_position(const JointVector& q, GuardReport& report) const noexcept {
    JointVector out;
    for (int i = 0; i < N; ++i) {
      const double lo = config_.lower(i) + config_.position_margin;
      const double hi = config_.upper(i) - config_.position_margin;
      out(i) = std::fmin(std::fmax(q(i), lo), hi);
      report.position_clamped += std::fabs(out(i) - q(i)) > kClampReportTolerance ? 1 : 0;
    }
    return out;
  }

  /// No motion: in torque mode follow the measured position with zero torque;
  /// in position mode brake a moving arm to rest within a_max and j_max (from
  /// the robot's IPO position while commanding, else from the last command),
  /// then command the robot's IPO position (from a usable sample while
  /// commanding), else repeat the last command.
  /// `ipo_current`: the sample is the newest, so its IPO position is where the
  /// robot is, even when the sample is not used otherwise.
  void hold(const RobotSample<N>& sample, bool usable, RobotCommand<N>& out, GuardReport& report,
            bool ipo_current = false) noexcept {
    report.held = true;
    have_wish_ = false;
    if (usable && out.has_torque) {
      last_velocity_.setZero();
      set_command(follow(sample.measured_position));
    } else if (!out.has_torque && moving()) {
      const bool from_ipo = (usable || ipo_current) && steps_from_ipo(sample);
      if (from_ipo) follow_robot(sample);
      const JointVector base = from_ipo ? sample.ipo_position : last_command_;
      const double dt = config_.sample_time * (from_ipo ? step_periods(sample) : 1);
      JointVector next;
      move(base, dt, JointVector::Zero(), config_.acceleration_limit, next, report);
      set_command(next);
      remember_motion();
    } else if (usable && sample.ipo_valid && sample.ipo_position.allFinite()) {
      set_command(sample.ipo_position);  // where the robot's interpolator is
    }
    out.position = last_command_;
  }

  /// Stale state: keep the last velocity for stale_limit cycles, then ramp it
  /// to zero (deceleration min(a_max, v_max / stop_time) per joint, with
  /// jerk-limited ends) and hold; the position-limit band brakes it earlier.
  void coast(RobotCommand<N>& out, GuardReport& report) noexcept {
    report.held = true;
    have_wish_ = false;
    JointVector deceleration = config_.acceleration_limit;
    JointVector target = last_velocity_;
    if (stale_cycles_ > config_.stale_limit) {
      target.setZero();
      for (int i = 0; i < N; ++i) {
        deceleration(i) = std::fmin(deceleration(i), config_.velocity_limit(i) / config_.stop_time);
      }
    }
    JointVector next;
    move(last_command_, config_.sample_time, target, deceleration, next, report);
    last_command_ = next;
    remember_motion();
    out.position = last_command_;
  }

  bool moving() const noexcept {
    return (last_velocity_.array() != 0.0).any() || (last_acceleration_.array() != 0.0).any();
  }

  /// Position mode: the motion of the commands sent lately, so that when the
  /// robot did not take the last ones (a lost, late or duplicated reply, seen
  /// in its IPO position), the next step continues the motion it executed.
  static constexpr int kMotionHistory = 8;
  struct SentMotion {
    JointVector position, velocity, acceleration;
  };

  void remember_motion() noexcept {
    sent_head_ = (sent_head_ + 1) % kMotionHistory;
    sent_[static_cast<std::size_t>(sent_head_)] = {last_command_, last_velocity_,
                                                   last_acceleration_};
    sent_count_ = sent_count_ < kMotionHistory ? sent_count_ + 1 : kMotionHistory;
  }

  /// From a usable sample stepping from the IPO position: takes the motion of
  /// the newest command sent that the IPO position equals (to 1e-9 rad), if
  /// any; the motion is unchanged when the robot took the last one.
  void follow_robot(const RobotSample<N>& sample) noexcept {
    if (!steps_from_ipo(sample)) return;
    for (int k = 0; k < sent_count_; ++k) {
      const auto& m =
          sent_[static_cast<std::size_t>((sent_head_ - k + kMotionHistory) % kMotionHistory)];
      if ((m.position - sample.ipo_position).cwiseAbs().maxCoeff() <= kClampReportTolerance) {
        last_velocity_ = m.velocity;
        last_acceleration_ = m.acceleration;
        return;
      }
    }
  }

  void at_rest() noexcept {
    sent_count_ = 0;
    have_wish_ = false;
    last_velocity_.setZero();
    last_acceleration_.setZero();
  }

  /// Speed (rad/s, >= 0) from which joint i stops within `distance` (rad) at
  /// half its a_max in steps of dt: v^2 / (2 b) + v dt / 2 = distance; half,
  /// so that a filter lagging behind it by its jerk limit still stops in time.
  double stopping_speed(int i, double distance, double dt) const noexcept {
    if (!(distance > 0.0)) return 0.0;
    const double b = 0.5 * config_.acceleration_limit(i);
    if (!std::isfinite(b)) return std::numeric_limits<double>::infinity();
    return b * dt * (std::sqrt(0.25 + 2.0 * distance / (b * dt * dt)) - 0.5);
  }

  /// Distance (rad, >= 0) a joint at velocity v >= 0 (rad/s) towards a limit
  /// and acceleration a (rad/s^2) needs to stop with deceleration at most A
  /// and jerk at most J: a ramps to -a1 at J, holds -A if a1 = A, and ramps
  /// back to 0 at J as the velocity reaches 0 (a1 = min(A, sqrt(J v + a^2/2))).
  static double stopping_distance(double v, double a, double A, double J) noexcept {
    if (v < 0.0) {
      // Moving away: it comes back only if a > 0 outlasts v.
      const double back = v + (a > 0.0 ? a * a / (2.0 * J) : 0.0);
      if (back <= 0.0) return 0.0;
      return stopping_distance(back, 0.0, A, J);
    }
    if (a < 0.0 && v <= a * a / (2.0 * J)) return v * (-a) / J;  // releasing the brake stops it
    const double a1 = std::fmin(A, std::sqrt(J * v + 0.5 * a * a));
    const double t1 = (a + a1) / J;
    const double s1 = v * t1 + 0.5 * a * t1 * t1 - J * t1 * t1 * t1 / 6.0;
    const double v1 = v + a * t1 - 0.5 * J * t1 * t1;
    const double v3 = a1 * a1 / (2.0 * J);
    const double s2 = a1 < A ? 0.0 : std::fmax(0.0, (v1 * v1 - v3 * v3) / (2.0 * A));
    return s1 + s2 + a1 * a1 * a1 / (6.0 * J * J);
  }

  /// Whether joint i, stepping from (base, v) with acceleration a over dt, can
  /// still stop inside the position-limit band (one more step of margin).
  bool stops_in_band(int i, double base, double dt, double v, double a) const noexcept {
    const double A = config_.acceleration_limit(i);
    const double J = config_.jerk_limit(i);
    const double lo = config_.lower(i) + config_.position_margin;
    const double hi = config_.upper(i) - config_.position_margin;
    const double v1 = v + a * dt;
    const double q1 = base + v1 * dt;
    const double margin = std::fabs(v1) * dt + A * dt * dt;
    return stopping_distance(v1, a, A, J) + margin <= std::fmax(0.0, hi - q1) &&
           stopping_distance(-v1, -a, A, J) + margin <= std::fmax(0.0, q1 - lo);
  }

  /// The acceleration nearest `a` in [a_lo, a_hi] from which joint i still
  /// stops inside the band (bisection, 40 steps); a_lo (a_hi) at full braking
  /// towards the upper (lower) limit when none does: the position limit then
  /// wins (see move()).
  double within_band(int i, double base, double dt, double v, double a, double a_lo,
                     double a_hi) const noexcept {
    if (stops_in_band(i, base, dt, v, a)) return a;
    const double hi = config_.upper(i) - config_.position_margin;
    const double lo = config_.lower(i) + config_.position_margin;
    // Which limit is in danger: the one the motion heads for.
    const double towards_upper =
        stopping_distance(v + a * dt, a, config_.acceleration_limit(i), config_.jerk_limit(i)) -
            (hi - base) >
        stopping_distance(-(v + a * dt), -a, config_.acceleration_limit(i), config_.jerk_limit(i)) -
            (base - lo);
    double ok = towards_upper ? a_lo : a_hi;
    if (!stops_in_band(i, base, dt, v, ok)) return ok;
    double bad = a;
    for (int k = 0; k < 40; ++k) {
      const double mid = 0.5 * (ok + bad);
      if (stops_in_band(i, base, dt, v, mid)) {
        ok = mid;
      } else {
        bad = mid;
      }
    }
    return ok;
  }

  /// Position mode, one step of dt (s) from `base` (N, rad): the velocity
  /// tracks `velocity_target` (N, rad/s) from the last commanded velocity and
  /// acceleration, its acceleration towards the target at most
  /// `acceleration` (N, <= a_max) and changing by at most j_max dt, braking
  /// early for the target and for the position-limit band. The result `next`
  /// stays within v_max dt of base and inside the band (from outside: towards
  /// it), those limits overriding the acceleration bound when they must
  /// (counted in report.motion_limit_overridden). Records the step's velocity
  /// and acceleration.
  /// `position_target` (N, rad, or nullptr): with a_max lifted (+inf), the
  /// position that velocity_target reaches, taken exactly (no rounding residue).
  void move(const JointVector& base, double dt, const JointVector& velocity_target,
            const JointVector& acceleration, JointVector& next, GuardReport& report,
            const JointVector* position_target = nullptr) noexcept {
    for (int i = 0; i < N; ++i) {
      const double v_max = config_.velocity_limit(i);
      const double a_max = config_.acceleration_limit(i);
      const double j_max = config_.jerk_limit(i);
      const double lo = config_.lower(i) + config_.position_margin;
      const double hi = config_.upper(i) - config_.position_margin;
      const double target = std::fmin(std::fmax(velocity_target(i), -v_max), v_max);
      const double v = last_velocity_(i);
      const double a0 = last_acceleration_(i);
      const double error = target - v;
      const double e = std::fabs(error);
      // The largest acceleration towards the target from which a ramp-down at
      // j_max still ends at it (as JointMotionLimiter::track).
      const double braking = std::isfinite(j_max)
                                 ? j_max * (std::sqrt(2.25 * dt * dt + 2.0 * e / j_max) - 1.5 * dt)
                                 : e / dt;
      const double magnitude = std::fmin(std::fmin(acceleration(i), e / dt), braking);
      const double jerk_step = j_max * dt;
      double a =
          std::fmin(std::fmax(std::copysign(magnitude, error), a0 - jerk_step), a0 + jerk_step);
      // Arriving this step when the next can return to zero acceleration, or
      // when the target itself is within a_max and j_max and a ramp-down of
      // that acceleration at j_max stays within v_max: a command that already
      // keeps the bounds passes as it is.
      const double exact = error / dt;
      const double v_after = target + exact * std::fabs(exact) / (2.0 * j_max);
      if ((e / dt <= std::fmin(jerk_step, acceleration(i)) ||
           (std::fabs(exact) <= acceleration(i) && std::fabs(v_after) <= v_max)) &&
          std::fabs(exact - a0) <= jerk_step) {
        a = exact;
      }
      a = std::fmin(std::fmax(a, -a_max), a_max);
      const double tracked = a;
      if (std::isfinite(a_max) && std::isfinite(j_max)) {
        a = within_band(i, base(i), dt, v, a, std::fmax(-a_max, a0 - jerk_step),
                        std::fmin(a_max, a0 + jerk_step));
      }
      double velocity = a == tracked && a == error / dt ? target : v + a * dt;
      velocity = std::fmin(std::fmax(velocity, -v_max), v_max);
      const double free =
          position_target != nullptr && !std::isfinite(a_max) && velocity == velocity_target(i)
              ? (*position_target)(i)
              : base(i) + velocity * dt;
      // Never further out of the band than base (from inside the margin the
      // filter moves back in), never outside the hard limits.
      double q = std::fmin(std::fmax(free, std::fmin(lo, base(i))), std::fmax(hi, base(i)));
      q = std::fmin(std::fmax(q, config_.lower(i)), config_.upper(i));
      const double reach = v_max * dt;
      q = std::fmin(std::fmax(q, base(i) - reach), base(i) + reach);
      // A step that overflows holds the joint at the last command (finite),
      // inside the hard limits.
      if (!std::isfinite(q)) q = std::fmin(std::fmax(base(i), config_.lower(i)), config_.upper(i));
      if (std::fabs(q - free) > kClampReportTolerance || velocity != v + a * dt) {
        // Only a cut that leaves the bounds counts (rounding does not).
        const double taken = (q - base(i)) / dt;
        const double a_taken = (taken - v) / dt;
        const bool within = std::fabs(a_taken) <= a_max * (1.0 + kMotionLimitTolerance) &&
                            std::fabs(a_taken - a0) <= j_max * dt * (1.0 + kMotionLimitTolerance);
        report.motion_limit_overridden += within ? 0 : 1;
      }
      next(i) = q;
      const double taken = (q - base(i)) / dt;
      last_acceleration_(i) = (taken - v) / dt;
      last_velocity_(i) = taken;
    }
  }

  /// Torque mode: the next position command towards the measured one `q`
  /// (N, rad), inside the hard limits and at most v_max Ts from the last.
  JointVector follow(const JointVector& q) const noexcept {
    JointVector out = q.cwiseMax(config_.lower).cwiseMin(config_.upper);
    if (!have_command_) return out;
    for (int i = 0; i < N; ++i) {
      const double max_step = config_.velocity_limit(i) * config_.sample_time;
      out(i) =
          std::fmin(std::fmax(out(i), last_command_(i) - max_step), last_command_(i) + max_step);
    }
    return out;
  }

  GuardConfig<N> config_{};
  JointVector last_command_ = JointVector::Zero();
  JointVector last_velocity_ = JointVector::Zero();
  JointVector last_acceleration_ = JointVector::Zero();
  JointVector last_wish_ = JointVector::Zero();
  std::array<SentMotion, kMotionHistory> sent_{};
  int sent_head_ = 0;
  int sent_count_ = 0;
  std::uint32_t newest_sequence_ = 0;
  bool have_newest_ = false;
  bool newest_ = false;
  bool have_wish_ = false;
  JointVector last_measured_ = JointVector::Zero();
  std::uint32_t last_sequence_ = 0;
  std::int64_t last_robot_time_ns_ = 0;
  int stale_cycles_ = 0;
  bool have_sample_ = false;
  bool have_command_ = false;
  bool was_active_ = false;
  bool latched_ = false;
  bool jump_latched_ = false;
  SampleCheck distrust_reason_ = SampleCheck::kJump;
  bool mode_mismatch_ = false;
};

}  // namespace hitflux::port

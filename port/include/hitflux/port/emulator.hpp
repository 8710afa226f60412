// Robot side of the robot link, with FRI's session semantics, for tests and
// demos (our own model of the behaviour in ../shared/reference/fri-notes.md;
// nothing here was checked against a real KUKA controller).
//
// One robot cycle k (period Ts, robot time k * Ts):
//   1. begin_cycle(sending): the sample of cycle k is built (state, quality
//      and IPO position as at the start of the cycle, the plant's
//      measurement); the transport sends it unless the robot is stalled;
//   2. receive(command) for every reply that reaches the robot before the
//      next send deadline (k + 1) * Ts; a reply to an earlier sequence is
//      late and ignored (it still counts for quality);
//   3. end_cycle(): the reply outcome, the command checks, the quality, the
//      state transition, then the plant advances one period.
// The state a sample reports is the state during that cycle; transitions
// happen at the end of a cycle and show in the next sample.
//
// Sequence numbers count cycles (sequence = k mod 2^32), also while stalled,
// so a client sees a gap after a stall. A reply is expected to a sample that
// was sent, in any state but IDLE, when sequence % receive_multiplier == 0
// (as client_step replies).
//
// Connection quality: a window of the last quality_window expected replies,
// each on time (good) or bad (missing: no reply before the deadline, or one
// that failed to decode; late: the reply came after its deadline). With
// bad = missing + late in the window:
//   EXCELLENT if bad <= excellent_max_bad, GOOD if bad <= good_max_bad,
//   FAIR if bad <= fair_max_bad, else POOR
// (defaults over 100 replies: 2, 6, 15). Opening the session (IDLE ->
// MONITORING_WAIT) fills the window with misses, so quality starts POOR and
// reaches GOOD after quality_window - good_max_bad good replies in a row.
//
// State machine:
//   IDLE for idle_cycles cycles, then MONITORING_WAIT.
//   MONITORING_WAIT -> MONITORING_READY after ready_after_cycles consecutive
//     cycles ending with quality >= GOOD (the cycle that reaches GOOD counts).
//   MONITORING_READY -> MONITORING_WAIT if quality < GOOD; else, if the robot
//     application wants to command (start_commanding at configure, or
//     request_commanding() since), -> COMMANDING_WAIT after
//     command_start_cycles cycles in MONITORING_READY with the request
//     pending. Entering COMMANDING_WAIT consumes the request and sets the IPO
//     position to the measured one.
//   COMMANDING_WAIT -> COMMANDING_ACTIVE at the end of a cycle that accepted
//     a command, once COMMANDING_WAIT has lasted commanding_wait_cycles.
//   In COMMANDING_WAIT and COMMANDING_ACTIVE every on-time reply is checked;
//   the session aborts (-> MONITORING_WAIT, IPO invalid, reason recorded,
//   no restart without request_commanding()) on, in this order:
//     a NaN/Inf position or torque                      kNonFiniteCommand
//     torque mode and a reply without torques           kMissingTorque
//     a position outside [position_min, position_max]   kJointLimit
//     position mode, |command - IPO| > max_axis_delta    kIllegalAxisDelta
//     COMMANDING_WAIT and |command - IPO| > ipo_tolerance kCommandFarFromIpo
//     torque mode, |command - measured| > torque_position_tolerance
//                                                       kPositionDrift
//     position mode, the commanded motion beyond acceleration_limit or
//     jerk_limit                                        kMotionLimit
//     quality < GOOD at the end of the cycle            kQuality
//   The motion check: v = (command - IPO) / (m Ts) is the velocity the robot
//   is asked for, its change over m Ts the acceleration, whose change over
//   m Ts is the jerk (check_joint_motion). Entering COMMANDING_WAIT starts the
//   history at rest (v = 0, a = 0). An expected reply that is not accepted
//   (missing, late) breaks it: the robot held by itself, so the next accepted
//   command only sets the velocity, the one after it the acceleration, and
//   checks resume from the third. The joint, the bound and the value of a
//   violation are kept (motion_violation(), RobotCycleRecord).
//   An accepted command becomes the IPO position and drives the plant; a
//   missing one leaves the IPO position and holds the plant.
// Commands that arrive while monitoring count for quality only.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>

#include "hitflux/motion_limits.hpp"
#include "hitflux/port/session.hpp"
#include "hitflux/setup_error.hpp"
#include "hitflux/status.hpp"

namespace hitflux::port {

/// What the robot moves: the emulator calls it once per cycle. The shipped
/// KinematicPlant follows the command; an ODE-simulator plant can replace it.
template <int N>
class RobotPlant {
 public:
  using JointVector = Eigen::Matrix<double, N, 1>;
  virtual ~RobotPlant() = default;
  /// Puts the robot at joint position `q` (rad), at rest.
  virtual void reset(const JointVector& q) = 0;
  /// Advances one period `Ts` (s) under `accepted` (nullptr: no command this
  /// cycle, the robot holds), the session state `s` during that period.
  virtual void advance(const RobotCommand<N>* accepted, SessionState s, double Ts) noexcept = 0;
  /// Fills out.measured_position (rad), out.measured_torque and
  /// out.external_torque (N m); leaves every other field alone.
  virtual void measure(RobotSample<N>& out) const noexcept = 0;
};

/// Measured position follows the accepted position command through a
/// first-order lag of time constant tau (s; 0: it equals the command one
/// period later). Holds without a command, and under a command with torques
/// (torque mode: a kinematic plant cannot integrate torques, so the robot
/// stays where it is). Measured torque is the last commanded torque (zero in
/// position mode); external torque is zero.
template <int N>
class KinematicPlant final : public RobotPlant<N> {
 public:
  using JointVector = Eigen::Matrix<double, N, 1>;
  /// `tau`: lag time constant, s (>= 0; throws std::invalid_argument otherwise).
  explicit KinematicPlant(double tau = 0.0) : tau_(tau) {
    if (!(tau >= 0.0) || !std::isfinite(tau)) {
      throw_invalid_argument("KinematicPlant tau must be finite and >= 0 (got " +
                             std::to_string(tau) + ")");
    }
  }
  void reset(const JointVector& q) override {
    q_ = q;
    torque_.setZero();
  }
  void advance(const RobotCommand<N>* accepted, SessionState s, double Ts) noexcept override {
    static_cast<void>(s);
    if (accepted == nullptr) return;
    if (accepted->has_torque) {
      torque_ = accepted->torque;
      return;
    }
    torque_.setZero();
    const double alpha = tau_ > 0.0 ? 1.0 - std::exp(-Ts / tau_) : 1.0;
    q_ += alpha * (accepted->position - q_);
  }
  void measure(RobotSample<N>& out) const noexcept override {
    out.measured_position = q_;
    out.measured_torque = torque_;
    out.external_torque.setZero();
  }

 private:
  double tau_;
  JointVector q_ = JointVector::Zero();
  JointVector torque_ = JointVector::Zero();
};

/// Largest quality window the emulator stores.
inline constexpr int kMaxQualityWindow = 1000;

template <int N>
struct EmulatorConfig {
  using JointVector = Eigen::Matrix<double, N, 1>;
  int period_ms = 1;           ///< send period Ts, whole ms, >= 1
  int receive_multiplier = 1;  ///< a reply to every m-th sample, 1..255
  ClientCommandMode command_mode = ClientCommandMode::kPosition;  ///< kPosition or kTorque
  JointVector initial_position = JointVector::Zero();             ///< rad
  JointVector position_min = JointVector::Constant(-2.96706);     ///< rad (-170 deg)
  JointVector position_max = JointVector::Constant(2.96706);      ///< rad (+170 deg)
  double max_axis_delta = 0.01;  ///< rad, largest change of a command from the IPO position
  double ipo_tolerance = 1e-3;   ///< rad, commands in COMMANDING_WAIT vs the IPO position
  double torque_position_tolerance = 0.05;  ///< rad, torque mode: command vs measured
  int idle_cycles = 1;                      ///< cycles in IDLE before the session opens, >= 1
  int ready_after_cycles = 10;     ///< cycles of quality >= GOOD for MONITORING_READY, >= 1
  int command_start_cycles = 10;   ///< cycles in MONITORING_READY before COMMANDING_WAIT, >= 1
  bool start_commanding = true;    ///< the robot application commands once ready
  int commanding_wait_cycles = 5;  ///< least cycles in COMMANDING_WAIT, >= 1
  int quality_window = 100;        ///< expected replies, 1..kMaxQualityWindow
  int excellent_max_bad = 2;       ///< bad replies in the window for EXCELLENT
  int good_max_bad = 6;            ///< ... for GOOD
  int fair_max_bad = 15;           ///< ... for FAIR
  /// rad/s^2 and rad/s^3 (> 0), position mode: the robot's bounds on the
  /// commanded motion (see the header comment). +inf: not checked; fill them
  /// from Model::acceleration_limits() and Model::jerk_limits() where the
  /// emulator stands for a modelled robot.
  JointVector acceleration_limit = JointVector::Constant(std::numeric_limits<double>::infinity());
  JointVector jerk_limit = JointVector::Constant(std::numeric_limits<double>::infinity());
};

// clang-format off
/// Why the robot aborted commanding.
enum class AbortReason : std::uint8_t {
  kNone = 0,
  kQuality,             ///< connection quality fell below GOOD while commanding
  kNonFiniteCommand,    ///< NaN/Inf in the commanded position or torque
  kMissingTorque,       ///< torque mode, and a reply carried no torques
  kJointLimit,          ///< commanded position outside the joint limits
  kIllegalAxisDelta,    ///< the command jumped more than max_axis_delta from the IPO position
  kCommandFarFromIpo,   ///< COMMANDING_WAIT: the command is not the IPO position (ipo_tolerance)
  kPositionDrift,       ///< torque mode: the commanded position drifted from the measured one
  kMotionLimit,         ///< position mode: the commanded acceleration or jerk beyond its bound
  kCount
};
// clang-format on

inline constexpr std::string_view kAbortReasonMessages[] = {
    "none",
    "connection quality below GOOD while commanding",
    "commanded position or torque is not finite",
    "torque mode: reply without torques",
    "commanded position outside the joint limits",
    "illegal axis delta: command jumped from the IPO position",
    "first commands not at the IPO position",
    "torque mode: commanded position drifted from the measured position",
    "commanded joint acceleration or jerk beyond its limit",
};
static_assert(sizeof(kAbortReasonMessages) / sizeof(kAbortReasonMessages[0]) ==
              static_cast<std::size_t>(AbortReason::kCount));
constexpr std::string_view message(AbortReason r) noexcept {
  return kAbortReasonMessages[static_cast<std::size_t>(r)];
}

/// How the robot classed one reply it received.
enum class ReplyClass : std::uint8_t {
  kOnTime,      ///< answers the current sample, before the deadline
  kLate,        ///< answers an earlier sample: too late, ignored
  kDuplicate,   ///< a second reply to the current sample: ignored
  kUnexpected,  ///< no reply was expected to that sample (IDLE, multiplier, future sequence)
};

/// Outcome of the reply to one cycle's sample.
enum class ReplyOutcome : std::uint8_t {
  kNotExpected,  ///< nothing sent, IDLE, or not a multiplier cycle
  kOnTime,
  kLate,     ///< set afterwards, when the late reply turns up
  kMissing,  ///< no valid reply before the deadline
};

/// What end_cycle() reports about the cycle just finished.
template <int N>
struct RobotCycleRecord {
  std::int64_t cycle = 0;
  SessionState session = SessionState::kIdle;            ///< during the cycle (as sent)
  ConnectionQuality quality = ConnectionQuality::kPoor;  ///< as sent
  bool sample_sent = false;
  ReplyOutcome reply = ReplyOutcome::kNotExpected;
  bool command_accepted = false;
  RobotCommand<N> accepted;                ///< valid when command_accepted
  AbortReason abort = AbortReason::kNone;  ///< raised this cycle
  /// kMotionLimit: the joint (0-based), the bound and the value it broke
  MotionLimitViolation motion_violation{};
  SessionState next_session = SessionState::kIdle;
  ConnectionQuality next_quality = ConnectionQuality::kPoor;
};

struct EmulatorCounters {
  std::uint64_t cycles = 0;
  std::uint64_t samples_sent = 0;
  std::uint64_t replies_expected = 0;
  std::uint64_t replies_on_time = 0;
  std::uint64_t replies_late = 0;     ///< expected replies that came after their deadline
  std::uint64_t replies_missing = 0;  ///< expected replies that never came (not late)
  std::uint64_t duplicates = 0;
  std::uint64_t unexpected = 0;
  std::uint64_t corrupt = 0;  ///< datagrams that failed to decode
  std::uint64_t aborts = 0;
};

template <int N>
class RobotEmulator {
 public:
  using JointVector = Eigen::Matrix<double, N, 1>;
  using Config = EmulatorConfig<N>;

  /// `plant` must outlive the emulator. Call configure() before the first cycle.
  explicit RobotEmulator(RobotPlant<N>& plant) : plant_(plant) {}

  /// Validates `c` (throws std::invalid_argument naming the field and value)
  /// and resets the emulator to cycle 0, IDLE, the plant at initial_position.
  void configure(const Config& c) {
    validate(c);
    config_ = c;
    configured_ = true;
    reset();
  }

  /// Back to cycle 0 with the configured settings (plant reset too).
  void reset() {
    if (!configured_) throw_logic_error("RobotEmulator::reset before configure");
    plant_.reset(config_.initial_position);
    state_ = SessionState::kIdle;
    quality_ = ConnectionQuality::kPoor;
    cycle_ = 0;
    state_cycles_ = 0;
    good_cycles_ = 0;
    commanding_requested_ = config_.start_commanding;
    abort_reason_ = AbortReason::kNone;
    motion_violation_ = MotionLimitViolation{};
    motion_history_ = 0;
    motion_velocity_.setZero();
    motion_acceleration_.setZero();
    ipo_.setZero();
    counters_ = EmulatorCounters{};
    window_size_ = 0;
    window_head_ = 0;
    window_missing_ = 0;
    window_late_ = 0;
    sending_ = false;
    expecting_ = false;
    got_reply_ = false;
  }

  /// The robot application asks for commanding again (after an abort, or
  /// when configured with start_commanding = false).
  void request_commanding() noexcept { commanding_requested_ = true; }

  /// Starts cycle cycle(): builds its sample. `sending` false: the robot
  /// stalls (the sample is not sent and no reply is expected).
  void begin_cycle(bool sending) noexcept {
    sending_ = sending;
    got_reply_ = false;
    sample_ = RobotSample<N>{};
    plant_.measure(sample_);
    sample_.session = state_;
    sample_.quality = quality_;
    sample_.command_mode = config_.command_mode;
    sample_.sample_time = period_s();
    sample_.receive_multiplier = static_cast<std::uint8_t>(config_.receive_multiplier);
    sample_.ipo_valid = commanding();
    sample_.ipo_position = commanding() ? ipo_ : JointVector::Zero();
    sample_.sequence = static_cast<std::uint32_t>(cycle_);
    sample_.robot_time_ns = cycle_ * period_ns();
    expecting_ = sending && state_ != SessionState::kIdle &&
                 sample_.sequence % static_cast<std::uint32_t>(config_.receive_multiplier) == 0;
    if (sending) ++counters_.samples_sent;
  }

  /// The sample of the current cycle (valid after begin_cycle). Transports
  /// send a copy (fault injection alters the copy only).
  const RobotSample<N>& sample() const noexcept { return sample_; }

  /// A reply reached the robot before the deadline of the current cycle.
  ReplyClass receive(const RobotCommand<N>& c) noexcept {
    const auto current = static_cast<std::uint32_t>(cycle_);
    if (c.sequence == current) {
      if (!expecting_) {
        ++counters_.unexpected;
        return ReplyClass::kUnexpected;
      }
      if (got_reply_) {
        ++counters_.duplicates;
        return ReplyClass::kDuplicate;
      }
      got_reply_ = true;
      reply_ = c;
      return ReplyClass::kOnTime;
    }
    const std::uint32_t age = current - c.sequence;  // wraps: future sequences look very old
    if (age > 0 && age <= static_cast<std::uint32_t>(kMaxQualityWindow) * 255u &&
        reclassify_late(c.sequence)) {
      return ReplyClass::kLate;
    }
    ++counters_.unexpected;
    return ReplyClass::kUnexpected;
  }

  /// A datagram reached the robot but failed to decode.
  void note_corrupt() noexcept { ++counters_.corrupt; }

  /// Ends the current cycle (see the header comment) and moves to the next.
  RobotCycleRecord<N> end_cycle() noexcept {
    RobotCycleRecord<N> r;
    r.cycle = cycle_;
    r.session = state_;
    r.quality = quality_;
    r.sample_sent = sending_;
    const SessionState during = state_;
    if (expecting_) {
      ++counters_.replies_expected;
      if (got_reply_) {
        ++counters_.replies_on_time;
        r.reply = ReplyOutcome::kOnTime;
        push_window(false);
      } else {
        ++counters_.replies_missing;
        r.reply = ReplyOutcome::kMissing;
        push_window(true);
      }
    }
    const RobotCommand<N>* accepted = nullptr;
    if (commanding() && got_reply_) {
      MotionLimitViolation violation;
      const AbortReason why = check(reply_, violation);
      if (why != AbortReason::kNone) {
        if (why == AbortReason::kMotionLimit) {
          motion_violation_ = violation;
          r.motion_violation = violation;
        }
        abort(why);
        r.abort = why;
      } else {
        accepted = &reply_;
        record_motion(reply_.position);
        ipo_ = reply_.position;
        r.command_accepted = true;
        r.accepted = reply_;
      }
    } else if (commanding() && expecting_) {
      motion_history_ = 0;  // the robot holds by itself: the history restarts
    }
    quality_ = window_quality();
    ++state_cycles_;
    switch (state_) {
      case SessionState::kIdle:
        if (state_cycles_ >= config_.idle_cycles) {
          open_window();
          quality_ = window_quality();
          enter(SessionState::kMonitoringWait);
        }
        break;
      case SessionState::kMonitoringWait:
        good_cycles_ = quality_ >= ConnectionQuality::kGood ? good_cycles_ + 1 : 0;
        if (good_cycles_ >= config_.ready_after_cycles) enter(SessionState::kMonitoringReady);
        break;
      case SessionState::kMonitoringReady:
        if (quality_ < ConnectionQuality::kGood) {
          enter(SessionState::kMonitoringWait);
        } else if (!commanding_requested_) {
          state_cycles_ = 0;  // counts cycles with the request pending
        } else if (state_cycles_ >= config_.command_start_cycles) {
          commanding_requested_ = false;
          RobotSample<N> m;
          plant_.measure(m);
          enter(SessionState::kCommandingWait);
          ipo_ = m.measured_position;
          motion_history_ = 2;  // at rest
          motion_velocity_.setZero();
          motion_acceleration_.setZero();
        }
        break;
      case SessionState::kCommandingWait:
      case SessionState::kCommandingActive:
        if (quality_ < ConnectionQuality::kGood) {
          abort(AbortReason::kQuality);
          r.abort = AbortReason::kQuality;
        } else if (state_ == SessionState::kCommandingWait && accepted != nullptr &&
                   state_cycles_ >= config_.commanding_wait_cycles) {
          enter(SessionState::kCommandingActive);
        }
        break;
    }
    plant_.advance(accepted, during, period_s());
    r.next_session = state_;
    r.next_quality = quality_;
    ++cycle_;
    ++counters_.cycles;
    return r;
  }

  SessionState state() const noexcept { return state_; }
  ConnectionQuality quality() const noexcept { return quality_; }
  /// The reason of the last abort (kNone if there was none since reset).
  AbortReason abort_reason() const noexcept { return abort_reason_; }
  /// The last kMotionLimit abort's joint (0-based), bound and value (empty if none).
  const MotionLimitViolation& motion_violation() const noexcept { return motion_violation_; }
  /// The cycle begin_cycle() starts next (or the one in progress).
  std::int64_t cycle() const noexcept { return cycle_; }
  /// Valid in COMMANDING_* only: the last accepted command, rad.
  const JointVector& ipo_position() const noexcept { return ipo_; }
  bool commanding() const noexcept {
    return state_ == SessionState::kCommandingWait || state_ == SessionState::kCommandingActive;
  }
  const EmulatorCounters& counters() const noexcept { return counters_; }
  const Config& config() const noexcept { return config_; }
  std::int64_t period_ns() const noexcept { return std::int64_t{config_.period_ms} * 1'000'000; }
  double period_s() const noexcept { return config_.period_ms * 1e-3; }
  /// Bad (missing, late) replies in the quality window.
  int window_missing() const noexcept { return window_missing_; }
  int window_late() const noexcept { return window_late_; }

 private:
  static void fail(const std::string& field, const std::string& why, const std::string& got) {
    throw_invalid_argument("EmulatorConfig." + field + " " + why + " (got " + got + ")");
  }
  static void validate(const Config& c) {
    if (c.period_ms < 1)
      fail("period_ms", "must be a whole number of ms >= 1", std::to_string(c.period_ms));
    if (c.receive_multiplier < 1 || c.receive_multiplier > 255) {
      fail("receive_multiplier", "must be in 1..255", std::to_string(c.receive_multiplier));
    }
    if (c.command_mode != ClientCommandMode::kPosition &&
        c.command_mode != ClientCommandMode::kTorque) {
      fail("command_mode", "must be kPosition or kTorque", std::string(name(c.command_mode)));
    }
    for (int i = 0; i < N; ++i) {
      const std::string j = "[" + std::to_string(i) + "]";
      if (!std::isfinite(c.position_min[i]) || !std::isfinite(c.position_max[i]) ||
          !(c.position_min[i] < c.position_max[i])) {
        fail("position_min" + j + "/position_max" + j, "must be finite with min < max",
             std::to_string(c.position_min[i]) + ", " + std::to_string(c.position_max[i]));
      }
      if (!(c.initial_position[i] >= c.position_min[i] &&
            c.initial_position[i] <= c.position_max[i])) {
        fail("initial_position" + j, "must lie within the position limits",
             std::to_string(c.initial_position[i]));
      }
    }
    const auto positive = [](double v, const char* field) {
      if (!(v > 0.0) || !std::isfinite(v)) fail(field, "must be finite and > 0", std::to_string(v));
    };
    positive(c.max_axis_delta, "max_axis_delta");
    positive(c.ipo_tolerance, "ipo_tolerance");
    positive(c.torque_position_tolerance, "torque_position_tolerance");
    for (int i = 0; i < N; ++i) {
      const std::string j = "[" + std::to_string(i) + "]";
      if (!(c.acceleration_limit[i] > 0.0)) {
        fail("acceleration_limit" + j, "must be > 0 rad/s^2 (+inf: not checked)",
             std::to_string(c.acceleration_limit[i]));
      }
      if (!(c.jerk_limit[i] > 0.0)) {
        fail("jerk_limit" + j, "must be > 0 rad/s^3 (+inf: not checked)",
             std::to_string(c.jerk_limit[i]));
      }
    }
    if (c.idle_cycles < 1) fail("idle_cycles", "must be >= 1", std::to_string(c.idle_cycles));
    const auto at_least_one = [](int v, const char* field) {
      if (v < 1) fail(field, "must be >= 1", std::to_string(v));
    };
    at_least_one(c.ready_after_cycles, "ready_after_cycles");
    at_least_one(c.command_start_cycles, "command_start_cycles");
    at_least_one(c.commanding_wait_cycles, "commanding_wait_cycles");
    if (c.quality_window < 1 || c.quality_window > kMaxQualityWindow) {
      fail("quality_window", "must be in 1.." + std::to_string(kMaxQualityWindow),
           std::to_string(c.quality_window));
    }
    if (c.excellent_max_bad < 0 || c.good_max_bad < c.excellent_max_bad ||
        c.fair_max_bad < c.good_max_bad || c.fair_max_bad >= c.quality_window) {
      fail("excellent_max_bad/good_max_bad/fair_max_bad",
           "must satisfy 0 <= excellent <= good <= fair < quality_window",
           std::to_string(c.excellent_max_bad) + ", " + std::to_string(c.good_max_bad) + ", " +
               std::to_string(c.fair_max_bad));
    }
  }

  void enter(SessionState s) noexcept {
    state_ = s;
    state_cycles_ = 0;
    good_cycles_ = 0;
  }

  void abort(AbortReason why) noexcept {
    abort_reason_ = why;
    ++counters_.aborts;
    enter(SessionState::kMonitoringWait);
  }

  double step_time() const noexcept { return period_s() * config_.receive_multiplier; }

  /// The motion of position command `q` from the IPO position, against the
  /// history (see the header comment); kNone while the history is too short.
  MotionLimitViolation check_motion(const JointVector& q) const noexcept {
    const double dt = step_time();
    const JointVector v = (q - ipo_) / dt;
    if (motion_history_ == 0) return {};
    // With only the velocity known, the acceleration is checked and the jerk
    // taken as zero (previous acceleration = this one).
    const JointVector a = (v - motion_velocity_) / dt;
    const JointVector& a_previous = motion_history_ >= 2 ? motion_acceleration_ : a;
    return check_joint_motion<N>(motion_velocity_, a_previous, v, config_.acceleration_limit,
                                 config_.jerk_limit, dt);
  }

  void record_motion(const JointVector& q) noexcept {
    const double dt = step_time();
    const JointVector v = (q - ipo_) / dt;
    motion_acceleration_ = (v - motion_velocity_) / dt;
    motion_velocity_ = v;
    motion_history_ = motion_history_ < 2 ? motion_history_ + 1 : 2;
  }

  AbortReason check(const RobotCommand<N>& c, MotionLimitViolation& violation) const noexcept {
    const bool torque_mode = config_.command_mode == ClientCommandMode::kTorque;
    if (!c.position.allFinite() || (c.has_torque && !c.torque.allFinite())) {
      return AbortReason::kNonFiniteCommand;
    }
    if (torque_mode && !c.has_torque) return AbortReason::kMissingTorque;
    if ((c.position.array() < config_.position_min.array()).any() ||
        (c.position.array() > config_.position_max.array()).any()) {
      return AbortReason::kJointLimit;
    }
    const double delta = (c.position - ipo_).cwiseAbs().maxCoeff();
    // In torque mode the robot follows the torques and the position sent must
    // stay with the measured one (kPositionDrift below), not with the IPO.
    if (!torque_mode && delta > config_.max_axis_delta) return AbortReason::kIllegalAxisDelta;
    if (state_ == SessionState::kCommandingWait && delta > config_.ipo_tolerance) {
      return AbortReason::kCommandFarFromIpo;
    }
    if (torque_mode && (c.position - sample_.measured_position).cwiseAbs().maxCoeff() >
                           config_.torque_position_tolerance) {
      return AbortReason::kPositionDrift;
    }
    if (!torque_mode) {
      violation = check_motion(c.position);
      if (violation) return AbortReason::kMotionLimit;
    }
    return AbortReason::kNone;
  }

  // Quality window: a ring of the last quality_window expected replies.
  enum Entry : std::uint8_t { kGoodEntry = 0, kMissingEntry = 1, kLateEntry = 2 };

  void open_window() noexcept {
    window_size_ = config_.quality_window;
    window_head_ = 0;
    for (int i = 0; i < window_size_; ++i) {
      window_[static_cast<std::size_t>(i)] = kMissingEntry;
      window_seq_[static_cast<std::size_t>(i)] = kNoSequence;
    }
    window_missing_ = window_size_;
    window_late_ = 0;
  }

  void push_window(bool missing) noexcept {
    if (window_size_ == 0) return;
    const auto h = static_cast<std::size_t>(window_head_);
    if (window_[h] == kMissingEntry) --window_missing_;
    if (window_[h] == kLateEntry) --window_late_;
    window_[h] = missing ? kMissingEntry : kGoodEntry;
    window_seq_[h] = static_cast<std::int64_t>(static_cast<std::uint32_t>(cycle_));
    if (missing) ++window_missing_;
    window_head_ = (window_head_ + 1) % window_size_;
  }

  /// A late reply to `sequence`: its miss becomes a late reply (true), if
  /// that sample expected a reply and had none.
  bool reclassify_late(std::uint32_t sequence) noexcept {
    for (int k = 1; k <= window_size_; ++k) {
      const auto i = static_cast<std::size_t>((window_head_ - k + window_size_) % window_size_);
      if (window_seq_[i] == kNoSequence) break;
      if (window_seq_[i] != static_cast<std::int64_t>(sequence)) continue;
      if (window_[i] != kMissingEntry) return false;
      window_[i] = kLateEntry;
      --window_missing_;
      ++window_late_;
      --counters_.replies_missing;
      ++counters_.replies_late;
      return true;
    }
    return false;
  }

  ConnectionQuality window_quality() const noexcept {
    if (window_size_ == 0) return ConnectionQuality::kPoor;
    const int bad = window_missing_ + window_late_;
    if (bad <= config_.excellent_max_bad) return ConnectionQuality::kExcellent;
    if (bad <= config_.good_max_bad) return ConnectionQuality::kGood;
    if (bad <= config_.fair_max_bad) return ConnectionQuality::kFair;
    return ConnectionQuality::kPoor;
  }

  static constexpr std::int64_t kNoSequence = -1;

  RobotPlant<N>& plant_;
  Config config_{};
  bool configured_ = false;
  SessionState state_ = SessionState::kIdle;
  ConnectionQuality quality_ = ConnectionQuality::kPoor;
  std::int64_t cycle_ = 0;
  int state_cycles_ = 0;
  int good_cycles_ = 0;
  bool commanding_requested_ = false;
  AbortReason abort_reason_ = AbortReason::kNone;
  MotionLimitViolation motion_violation_{};
  int motion_history_ = 0;  ///< 0: none, 1: velocity known, 2: velocity and acceleration
  JointVector motion_velocity_ = JointVector::Zero();
  JointVector motion_acceleration_ = JointVector::Zero();
  JointVector ipo_ = JointVector::Zero();
  EmulatorCounters counters_{};
  RobotSample<N> sample_{};
  RobotCommand<N> reply_{};
  bool sending_ = false;
  bool expecting_ = false;
  bool got_reply_ = false;
  std::array<std::uint8_t, kMaxQualityWindow> window_{};
  std::array<std::int64_t, kMaxQualityWindow> window_seq_{};
  int window_size_ = 0;
  int window_head_ = 0;
  int window_missing_ = 0;
  int window_late_ = 0;
};

}  // namespace hitflux::port

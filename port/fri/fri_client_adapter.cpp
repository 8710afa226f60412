// FRI callbacks on top of a CycleHandler<7>. Every SDK call is inside a
// try block: the callbacks run inside ClientApplication::step(), which must
// never see an exception from us.
#include "hitflux/port/fri_client_adapter.hpp"

#include <cmath>

#include "hitflux/port/rt_runner.hpp"

namespace hitflux::port {

namespace {

constexpr int kJoints = 7;
static_assert(KUKA::FRI::LBRState::NUMBER_OF_JOINTS == kJoints);

using JointVector = RobotSample<kJoints>::JointVector;

JointVector to_vector(const double* values) noexcept {
  JointVector v;
  for (int j = 0; j < kJoints; ++j) v[j] = values[j];
  return v;
}

bool is_commanding(SessionState s) noexcept {
  return s == SessionState::kCommandingWait || s == SessionState::kCommandingActive;
}

}  // namespace

SessionState from_fri(KUKA::FRI::ESessionState s) noexcept {
  switch (s) {
    case KUKA::FRI::IDLE:
      return SessionState::kIdle;
    case KUKA::FRI::MONITORING_WAIT:
      return SessionState::kMonitoringWait;
    case KUKA::FRI::MONITORING_READY:
      return SessionState::kMonitoringReady;
    case KUKA::FRI::COMMANDING_WAIT:
      return SessionState::kCommandingWait;
    case KUKA::FRI::COMMANDING_ACTIVE:
      return SessionState::kCommandingActive;
    default:
      return SessionState::kIdle;
  }
}

ConnectionQuality from_fri(KUKA::FRI::EConnectionQuality q) noexcept {
  switch (q) {
    case KUKA::FRI::POOR:
      return ConnectionQuality::kPoor;
    case KUKA::FRI::FAIR:
      return ConnectionQuality::kFair;
    case KUKA::FRI::GOOD:
      return ConnectionQuality::kGood;
    case KUKA::FRI::EXCELLENT:
      return ConnectionQuality::kExcellent;
    default:
      return ConnectionQuality::kPoor;
  }
}

ClientCommandMode from_fri(KUKA::FRI::EClientCommandMode m) noexcept {
  switch (m) {
    case KUKA::FRI::NO_COMMAND_MODE:
      return ClientCommandMode::kNoCommand;
#if FRI_CLIENT_VERSION_MAJOR >= 2
    case KUKA::FRI::JOINT_POSITION:
      return ClientCommandMode::kPosition;
    case KUKA::FRI::CARTESIAN_POSE:
      return ClientCommandMode::kCartesianPose;
#else
    case KUKA::FRI::POSITION:
      return ClientCommandMode::kPosition;
#endif
    case KUKA::FRI::WRENCH:
      return ClientCommandMode::kWrench;
    case KUKA::FRI::TORQUE:
      return ClientCommandMode::kTorque;
    default:
      return ClientCommandMode::kNoCommand;
  }
}

void FriClientAdapter::onStateChange(KUKA::FRI::ESessionState old_state,
                                     KUKA::FRI::ESessionState new_state) noexcept {
  const SessionState to = from_fri(new_state);
  if (!is_commanding(to)) mode_mismatch_ = false;
  handler_.on_session_change(from_fri(old_state), to);
}

void FriClientAdapter::monitor() noexcept { cycle(Phase::kMonitor); }
void FriClientAdapter::waitForCommand() noexcept { cycle(Phase::kWaitForCommand); }
void FriClientAdapter::command() noexcept { cycle(Phase::kCommand); }

bool FriClientAdapter::read_state(bool read_ipo) noexcept {
  try {
    const KUKA::FRI::LBRState& s = robotState();
    sample_.receive_time_ns = monotonic_now_ns();
    sample_.session = from_fri(s.getSessionState());
    sample_.quality = from_fri(s.getConnectionQuality());
    robot_mode_ = from_fri(s.getClientCommandMode());
    sample_.command_mode = mode_mismatch_ ? ClientCommandMode::kNoCommand : robot_mode_;
    sample_.sample_time = s.getSampleTime();
    sample_.receive_multiplier = 1;  // the SDK answers the multiplier itself
    sample_.measured_position = to_vector(s.getMeasuredJointPosition());
    sample_.measured_torque = to_vector(s.getMeasuredTorque());
    sample_.external_torque = to_vector(s.getExternalTorque());
    const std::int64_t t = static_cast<std::int64_t>(s.getTimestampSec()) * 1'000'000'000 +
                           static_cast<std::int64_t>(s.getTimestampNanoSec());
    if (have_robot_time_ && t > last_robot_time_ns_) ++sample_.sequence;
    if (!have_robot_time_ || t > last_robot_time_ns_) last_robot_time_ns_ = t;
    have_robot_time_ = true;
    sample_.robot_time_ns = t;
  } catch (...) {
    ++sdk_exceptions_;
    return false;
  }
  sample_.ipo_valid = false;
  if (read_ipo) {
    try {
      sample_.ipo_position = to_vector(robotState().getIpoJointPosition());
      sample_.ipo_valid = true;
    } catch (...) {
      ++sdk_exceptions_;
    }
  }
  return true;
}

// SDK 2.x throws from setJointPosition outside JOINT_POSITION, WRENCH and
// TORQUE, and from setTorque outside TORQUE; 1.x takes both in any mode.
bool FriClientAdapter::accepts_joint_position() const noexcept {
#if FRI_CLIENT_VERSION_MAJOR >= 2
  return robot_mode_ == ClientCommandMode::kPosition || robot_mode_ == ClientCommandMode::kWrench ||
         robot_mode_ == ClientCommandMode::kTorque;
#else
  return true;
#endif
}
bool FriClientAdapter::accepts_torque() const noexcept {
  return robot_mode_ == ClientCommandMode::kTorque;
}

void FriClientAdapter::write_command() noexcept {
  double values[kJoints];
  bool refused = false;
  if (accepts_joint_position()) {
    try {
      for (int j = 0; j < kJoints; ++j) values[j] = command_.position[j];
      robotCommand().setJointPosition(values);
    } catch (...) {
      ++sdk_exceptions_;
      refused = true;
    }
  } else {
    refused = true;
  }
  if (sample_.command_mode == ClientCommandMode::kTorque && accepts_torque()) {
    try {
      for (int j = 0; j < kJoints; ++j) values[j] = command_.has_torque ? command_.torque[j] : 0.0;
      robotCommand().setTorque(values);
    } catch (...) {
      ++sdk_exceptions_;
      refused = true;
    }
  }
  if (refused) {
    ++rejected_commands_;
    mode_mismatch_ = true;
  }
}

void FriClientAdapter::cycle(Phase phase) noexcept {
  ++cycles_;
  if (!read_state(phase != Phase::kMonitor)) {
    // The state could not be read: repeat the last command (if any) untouched.
    if (phase != Phase::kMonitor && have_command_) write_command();
    status_ = CycleStatus::kRejectedState;
    return;
  }
  RobotCommand<7> next;
  status_ = handler_.on_cycle(sample_, next);
  next.sequence = sample_.sequence;
  command_ = next;
  have_command_ = true;
  if (phase != Phase::kMonitor) write_command();
}

}  // namespace hitflux::port

// SDK-free types of the robot link, owned by hitflux: the FRI session state,
// connection quality and command mode (the same numeric values as KUKA's FRI
// client SDK, ../shared/reference/fri-notes.md), one received robot sample and
// one command. Fixed-size, no heap: every object here may live on the
// real-time path.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string_view>

namespace hitflux::port {

/// FRI's ESessionState (same values).
enum class SessionState : std::uint8_t {
  kIdle = 0,
  kMonitoringWait = 1,
  kMonitoringReady = 2,
  kCommandingWait = 3,
  kCommandingActive = 4,
};

/// FRI's EConnectionQuality (same values); commanding needs kGood or better.
enum class ConnectionQuality : std::uint8_t {
  kPoor = 0,
  kFair = 1,
  kGood = 2,
  kExcellent = 3,
};

/// FRI's EClientCommandMode (same values; kPosition is JOINT_POSITION in SDK 2.x).
enum class ClientCommandMode : std::uint8_t {
  kNoCommand = 0,
  kPosition = 1,
  kWrench = 2,
  kTorque = 3,
  kCartesianPose = 4,
};

constexpr std::string_view name(SessionState s) noexcept {
  switch (s) {
    case SessionState::kIdle:
      return "IDLE";
    case SessionState::kMonitoringWait:
      return "MONITORING_WAIT";
    case SessionState::kMonitoringReady:
      return "MONITORING_READY";
    case SessionState::kCommandingWait:
      return "COMMANDING_WAIT";
    case SessionState::kCommandingActive:
      return "COMMANDING_ACTIVE";
  }
  return "unknown session state";
}
constexpr std::string_view name(ConnectionQuality q) noexcept {
  switch (q) {
    case ConnectionQuality::kPoor:
      return "POOR";
    case ConnectionQuality::kFair:
      return "FAIR";
    case ConnectionQuality::kGood:
      return "GOOD";
    case ConnectionQuality::kExcellent:
      return "EXCELLENT";
  }
  return "unknown connection quality";
}
constexpr std::string_view name(ClientCommandMode m) noexcept {
  switch (m) {
    case ClientCommandMode::kNoCommand:
      return "NO_COMMAND_MODE";
    case ClientCommandMode::kPosition:
      return "POSITION";
    case ClientCommandMode::kWrench:
      return "WRENCH";
    case ClientCommandMode::kTorque:
      return "TORQUE";
    case ClientCommandMode::kCartesianPose:
      return "CARTESIAN_POSE";
  }
  return "unknown command mode";
}

/// One message from the robot, as the client sees it. N joints (7 for an LBR).
template <int N>
struct RobotSample {
  using JointVector = Eigen::Matrix<double, N, 1>;
  SessionState session = SessionState::kIdle;
  ConnectionQuality quality = ConnectionQuality::kPoor;
  ClientCommandMode command_mode = ClientCommandMode::kNoCommand;
  double sample_time = 0.001;  ///< robot send period Ts, s
  /// The robot expects a reply to every receive_multiplier-th message (FRI).
  std::uint8_t receive_multiplier = 1;
  JointVector measured_position = JointVector::Zero();  ///< rad
  JointVector measured_torque = JointVector::Zero();    ///< N m
  JointVector external_torque = JointVector::Zero();    ///< N m (estimated by the robot)
  JointVector ipo_position = JointVector::Zero();       ///< rad, the robot's interpolator
  bool ipo_valid = false;                               ///< false while monitoring
  std::uint32_t sequence = 0;                           ///< robot's message counter
  std::int64_t robot_time_ns = 0;                       ///< robot timestamp
  std::int64_t receive_time_ns = 0;                     ///< local monotonic receive time
};

/// One reply to the robot: positions always (FRI wants them in every mode),
/// torques when the command mode is kTorque.
template <int N>
struct RobotCommand {
  using JointVector = Eigen::Matrix<double, N, 1>;
  JointVector position = JointVector::Zero();  ///< rad
  JointVector torque = JointVector::Zero();    ///< N m (kTorque only)
  bool has_torque = false;
  std::uint32_t sequence = 0;  ///< sequence of the sample it answers
};

}  // namespace hitflux::port

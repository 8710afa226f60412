// KUKA FRI client SDK adapter: an LBRClient whose callbacks convert the SDK's
// LBRState into a RobotSample<7>, run a CycleHandler<7> and write its
// RobotCommand<7> back. Built only with the user's SDK (port/fri/part.cmake);
// handles SDK 1.x (POSITION, getCommandedJointPosition) and 2.x
// (JOINT_POSITION, setters that throw on a command-mode mismatch). No SDK
// exception leaves a callback, and no setter is called in a command mode
// where the SDK would refuse it (its FRIException prints from its constructor).
#pragma once

// KUKA's headers are not self-contained (they use NULL and size_t without
// including their headers): the standard headers come first.
#include <cstddef>
#include <cstdint>

#include <friClientVersion.h>
#include <friLBRClient.h>

#include "hitflux/port/cycle_handler.hpp"
#include "hitflux/port/session.hpp"

namespace hitflux::port {

/// SDK major version this adapter was compiled against.
inline constexpr int kFriClientVersionMajor = FRI_CLIENT_VERSION_MAJOR;
inline constexpr int kFriClientVersionMinor = FRI_CLIENT_VERSION_MINOR;

SessionState from_fri(KUKA::FRI::ESessionState s) noexcept;
ConnectionQuality from_fri(KUKA::FRI::EConnectionQuality q) noexcept;
/// Modes this build of the SDK does not name map to kNoCommand.
ClientCommandMode from_fri(KUKA::FRI::EClientCommandMode m) noexcept;

/// Forwards the SDK's callbacks to a handler. monitor() runs the handler too
/// (so it sees every sample) but writes nothing: the robot ignores commands
/// while monitoring. waitForCommand() and command() write the positions always
/// and the torques in torque mode. The handler must outlive the adapter.
class FriClientAdapter : public KUKA::FRI::LBRClient {
 public:
  explicit FriClientAdapter(CycleHandler<7>& handler) noexcept : handler_(handler) {}

  void onStateChange(KUKA::FRI::ESessionState old_state,
                     KUKA::FRI::ESessionState new_state) noexcept override;
  void monitor() noexcept override;
  void waitForCommand() noexcept override;
  void command() noexcept override;

  /// The last sample given to the handler (sequence synthesised from the robot timestamp).
  [[nodiscard]] const RobotSample<7>& last_sample() const noexcept { return sample_; }
  [[nodiscard]] const RobotCommand<7>& last_command() const noexcept { return command_; }
  [[nodiscard]] CycleStatus last_status() const noexcept { return status_; }
  /// Callbacks since construction.
  [[nodiscard]] std::uint64_t cycles() const noexcept { return cycles_; }
  /// Exceptions the SDK threw inside a callback (all caught).
  [[nodiscard]] std::uint64_t sdk_exceptions() const noexcept { return sdk_exceptions_; }
  /// Commands not written because the robot's command mode does not take
  /// them (2.x), or setters the SDK refused.
  [[nodiscard]] std::uint64_t rejected_commands() const noexcept { return rejected_commands_; }
  /// True from a refused setter until the session leaves the commanding states:
  /// meanwhile samples carry command_mode kNoCommand, so the handler sees a
  /// command-mode mismatch.
  [[nodiscard]] bool mode_mismatch() const noexcept { return mode_mismatch_; }

 private:
  enum class Phase : std::uint8_t { kMonitor, kWaitForCommand, kCommand };
  void cycle(Phase phase) noexcept;
  bool read_state(bool read_ipo) noexcept;
  void write_command() noexcept;
  bool accepts_joint_position() const noexcept;
  bool accepts_torque() const noexcept;

  CycleHandler<7>& handler_;
  RobotSample<7> sample_;
  ClientCommandMode robot_mode_ = ClientCommandMode::kNoCommand;  ///< as the robot reports it
  RobotCommand<7> command_;
  CycleStatus status_ = CycleStatus::kNotCommanding;
  std::int64_t last_robot_time_ns_ = 0;
  bool have_robot_time_ = false;
  bool have_command_ = false;
  bool mode_mismatch_ = false;
  std::uint64_t cycles_ = 0;
  std::uint64_t sdk_exceptions_ = 0;
  std::uint64_t rejected_commands_ = 0;
};

}  // namespace hitflux::port

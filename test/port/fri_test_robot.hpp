// Test seam for the FRI adapter: the robot side of one in-process FRI link. A
// test writes what the robot sends (FriRobotMessage) and reads what the client
// replied (FriClientReply); in between the SDK's own ClientApplication::step()
// decodes the message, runs the LBRClient's callbacks and encodes the reply,
// so a test touches no SDK internals. Each SDK provides its implementation:
// test/port/fake_fri/fri_test_robot_fake.cpp for the fake SDKs; for another
// SDK, HITFLUX_FRI_TEST_ROBOT_SOURCES names one (test/port/fri.cmake), else the
// adapter test runs its robot-free cases only.
#pragma once

#include <cstddef>

#include <friLBRClient.h>

#include <memory>

namespace hitflux::test {

struct FriRobotMessage {
  int session_state = 0;  ///< KUKA::FRI::ESessionState
  int quality = 0;        ///< KUKA::FRI::EConnectionQuality
  int command_mode = 0;   ///< KUKA::FRI::EClientCommandMode
  int send_period_ms = 1;
  unsigned sequence = 0;
  unsigned timestamp_sec = 0;
  unsigned timestamp_nanosec = 0;
  // Fields the robot may leave out of a message.
  bool has_measured_position = true;
  bool has_measured_torque = true;
  bool has_external_torque = true;
  bool has_ipo_position = false;
  double measured_position[7] = {};
  double measured_torque[7] = {};
  double external_torque[7] = {};
  double ipo_position[7] = {};
};

struct FriClientReply {
  bool has_joint_position = false;
  double joint_position[7] = {};
  bool has_torque = false;
  double torque[7] = {};
};

class FriTestRobot {
 public:
  explicit FriTestRobot(KUKA::FRI::LBRClient& client);
  ~FriTestRobot();
  FriTestRobot(const FriTestRobot&) = delete;
  FriTestRobot& operator=(const FriTestRobot&) = delete;

  /// One message through ClientApplication::step(); returns step()'s result.
  /// `reply` is what the client sent back (unchanged when it sent nothing).
  bool exchange(const FriRobotMessage& message, FriClientReply& reply);
  /// One message whose framing is broken (a wrong CRC in 2.x, a wrong size in 1.x).
  bool exchange_corrupt(const FriRobotMessage& message);
  /// Replies the client has sent since construction.
  int replies() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hitflux::test

// FRI adapter against an FRI client SDK (the fake SDKs 1.15 and 2.7 of
// test/port/fake_fri, or a user's SDK), through the SDK's public API only:
// the enum mapping, the SDK's UdpConnection timeout, hitflux's poll-based
// connection (stop flag, round limit, deadline within one poll slice) and,
// where the SDK provides the robot-side seam (fri_test_robot.hpp), whole
// messages through ClientApplication::step(): state conversion field by
// field, the IPO position read only while commanding, stale fields, the
// sequence synthesised from the robot timestamp, positions and torques
// written per mode and callback, setters the SDK would refuse not called (no
// FRIException text), broken framing dropped.
#include <doctest/doctest.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>

#include <friUdpConnection.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <unistd.h>

#include "hitflux/port/fri_client_adapter.hpp"
#include "hitflux/port/fri_udp_connection.hpp"
#include "hitflux/port/rt_runner.hpp"

#if HITFLUX_FRI_TEST_ROBOT
#include "fri_test_robot.hpp"
#endif

namespace {

namespace fri = KUKA::FRI;
using hitflux::port::ClientCommandMode;
using hitflux::port::ConnectionQuality;
using hitflux::port::CycleStatus;
using hitflux::port::FriClientAdapter;
using hitflux::port::RobotCommand;
using hitflux::port::RobotSample;
using hitflux::port::SessionState;
using Clock = std::chrono::steady_clock;

/// A UDP port of this test: the SDK versions' builds run side by side, each on its own ports.
constexpr int test_port(int n) { return n + 10 * FRI_CLIENT_VERSION_MAJOR; }

#if FRI_CLIENT_VERSION_MAJOR >= 2
constexpr fri::EClientCommandMode kFriPosition = fri::JOINT_POSITION;
#else
constexpr fri::EClientCommandMode kFriPosition = fri::POSITION;
#endif

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

}  // namespace

TEST_CASE("SDK enums map to hitflux's by value") {
  using hitflux::port::from_fri;
  CHECK(from_fri(fri::IDLE) == SessionState::kIdle);
  CHECK(from_fri(fri::MONITORING_WAIT) == SessionState::kMonitoringWait);
  CHECK(from_fri(fri::MONITORING_READY) == SessionState::kMonitoringReady);
  CHECK(from_fri(fri::COMMANDING_WAIT) == SessionState::kCommandingWait);
  CHECK(from_fri(fri::COMMANDING_ACTIVE) == SessionState::kCommandingActive);
  CHECK(from_fri(fri::POOR) == ConnectionQuality::kPoor);
  CHECK(from_fri(fri::FAIR) == ConnectionQuality::kFair);
  CHECK(from_fri(fri::GOOD) == ConnectionQuality::kGood);
  CHECK(from_fri(fri::EXCELLENT) == ConnectionQuality::kExcellent);
  CHECK(from_fri(fri::NO_COMMAND_MODE) == ClientCommandMode::kNoCommand);
  CHECK(from_fri(kFriPosition) == ClientCommandMode::kPosition);
  CHECK(from_fri(fri::WRENCH) == ClientCommandMode::kWrench);
  CHECK(from_fri(fri::TORQUE) == ClientCommandMode::kTorque);
#if FRI_CLIENT_VERSION_MAJOR >= 2
  CHECK(from_fri(fri::CARTESIAN_POSE) == ClientCommandMode::kCartesianPose);
#endif
  CHECK(hitflux::port::kFriClientVersionMajor == FRI_CLIENT_VERSION_MAJOR);
}

TEST_CASE("the SDK's UdpConnection: a receive timeout returns; hitflux's connection stops") {
  // The SDK's connection with a 30 ms timeout and nobody sending: -1 after the timeout.
  fri::UdpConnection sdk(30);
  REQUIRE(sdk.open(test_port(30271), nullptr));
  char buffer[1500];
  Clock::time_point t = Clock::now();
  CHECK(sdk.receive(buffer, sizeof(buffer)) <= 0);
  const double waited = ms_since(t);
  CHECK(waited >= 29.0);
  CHECK(waited < 1000.0);
  sdk.close();

  std::atomic<bool> stop{false};
  {
    // A stop flag set from elsewhere ends the wait within one 20 ms slice.
    hitflux::port::FriUdpConnection c(stop, 20);
    REQUIRE(c.open(test_port(30272), nullptr));
    std::thread setter([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(60));
      stop.store(true);
    });
    t = Clock::now();
    CHECK(c.receive(buffer, sizeof(buffer)) == -1);
    const double stopped_after = ms_since(t);
    setter.join();
    CHECK(stopped_after >= 59.0);
    CHECK(stopped_after < 60.0 + 20.0 + 50.0);  // one slice, and scheduling slack
    CHECK(c.silent_rounds() >= 2);
    CHECK_FALSE(c.failed());
  }
  stop.store(false);
  {
    // A round limit: five silent slices of 5 ms.
    hitflux::port::FriUdpConnection c(stop, 5);
    REQUIRE(c.open(test_port(30273), nullptr));
    c.set_round_limit(5);
    CHECK(c.receive(buffer, sizeof(buffer)) == -1);
    CHECK(c.rounds() == 5);
    CHECK(c.silent_rounds() == 5);
  }
  {
    // A deadline.
    hitflux::port::FriUdpConnection c(stop, 10);
    REQUIRE(c.open(test_port(30274), nullptr));
    t = Clock::now();
    c.set_deadline(t + std::chrono::milliseconds(35));
    CHECK(c.receive(buffer, sizeof(buffer)) == -1);
    const double ended = ms_since(t);
    CHECK(ended >= 34.0);
    CHECK(ended < 35.0 + 10.0 + 50.0);
  }
  hitflux::port::FriUdpConnection bad(stop, 10);
  CHECK_FALSE(bad.open(0, nullptr));
  CHECK_FALSE(bad.open(test_port(30275), "not an address"));
  CHECK_FALSE(bad.isOpen());
}

#if HITFLUX_FRI_TEST_ROBOT

namespace {

using hitflux::test::FriClientReply;
using hitflux::test::FriRobotMessage;
using hitflux::test::FriTestRobot;

// Records what it is given; commands measured + 0.25 rad and torques 1..7 N m.
class RecordingHandler final : public hitflux::port::CycleHandler<7> {
 public:
  void on_session_change(SessionState f, SessionState t) noexcept override {
    ++changes;
    from = f;
    to = t;
  }
  CycleStatus on_cycle(const RobotSample<7>& s, RobotCommand<7>& c) noexcept override {
    ++cycles;
    sample = s;
    c.position = s.measured_position.array() + 0.25;
    c.has_torque = send_torque;
    for (int j = 0; j < 7; ++j) c.torque[j] = 1.0 + j;
    return CycleStatus::kCommandClamped;
  }
  int cycles = 0;
  int changes = 0;
  SessionState from = SessionState::kIdle, to = SessionState::kIdle;
  RobotSample<7> sample;
  bool send_torque = true;
};

FriRobotMessage message(fri::ESessionState session, fri::EClientCommandMode mode) {
  FriRobotMessage m;
  m.session_state = session;
  m.quality = fri::GOOD;
  m.command_mode = mode;
  m.send_period_ms = 2;
  m.timestamp_sec = 1234;
  m.timestamp_nanosec = 567'000'000;
  m.has_ipo_position = session == fri::COMMANDING_WAIT || session == fri::COMMANDING_ACTIVE;
  // Binary fractions: exact however a compiler evaluates them.
  for (int j = 0; j < 7; ++j) {
    m.measured_position[j] = 0.125 * (j + 1);
    m.measured_torque[j] = 10.0 + j;
    m.external_torque[j] = -1.0 - j;
    m.ipo_position[j] = 0.125 * (j + 1) + 0.0078125;
  }
  return m;
}

/// Runs `f` with stdout going to a file; returns what was printed.
template <class F>
std::string printed_by(F f) {
  std::fflush(stdout);
  char path[] = "/tmp/hitflux_fri_stdout_XXXXXX";
  const int fd = mkstemp(path);
  REQUIRE(fd >= 0);
  const int saved = dup(1);
  dup2(fd, 1);
  f();
  std::fflush(stdout);
  dup2(saved, 1);
  close(saved);
  close(fd);
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::remove(path);
  return text;
}

}  // namespace

TEST_CASE("commanding state converts field by field, IPO included") {
  RecordingHandler h;
  FriClientAdapter a(h);
  FriTestRobot robot(a);
  FriClientReply reply;
  const std::int64_t before = hitflux::port::monotonic_now_ns();
  CHECK(robot.exchange(message(fri::COMMANDING_ACTIVE, kFriPosition), reply));
  const std::int64_t after = hitflux::port::monotonic_now_ns();
  REQUIRE(h.cycles == 1);
  CHECK(h.changes == 1);
  CHECK(h.to == SessionState::kCommandingActive);
  const RobotSample<7>& s = h.sample;
  CHECK(s.session == SessionState::kCommandingActive);
  CHECK(s.quality == ConnectionQuality::kGood);
  CHECK(s.command_mode == ClientCommandMode::kPosition);
  CHECK(s.sample_time == 0.002);
  CHECK(s.receive_multiplier == 1);
  for (int j = 0; j < 7; ++j) {
    CAPTURE(j);
    CHECK(s.measured_position[j] == 0.125 * (j + 1));
    CHECK(s.measured_torque[j] == 10.0 + j);
    CHECK(s.external_torque[j] == -1.0 - j);
    CHECK(s.ipo_position[j] == 0.125 * (j + 1) + 0.0078125);
  }
  CHECK(s.ipo_valid);
  CHECK(s.robot_time_ns == 1234 * 1'000'000'000LL + 567'000'000LL);
  CHECK(s.receive_time_ns >= before);
  CHECK(s.receive_time_ns <= after);
  CHECK(a.last_status() == CycleStatus::kCommandClamped);
  CHECK(a.sdk_exceptions() == 0);
}

TEST_CASE("IPO position read only while commanding; monitoring writes no command") {
  RecordingHandler h;
  FriClientAdapter a(h);
  FriTestRobot robot(a);
  FriClientReply reply;
  const std::string text = printed_by([&] {
    CHECK(robot.exchange(message(fri::MONITORING_READY, kFriPosition), reply));
  });
  CHECK(h.cycles == 1);
  CHECK(h.sample.session == SessionState::kMonitoringReady);
  CHECK_FALSE(h.sample.ipo_valid);
  CHECK_FALSE(reply.has_joint_position);
  CHECK_FALSE(reply.has_torque);
  CHECK(a.sdk_exceptions() == 0);
  CHECK(text.empty());

  CHECK(robot.exchange(message(fri::COMMANDING_WAIT, kFriPosition), reply));
  CHECK(h.changes == 2);
  CHECK(h.from == SessionState::kMonitoringReady);
  CHECK(h.to == SessionState::kCommandingWait);
  CHECK(h.sample.ipo_valid);
  CHECK(h.sample.ipo_position[6] == 0.875 + 0.0078125);
  CHECK(reply.has_joint_position);

  // A commanding message without the IPO field: the SDK's getter throws; caught.
  FriRobotMessage m = message(fri::COMMANDING_ACTIVE, kFriPosition);
  m.has_ipo_position = false;
  CHECK(robot.exchange(m, reply));
  CHECK_FALSE(h.sample.ipo_valid);
  CHECK(a.sdk_exceptions() == 1);
  CHECK(h.cycles == 3);
}

TEST_CASE("a field the robot left out keeps its last value, as the SDK's buffers do") {
  RecordingHandler h;
  FriClientAdapter a(h);
  FriTestRobot robot(a);
  FriClientReply reply;
  CHECK(robot.exchange(message(fri::COMMANDING_ACTIVE, kFriPosition), reply));
  FriRobotMessage m = message(fri::COMMANDING_ACTIVE, kFriPosition);
  m.timestamp_nanosec += 1'000'000;
  m.has_measured_torque = false;
  for (int j = 0; j < 7; ++j) m.measured_torque[j] = 99.0;
  CHECK(robot.exchange(m, reply));
  for (int j = 0; j < 7; ++j) CHECK(h.sample.measured_torque[j] == 10.0 + j);
  CHECK(a.sdk_exceptions() == 0);
}

TEST_CASE("sequence advances with the robot timestamp only") {
  RecordingHandler h;
  FriClientAdapter a(h);
  FriTestRobot robot(a);
  FriClientReply reply;
  FriRobotMessage m = message(fri::COMMANDING_ACTIVE, kFriPosition);
  CHECK(robot.exchange(m, reply));
  const std::uint32_t first = h.sample.sequence;
  m.timestamp_nanosec += 1'000'000;
  CHECK(robot.exchange(m, reply));
  CHECK(h.sample.sequence == first + 1);
  CHECK(robot.exchange(m, reply));  // same timestamp: a repeated message
  CHECK(h.sample.sequence == first + 1);
  m.timestamp_sec += 1;
  m.timestamp_nanosec = 0;  // carries into the seconds
  CHECK(robot.exchange(m, reply));
  CHECK(h.sample.sequence == first + 2);
  m.timestamp_sec -= 1;  // backwards
  CHECK(robot.exchange(m, reply));
  CHECK(h.sample.sequence == first + 2);
  CHECK(a.last_command().sequence == first + 2);
}

TEST_CASE("position mode writes positions only") {
  RecordingHandler h;
  FriClientAdapter a(h);
  FriTestRobot robot(a);
  FriClientReply reply;
  CHECK(robot.exchange(message(fri::COMMANDING_ACTIVE, kFriPosition), reply));
  CHECK(reply.has_joint_position);
  CHECK_FALSE(reply.has_torque);
  for (int j = 0; j < 7; ++j) CHECK(reply.joint_position[j] == 0.125 * (j + 1) + 0.25);
  CHECK(a.rejected_commands() == 0);
}

TEST_CASE("torque mode: torques sent in waitForCommand and command, positions too") {
  RecordingHandler h;
  FriClientAdapter a(h);
  FriTestRobot robot(a);
  FriClientReply reply;
  CHECK(robot.exchange(message(fri::COMMANDING_WAIT, fri::TORQUE), reply));
  CHECK(reply.has_joint_position);
  REQUIRE(reply.has_torque);
  for (int j = 0; j < 7; ++j) CHECK(reply.torque[j] == 1.0 + j);
  reply = FriClientReply{};
  CHECK(robot.exchange(message(fri::COMMANDING_ACTIVE, fri::TORQUE), reply));
  CHECK(reply.has_joint_position);
  CHECK(reply.has_torque);
  // A handler that leaves has_torque false in torque mode: zero torques go out.
  h.send_torque = false;
  CHECK(robot.exchange(message(fri::COMMANDING_ACTIVE, fri::TORQUE), reply));
  REQUIRE(reply.has_torque);
  for (int j = 0; j < 7; ++j) CHECK(reply.torque[j] == 0.0);
  CHECK(reply.joint_position[0] == 0.125 + 0.25);
  CHECK(a.rejected_commands() == 0);
  CHECK(a.sdk_exceptions() == 0);
}

TEST_CASE("wrench mode: joint positions written, no torque") {
  RecordingHandler h;
  FriClientAdapter a(h);
  FriTestRobot robot(a);
  FriClientReply reply;
  CHECK(robot.exchange(message(fri::COMMANDING_ACTIVE, fri::WRENCH), reply));
  CHECK(reply.has_joint_position);
  CHECK_FALSE(reply.has_torque);
  CHECK(a.rejected_commands() == 0);
}

#if FRI_CLIENT_VERSION_MAJOR >= 2
TEST_CASE("2.x: no joint positions in CARTESIAN_POSE mode, no SDK text, a mode mismatch") {
  RecordingHandler h;
  FriClientAdapter a(h);
  FriTestRobot robot(a);
  FriClientReply reply;
  std::string text = printed_by([&] {
    CHECK(robot.exchange(message(fri::COMMANDING_WAIT, fri::CARTESIAN_POSE), reply));
  });
  CHECK(h.sample.command_mode == ClientCommandMode::kCartesianPose);
  CHECK_FALSE(reply.has_joint_position);
  CHECK(a.rejected_commands() == 1);
  CHECK(a.sdk_exceptions() == 0);
  CHECK(a.mode_mismatch());
  CHECK(text.empty());
  text = printed_by([&] {
    CHECK(robot.exchange(message(fri::COMMANDING_ACTIVE, fri::CARTESIAN_POSE), reply));
  });
  CHECK(text.empty());
  CHECK(h.sample.command_mode == ClientCommandMode::kNoCommand);  // the handler sees it
  CHECK(a.rejected_commands() == 2);
  // Leaving the commanding states clears it.
  CHECK(robot.exchange(message(fri::MONITORING_READY, kFriPosition), reply));
  CHECK_FALSE(a.mode_mismatch());
  CHECK(h.sample.command_mode == ClientCommandMode::kPosition);
}
#endif

TEST_CASE("IDLE: no callback, no reply; broken framing: no callback") {
  RecordingHandler h;
  FriClientAdapter a(h);
  FriTestRobot robot(a);
  FriClientReply reply;
  CHECK(robot.exchange(message(fri::IDLE, fri::NO_COMMAND_MODE), reply));
  CHECK(h.cycles == 0);
  CHECK(robot.replies() == 0);
  CHECK_FALSE(robot.exchange_corrupt(message(fri::COMMANDING_ACTIVE, kFriPosition)));
  CHECK(h.cycles == 0);
  CHECK(robot.replies() == 0);
  CHECK(robot.exchange(message(fri::COMMANDING_ACTIVE, kFriPosition), reply));
  CHECK(h.cycles == 1);
  CHECK(robot.replies() == 1);
}

#else
TEST_CASE("robot-side seam") {
  MESSAGE("no robot-side seam (fri_test_robot.hpp) for this SDK: message-level cases skipped");
}
#endif

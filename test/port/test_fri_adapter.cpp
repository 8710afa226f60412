// FRI adapter against the fake SDK (test/port/fake_fri, variant 1.15 or 2.7
// by FRI_CLIENT_VERSION_MAJOR): state conversion field by field, the IPO
// position read only while commanding, the sequence synthesised from the
// robot timestamp, positions and torques written per mode and callback,
// refused setters caught and reported as a command-mode mismatch, nothing
// thrown out of a callback.
#include <doctest/doctest.h>

#include <cstdint>

#include "hitflux/port/fri_client_adapter.hpp"
#include "hitflux/port/rt_runner.hpp"

namespace {

namespace fri = KUKA::FRI;
using hitflux::port::ClientCommandMode;
using hitflux::port::ConnectionQuality;
using hitflux::port::CycleStatus;
using hitflux::port::FriClientAdapter;
using hitflux::port::RobotCommand;
using hitflux::port::RobotSample;
using hitflux::port::SessionState;

#if FRI_CLIENT_VERSION_MAJOR >= 2
constexpr fri::EClientCommandMode kFriPosition = fri::JOINT_POSITION;
#else
constexpr fri::EClientCommandMode kFriPosition = fri::POSITION;
#endif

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

void fill(fri::LBRState& s, fri::ESessionState session, fri::EClientCommandMode mode) {
  s.session_state = session;
  s.quality = fri::GOOD;
  s.command_mode = mode;
  s.sample_time = 0.002;
  s.timestamp_sec = 1234;
  s.timestamp_nanosec = 567'000'000;
  // Binary fractions: exact however a compiler evaluates them (clang folds a * b + c fused).
  for (int j = 0; j < 7; ++j) {
    s.measured_position[j] = 0.125 * (j + 1);
    s.measured_torque[j] = 10.0 + j;
    s.external_torque[j] = -1.0 - j;
    s.ipo_position[j] = 0.125 * (j + 1) + 0.0078125;
  }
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

TEST_CASE("commanding state converts field by field, IPO included") {
  RecordingHandler h;
  FriClientAdapter a(h);
  fill(a.fake_state(), fri::COMMANDING_ACTIVE, kFriPosition);
  const std::int64_t before = hitflux::port::monotonic_now_ns();
  a.command();
  const std::int64_t after = hitflux::port::monotonic_now_ns();
  REQUIRE(h.cycles == 1);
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

TEST_CASE("IPO position is read only while commanding; monitor writes nothing") {
  RecordingHandler h;
  FriClientAdapter a(h);
  fri::LBRState& st = a.fake_state();
  fill(st, fri::MONITORING_READY, kFriPosition);
  a.monitor();
  CHECK(h.cycles == 1);
  CHECK(h.sample.session == SessionState::kMonitoringReady);
  CHECK_FALSE(h.sample.ipo_valid);
  CHECK(st.ipo_reads == 0);
  CHECK(a.fake_command().joint_position_calls == 0);
  CHECK(a.fake_command().torque_calls == 0);
  CHECK(a.sdk_exceptions() == 0);

  st.session_state = fri::COMMANDING_WAIT;
  a.onStateChange(fri::MONITORING_READY, fri::COMMANDING_WAIT);
  CHECK(h.changes == 1);
  CHECK(h.from == SessionState::kMonitoringReady);
  CHECK(h.to == SessionState::kCommandingWait);
  a.waitForCommand();
  CHECK(st.ipo_reads == 1);
  CHECK(h.sample.ipo_valid);
  CHECK(h.sample.ipo_position[6] == st.ipo_position[6]);

  // Called in a state where the SDK refuses the IPO read: caught, not valid.
  st.session_state = fri::MONITORING_WAIT;
  a.command();
  CHECK(st.ipo_reads == 2);
  CHECK_FALSE(h.sample.ipo_valid);
  CHECK(a.sdk_exceptions() == 1);
  CHECK(h.cycles == 3);
}

TEST_CASE("sequence advances with the robot timestamp only") {
  RecordingHandler h;
  FriClientAdapter a(h);
  fri::LBRState& st = a.fake_state();
  fill(st, fri::COMMANDING_ACTIVE, kFriPosition);
  a.command();
  const std::uint32_t first = h.sample.sequence;
  st.timestamp_nanosec += 1'000'000;
  a.command();
  CHECK(h.sample.sequence == first + 1);
  a.command();  // same timestamp: a repeated message
  CHECK(h.sample.sequence == first + 1);
  st.timestamp_sec += 1;
  st.timestamp_nanosec = 0;  // carries into the seconds
  a.command();
  CHECK(h.sample.sequence == first + 2);
  st.timestamp_sec -= 1;  // backwards
  a.command();
  CHECK(h.sample.sequence == first + 2);
  CHECK(a.last_command().sequence == first + 2);
}

TEST_CASE("position mode writes positions only") {
  RecordingHandler h;
  FriClientAdapter a(h);
  fill(a.fake_state(), fri::COMMANDING_ACTIVE, kFriPosition);
  a.command();
  const auto& c = a.fake_command();
  CHECK(c.joint_position_calls == 1);
  CHECK(c.torque_calls == 0);
  for (int j = 0; j < 7; ++j) CHECK(c.joint_position[j] == 0.125 * (j + 1) + 0.25);
}

TEST_CASE("torque mode: torques sent in waitForCommand and command, positions too") {
  RecordingHandler h;
  FriClientAdapter a(h);
  fri::LBRState& st = a.fake_state();
  fill(st, fri::COMMANDING_WAIT, fri::TORQUE);
  a.waitForCommand();
  const auto& c = a.fake_command();
  CHECK(c.joint_position_calls == 1);
  CHECK(c.torque_calls == 1);
  for (int j = 0; j < 7; ++j) CHECK(c.torque[j] == 1.0 + j);
  st.session_state = fri::COMMANDING_ACTIVE;
  a.command();
  CHECK(c.joint_position_calls == 2);
  CHECK(c.torque_calls == 2);
  // A handler that leaves has_torque false in torque mode: zero torques go out.
  h.send_torque = false;
  a.command();
  CHECK(c.torque_calls == 3);
  for (int j = 0; j < 7; ++j) CHECK(c.torque[j] == 0.0);
  CHECK(c.joint_position[0] == 0.125 + 0.25);
  CHECK(a.rejected_commands() == 0);
}

TEST_CASE("a refused setter is caught and reported as a command-mode mismatch") {
  RecordingHandler h;
  FriClientAdapter a(h);
  fri::LBRState& st = a.fake_state();
  fill(st, fri::COMMANDING_ACTIVE, kFriPosition);
  a.robotCommand().throw_on_set = true;
  a.command();  // must return normally (a throw would terminate: the callback is noexcept)
  CHECK(a.rejected_commands() == 1);
  CHECK(a.mode_mismatch());
  CHECK(h.sample.command_mode == ClientCommandMode::kPosition);  // seen before the refusal
  a.robotCommand().throw_on_set = false;
  st.timestamp_nanosec += 1'000'000;
  a.command();
  CHECK(h.sample.command_mode == ClientCommandMode::kNoCommand);  // the handler sees it now
  CHECK(a.mode_mismatch());
  // Leaving the commanding states clears it.
  a.onStateChange(fri::COMMANDING_ACTIVE, fri::MONITORING_READY);
  st.session_state = fri::MONITORING_READY;
  CHECK_FALSE(a.mode_mismatch());
  a.monitor();
  CHECK(h.sample.command_mode == ClientCommandMode::kPosition);
}

#if FRI_CLIENT_VERSION_MAJOR >= 2
TEST_CASE("2.x: joint positions in CARTESIAN_POSE mode throw in the SDK; caught and reported") {
  RecordingHandler h;
  FriClientAdapter a(h);
  fri::LBRState& st = a.fake_state();
  fill(st, fri::COMMANDING_WAIT, fri::CARTESIAN_POSE);
  a.waitForCommand();
  CHECK(h.sample.command_mode == ClientCommandMode::kCartesianPose);
  CHECK(a.fake_command().joint_position_calls == 0);
  CHECK(a.rejected_commands() == 1);
  CHECK(a.sdk_exceptions() == 1);
  a.command();
  CHECK(h.sample.command_mode == ClientCommandMode::kNoCommand);
  CHECK(a.rejected_commands() == 2);
  // setTorque outside TORQUE mode would throw too: the adapter never calls it there.
  fill(st, fri::COMMANDING_ACTIVE, fri::WRENCH);
  a.onStateChange(fri::COMMANDING_ACTIVE, fri::IDLE);
  a.command();
  CHECK(a.fake_command().joint_position_calls == 1);
  CHECK(a.fake_command().torque_calls == 0);
  CHECK(a.rejected_commands() == 2);
}
#endif

TEST_CASE("an unreadable state: no handler call, the last command repeated, nothing thrown") {
  RecordingHandler h;
  FriClientAdapter a(h);
  fri::LBRState& st = a.fake_state();
  fill(st, fri::COMMANDING_ACTIVE, kFriPosition);
  a.command();
  REQUIRE(h.cycles == 1);
  st.throw_on_read = true;
  a.monitor();
  a.waitForCommand();
  a.command();
  CHECK(h.cycles == 1);
  CHECK(a.cycles() == 4);
  CHECK(a.last_status() == CycleStatus::kRejectedState);
  CHECK(a.sdk_exceptions() == 3);
  CHECK(a.fake_command().joint_position_calls == 3);  // first command, then repeated twice
  CHECK(a.fake_command().joint_position[3] == 0.5 + 0.25);
}

// Robot emulator on the virtual link: the session state machine, connection
// quality, every abort reason, the receive multiplier, configuration errors.
// Expected cycle numbers are worked out by hand from the documented rules
// (emulator.hpp) and the default configuration.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "emulator_test_support.hpp"
#include "hitflux/port/emulator.hpp"
#include "hitflux/port/virtual_link.hpp"

using namespace hitflux::port;
using hitflux::port::test::kN;
using hitflux::port::test::ScriptedHandler;
using hitflux::port::test::Vec;

namespace {

std::int64_t first_cycle_in(const std::vector<TraceEntry<kN>>& t, SessionState s) {
  for (const auto& e : t) {
    if (e.robot.session == s) return e.robot.cycle;
  }
  return -1;
}
std::int64_t first_cycle_with_quality(const std::vector<TraceEntry<kN>>& t, ConnectionQuality q) {
  for (const auto& e : t) {
    if (e.robot.quality == q) return e.robot.cycle;
  }
  return -1;
}
bool commanding(SessionState s) {
  return s == SessionState::kCommandingWait || s == SessionState::kCommandingActive;
}

// Defaults: idle 1, window 100 (GOOD at <= 6 bad, EXCELLENT at <= 2), ready
// after 10 GOOD cycles, commanding 10 cycles later, COMMANDING_WAIT >= 5.
// Cycle 0 is IDLE; the session opens at its end with 100 misses in the
// window; cycle c >= 1 adds a good reply, so bad = 100 - c at the end of
// cycle c: GOOD at the end of cycle 94 (shown from 95), EXCELLENT at the end
// of 98 (shown from 99). GOOD cycles 94..103 -> MONITORING_READY from 104;
// READY cycles 104..113 -> COMMANDING_WAIT from 114; WAIT cycles 114..118 ->
// COMMANDING_ACTIVE from 119.
constexpr std::int64_t kFirstReady = 104;
constexpr std::int64_t kFirstCommandingWait = 114;
constexpr std::int64_t kFirstActive = 119;

}  // namespace

TEST_CASE("a mirroring client takes the session to COMMANDING_ACTIVE on the expected cycle") {
  KinematicPlant<kN> plant;
  RobotEmulator<kN> robot(plant);
  EmulatorConfig<kN> cfg;
  cfg.initial_position << 0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7;
  robot.configure(cfg);
  ScriptedHandler handler;
  VirtualSession<kN> session(robot, handler);
  session.run(300);
  const auto& t = session.trace();
  REQUIRE(t.size() == 300);

  CHECK(t[0].robot.session == SessionState::kIdle);
  CHECK(t[0].client_replies == 0);  // nothing is sent in IDLE
  CHECK(t[0].robot.reply == ReplyOutcome::kNotExpected);
  CHECK(first_cycle_in(t, SessionState::kMonitoringWait) == 1);
  CHECK(first_cycle_with_quality(t, ConnectionQuality::kFair) == 86);  // bad 15 after cycle 85
  CHECK(first_cycle_with_quality(t, ConnectionQuality::kGood) == 95);
  CHECK(first_cycle_with_quality(t, ConnectionQuality::kExcellent) == 99);
  CHECK(first_cycle_in(t, SessionState::kMonitoringReady) == kFirstReady);
  CHECK(first_cycle_in(t, SessionState::kCommandingWait) == kFirstCommandingWait);
  CHECK(first_cycle_in(t, SessionState::kCommandingActive) == kFirstActive);
  CHECK(t.back().robot.session == SessionState::kCommandingActive);
  CHECK(robot.abort_reason() == AbortReason::kNone);
  CHECK(session.client_session() == SessionState::kCommandingActive);

  // Every sample after IDLE got an on-time reply; latencies 100 us each way.
  for (std::size_t k = 1; k < t.size(); ++k) CHECK(t[k].robot.reply == ReplyOutcome::kOnTime);
  // IPO valid exactly while commanding, equal to the measured position on
  // entering COMMANDING_WAIT; receive time = send time + latency.
  for (const auto& s : handler.seen) {
    CHECK(s.ipo_valid == commanding(s.session));
    if (s.sequence == kFirstCommandingWait) CHECK(s.ipo == s.measured);
    CHECK(s.receive_time_ns == std::int64_t{s.sequence} * 1'000'000 + 100'000);
  }
  CHECK((handler.seen.back().measured - cfg.initial_position).norm() == 0.0);
  // Commands are accepted only while commanding.
  for (const auto& e : t) CHECK(e.robot.command_accepted == commanding(e.robot.session));
}

TEST_CASE("start_commanding = false waits in MONITORING_READY for request_commanding()") {
  KinematicPlant<kN> plant;
  RobotEmulator<kN> robot(plant);
  EmulatorConfig<kN> cfg;
  cfg.start_commanding = false;
  robot.configure(cfg);
  ScriptedHandler handler;
  VirtualSession<kN> session(robot, handler);
  session.run(500);
  CHECK(robot.state() == SessionState::kMonitoringReady);
  robot.request_commanding();  // at the start of cycle 500
  session.run(20);
  // READY cycles 500..509 with the request -> WAIT 510..514 -> ACTIVE from 515.
  CHECK(first_cycle_in(session.trace(), SessionState::kCommandingWait) == 510);
  CHECK(first_cycle_in(session.trace(), SessionState::kCommandingActive) == 515);
}

namespace {

struct AbortRun {
  KinematicPlant<kN> plant;
  RobotEmulator<kN> robot{plant};
  ScriptedHandler handler;
  std::vector<TraceEntry<kN>> trace;

  void run(EmulatorConfig<kN> cfg, int cycles) {
    robot.configure(cfg);
    VirtualSession<kN> s(robot, handler);
    s.run(cycles);
    trace = s.trace();
  }
};

void check_abort_at(const AbortRun& r, std::int64_t cycle, AbortReason why) {
  const auto& e = r.trace[static_cast<std::size_t>(cycle)];
  CHECK(commanding(e.robot.session));
  CHECK(e.robot.abort == why);
  CHECK_FALSE(e.robot.command_accepted);
  CHECK(e.robot.next_session == SessionState::kMonitoringWait);
  CHECK(r.robot.abort_reason() == why);
  CHECK(r.robot.counters().aborts == 1);
  // Only one abort, no restart without request_commanding().
  for (std::size_t k = static_cast<std::size_t>(cycle) + 1; k < r.trace.size(); ++k) {
    CHECK_FALSE(commanding(r.trace[k].robot.session));
    CHECK(r.trace[k].robot.abort == AbortReason::kNone);
  }
  for (std::size_t k = 0; k < static_cast<std::size_t>(cycle); ++k) {
    CHECK(r.trace[k].robot.abort == AbortReason::kNone);
  }
}

}  // namespace

TEST_CASE("each abort reason") {
  EmulatorConfig<kN> cfg;
  const std::int64_t at = 150;  // COMMANDING_ACTIVE from 119

  SUBCASE("illegal axis delta") {
    AbortRun r;
    r.handler.act_at = at;
    r.handler.offset[3] = 0.02;  // > max_axis_delta 0.01
    r.run(cfg, 400);
    check_abort_at(r, at, AbortReason::kIllegalAxisDelta);
  }
  SUBCASE("a step just under max_axis_delta is accepted") {
    AbortRun r;
    r.handler.act_at = at;
    r.handler.offset[3] = 0.0099;
    r.run(cfg, 400);
    CHECK(r.robot.counters().aborts == 0);
    CHECK(r.trace[at].robot.command_accepted);
    CHECK(r.trace[at].robot.accepted.position[3] == doctest::Approx(0.0099).epsilon(1e-12));
    CHECK(r.robot.state() == SessionState::kCommandingActive);
  }
  SUBCASE("NaN command") {
    AbortRun r;
    r.handler.act_at = at;
    r.handler.nan_at_act = true;
    r.run(cfg, 400);
    check_abort_at(r, at, AbortReason::kNonFiniteCommand);
  }
  SUBCASE("joint limit") {
    cfg.initial_position[1] = cfg.position_max[1] - 0.005;
    AbortRun r;
    r.handler.act_at = at;
    r.handler.offset[1] = 0.008;  // within the axis delta, beyond the limit
    r.run(cfg, 400);
    check_abort_at(r, at, AbortReason::kJointLimit);
  }
  SUBCASE("first commands not at the IPO position") {
    AbortRun r;
    r.handler.act_at = kFirstCommandingWait + 1;
    r.handler.offset[0] = 0.005;  // > ipo_tolerance 1e-3, < max_axis_delta
    r.run(cfg, 400);
    check_abort_at(r, kFirstCommandingWait + 1, AbortReason::kCommandFarFromIpo);
  }
  SUBCASE("torque mode: a reply without torques") {
    cfg.command_mode = ClientCommandMode::kTorque;
    AbortRun r;
    r.handler.torque = true;
    r.handler.act_at = at;
    r.handler.drop_torque_from_act = true;
    r.run(cfg, 400);
    check_abort_at(r, at, AbortReason::kMissingTorque);
  }
  SUBCASE("torque mode: no torques while monitoring is fine, commanding needs them") {
    cfg.command_mode = ClientCommandMode::kTorque;
    AbortRun r;
    r.handler.torque = false;
    r.run(cfg, 400);
    check_abort_at(r, kFirstCommandingWait, AbortReason::kMissingTorque);
  }
  SUBCASE("torque mode: commanded position drifts from the measured one") {
    cfg.command_mode = ClientCommandMode::kTorque;
    AbortRun r;
    r.handler.torque = true;
    r.handler.act_at = at;
    r.handler.ramp_per_cycle = 0.004;  // each step within max_axis_delta
    r.run(cfg, 400);
    // The command at cycle at + j is 0.004 (j + 1) from the (held) measured
    // position: beyond 0.05 first at j = 12.
    check_abort_at(r, at + 12, AbortReason::kPositionDrift);
  }
  SUBCASE("quality below GOOD while commanding: a burst of 10 lost replies") {
    FaultPlan plan;
    plan.to_robot.burst_at = at - 1;  // reply index: cycle 0 had none, so reply k answers cycle k+1
    plan.to_robot.burst_length = 10;
    FaultInjector faults(plan);
    KinematicPlant<kN> plant;
    RobotEmulator<kN> robot(plant);
    robot.configure(cfg);
    ScriptedHandler handler;
    VirtualSession<kN> s(robot, handler, {}, &faults);
    s.run(400);
    const auto& t = s.trace();
    for (std::int64_t k = at; k < at + 10; ++k) {
      CHECK(t[static_cast<std::size_t>(k)].robot.reply == ReplyOutcome::kMissing);
    }
    // Window all good before; bad 7 (> good_max_bad 6) at the end of cycle at + 6.
    CHECK(t[at + 5].robot.next_quality == ConnectionQuality::kGood);
    CHECK(t[at + 6].robot.next_quality == ConnectionQuality::kFair);
    CHECK(t[at + 6].robot.abort == AbortReason::kQuality);
    CHECK(t[at + 6].robot.next_session == SessionState::kMonitoringWait);
    CHECK(robot.counters().aborts == 1);
    for (std::size_t k = at + 7; k < t.size(); ++k) CHECK_FALSE(commanding(t[k].robot.session));
    // Quality recovers (window slides past the burst) but commanding stays off...
    CHECK(robot.state() == SessionState::kMonitoringReady);
    // ... until the robot application asks again.
    robot.request_commanding();
    s.run(100);
    CHECK(robot.state() == SessionState::kCommandingActive);
    CHECK(robot.counters().aborts == 1);
  }
  SUBCASE("a burst of 5 lost replies degrades quality but keeps commanding") {
    FaultPlan plan;
    plan.to_robot.burst_at = at - 1;
    plan.to_robot.burst_length = 5;
    FaultInjector faults(plan);
    KinematicPlant<kN> plant;
    RobotEmulator<kN> robot(plant);
    robot.configure(cfg);
    ScriptedHandler handler;
    VirtualSession<kN> s(robot, handler, {}, &faults);
    s.run(400);
    const auto& t = s.trace();
    // Bad replies in the window: 2 at the end of cycle at + 1, 3 at at + 2, 5 at at + 4.
    CHECK(t[at + 1].robot.next_quality == ConnectionQuality::kExcellent);
    CHECK(t[at + 2].robot.next_quality == ConnectionQuality::kGood);
    CHECK(t[at + 4].robot.next_quality == ConnectionQuality::kGood);
    CHECK(robot.counters().aborts == 0);
    CHECK(robot.state() == SessionState::kCommandingActive);
    // Missing commands hold the IPO position and the plant.
    CHECK_FALSE(t[at].robot.command_accepted);
  }
}

TEST_CASE("late replies count for quality and are not used") {
  // Client processing 950 us: the reply arrives 1.15 ms after the send, after
  // the next send deadline, every cycle.
  KinematicPlant<kN> plant;
  RobotEmulator<kN> robot(plant);
  robot.configure(EmulatorConfig<kN>{});
  ScriptedHandler handler;
  VirtualSession<kN> s(robot, handler, {100'000, 950'000});
  s.run(300);
  const auto& t = s.trace();
  for (std::size_t k = 1; k + 1 < t.size(); ++k) CHECK(t[k].robot.reply == ReplyOutcome::kLate);
  CHECK(t.back().robot.reply == ReplyOutcome::kMissing);  // its reply is still in flight
  CHECK(robot.state() == SessionState::kMonitoringWait);
  CHECK(robot.quality() == ConnectionQuality::kPoor);
  CHECK(robot.window_late() == 100 - 1);
  CHECK(robot.counters().replies_on_time == 0);
}

TEST_CASE("receive multiplier: a reply to every m-th sample") {
  KinematicPlant<kN> plant;
  RobotEmulator<kN> robot(plant);
  EmulatorConfig<kN> cfg;
  cfg.receive_multiplier = 3;
  robot.configure(cfg);
  ScriptedHandler handler;
  VirtualSession<kN> s(robot, handler);
  s.run(400);
  const auto& t = s.trace();
  for (std::size_t k = 1; k < t.size(); ++k) {
    const bool expected = k % 3 == 0;
    CHECK(t[k].client_samples == 1);
    CHECK(t[k].client_replies == (expected ? 1 : 0));
    CHECK(t[k].robot.reply == (expected ? ReplyOutcome::kOnTime : ReplyOutcome::kNotExpected));
  }
  // Good replies come at cycles 3, 6, ...: the 94th at cycle 282 (GOOD at its
  // end), READY from 292, WAIT from 302, ACTIVE after WAIT cycle 306 (>= 5
  // cycles and a reply in it), so from 307.
  CHECK(first_cycle_in(t, SessionState::kMonitoringReady) == 292);
  CHECK(first_cycle_in(t, SessionState::kCommandingWait) == 302);
  CHECK(first_cycle_in(t, SessionState::kCommandingActive) == 307);
}

TEST_CASE("the robot stops expecting replies in IDLE and ignores unexpected ones") {
  KinematicPlant<kN> plant;
  RobotEmulator<kN> robot(plant);
  robot.configure(EmulatorConfig<kN>{});
  robot.begin_cycle(true);
  CHECK(robot.sample().session == SessionState::kIdle);
  RobotCommand<kN> c;
  c.sequence = 0;
  CHECK(robot.receive(c) == ReplyClass::kUnexpected);
  c.sequence = 5;  // a future sequence
  CHECK(robot.receive(c) == ReplyClass::kUnexpected);
  const auto r = robot.end_cycle();
  CHECK(r.reply == ReplyOutcome::kNotExpected);
  CHECK(robot.counters().unexpected == 2);
  robot.begin_cycle(true);
  c.sequence = 1;
  CHECK(robot.receive(c) == ReplyClass::kOnTime);
  CHECK(robot.receive(c) == ReplyClass::kDuplicate);
}

TEST_CASE("configuration errors name the field and the value") {
  KinematicPlant<kN> plant;
  RobotEmulator<kN> robot(plant);
  const auto message_of = [&](EmulatorConfig<kN> c) {
    try {
      robot.configure(c);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EmulatorConfig<kN> c;
  c.period_ms = 0;
  CHECK(message_of(c).find("period_ms") != std::string::npos);
  CHECK(message_of(c).find("got 0") != std::string::npos);
  c = {};
  c.receive_multiplier = 256;
  CHECK(message_of(c).find("receive_multiplier") != std::string::npos);
  c = {};
  c.command_mode = ClientCommandMode::kWrench;
  CHECK(message_of(c).find("WRENCH") != std::string::npos);
  c = {};
  c.initial_position[4] = 3.5;
  CHECK(message_of(c).find("initial_position[4]") != std::string::npos);
  c = {};
  c.position_min[2] = 1.0;
  c.position_max[2] = 0.5;
  CHECK(message_of(c).find("position_min[2]") != std::string::npos);
  c = {};
  c.max_axis_delta = -1.0;
  CHECK(message_of(c).find("max_axis_delta") != std::string::npos);
  c = {};
  c.quality_window = kMaxQualityWindow + 1;
  CHECK(message_of(c).find("quality_window") != std::string::npos);
  c = {};
  c.good_max_bad = 1;  // below excellent_max_bad 2
  CHECK(message_of(c).find("good_max_bad") != std::string::npos);
  c = {};
  c.idle_cycles = 0;
  CHECK(message_of(c).find("idle_cycles") != std::string::npos);
  c = {};
  c.acceleration_limit[3] = std::nan("");
  CHECK(message_of(c).find("acceleration_limit[3]") != std::string::npos);
  c = {};
  c.jerk_limit[6] = 0.0;
  CHECK(message_of(c).find("jerk_limit[6]") != std::string::npos);
  CHECK(message_of(EmulatorConfig<kN>{}) == "no exception");
  CHECK_THROWS_AS(KinematicPlant<kN>(-0.1), std::invalid_argument);
  CHECK_THROWS_AS(VirtualLink<kN>(VirtualLinkConfig{-1, 0}), std::invalid_argument);
}

TEST_CASE("kinematic plant lag: first-order approach to the command") {
  KinematicPlant<kN> plant(0.01);
  plant.reset(Vec::Zero());
  RobotCommand<kN> c;
  c.position.setConstant(1.0);
  plant.advance(&c, SessionState::kCommandingActive, 0.001);
  RobotSample<kN> s;
  plant.measure(s);
  CHECK(s.measured_position[0] == doctest::Approx(1.0 - std::exp(-0.1)));
  plant.advance(nullptr, SessionState::kCommandingActive, 0.001);
  RobotSample<kN> s2;
  plant.measure(s2);
  CHECK(s2.measured_position[0] == s.measured_position[0]);
}

namespace {

/// Mirrors the IPO position until COMMANDING_ACTIVE, then steps joint `joint`
/// from the IPO position at a velocity integrated from an acceleration
/// profile (rad/s^2, `acceleration(n)` for the n-th active command) over Ts.
template <class Profile>
class AccelerationScript final : public CycleHandler<kN> {
 public:
  AccelerationScript(int joint, Profile acceleration)
      : joint_(joint), acceleration_(acceleration) {}
  CycleStatus on_cycle(const RobotSample<kN>& s, RobotCommand<kN>& c) noexcept override {
    c.has_torque = false;
    c.torque.setZero();
    if (s.session != SessionState::kCommandingActive) {
      c.position = s.ipo_valid ? s.ipo_position : s.measured_position;
      return CycleStatus::kNotCommanding;
    }
    velocity_ += acceleration_(active_) * kPeriod;
    ++active_;
    c.position = s.ipo_position;
    c.position[joint_] += velocity_ * kPeriod;
    return CycleStatus::kOk;
  }
  int active_commands() const { return active_; }

 private:
  static constexpr double kPeriod = 1e-3;
  int joint_;
  Profile acceleration_;
  double velocity_ = 0.0;
  int active_ = 0;
};

EmulatorConfig<kN> motion_limited_config() {
  EmulatorConfig<kN> cfg;
  cfg.acceleration_limit.setConstant(10.0);  // rad/s^2
  cfg.jerk_limit.setConstant(500.0);         // rad/s^3
  return cfg;
}

}  // namespace

TEST_CASE("position mode: a jump in the commanded acceleration faults, naming the joint") {
  // Joint 3 ramps its acceleration at 250 rad/s^3 (half j_max) to 5 rad/s^2
  // over 20 commands, holds it, and at the 60th command jumps to 9 rad/s^2
  // (a change of 4 rad/s^2 in 1 ms: a jerk of 4000 rad/s^3).
  const auto profile = [](int n) { return n < 20 ? 0.25 * (n + 1) : n < 59 ? 5.0 : 9.0; };
  KinematicPlant<kN> plant;
  RobotEmulator<kN> robot(plant);
  robot.configure(motion_limited_config());
  AccelerationScript<decltype(profile)> script(2, profile);
  VirtualSession<kN> session(robot, script);
  session.run(kFirstActive + 100);
  const std::int64_t at = kFirstActive + 59;
  const auto& e = session.trace()[static_cast<std::size_t>(at)];
  CHECK(e.robot.abort == AbortReason::kMotionLimit);
  CHECK(e.robot.next_session == SessionState::kMonitoringWait);
  CHECK(robot.abort_reason() == AbortReason::kMotionLimit);
  CHECK(robot.counters().aborts == 1);
  CHECK(robot.state() != SessionState::kCommandingActive);
  const hitflux::MotionLimitViolation& m = robot.motion_violation();
  CHECK(m.limit == hitflux::MotionLimit::kJerk);
  CHECK(m.joint == 2);
  CHECK(m.value == doctest::Approx(4000.0).epsilon(1e-6));
  CHECK(m.bound == 500.0);
  CHECK(e.robot.motion_violation.joint == 2);
  for (std::int64_t k = kFirstActive; k < at; ++k) {
    CHECK(session.trace()[static_cast<std::size_t>(k)].robot.command_accepted);
  }
}

TEST_CASE("position mode: an acceleration beyond a_max faults; within the bounds nothing does") {
  // Acceleration ramping at 400 rad/s^3 (within j_max 500): beyond a_max =
  // 10 rad/s^2 at the 26th command (10.4).
  const auto ramp = [](int n) { return 0.4 * (n + 1); };
  KinematicPlant<kN> plant;
  RobotEmulator<kN> robot(plant);
  robot.configure(motion_limited_config());
  AccelerationScript<decltype(ramp)> script(5, ramp);
  VirtualSession<kN> session(robot, script);
  session.run(kFirstActive + 60);
  const hitflux::MotionLimitViolation& m = robot.motion_violation();
  CHECK(robot.abort_reason() == AbortReason::kMotionLimit);
  CHECK(m.limit == hitflux::MotionLimit::kAcceleration);
  CHECK(m.joint == 5);
  CHECK(m.value == doctest::Approx(10.4).epsilon(1e-6));
  CHECK(session.trace()[static_cast<std::size_t>(kFirstActive + 25)].robot.abort ==
        AbortReason::kMotionLimit);

  // The same first 25 commands (up to 10 rad/s^2), then a constant velocity:
  // the acceleration drops from 10 to 0 in one cycle (jerk 10000): fault. A
  // gentle ramp-down instead passes.
  const auto gentle = [](int n) {
    return n < 25 ? 0.4 * (n + 1) : std::max(0.0, 10.0 - 0.4 * (n - 24));
  };
  KinematicPlant<kN> plant2;
  RobotEmulator<kN> robot2(plant2);
  robot2.configure(motion_limited_config());
  AccelerationScript<decltype(gentle)> script2(5, gentle);
  VirtualSession<kN> session2(robot2, script2);
  session2.run(kFirstActive + 300);
  CHECK(robot2.counters().aborts == 0);
  CHECK(robot2.state() == SessionState::kCommandingActive);
  CHECK_FALSE(robot2.motion_violation());
}

TEST_CASE("a missing reply restarts the motion history: the robot held by itself") {
  // About 0.1 rad/s on joint 1, reached and ended within the bounds, then one
  // reply lost: the robot holds for a cycle (velocity 0), and the next
  // command, again 0.1 rad/s from the IPO, is not taken as a jump of the
  // client's command.
  FaultPlan plan;
  plan.to_robot.burst_at = kFirstActive + 100;  // reply packets start at cycle 1
  plan.to_robot.burst_length = 1;
  const auto profile = [](int n) {
    return n < 20 ? 0.25 * (n + 1) : n < 40 ? 5.0 - 0.25 * (n - 19) : 0.0;
  };
  KinematicPlant<kN> plant;
  RobotEmulator<kN> robot(plant);
  robot.configure(motion_limited_config());
  AccelerationScript<decltype(profile)> script(0, profile);
  FaultInjector faults(plan);
  VirtualSession<kN> session(robot, script, VirtualLinkConfig{}, &faults);
  session.run(kFirstActive + 400);
  CHECK(robot.counters().replies_missing == 1);
  CHECK(robot.counters().aborts == 0);
  CHECK(robot.state() == SessionState::kCommandingActive);
}

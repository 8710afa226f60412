// The safety guard and the controller cycle handler, sample by sample: every
// rule of port/include/hitflux/port/safety_guard.hpp, each against values
// worked out here from the limits (not from the guard), plus randomised
// property tests that no command ever leaves the position, step or torque
// limits, nor (position mode) the acceleration and jerk limits in the robot's
// view of the command sequence, whatever the samples and the controller's
// wishes.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <utility>

#include "hitflux/port/controller_cycle.hpp"
#include "hitflux/port/safety_guard.hpp"
#include "hitflux/robots/iiwa7.hpp"

namespace {
using hitflux::port::ClientCommandMode;
using hitflux::port::CycleStatus;
using hitflux::port::GuardConfig;
using hitflux::port::GuardReport;
using hitflux::port::RobotCommand;
using hitflux::port::RobotSample;
using hitflux::port::SafetyGuard;
using hitflux::port::SampleCheck;
using hitflux::port::SessionState;
using Robot = hitflux::robots::iiwa7::Robot;
constexpr int N = 7;
using JointVector = Eigen::Matrix<double, N, 1>;
constexpr double kTs = 0.001;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The iiwa 7's limits; the rules other than acceleration and jerk are
/// checked with those two lifted (+inf), so that a step command shows them
/// alone (the motion limits have their own tests below).
GuardConfig<N> iiwa7_guard(ClientCommandMode mode = ClientCommandMode::kPosition) {
  const hitflux::Model<Robot> model;
  auto config = hitflux::port::guard_config_from(model, kTs, mode);
  config.acceleration_limit.setConstant(std::numeric_limits<double>::infinity());
  config.jerk_limit.setConstant(std::numeric_limits<double>::infinity());
  return config;
}
GuardConfig<N> iiwa7_motion_limited_guard() {
  const hitflux::Model<Robot> model;
  return hitflux::port::guard_config_from(model, kTs, ClientCommandMode::kPosition);
}

RobotSample<N> sample_at(std::uint32_t seq, SessionState session, const JointVector& q,
                         ClientCommandMode mode = ClientCommandMode::kPosition) {
  RobotSample<N> s;
  s.session = session;
  s.command_mode = mode;
  s.quality = hitflux::port::ConnectionQuality::kExcellent;
  s.sample_time = kTs;
  s.sequence = seq;
  s.robot_time_ns = static_cast<std::int64_t>(seq) * 1'000'000;
  s.measured_position = q;
  s.ipo_position = q;
  s.ipo_valid =
      session == SessionState::kCommandingWait || session == SessionState::kCommandingActive;
  return s;
}

struct Cycle {
  CycleStatus status;
  SampleCheck check;
  RobotCommand<N> command;
  GuardReport report;
};

Cycle run(SafetyGuard<N>& guard, const RobotSample<N>& s, const JointVector* position,
          const JointVector* torque = nullptr) {
  Cycle c{};
  c.check = guard.check_sample(s);
  c.status = guard.filter(s, c.check, position, torque, c.command, c.report);
  return c;
}

const JointVector kHome = (JointVector() << -0.6, 0.5, 0.0, -1.9, 0.0, 0.6, 0.0).finished();
}  // namespace

TEST_CASE("guard configure rejects bad limits naming the joint and leaves the guard unchanged") {
  SafetyGuard<N> guard;
  guard.configure(iiwa7_guard());
  auto c = iiwa7_guard();
  c.lower(2) = 1.0;
  c.upper(2) = 1.01;  // narrower than two margins
  CHECK_THROWS_WITH_AS(guard.configure(c), doctest::Contains("joint 3"), std::invalid_argument);
  c = iiwa7_guard();
  c.velocity_limit(5) = -1.0;
  CHECK_THROWS_WITH_AS(guard.configure(c), doctest::Contains("joint 6: velocity_limit"),
                       std::invalid_argument);
  c = iiwa7_guard();
  c.torque_limit(0) = kNaN;
  CHECK_THROWS_WITH_AS(guard.configure(c), doctest::Contains("joint 1: torque_limit"),
                       std::invalid_argument);
  c = iiwa7_guard();
  c.sample_time = 0.0;
  CHECK_THROWS_WITH_AS(guard.configure(c), doctest::Contains("sample_time"), std::invalid_argument);
  // Finite but beyond any robot's period: times a receive multiplier it would
  // make a step of infinite length.
  c.sample_time = 1e308;
  CHECK_THROWS_WITH_AS(guard.configure(c), doctest::Contains("sample_time must be <= 1"),
                       std::invalid_argument);
  c = iiwa7_guard();
  c.command_mode = ClientCommandMode::kWrench;
  CHECK_THROWS_WITH_AS(guard.configure(c), doctest::Contains("WRENCH"), std::invalid_argument);
  CHECK(guard.config().velocity_limit(5) == iiwa7_guard().velocity_limit(5));
  CHECK(guard.config().command_mode == ClientCommandMode::kPosition);
}

TEST_CASE("COMMANDING_WAIT mirrors the IPO position, so the first active command is the robot's") {
  SafetyGuard<N> guard;
  guard.configure(iiwa7_guard());
  auto wait = sample_at(1, SessionState::kCommandingWait, kHome);
  wait.ipo_position = kHome + JointVector::Constant(1e-4);  // the interpolator, not the encoder
  const JointVector far = kHome + JointVector::Constant(0.3);
  const Cycle w = run(guard, wait, &far);
  CHECK(w.status == CycleStatus::kNotCommanding);
  CHECK(w.command.position == wait.ipo_position);
  // Without a valid IPO the measured position is mirrored.
  auto monitoring = sample_at(2, SessionState::kMonitoringReady, kHome);
  CHECK(run(guard, monitoring, &far).command.position == kHome);
  // First COMMANDING_ACTIVE cycle: the controller asks for its own position.
  auto wait2 = sample_at(3, SessionState::kCommandingWait, kHome);
  CHECK(run(guard, wait2, nullptr).command.position == kHome);
  const Cycle a = run(guard, sample_at(4, SessionState::kCommandingActive, kHome), &kHome);
  CHECK(a.status == CycleStatus::kOk);
  CHECK(a.command.position == kHome);
}

TEST_CASE("positions are clamped inside the margin and each step to v_max Ts") {
  const auto config = iiwa7_guard();
  SafetyGuard<N> guard;
  guard.configure(config);
  static_cast<void>(run(guard, sample_at(1, SessionState::kCommandingWait, kHome), nullptr));
  // A small step passes unchanged.
  JointVector small = kHome;
  small(0) += 0.5 * config.velocity_limit(0) * kTs;
  Cycle c = run(guard, sample_at(2, SessionState::kCommandingActive, kHome), &small);
  CHECK(c.status == CycleStatus::kOk);
  CHECK(c.command.position == small);
  // A large one is cut to v_max Ts on every joint, keeping its sign.
  const JointVector base = c.command.position;
  JointVector big = base;
  big(1) += 1.0;
  big(3) -= 1.0;
  c = run(guard, sample_at(3, SessionState::kCommandingActive, kHome), &big);
  CHECK(c.status == CycleStatus::kCommandClamped);
  CHECK(c.report.step_clamped == 2);
  CHECK(c.command.position(1) ==
        doctest::Approx(base(1) + config.velocity_limit(1) * kTs).epsilon(1e-12));
  CHECK(c.command.position(3) ==
        doctest::Approx(base(3) - config.velocity_limit(3) * kTs).epsilon(1e-12));
  // Driving a joint into its limit ends at upper - margin, approached in steps.
  JointVector beyond = kHome;
  beyond(6) = config.upper(6) + 1.0;
  double last = c.command.position(6);
  for (std::uint32_t k = 4; k < 4000; ++k) {
    c = run(guard, sample_at(k, SessionState::kCommandingActive, c.command.position), &beyond);
    REQUIRE(c.command.position(6) - last <= config.velocity_limit(6) * kTs * (1 + 1e-12));
    last = c.command.position(6);
  }
  CHECK(c.command.position(6) == doctest::Approx(config.upper(6) - config.position_margin));
  CHECK(c.report.position_clamped >= 1);
}

TEST_CASE("torques are clamped to the iiwa 7 effort limits; positions follow the measured ones") {
  SafetyGuard<N> guard;
  guard.configure(iiwa7_guard(ClientCommandMode::kTorque));
  const JointVector limits = (JointVector() << 176, 176, 110, 110, 110, 40, 40).finished();
  CHECK(guard.config().torque_limit == limits);
  static_cast<void>(
      run(guard, sample_at(1, SessionState::kCommandingWait, kHome, ClientCommandMode::kTorque),
          nullptr));
  const JointVector huge = JointVector::Constant(1e4);
  JointVector measured = kHome;
  measured(2) += 1e-3;
  const Cycle c = run(
      guard, sample_at(2, SessionState::kCommandingActive, measured, ClientCommandMode::kTorque),
      &kHome, &huge);
  CHECK(c.status == CycleStatus::kCommandClamped);
  CHECK(c.command.has_torque);
  CHECK(c.command.torque == limits);
  CHECK(c.report.torque_clamped == N);
  CHECK(c.command.position == measured);
}

TEST_CASE("torque mode: inside the margin band no torque pushes further towards the limit") {
  SafetyGuard<N> guard;
  guard.configure(iiwa7_guard(ClientCommandMode::kTorque));
  JointVector near_limit = kHome;
  near_limit(5) = guard.config().lower(5) + 0.5 * guard.config().position_margin;
  static_cast<void>(run(
      guard, sample_at(1, SessionState::kCommandingWait, near_limit, ClientCommandMode::kTorque),
      nullptr));
  const JointVector down = JointVector::Constant(-5.0);
  const Cycle c = run(
      guard, sample_at(2, SessionState::kCommandingActive, near_limit, ClientCommandMode::kTorque),
      &kHome, &down);
  CHECK(c.check == SampleCheck::kFresh);
  CHECK(c.command.torque(5) == 0.0);
  CHECK(c.command.torque(4) == -5.0);
  CHECK(c.command.position == near_limit);  // mirrored, not pulled into the band
  const JointVector up = JointVector::Constant(5.0);
  const Cycle d = run(
      guard, sample_at(3, SessionState::kCommandingActive, near_limit, ClientCommandMode::kTorque),
      &kHome, &up);
  CHECK(d.command.torque(5) == 5.0);
}

TEST_CASE("a non-finite or missing controller command holds the last position") {
  SafetyGuard<N> guard;
  guard.configure(iiwa7_guard());
  static_cast<void>(run(guard, sample_at(1, SessionState::kCommandingWait, kHome), nullptr));
  JointVector bad = kHome;
  bad(4) = kNaN;
  Cycle c = run(guard, sample_at(2, SessionState::kCommandingActive, kHome), &bad);
  CHECK(c.status == CycleStatus::kRejectedCommand);
  CHECK(c.command.position == kHome);
  c = run(guard, sample_at(3, SessionState::kCommandingActive, kHome), nullptr);
  CHECK(c.status == CycleStatus::kControllerFailed);
  CHECK(c.command.position == kHome);
}

TEST_CASE(
    "stale samples: coast for stale_limit cycles, then ramp to zero and hold; fresh ones recover") {
  auto config = iiwa7_guard();
  config.stale_limit = 3;
  config.stop_time = 0.02;
  SafetyGuard<N> guard;
  guard.configure(config);
  static_cast<void>(run(guard, sample_at(1, SessionState::kCommandingWait, kHome), nullptr));
  // Move joint 1 at 0.5 rad/s for a few cycles.
  JointVector q = kHome;
  std::uint32_t seq = 2;
  for (; seq < 12; ++seq) {
    JointVector next = guard.last_position_command();
    next(0) += 0.5 * kTs;
    const Cycle c = run(guard, sample_at(seq, SessionState::kCommandingActive, q), &next);
    REQUIRE(c.status == CycleStatus::kOk);
    q = c.command.position;
  }
  const double v0 = guard.last_velocity()(0);
  CHECK(v0 == doctest::Approx(0.5));
  // The same sample again (a duplicate) and an older one (reordered).
  const auto duplicate = sample_at(seq - 1, SessionState::kCommandingActive, q);
  double previous = guard.last_position_command()(0);
  const JointVector wish = JointVector::Constant(5.0);
  std::vector<double> velocities;
  for (int k = 0; k < 40; ++k) {
    const auto s = k % 2 == 0 ? duplicate : sample_at(seq - 3, SessionState::kCommandingActive, q);
    const Cycle c = run(guard, s, &wish);
    REQUIRE(c.check == SampleCheck::kStale);
    REQUIRE(c.status == CycleStatus::kStaleState);
    velocities.push_back((c.command.position(0) - previous) / kTs);
    previous = c.command.position(0);
  }
  // stale_limit cycles at the last velocity, then a ramp of v_max / stop_time.
  for (int k = 0; k < 3; ++k) CHECK(velocities[static_cast<std::size_t>(k)] == doctest::Approx(v0));
  const double dv = config.velocity_limit(0) / config.stop_time * kTs;
  CHECK(velocities[3] == doctest::Approx(std::max(0.0, v0 - dv)).epsilon(1e-6));
  const int cycles_to_stop = static_cast<int>(std::ceil(v0 / dv));
  for (std::size_t k = 3; k < velocities.size(); ++k) {
    CHECK(velocities[k] <= velocities[k - 1] + 1e-9);
    CHECK(velocities[k] >= -1e-9);
  }
  CHECK(velocities[static_cast<std::size_t>(3 + cycles_to_stop)] == doctest::Approx(0.0));
  CHECK(velocities.back() == 0.0);
  // A fresh sample: the controller's command is used again.
  JointVector next = guard.last_position_command();
  next(1) += 1e-4;
  const Cycle c =
      run(guard, sample_at(seq + 5, SessionState::kCommandingActive, guard.last_position_command()),
          &next);
  CHECK(c.check == SampleCheck::kFresh);
  CHECK(c.status == CycleStatus::kOk);
  CHECK(c.command.position == next);
}

TEST_CASE("NaN in the state is not used; a timestamp that does not advance is stale") {
  SafetyGuard<N> guard;
  guard.configure(iiwa7_guard());
  static_cast<void>(run(guard, sample_at(1, SessionState::kCommandingWait, kHome), nullptr));
  auto s = sample_at(2, SessionState::kCommandingActive, kHome);
  s.measured_position(3) = kNaN;
  const JointVector wish = kHome + JointVector::Constant(1e-4);
  Cycle c = run(guard, s, &wish);
  CHECK(c.check == SampleCheck::kNonFinite);
  CHECK(c.status == CycleStatus::kRejectedState);
  CHECK(c.command.position.allFinite());
  CHECK(c.command.position == kHome);
  s = sample_at(3, SessionState::kCommandingActive, kHome);
  s.external_torque(0) = std::numeric_limits<double>::infinity();
  CHECK(run(guard, s, &wish).check == SampleCheck::kNonFinite);
  s = sample_at(4, SessionState::kCommandingActive, kHome);
  s.robot_time_ns = 1'000'000;  // the robot clock went back
  CHECK(run(guard, s, &wish).check == SampleCheck::kStale);
  c = run(guard, sample_at(5, SessionState::kCommandingActive, kHome), &wish);
  CHECK(c.status == CycleStatus::kOk);
  CHECK(c.command.position == wish);
}

TEST_CASE("sequence numbers wrap around") {
  SafetyGuard<N> guard;
  guard.configure(iiwa7_guard());
  auto s = sample_at(0xFFFFFFFFu, SessionState::kCommandingWait, kHome);
  s.robot_time_ns = 5'000'000;
  static_cast<void>(run(guard, s, nullptr));
  s = sample_at(0, SessionState::kCommandingActive, kHome);
  s.robot_time_ns = 6'000'000;
  CHECK(run(guard, s, &kHome).check == SampleCheck::kFresh);
}

TEST_CASE("a position reported outside the limits is never used and never sent back") {
  // Found by fuzz_controller: the guard mirrored such a position in its reply.
  const GuardConfig<N> config = iiwa7_guard();
  const double step = config.velocity_limit(5) * kTs;  // joint 6: the allowed slack
  for (const SessionState session : {SessionState::kMonitoringReady, SessionState::kCommandingWait,
                                     SessionState::kCommandingActive}) {
    CAPTURE(static_cast<int>(session));
    SafetyGuard<N> guard;
    guard.configure(config);
    // Within one step outside the limit: used, but the mirrored position is clamped.
    JointVector q = kHome;
    q(5) = config.upper(5) + 0.5 * step;
    Cycle c = run(guard, sample_at(1, session, q), &kHome);
    CHECK(c.check == SampleCheck::kFirst);
    CHECK(c.command.position(5) <= config.upper(5));
    // Beyond it: distrusted and latched, the reply stays within the limits.
    q(5) = config.upper(5) + 2.0 * step;
    c = run(guard, sample_at(2, session, q), &kHome);
    CHECK(c.check == SampleCheck::kOutOfLimits);
    CHECK(guard.latched());
    CHECK(c.command.position(5) <= config.upper(5));
    CHECK(c.command.position(5) >= config.lower(5));
    // Later samples, even normal ones, are not trusted until reset().
    c = run(guard, sample_at(3, session, kHome), &kHome);
    CHECK(c.check == SampleCheck::kOutOfLimits);
    guard.reset();
    c = run(guard, sample_at(4, session, kHome), nullptr);
    CHECK(c.check == SampleCheck::kFirst);
  }
  // The first sample of all beyond the limits: no command yet, the reply is inside the limits.
  SafetyGuard<N> guard;
  guard.configure(config);
  JointVector far = kHome;
  far(0) = config.lower(0) - 1.0;
  const Cycle c = run(guard, sample_at(1, SessionState::kCommandingActive, far), &kHome);
  CHECK(c.check == SampleCheck::kOutOfLimits);
  CHECK(c.status == CycleStatus::kRejectedState);
  for (int i = 0; i < N; ++i) {
    CHECK(c.command.position(i) >= config.lower(i));
    CHECK(c.command.position(i) <= config.upper(i));
  }
}

TEST_CASE("a jump in the measured position latches until reset") {
  SafetyGuard<N> guard;
  guard.configure(iiwa7_guard());
  static_cast<void>(run(guard, sample_at(1, SessionState::kCommandingWait, kHome), nullptr));
  static_cast<void>(run(guard, sample_at(2, SessionState::kCommandingActive, kHome), &kHome));
  JointVector jumped = kHome;
  jumped(2) += 0.2;  // 0.2 rad in 1 ms
  const JointVector wish = kHome + JointVector::Constant(1e-4);
  Cycle c = run(guard, sample_at(3, SessionState::kCommandingActive, jumped), &wish);
  CHECK(c.check == SampleCheck::kJump);
  CHECK(c.status == CycleStatus::kLatched);
  CHECK(c.command.position == kHome);
  // It stays latched even when the samples look normal again.
  for (std::uint32_t k = 4; k < 20; ++k) {
    c = run(guard, sample_at(k, SessionState::kCommandingActive, jumped), &wish);
    CHECK(c.status == CycleStatus::kLatched);
    CHECK(c.command.position == kHome);
  }
  guard.reset();
  c = run(guard, sample_at(20, SessionState::kCommandingWait, jumped), nullptr);
  CHECK(c.status == CycleStatus::kNotCommanding);
  CHECK(c.command.position == jumped);
}

TEST_CASE("leaving COMMANDING_ACTIVE latches: re-entering does not resume motion") {
  SafetyGuard<N> guard;
  guard.configure(iiwa7_guard());
  static_cast<void>(run(guard, sample_at(1, SessionState::kCommandingWait, kHome), nullptr));
  JointVector wish = kHome;
  wish(0) += 1e-4;
  CHECK(run(guard, sample_at(2, SessionState::kCommandingActive, kHome), &wish).status ==
        CycleStatus::kOk);
  Cycle c = run(guard, sample_at(3, SessionState::kMonitoringReady, wish), &wish);
  CHECK(c.status == CycleStatus::kLatched);
  CHECK(guard.latched());
  c = run(guard, sample_at(4, SessionState::kCommandingWait, wish), nullptr);
  CHECK(c.status == CycleStatus::kLatched);
  JointVector further = wish;
  further(0) += 1e-4;
  c = run(guard, sample_at(5, SessionState::kCommandingActive, wish), &further);
  CHECK(c.status == CycleStatus::kLatched);
  CHECK(c.command.position == wish);  // the mirrored robot position, not the wish
  guard.reset();
  static_cast<void>(run(guard, sample_at(6, SessionState::kCommandingWait, wish), nullptr));
  c = run(guard, sample_at(7, SessionState::kCommandingActive, wish), &further);
  CHECK(c.status == CycleStatus::kOk);
  CHECK(c.command.position == further);
}

TEST_CASE("a command-mode mismatch stops motion") {
  SafetyGuard<N> guard;
  guard.configure(iiwa7_guard(ClientCommandMode::kTorque));
  static_cast<void>(
      run(guard, sample_at(1, SessionState::kCommandingWait, kHome, ClientCommandMode::kTorque),
          nullptr));
  const JointVector tau = JointVector::Constant(1.0);
  const Cycle c =
      run(guard, sample_at(2, SessionState::kCommandingActive, kHome, ClientCommandMode::kPosition),
          &kHome, &tau);
  CHECK(c.status == CycleStatus::kCommandModeMismatch);
  CHECK(hitflux::port::tier(c.status) == hitflux::StatusTier::kFailed);
  CHECK(c.command.torque == JointVector::Zero());
  CHECK(c.command.position == kHome);
  CHECK(guard.command_mode_mismatch());
}

TEST_CASE("property: whatever arrives, no command leaves the position, step or torque limits") {
  for (const ClientCommandMode mode : {ClientCommandMode::kPosition, ClientCommandMode::kTorque}) {
    const auto config = iiwa7_guard(mode);
    SafetyGuard<N> guard;
    guard.configure(config);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::uniform_int_distribution<int> pick(0, 99);
    // The robot: `ipo` is the last command it accepted, `q` what it measures.
    JointVector ipo = kHome, q = kHome;
    std::uint32_t seq = 100;
    JointVector previous = kHome;
    bool have_previous = false;
    long commands = 0;
    int last_event = -1;
    for (int k = 0; k < 200000; ++k) {
      const int event = pick(rng);
      SessionState session = SessionState::kCommandingActive;
      if (event < 2) session = SessionState::kCommandingWait;
      if (event == 2) session = SessionState::kMonitoringReady;
      if (event == 3) guard.reset();
      if (event >= 4 && event < 8) {
        // the robot moves on its own (small), or far (a jump)
        for (int i = 0; i < N; ++i) q(i) += (event == 4 ? 0.5 : 0.001) * u(rng);
      }
      if (event < 90)
        ++seq;
      else if (event < 95)
        seq -= 2;  // reordered
      auto s = sample_at(seq, session, q, event == 96 ? ClientCommandMode::kPosition : mode);
      s.ipo_position = ipo;
      if (event == 97) s.measured_position(static_cast<int>(seq % N)) = kNaN;
      JointVector wish;
      JointVector torque;
      for (int i = 0; i < N; ++i) {
        wish(i) = guard.last_position_command()(i) + (event == 98 ? 10.0 : 0.01) * u(rng);
        torque(i) = 500.0 * u(rng);
      }
      if (event == 99) wish(0) = kNaN;
      const Cycle c = run(guard, s, event == 91 ? nullptr : &wish, &torque);
      REQUIRE(c.command.position.allFinite());
      REQUIRE(c.command.torque.allFinite());
      for (int i = 0; i < N; ++i) {
        REQUIRE(c.command.position(i) >= config.lower(i));
        REQUIRE(c.command.position(i) <= config.upper(i));
        REQUIRE(std::fabs(c.command.torque(i)) <= config.torque_limit(i));
      }
      const bool active = s.session == SessionState::kCommandingActive;
      const bool fresh = c.check == SampleCheck::kFresh;
      if (mode == ClientCommandMode::kPosition && active && event != 3) {
        // From a fresh sample a step is measured from the robot's IPO; from a
        // stale one the client's output is continuous within one step.
        // (After a reset the guard restarts from the robot's position.)
        const JointVector& base = fresh ? ipo : previous;
        if (fresh || have_previous) {
          for (int i = 0; i < N; ++i) {
            INFO("cycle " << k << ", event " << event << ", previous event " << last_event);
            REQUIRE(std::fabs(c.command.position(i) - base(i)) <=
                    config.velocity_limit(i) * kTs * (1.0 + 1e-9));
          }
        }
      }
      have_previous = active && event != 3;
      previous = c.command.position;
      // The robot accepts the reply (unless it is lost: events 80 to 84) and,
      // apart from the faults above, measures what it was commanded.
      const bool delivered = event < 80 || event > 84;
      if ((active || s.session == SessionState::kCommandingWait) && delivered) {
        ipo = c.command.position;
        if (c.check != SampleCheck::kNonFinite) q = ipo;
      }
      ++commands;
      last_event = event;
    }
    CHECK(commands == 200000);
  }
}

TEST_CASE("clamps at rounding level (<= 1e-9 rad) are applied but not reported") {
  SafetyGuard<N> guard;
  const GuardConfig<N> config = iiwa7_guard();
  guard.configure(config);
  JointVector q = kHome;
  static_cast<void>(run(guard, sample_at(1, SessionState::kCommandingWait, q), nullptr));
  const JointVector max_step = config.velocity_limit * kTs;
  // A step of exactly v_max Ts as the controller writes it, base + v_max Ts, whose
  // difference from the base rounds a few ulp above v_max Ts.
  JointVector wish = q + max_step;
  wish(0) = q(0) + max_step(0) + 4e-16;
  Cycle c = run(guard, sample_at(2, SessionState::kCommandingActive, q), &wish);
  CHECK(c.status == CycleStatus::kOk);
  CHECK(c.report.step_clamped == 0);
  for (int i = 0; i < N; ++i) {
    CHECK(std::fabs(c.command.position(i) - q(i)) <= max_step(i) * (1.0 + 1e-12));
  }
  wish = q;
  wish(1) = q(1) + max_step(1) + 1e-6;
  c = run(guard, sample_at(3, SessionState::kCommandingActive, q), &wish);
  CHECK(c.status == CycleStatus::kCommandClamped);
  CHECK(c.report.step_clamped == 1);

  // At the position limit minus the margin plus 1e-12 rad: clamped, not reported.
  SafetyGuard<N> at_limit;
  at_limit.configure(config);
  const double hi = config.upper(3) - config.position_margin;
  q = kHome;
  q(3) = hi - 0.5 * max_step(3);
  static_cast<void>(run(at_limit, sample_at(1, SessionState::kCommandingWait, q), nullptr));
  wish = q;
  wish(3) = hi + 1e-12;
  c = run(at_limit, sample_at(2, SessionState::kCommandingActive, q), &wish);
  CHECK(c.status == CycleStatus::kOk);
  CHECK(c.report.position_clamped == 0);
  CHECK(c.command.position(3) == hi);
  // Beyond rounding level: reported.
  wish(3) = hi + 1e-6;
  c = run(at_limit, sample_at(3, SessionState::kCommandingActive, q), &wish);
  CHECK(c.status == CycleStatus::kCommandClamped);
  CHECK(c.report.position_clamped == 1);
  CHECK(c.command.position(3) == hi);
}

namespace {
/// The robot's view of the commands it accepts each period: velocity, second
/// and third differences of the position sequence over Ts, from the positions
/// alone (not from the guard's state). A restart forgets the history (the
/// robot stopped by itself, or the first command).
struct MotionRecord {
  JointVector q, v, a;
  int known = 0;  // commands in the history: 1 position, 2 velocity, 3 acceleration
  void restart() { known = 0; }
  /// Appends `next`; returns the joint and kind (1 acceleration, 2 jerk) of
  /// the first bound it breaks, or -1.
  std::pair<int, int> add(const JointVector& next, const GuardConfig<N>& c) {
    std::pair<int, int> broken{-1, 0};
    const JointVector v_next = (next - q) / kTs;
    const JointVector a_next = (v_next - v) / kTs;
    for (int i = 0; i < N && broken.first < 0; ++i) {
      if (known >= 2 && std::fabs(a_next(i)) > c.acceleration_limit(i) * (1 + 1e-9) + 1e-6) {
        broken = {i, 1};
      } else if (known >= 3 &&
                 std::fabs(a_next(i) - a(i)) / kTs > c.jerk_limit(i) * (1 + 1e-9) + 1e-3) {
        broken = {i, 2};
      }
    }
    if (known >= 1) v = v_next;
    if (known >= 2) a = a_next;
    q = next;
    known = std::min(known + 1, 3);
    return broken;
  }
};
}  // namespace

TEST_CASE("configure refuses missing acceleration or jerk limits, naming the joint") {
  SafetyGuard<N> guard;
  auto config = iiwa7_motion_limited_guard();
  config.acceleration_limit(2) = kNaN;
  CHECK_THROWS_WITH(guard.configure(config), doctest::Contains("joint 3: acceleration_limit"));
  config = iiwa7_motion_limited_guard();
  config.jerk_limit(5) = -1.0;
  CHECK_THROWS_WITH(guard.configure(config), doctest::Contains("joint 6: jerk_limit"));
  GuardConfig<N> unfilled = iiwa7_motion_limited_guard();
  unfilled.acceleration_limit = GuardConfig<N>{}.acceleration_limit;
  CHECK_THROWS_WITH(guard.configure(unfilled), doctest::Contains("joint 1: acceleration_limit"));
}

TEST_CASE("position mode: from rest, a step command ramps in within a_max and j_max") {
  const auto config = iiwa7_motion_limited_guard();
  SafetyGuard<N> guard;
  guard.configure(config);
  static_cast<void>(run(guard, sample_at(1, SessionState::kCommandingWait, kHome), nullptr));
  MotionRecord robot;
  robot.add(kHome, config);  // the robot at rest at the IPO position
  robot.add(kHome, config);
  robot.add(kHome, config);
  JointVector wish = kHome;
  wish(1) += 0.3;  // a step of 0.3 rad in one cycle
  JointVector q = kHome;
  for (std::uint32_t k = 2; k < 1500; ++k) {
    const Cycle c = run(guard, sample_at(k, SessionState::kCommandingActive, q), &wish);
    CAPTURE(k);
    REQUIRE(robot.add(c.command.position, config).first == -1);
    if (k == 2) {
      // The first active step: at most j_max Ts^2 (acceleration j_max Ts).
      CHECK(c.status == CycleStatus::kCommandClamped);
      CHECK(c.report.motion_limited == 1);
      CHECK(c.command.position(1) - kHome(1) > 0.0);
      CHECK(c.command.position(1) - kHome(1) <= config.jerk_limit(1) * kTs * kTs * kTs * 1.000001);
    }
    q = c.command.position;
  }
  CHECK(q(1) <= wish(1));  // no overshoot
  CHECK(q(1) == doctest::Approx(wish(1)).epsilon(1e-2));
}

TEST_CASE("property: position mode, no command sequence leaves a_max or j_max in any path") {
  const auto config = iiwa7_motion_limited_guard();
  SafetyGuard<N> guard;
  guard.configure(config);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> pick(0, 999);
  JointVector q = kHome;  // the robot's IPO position (it accepts every command)
  std::uint32_t seq = 10;
  MotionRecord robot;
  JointVector target = kHome;
  int overridden = 0, latches = 0, stale = 0, limited = 0;
  long moving_latches = 0;
  SessionState session = SessionState::kCommandingWait;
  int mismatch_cycles = 0;
  for (int k = 0; k < 300000; ++k) {
    const int event = pick(rng);
    // Mostly commanding; now and then the robot leaves ACTIVE (and is re-enabled
    // through COMMANDING_WAIT and a reset), the mode differs, samples go stale.
    if (session != SessionState::kCommandingActive) {
      if (session == SessionState::kMonitoringReady && event < 100) {
        guard.reset();
        session = SessionState::kCommandingWait;
      } else if (session == SessionState::kCommandingWait && event < 200) {
        session = SessionState::kCommandingActive;
      }
    } else if (event == 0) {
      session = SessionState::kMonitoringReady;
    }
    if (event == 1 && session == SessionState::kCommandingActive) {
      mismatch_cycles = 200;  // a latch while moving
      moving_latches += guard.last_velocity().cwiseAbs().maxCoeff() > 0.1 ? 1 : 0;
    }
    if (event == 2) guard.reset();  // reset while moving
    // The controller's wishes: smooth, wild targets anywhere (beyond the
    // limits too), single-cycle steps, NaN, nothing.
    if (event < 20) {
      for (int i = 0; i < N; ++i) target(i) = 4.0 * u(rng);
    }
    JointVector wish = target;
    if (event >= 20 && event < 30) wish += JointVector::Constant(0.5 * u(rng));
    if (event == 30) wish(3) = kNaN;
    const bool stale_sample = event >= 40 && event < 60;
    if (!stale_sample) ++seq;
    auto s =
        sample_at(seq, session, q,
                  mismatch_cycles > 0 ? ClientCommandMode::kTorque : ClientCommandMode::kPosition);
    s.ipo_position = q;
    if (mismatch_cycles > 0) --mismatch_cycles;
    const Cycle c = run(guard, s, event == 31 ? nullptr : &wish);
    if (mismatch_cycles == 0 && guard.latched() && session == SessionState::kCommandingActive &&
        event > 100) {
      // recover: as an operator would, reset once the robot is back in position mode
      guard.reset();
    }
    stale += c.check == SampleCheck::kStale ? 1 : 0;
    latches += c.status == CycleStatus::kLatched || c.status == CycleStatus::kCommandModeMismatch;
    limited += c.report.motion_limited > 0 ? 1 : 0;
    for (int i = 0; i < N; ++i) {
      REQUIRE(c.command.position(i) >= config.lower(i));
      REQUIRE(c.command.position(i) <= config.upper(i));
    }
    if (s.session == SessionState::kCommandingActive ||
        s.session == SessionState::kCommandingWait) {
      const auto broken = robot.add(c.command.position, config);
      if (c.report.motion_limit_overridden > 0) {
        ++overridden;
      } else {
        INFO("cycle " << k << ", event " << event << ", joint " << broken.first + 1 << ", "
                      << std::string(broken.second == 1 ? "acceleration" : "jerk") << ", status "
                      << static_cast<int>(c.status) << ", check " << static_cast<int>(c.check)
                      << ", session " << static_cast<int>(s.session));
        REQUIRE(broken.first == -1);
      }
      q = c.command.position;
    } else {
      robot.restart();  // the robot stops by itself and ignores commands
      q = c.command.position;
    }
  }
  MESSAGE("latched cycles " << latches << " (latches while moving > 0.1 rad/s: " << moving_latches
                            << "), stale " << stale << ", motion-limited " << limited
                            << ", hard limit overrode the bounds " << overridden);
  CHECK(moving_latches > 10);
  CHECK(stale > 1000);
  CHECK(overridden == 0);
}

TEST_CASE("a latch while moving brakes to rest within a_max and j_max, then holds") {
  const auto config = iiwa7_motion_limited_guard();
  SafetyGuard<N> guard;
  guard.configure(config);
  static_cast<void>(run(guard, sample_at(1, SessionState::kCommandingWait, kHome), nullptr));
  JointVector q = kHome;
  JointVector wish = kHome;
  wish(0) += 1.0;
  std::uint32_t k = 2;
  for (; k < 200; ++k)
    q = run(guard, sample_at(k, SessionState::kCommandingActive, q), &wish).command.position;
  const double v0 = guard.last_velocity()(0);
  REQUIRE(v0 > 1.0);
  MotionRecord robot;
  robot.add(q - 2 * guard.last_velocity() * kTs, config);
  robot.add(q - guard.last_velocity() * kTs, config);
  robot.add(q, config);
  int cycles_to_rest = -1;
  for (int n = 0; n < 400; ++n, ++k) {
    const Cycle c = run(
        guard, sample_at(k, SessionState::kCommandingActive, q, ClientCommandMode::kTorque), &wish);
    CHECK(c.status == CycleStatus::kCommandModeMismatch);
    REQUIRE(robot.add(c.command.position, config).first == -1);
    if (cycles_to_rest < 0 && c.command.position == q) cycles_to_rest = n;
    q = c.command.position;
  }
  // Not a dead stop: at a_max the stop takes at least v0 / a_max.
  CHECK(cycles_to_rest >= static_cast<int>(v0 / config.acceleration_limit(0) / kTs));
  CHECK(cycles_to_rest < 400);
  CHECK(guard.last_velocity().isZero());
}

TEST_CASE("position mode: a command that keeps a_max and j_max passes unchanged") {
  // Joint 2 follows q(t) = q0 + A (w t - sin(w t)) from rest: speed
  // A w (1 - cos(w t)) <= 1.6 rad/s (v_max 1.71), acceleration A w^2 sin(w t)
  // <= 8 rad/s^2 and jerk A w^3 cos(w t) <= 80 rad/s^3 (iiwa 7 joint 2: a_max
  // 12.7, j_max 635). The samples' differences stay within the bounds, so the
  // guard has nothing to cut (its braking rule alone would have lagged).
  const auto config = iiwa7_motion_limited_guard();
  SafetyGuard<N> guard;
  guard.configure(config);
  const double w = 10.0, A = 0.08;
  JointVector q = kHome;
  static_cast<void>(run(guard, sample_at(1, SessionState::kCommandingWait, q), nullptr));
  int changed = 0;
  for (std::uint32_t k = 2; k < 1000; ++k) {
    const double t = (k - 1) * kTs;
    JointVector wish = kHome;
    wish(1) += A * (w * t - std::sin(w * t));
    const Cycle c = run(guard, sample_at(k, SessionState::kCommandingActive, q), &wish);
    changed += std::fabs(c.command.position(1) - wish(1)) > 1e-12 ? 1 : 0;
    changed += c.report.motion_limited;
    q = c.command.position;
  }
  CHECK(changed == 0);
}

// ControllerCycle: the hitting controller run sample by sample through the
// guard, on a robot that tracks its position commands exactly (a kinematic
// loop). Checked against the controller stepped directly on the same states.
#include <doctest/doctest.h>

#include "hitflux/port/controller_cycle.hpp"
#include "hitflux/robots/iiwa7.hpp"

namespace {
using hitflux::port::ClientCommandMode;
using hitflux::port::ControllerCycle;
using hitflux::port::CycleStatus;
using hitflux::port::RobotCommand;
using hitflux::port::RobotSample;
using hitflux::port::SessionState;
using Robot = hitflux::robots::iiwa7::Robot;
using JointVector = Robot::JointVector;
constexpr double kTs = 0.001;

hitflux::HittingControllerConfig<Robot> hit_config() {
  hitflux::HittingControllerConfig<Robot> c;
  c.mode = hitflux::ControlMode::kIncreasingInertia;
  c.hit_point = Eigen::Vector3d(0.75, 0.0, 0.25);
  c.direction = Eigen::Vector3d::UnitX();
  c.desired_flux = 0.6;
  c.q_m_seed << 0.0, 1.0, 0.0, -1.4, 0.0, -0.8, 0.0;
  return c;
}

const JointVector kStart = (JointVector() << -0.6, 0.5, 0.0, -1.9, 0.0, 0.6, 0.0).finished();

RobotSample<7> sample(std::uint32_t seq, SessionState s, const JointVector& q,
                      ClientCommandMode m) {
  RobotSample<7> r;
  r.session = s;
  r.command_mode = m;
  r.quality = hitflux::port::ConnectionQuality::kExcellent;
  r.sequence = seq;
  r.robot_time_ns = static_cast<std::int64_t>(seq) * 1'000'000;
  r.measured_position = q;
  r.ipo_position = q;
  r.ipo_valid = s == SessionState::kCommandingWait || s == SessionState::kCommandingActive;
  return r;
}
}  // namespace

/// The model's limits with acceleration and jerk lifted (+inf): the tests of
/// the cycle's step arithmetic see the controller's step unshaped (the guard's
/// motion limits have their own tests in test_safety_guard.cpp).
hitflux::port::GuardConfig<7> step_arithmetic_guard(const hitflux::Model<Robot>& model) {
  auto config = hitflux::port::guard_config_from(model, kTs, ClientCommandMode::kPosition);
  config.acceleration_limit.setConstant(std::numeric_limits<double>::infinity());
  config.jerk_limit.setConstant(std::numeric_limits<double>::infinity());
  return config;
}

TEST_CASE("position mode: the command is q_c + qd Ts of the controller stepped on the same state") {
  const hitflux::Model<Robot> model;
  hitflux::HittingController<Robot> controller(model), reference(model);
  REQUIRE(controller.configure(hit_config()).succeeded());
  REQUIRE(reference.configure(hit_config()).succeeded());
  REQUIRE(reference.activate() == hitflux::Status::kOk);
  ControllerCycle<Robot> cycle(
      controller, hitflux::port::guard_config_from(model, kTs, ClientCommandMode::kPosition));
  JointVector q = kStart;
  RobotCommand<7> cmd;
  CHECK(cycle.on_cycle(sample(1, SessionState::kCommandingWait, q, ClientCommandMode::kPosition),
                       cmd) == CycleStatus::kNotCommanding);
  CHECK(cmd.position == q);
  JointVector previous_q = q;
  for (std::uint32_t k = 2; k < 600; ++k) {
    const auto s = sample(k, SessionState::kCommandingActive, q, ClientCommandMode::kPosition);
    const CycleStatus status = cycle.on_cycle(s, cmd);
    REQUIRE(hitflux::port::tier(status) != hitflux::StatusTier::kFailed);
    hitflux::RobotState<Robot> state;
    state.q = q;
    state.qd = k == 2 ? JointVector::Zero().eval() : ((q - previous_q) / kTs).eval();
    hitflux::JointCommand<Robot> direct;
    REQUIRE(hitflux::succeeded(reference.step(state, kTs, direct)));
    if (status == CycleStatus::kOk) {
      // The robot tracks exactly, so q_c = q and the step is the controller's.
      REQUIRE((cmd.position - (q + direct.velocity * kTs)).cwiseAbs().maxCoeff() < 1e-12);
    }
    previous_q = q;
    q = cmd.position;
  }
  // It has moved towards the hitting line.
  Eigen::Matrix3d R;
  Eigen::Vector3d x0, x1;
  Robot::tool_pose(kStart, R, x0);
  Robot::tool_pose(q, R, x1);
  CHECK((x1 - Eigen::Vector3d(0.75, 0.0, 0.25)).norm() <
        (x0 - Eigen::Vector3d(0.75, 0.0, 0.25)).norm());
}

TEST_CASE(
    "torque mode: tau = M Kv (qd_c - qd) + C qd within the effort limits, positions mirrored") {
  const hitflux::Model<Robot> model;
  hitflux::HittingController<Robot> controller(model);
  REQUIRE(controller.configure(hit_config()).succeeded());
  hitflux::port::ControllerCycleConfig cc;
  cc.velocity_gain = 40.0;
  ControllerCycle<Robot> cycle(
      controller, hitflux::port::guard_config_from(model, kTs, ClientCommandMode::kTorque), cc);
  RobotCommand<7> cmd;
  static_cast<void>(cycle.on_cycle(
      sample(1, SessionState::kCommandingWait, kStart, ClientCommandMode::kTorque), cmd));
  CHECK(cmd.has_torque);
  CHECK(cmd.torque == JointVector::Zero());
  const CycleStatus s = cycle.on_cycle(
      sample(2, SessionState::kCommandingActive, kStart, ClientCommandMode::kTorque), cmd);
  REQUIRE(hitflux::port::tier(s) != hitflux::StatusTier::kFailed);
  CHECK(cmd.position == kStart);
  // qd = 0 at the first active sample: tau = M(q) Kv qd_c, from the mass matrix here.
  Robot::MassMatrix M;
  Robot::mass_matrix(kStart, M);
  const JointVector expected = M * (cc.velocity_gain * cycle.last_record().joint_velocity);
  const JointVector limit = model.effort_limits();
  for (int i = 0; i < 7; ++i) {
    const double e = std::fmin(std::fmax(expected(i), -limit(i)), limit(i));
    CHECK(cmd.torque(i) == doctest::Approx(e).epsilon(1e-9));
  }
}

TEST_CASE("contact from the external torque switches the controller to its post-impact DS") {
  const hitflux::Model<Robot> model;
  hitflux::HittingController<Robot> controller(model);
  REQUIRE(controller.configure(hit_config()).succeeded());
  ControllerCycle<Robot> cycle(
      controller, hitflux::port::guard_config_from(model, kTs, ClientCommandMode::kPosition));
  RobotCommand<7> cmd;
  static_cast<void>(cycle.on_cycle(
      sample(1, SessionState::kCommandingWait, kStart, ClientCommandMode::kPosition), cmd));
  auto s = sample(2, SessionState::kCommandingActive, kStart, ClientCommandMode::kPosition);
  s.external_torque(1) = 5.0;  // below the 8 N m default
  static_cast<void>(cycle.on_cycle(s, cmd));
  CHECK_FALSE(controller.in_contact());
  s = sample(3, SessionState::kCommandingActive, kStart, ClientCommandMode::kPosition);
  s.external_torque(1) = -12.0;
  static_cast<void>(cycle.on_cycle(s, cmd));
  CHECK(controller.in_contact());
  cycle.reset();
  CHECK_FALSE(controller.in_contact());
}

TEST_CASE("the first active command is IPO + the controller's step, whatever came before") {
  const hitflux::Model<Robot> model;
  // The robot's interpolator a little off the measured position (tracking lag).
  const JointVector ipo =
      kStart + (JointVector() << 0.002, -0.001, 0.0015, 0.001, -0.002, 0.0005, 0.001).finished();
  enum class Before { kNothing, kMonitoring, kUnusableFirst };
  for (const Before before : {Before::kNothing, Before::kMonitoring, Before::kUnusableFirst}) {
    CAPTURE(static_cast<int>(before));
    hitflux::HittingController<Robot> controller(model), reference(model);
    REQUIRE(controller.configure(hit_config()).succeeded());
    REQUIRE(reference.configure(hit_config()).succeeded());
    REQUIRE(reference.activate() == hitflux::Status::kOk);
    ControllerCycle<Robot> cycle(controller, step_arithmetic_guard(model));
    RobotCommand<7> cmd;
    std::uint32_t seq = 1;
    if (before == Before::kMonitoring) {
      // Monitoring: no IPO, the guard mirrors the measured position.
      for (; seq < 4; ++seq) {
        static_cast<void>(cycle.on_cycle(
            sample(seq, SessionState::kMonitoringReady, kStart, ClientCommandMode::kPosition),
            cmd));
      }
    } else if (before == Before::kUnusableFirst) {
      auto bad =
          sample(seq++, SessionState::kCommandingActive, kStart, ClientCommandMode::kPosition);
      bad.measured_position(2) = std::nan("");
      static_cast<void>(cycle.on_cycle(bad, cmd));
    }
    auto s = sample(seq, SessionState::kCommandingActive, kStart, ClientCommandMode::kPosition);
    s.ipo_position = ipo;
    const CycleStatus status = cycle.on_cycle(s, cmd);
    hitflux::RobotState<Robot> state;
    state.q = kStart;
    hitflux::JointCommand<Robot> direct;
    REQUIRE(hitflux::succeeded(reference.step(state, kTs, direct)));
    // Every joint moves in the controller's direction by the controller's own step.
    CHECK(status == CycleStatus::kOk);
    const JointVector step = cmd.position - ipo;
    for (int j = 0; j < 7; ++j) {
      CAPTURE(j);
      CHECK(std::fabs(step(j) - direct.velocity(j) * kTs) < 1e-12);
    }
    CHECK(cycle.last_record().guard.step_clamped == 0);
  }
}

TEST_CASE("a kinematic run reports no clamps at rounding level") {
  const hitflux::Model<Robot> model;
  hitflux::HittingController<Robot> controller(model);
  REQUIRE(controller.configure(hit_config()).succeeded());
  ControllerCycle<Robot> cycle(controller, step_arithmetic_guard(model));
  JointVector q = kStart;
  RobotCommand<7> cmd;
  static_cast<void>(cycle.on_cycle(
      sample(1, SessionState::kCommandingWait, q, ClientCommandMode::kPosition), cmd));
  const JointVector v_max = model.velocity_limits();
  const double margin = cycle.guard().config().position_margin;
  int clamped = 0, saturated = 0;
  for (std::uint32_t k = 2; k < 1500; ++k) {
    const auto s = sample(k, SessionState::kCommandingActive, q, ClientCommandMode::kPosition);
    const CycleStatus status = cycle.on_cycle(s, cmd);
    REQUIRE(hitflux::port::tier(status) != hitflux::StatusTier::kFailed);
    // A clamp is reported only when the controller asked for more than the limits by more
    // than rounding: a step beyond v_max Ts, or a position inside the 1 degree margin band,
    // by over 1e-9 rad.
    const JointVector asked = cycle.last_record().joint_velocity * kTs;
    const JointVector wished = q + asked;
    bool beyond = false;
    for (int j = 0; j < 7; ++j) {
      beyond = beyond || std::fabs(asked(j)) > v_max(j) * kTs + 1e-9 ||
               wished(j) > model.upper_limits()(j) - margin + 1e-9 ||
               wished(j) < model.lower_limits()(j) + margin - 1e-9;
    }
    saturated += (asked.cwiseAbs() - v_max * kTs).maxCoeff() > -1e-12 ? 1 : 0;
    if (status == CycleStatus::kCommandClamped) {
      ++clamped;
      CHECK(beyond);
    }
    q = cmd.position;
  }
  MESSAGE("cycles at a velocity limit: " << saturated << ", reported clamped: " << clamped);
  CHECK(saturated > 0);  // the run does reach the velocity limits
}

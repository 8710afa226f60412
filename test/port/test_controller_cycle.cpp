// ControllerCycle: the hitting controller run sample by sample through the
// guard, on a robot that tracks its position commands exactly (a kinematic
// loop). Checked against the controller stepped directly on the same states.
#include <doctest/doctest.h>

#include "hitflux/port/controller_cycle.hpp"
#include "iiwa7.hpp"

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

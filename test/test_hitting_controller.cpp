// The hitting controller: configuration errors name the parameter, every
// command respects the limits, bad states give a hold, steps are
// deterministic, and a closed-loop kinematic hit reaches the hit point moving
// along h.
#include <doctest/doctest.h>

#include <cstring>
#include <random>

#include "hitflux/hitting_controller.hpp"
#include "support/robots.hpp"

using namespace hitflux::test;
using Robot = Iiwa7;
using Config = hitflux::HittingControllerConfig<Robot>;

namespace {

Config base_config() {
  Config c;
  c.hit_point = Eigen::Vector3d(0.55, 0.2, 0.35);
  c.direction = Eigen::Vector3d::UnitX();
  c.q_m_seed << 0.3, 0.7, 0.0, -1.4, 0.0, 0.9, 0.0;
  return c;
}

void expect_rejected(Config c, const std::string& fragment) {
  hitflux::Model<Robot> model;
  hitflux::HittingController<Robot> controller(model);
  CHECK_THROWS_WITH_AS(controller.configure(c), doctest::Contains(fragment.c_str()),
                       std::invalid_argument);
  CHECK(!controller.configured());
}

}  // namespace

TEST_CASE("invalid configurations are rejected naming the parameter") {
  Config c = base_config();
  c.direction = Eigen::Vector3d::Zero();
  expect_rejected(c, "direction");
  c = base_config();
  c.object_mass = 0.0;
  expect_rejected(c, "object_mass");
  c = base_config();
  c.desired_flux = -0.1;
  expect_rejected(c, "desired_flux");
  c = base_config();
  c.hit_point = Eigen::Vector3d(3.0, 0.0, 0.5);
  expect_rejected(c, "outside the reachable sphere");
  c = base_config();
  c.hit_point(1) = NAN;
  expect_rejected(c, "hit_point is not finite");
  c = base_config();
  c.sigma = 0.0;
  expect_rejected(c, "sigma");
  c = base_config();
  c.mode = hitflux::ControlMode::kInertiaQp;
  expect_rejected(c, "desired_inertia_matrix is required");
  Eigen::Matrix3d paper;
  paper << 3.2, 3.07, -0.32, 3.07, 3.0, -0.31, -0.32, -0.31, 0.03;  // Section VIII-C
  c.desired_inertia_matrix = paper;
  expect_rejected(c, "desired_inertia_matrix: not positive definite");
}

TEST_CASE("every command is finite and within velocity and position limits; bad states hold") {
  hitflux::Model<Robot> model;
  for (const auto mode :
       {hitflux::ControlMode::kInverseKinematics, hitflux::ControlMode::kIncreasingInertia,
        hitflux::ControlMode::kSpecificInertia, hitflux::ControlMode::kInertiaQp,
        hitflux::ControlMode::kHighSpeedBaseline}) {
    Config c = base_config();
    c.mode = mode;
    c.desired_inertia_matrix = Eigen::Matrix3d(Eigen::Vector3d(4.0, 3.0, 2.0).asDiagonal());
    hitflux::HittingController<Robot> controller(model);
    controller.configure(c);
    std::mt19937_64 rng(static_cast<std::uint64_t>(mode) + 1);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int commanded = 0;
    for (int t = 0; t < 2000; ++t) {
      hitflux::RobotState<Robot> state;
      for (int i = 0; i < 7; ++i) {
        // Uniform within limits, a quarter of them pressed against a limit.
        const double lo = model.lower_limits()(i), hi = model.upper_limits()(i);
        state.q(i) = (t % 4 == 0) ? (u(rng) < 0.5 ? lo : hi) : lo + (hi - lo) * u(rng);
        state.qd(i) = (2.0 * u(rng) - 1.0) * model.velocity_limits()(i);
      }
      hitflux::JointCommand<Robot> command;
      const double dt = 1e-3;
      const hitflux::Status s = controller.step(state, dt, command);
      REQUIRE(command.velocity.allFinite());
      if (!hitflux::ok(s)) {
        CHECK(command.velocity.isZero());
        continue;
      }
      ++commanded;
      for (int i = 0; i < 7; ++i) {
        CHECK(std::fabs(command.velocity(i)) <= model.velocity_limits()(i) * (1.0 + 1e-12));
        const double next = state.q(i) + dt * command.velocity(i);
        CHECK(next >= model.lower_limits()(i) - 1e-12);
        CHECK(next <= model.upper_limits()(i) + 1e-12);
      }
    }
    CHECK(commanded > 1900);
    hitflux::RobotState<Robot> bad;
    bad.q(2) = NAN;
    hitflux::JointCommand<Robot> command;
    command.velocity.setConstant(1.0);
    CHECK(controller.step(bad, 1e-3, command) == hitflux::Status::kNonFiniteInput);
    CHECK(command.velocity.isZero());
    CHECK(controller.step(hitflux::RobotState<Robot>{}, 0.0, command) ==
          hitflux::Status::kInvalidArgument);
  }
}

TEST_CASE("steps are bit-identical for identical inputs") {
  hitflux::Model<Robot> model;
  hitflux::HittingController<Robot> a(model), b(model);
  a.configure(base_config());
  b.configure(base_config());
  hitflux::RobotState<Robot> state;
  state.q << 0.2, 0.5, 0.1, -1.2, 0.2, 0.8, 0.1;
  for (int t = 0; t < 100; ++t) {
    hitflux::JointCommand<Robot> ca, cb;
    REQUIRE(a.step(state, 1e-3, ca) == hitflux::Status::kOk);
    REQUIRE(b.step(state, 1e-3, cb) == hitflux::Status::kOk);
    CHECK(std::memcmp(ca.velocity.data(), cb.velocity.data(), sizeof(double) * 7) == 0);
    state.q += 1e-3 * ca.velocity;
  }
}

TEST_CASE("closed-loop kinematic hit: the tool reaches the hit point moving along h") {
  hitflux::Model<Robot> model;
  hitflux::HittingController<Robot> controller(model);
  Config c = base_config();
  c.mode = hitflux::ControlMode::kIncreasingInertia;
  controller.configure(c);
  hitflux::RobotState<Robot> state;
  state.q << 0.6, 0.3, 0.0, -1.8, 0.0, 1.0, 0.0;
  Eigen::Matrix3d R;
  Eigen::Vector3d x;
  Robot::tool_pose(state.q, R, x);
  REQUIRE(x.x() < c.hit_point.x() - 0.1);
  const double dt = 1e-3;
  hitflux::JointCommand<Robot> command;
  double crossing_speed = 0.0, crossing_offset = 1.0, crossing_flux = 0.0;
  for (int t = 0; t < 10000; ++t) {
    REQUIRE(controller.step(state, dt, command) == hitflux::Status::kOk);
    Robot::Jacobian J;
    Robot::tool_jacobian(state.q, J);
    const Eigen::Vector3d v = J.topRows<3>() * command.velocity;
    const Eigen::Vector3d before = x;
    state.q += dt * command.velocity;
    Robot::tool_pose(state.q, R, x);
    if (before.x() < c.hit_point.x() && x.x() >= c.hit_point.x()) {
      crossing_speed = v.dot(c.direction);
      crossing_offset = (x - c.hit_point).norm();
      crossing_flux =
          hitflux::hitting_flux(command.directional_inertia, c.object_mass, crossing_speed);
      break;
    }
  }
  MESSAGE("crossing: offset " << crossing_offset << " m, speed along h " << crossing_speed
                              << " m/s, flux " << crossing_flux << " m/s (desired "
                              << c.desired_flux << ")");
  CHECK(crossing_offset < 0.02);
  CHECK(crossing_speed > 0.0);
  CHECK(crossing_flux > 0.5 * c.desired_flux);
}

// The hitting controller: configuration errors name the parameter, every
// command respects the limits, bad states give a hold, steps are
// deterministic, and a closed-loop kinematic hit reaches the hit point moving
// along h.
#include <doctest/doctest.h>

#include <cstring>
#include <random>
#include <vector>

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
  // Fields configure used to accept with NaN (the NaN then only clipped the command);
  // fuzz_controller checks that no non-finite field is accepted.
  c = base_config();
  c.singular_threshold = NAN;
  expect_rejected(c, "singular_threshold");
  c = base_config();
  c.max_damping = -0.1;
  expect_rejected(c, "max_damping");
  c = base_config();
  c.qp_weights.stein = INFINITY;
  expect_rejected(c, "qp_weights.stein");
  c = base_config();
  c.qp_weights.velocity = 0.0;
  expect_rejected(c, "qp_weights.velocity");
  c = base_config();
  c.q_m_seed(3) = NAN;
  expect_rejected(c, "q_m_seed");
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
    // Specific mode holds lambda_h = h^T Lambda_t h (eq. 3) here, 6 kg.
    if (mode == hitflux::ControlMode::kSpecificInertia) {
      c.impact_inertia = hitflux::ImpactInertia::kDirectionalInertia;
    }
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
    REQUIRE(hitflux::ok(a.step(state, 1e-3, ca)));
    REQUIRE(hitflux::ok(b.step(state, 1e-3, cb)));
    CHECK(std::memcmp(ca.velocity.data(), cb.velocity.data(), sizeof(double) * 7) == 0);
    state.q += 1e-3 * ca.velocity;
  }
}

namespace {

struct Crossing {
  double offset = 1.0;          ///< |x - x*| when the tool crosses the target plane, m
  double speed = 0.0;           ///< tool speed along h then, m/s
  double flux = 0.0;            ///< eq. 7 with the step's lambda_h, m/s
  int limited_steps = 0;        ///< steps that returned kCommandLimited
  bool limited_at_hit = false;  ///< the crossing step did
  int steps = 0;                ///< control steps until the crossing
  /// First step with lambda_h within 2 % of desired_inertia, and the largest
  /// |lambda_h - desired_inertia| / desired_inertia from then to the crossing.
  int lambda_settled_step = -1;
  double lambda_deviation = 0.0;
};

/// Kinematic closed loop (q += dt qd) from q0 until the tool crosses the plane
/// through x* normal to h; then, when `contact` is set, reports the contact
/// and keeps stepping for 3 s, recording the tool path after contact.
Crossing closed_loop_hit(hitflux::HittingController<Robot>& controller, const Config& c,
                         Robot::JointVector q0, std::vector<Eigen::Vector3d>* after_contact) {
  hitflux::RobotState<Robot> state;
  state.q = q0;
  Eigen::Matrix3d R;
  Eigen::Vector3d x;
  Robot::tool_pose(state.q, R, x);
  REQUIRE(x.x() < c.hit_point.x() - 0.1);
  const double dt = 1e-3;
  hitflux::JointCommand<Robot> command;
  Crossing out;
  for (int t = 0; t < 10000; ++t) {
    const hitflux::Status s = controller.step(state, dt, command);
    REQUIRE(hitflux::ok(s));
    const bool limited = s == hitflux::Status::kCommandLimited;
    out.limited_steps += limited ? 1 : 0;
    out.steps = t + 1;
    const double deviation =
        std::fabs(command.impact_inertia - c.desired_inertia) / c.desired_inertia;
    if (out.lambda_settled_step < 0 && deviation < 0.02) out.lambda_settled_step = t;
    if (out.lambda_settled_step >= 0) {
      out.lambda_deviation = std::fmax(out.lambda_deviation, deviation);
    }
    Robot::Jacobian J;
    Robot::tool_jacobian(state.q, J);
    const Eigen::Vector3d v = J.topRows<3>() * command.velocity;
    const Eigen::Vector3d before = x;
    state.q += dt * command.velocity;
    Robot::tool_pose(state.q, R, x);
    if (before.x() < c.hit_point.x() && x.x() >= c.hit_point.x()) {
      out.speed = v.dot(c.direction);
      out.offset = (x - c.hit_point).norm();
      out.flux = hitflux::hitting_flux(command.impact_inertia, c.object_mass, out.speed);
      out.limited_at_hit = limited;
      break;
    }
  }
  if (after_contact != nullptr) {
    controller.notify_contact(x);
    for (int t = 0; t < 3000; ++t) {
      REQUIRE(hitflux::ok(controller.step(state, dt, command)));
      state.q += dt * command.velocity;
      Robot::tool_pose(state.q, R, x);
      after_contact->push_back(x);
    }
  }
  return out;
}

}  // namespace

TEST_CASE("closed-loop kinematic hit: exact-speed DS delivers the desired flux at the target") {
  hitflux::Model<Robot> model;
  Robot::JointVector q0;
  q0 << 0.6, 0.3, 0.0, -1.8, 0.0, 1.0, 0.0;
  for (const auto mode :
       {hitflux::ControlMode::kInverseKinematics, hitflux::ControlMode::kIncreasingInertia,
        hitflux::ControlMode::kSpecificInertia, hitflux::ControlMode::kInertiaQp}) {
    CAPTURE(static_cast<int>(mode));
    Config c = base_config();
    c.mode = mode;
    c.desired_inertia_matrix = Eigen::Matrix3d(Eigen::Vector3d(4.0, 3.0, 2.0).asDiagonal());
    // Specific mode holds lambda_h = h^T Lambda_t h (eq. 3) here, 6 kg.
    if (mode == hitflux::ControlMode::kSpecificInertia) {
      c.impact_inertia = hitflux::ImpactInertia::kDirectionalInertia;
    }
    hitflux::HittingController<Robot> controller(model);
    controller.configure(c);
    const Crossing exact = closed_loop_hit(controller, c, q0, nullptr);
    c.ds_form = hitflux::HittingDsForm::kPaper;
    controller.configure(c);
    const Crossing paper = closed_loop_hit(controller, c, q0, nullptr);
    MESSAGE("mode " << static_cast<int>(mode) << ": exact-speed DS offset " << exact.offset
                    << " m, flux " << exact.flux << "; paper's eq. 8 offset " << paper.offset
                    << " m, flux " << paper.flux << " (desired " << c.desired_flux << "); "
                    << exact.limited_steps << " approach steps velocity-limited");
    CHECK(!exact.limited_at_hit);
    if (mode == hitflux::ControlMode::kSpecificInertia) {
      MESSAGE("specific inertia " << c.desired_inertia << " kg: within 2 % from step "
                                  << exact.lambda_settled_step << " on, largest deviation "
                                  << 100.0 * exact.lambda_deviation << " % up to the hit at step "
                                  << exact.steps);
      REQUIRE(exact.lambda_settled_step >= 0);
      CHECK(exact.steps - exact.lambda_settled_step > 100);
      CHECK(exact.lambda_deviation < 0.02);
    }
    CHECK(exact.offset < c.ds_tube + 1e-3);
    CHECK(exact.flux == doctest::Approx(c.desired_flux).epsilon(0.01));
    // Eq. 8 as printed arrives with alpha < 1: on the line, but too slow.
    CHECK(paper.offset < 0.02);
    CHECK(paper.flux < 0.99 * c.desired_flux);
  }
}

TEST_CASE("after contact the post-impact DS runs on along h, never faster, and stops") {
  hitflux::Model<Robot> model;
  Robot::JointVector q0;
  q0 << 0.6, 0.3, 0.0, -1.8, 0.0, 1.0, 0.0;
  Config c = base_config();
  hitflux::HittingController<Robot> controller(model);
  controller.configure(c);
  std::vector<Eigen::Vector3d> path;
  const Crossing hit = closed_loop_hit(controller, c, q0, &path);
  REQUIRE(controller.in_contact());
  REQUIRE(path.size() == 3000);
  const Eigen::Vector3d contact = path.front();
  double max_speed = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    max_speed = std::fmax(max_speed, (path[i] - path[i - 1]).norm() / 1e-3);
  }
  const Eigen::Vector3d stop = contact + c.post_impact_distance * c.direction;
  MESSAGE("post-impact: max speed " << max_speed << " m/s (contact " << hit.speed
                                    << "), final distance to the stop point "
                                    << (path.back() - stop).norm() << " m");
  CHECK(max_speed <= hit.speed * 1.02);
  CHECK((path.back() - stop).norm() < 2e-3);
  CHECK((path.back() - path[path.size() - 2]).norm() / 1e-3 < 1e-2);
  // A second contact report does not move the stop point.
  controller.notify_contact(contact + Eigen::Vector3d(0.0, 0.0, 0.3));
  hitflux::RobotState<Robot> state;
  state.q = q0;
  hitflux::JointCommand<Robot> command;
  REQUIRE(hitflux::ok(controller.step(state, 1e-3, command)));
  Eigen::Matrix3d R;
  Eigen::Vector3d x;
  Robot::tool_pose(q0, R, x);
  CHECK(command.task_velocity.dot(stop - x) > 0.0);
}

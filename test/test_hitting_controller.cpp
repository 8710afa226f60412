// The hitting controller: configuration errors name the parameter, every
// command respects the limits, bad states give a hold, steps are
// deterministic, and a closed-loop kinematic hit reaches the hit point moving
// along h.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <string>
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
  const hitflux::ConfigureResult r = controller.configure(c);
  CHECK(hitflux::failed(r.status));
  CHECK(std::string(r.message()).find(fragment) != std::string::npos);
  CHECK(!controller.configured());
}

/// Configures and activates `controller` (both must succeed).
void start(hitflux::HittingController<Robot>& controller, const Config& c) {
  const hitflux::ConfigureResult r = controller.configure(c);
  REQUIRE_MESSAGE(r.succeeded(), r.message());
  REQUIRE(controller.activate() == hitflux::Status::kOk);
}

}  // namespace

TEST_CASE("invalid configurations are rejected naming the parameter") {
  Config c = base_config();
  c.direction = Eigen::Vector3d::Zero();
  expect_rejected(c, "direction = 0: its norm");
  c = base_config();
  c.object_mass = 0.0;
  expect_rejected(c, "object_mass = 0: must be > 0 kg");
  c = base_config();
  c.desired_flux = -0.1;
  expect_rejected(c, "desired_flux = -0.1: must be > 0 m/s");
  c = base_config();
  c.hit_point = Eigen::Vector3d(3.0, 0.0, 0.5);
  expect_rejected(c, "outside the reachable sphere");
  c = base_config();
  c.hit_point(1) = NAN;
  expect_rejected(c, "hit_point = nan: component 1 not finite");
  c = base_config();
  c.sigma = 0.0;
  expect_rejected(c, "sigma = 0: must be > 0 sqrt(m)");
  // Fields configure used to accept with NaN (the NaN then only clipped the command);
  // fuzz_controller checks that no non-finite field is accepted.
  c = base_config();
  c.singular_threshold = NAN;
  expect_rejected(c, "singular_threshold = nan: not finite");
  c = base_config();
  c.max_damping = -0.1;
  expect_rejected(c, "max_damping = -0.1: must be >= 0");
  c = base_config();
  c.qp_weights.stein = INFINITY;
  expect_rejected(c, "qp_weights.stein = inf: not finite");
  c = base_config();
  c.mode = hitflux::ControlMode::kInertiaQp;
  c.desired_inertia_matrix = Eigen::Matrix3d::Identity();
  c.qp_weights.velocity = 0.0;
  expect_rejected(c, "qp_weights.velocity = 0: must be > 0");
  c = base_config();
  c.q_m_seed(3) = NAN;
  expect_rejected(c, "q_m_seed = nan: joint 4 not finite");
  c = base_config();
  c.mode = hitflux::ControlMode::kInertiaQp;
  expect_rejected(c, "desired_inertia_matrix = nan: required in inertia-QP mode");
  Eigen::Matrix3d paper;
  paper << 3.2, 3.07, -0.32, 3.07, 3.0, -0.31, -0.32, -0.31, 0.03;  // Section VIII-C
  c.desired_inertia_matrix = paper;
  expect_rejected(c, "desired_inertia_matrix = -0.");
  expect_rejected(c, "not positive definite");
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
    start(controller, c);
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
      if (hitflux::failed(s)) {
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
          hitflux::Status::kInvalidTimeStep);
  }
}

TEST_CASE("inertia-QP step: an exhausted QP budget is reported degraded with a feasible command") {
  hitflux::Model<Robot> model;
  Config c = base_config();
  c.mode = hitflux::ControlMode::kInertiaQp;
  c.desired_inertia_matrix = Eigen::Matrix3d(Eigen::Vector3d(4.0, 3.0, 2.0).asDiagonal());
  c.qp_iteration_budget = 0;
  expect_rejected(c, "qp_iteration_budget = 0: must be >= 1");
  // One iteration: every state whose QP needs more than one active-set change runs out.
  c.qp_iteration_budget = 1;
  hitflux::HittingController<Robot> starved(model);
  start(starved, c);
  c.qp_iteration_budget = hitflux::box_qp_default_budget<Robot::kDof>();
  hitflux::HittingController<Robot> budgeted(model);
  start(budgeted, c);
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int exhausted = 0, moved = 0, exhausted_with_default = 0;
  constexpr double dt = 1e-3;
  for (int t = 0; t < 400; ++t) {
    hitflux::RobotState<Robot> state;
    for (int i = 0; i < 7; ++i) {
      // Half of the joints within 2 mrad of a limit: position bounds become active.
      const double lo = model.lower_limits()(i), hi = model.upper_limits()(i);
      state.q(i) = u(rng) < 0.5 ? (u(rng) < 0.5 ? lo + 2e-3 * u(rng) : hi - 2e-3 * u(rng))
                                : lo + (hi - lo) * u(rng);
    }
    REQUIRE(starved.deactivate() == hitflux::Status::kOk);
    REQUIRE(starved.activate() == hitflux::Status::kOk);
    REQUIRE(budgeted.deactivate() == hitflux::Status::kOk);
    REQUIRE(budgeted.activate() == hitflux::Status::kOk);
    hitflux::JointCommand<Robot> command, reference;
    const hitflux::Status s = starved.step(state, dt, command);
    const hitflux::Status r = budgeted.step(state, dt, reference);
    exhausted_with_default += r == hitflux::Status::kQpBudgetExhausted;
    if (s != hitflux::Status::kQpBudgetExhausted) continue;
    ++exhausted;
    CHECK(hitflux::succeeded(s));
    CHECK(!hitflux::nominal(s));
    REQUIRE(command.velocity.allFinite());
    moved += !command.velocity.isZero();
    for (int i = 0; i < 7; ++i) {
      CHECK(std::fabs(command.velocity(i)) <= model.velocity_limits()(i) * (1.0 + 1e-12));
      const double next = state.q(i) + dt * command.velocity(i);
      CHECK(next >= model.lower_limits()(i) - 1e-12);
      CHECK(next <= model.upper_limits()(i) + 1e-12);
    }
  }
  MESSAGE(exhausted, " of 400 exhausted, ", moved, " of them moving");
  CHECK(exhausted > 40);
  CHECK(moved > exhausted / 2);  // the best iterate, mostly better than the clipped (zero) start
  CHECK(exhausted_with_default == 0);
}

TEST_CASE("steps are bit-identical for identical inputs") {
  hitflux::Model<Robot> model;
  hitflux::HittingController<Robot> a(model), b(model);
  start(a, base_config());
  start(b, base_config());
  hitflux::RobotState<Robot> state;
  state.q << 0.2, 0.5, 0.1, -1.2, 0.2, 0.8, 0.1;
  for (int t = 0; t < 100; ++t) {
    hitflux::JointCommand<Robot> ca, cb;
    REQUIRE(hitflux::succeeded(a.step(state, 1e-3, ca)));
    REQUIRE(hitflux::succeeded(b.step(state, 1e-3, cb)));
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
  /// With c.face_axis: angle between the face normal (from the tool rotation) and h then, rad.
  double face_misalignment = 0.0;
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
    REQUIRE(hitflux::succeeded(s));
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
      if (c.face_axis) {
        const Eigen::Vector3d n = R * c.face_axis->normalized();
        out.face_misalignment = std::atan2(n.cross(c.direction).norm(), n.dot(c.direction));
      }
      break;
    }
  }
  if (after_contact != nullptr) {
    controller.notify_contact(x);
    for (int t = 0; t < 3000; ++t) {
      REQUIRE(hitflux::succeeded(controller.step(state, dt, command)));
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
  for (const bool limit_motion : {false, true})
  for (const auto mode :
       {hitflux::ControlMode::kInverseKinematics, hitflux::ControlMode::kIncreasingInertia,
        hitflux::ControlMode::kSpecificInertia, hitflux::ControlMode::kInertiaQp}) {
    CAPTURE(limit_motion);
    CAPTURE(static_cast<int>(mode));
    Config c = base_config();
    c.mode = mode;
    c.limit_motion = limit_motion;
    c.desired_inertia_matrix = Eigen::Matrix3d(Eigen::Vector3d(4.0, 3.0, 2.0).asDiagonal());
    // Specific mode holds lambda_h = h^T Lambda_t h (eq. 3) here, 6 kg.
    if (mode == hitflux::ControlMode::kSpecificInertia) {
      c.impact_inertia = hitflux::ImpactInertia::kDirectionalInertia;
    }
    hitflux::HittingController<Robot> controller(model);
    start(controller, c);
    const Crossing exact = closed_loop_hit(controller, c, q0, nullptr);
    c.ds_form = hitflux::HittingDsForm::kPaper;
    REQUIRE(controller.deactivate() == hitflux::Status::kOk);
    start(controller, c);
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

namespace {

/// A hit along +x at (0.7, 0.2, 0.35) m from a start 0.2 m behind and 0.1 m
/// beside it, where the tool's z axis (the face normal below) is 78 degrees
/// off h.
Config flat_striker_config() {
  Config c = base_config();
  c.hit_point = Eigen::Vector3d(0.7, 0.2, 0.35);
  c.face_axis = Eigen::Vector3d(0.0, 0.0, 2.0);  // normalised by configure
  return c;
}

Robot::JointVector flat_striker_start() {
  Robot::JointVector q0;
  q0 << 0.567, 0.516, -0.029, -1.553, -0.008, 0.842, 0.0;
  return q0;
}

}  // namespace

TEST_CASE("a flat striker's face is square to h at the hit in every mode, flux kept") {
  hitflux::Model<Robot> model;
  for (const bool limit_motion : {false, true})
  for (const auto mode :
       {hitflux::ControlMode::kInverseKinematics, hitflux::ControlMode::kIncreasingInertia,
        hitflux::ControlMode::kSpecificInertia, hitflux::ControlMode::kHighSpeedBaseline,
        hitflux::ControlMode::kInertiaQp}) {
    CAPTURE(limit_motion);
    CAPTURE(static_cast<int>(mode));
    Config c = flat_striker_config();
    c.mode = mode;
    c.limit_motion = limit_motion;
    c.baseline_speed = 0.65;
    c.desired_inertia_matrix = Eigen::Matrix3d(Eigen::Vector3d(4.0, 3.0, 2.0).asDiagonal());
    if (mode == hitflux::ControlMode::kSpecificInertia) {
      c.impact_inertia = hitflux::ImpactInertia::kDirectionalInertia;
    }
    hitflux::HittingController<Robot> controller(model);
    start(controller, c);
    const Crossing square = closed_loop_hit(controller, c, flat_striker_start(), nullptr);
    MESSAGE("mode " << static_cast<int>(mode) << std::string(limit_motion ? " shaped" : "")
                    << ": face angle at the hit " << square.face_misalignment * 180.0 / std::numbers::pi
                    << " deg, offset " << square.offset << " m, flux " << square.flux
                    << " m/s, speed " << square.speed << " m/s, " << square.steps << " steps");
    CHECK(square.face_misalignment < 0.05 * std::numbers::pi / 180.0);
    CHECK(square.offset < c.ds_tube + 1e-3);
    if (mode == hitflux::ControlMode::kHighSpeedBaseline) {
      CHECK(square.speed == doctest::Approx(c.baseline_speed).epsilon(0.01));
    } else {
      CHECK(square.flux == doctest::Approx(c.desired_flux).epsilon(0.01));
    }
  }
}

TEST_CASE("without the orientation task the face is not square at the same hit") {
  hitflux::Model<Robot> model;
  Config measured = flat_striker_config();  // its face_axis only measures the angle
  Config c = measured;
  c.face_axis.reset();
  hitflux::HittingController<Robot> controller(model);
  start(controller, c);
  const Crossing free = closed_loop_hit(controller, measured, flat_striker_start(), nullptr);
  MESSAGE("orientation free: face angle at the hit "
          << free.face_misalignment * 180.0 / std::numbers::pi << " deg");
  CHECK(free.face_misalignment > 0.1);
}

TEST_CASE("after contact the post-impact DS runs on along h, never faster, and stops") {
  hitflux::Model<Robot> model;
  Robot::JointVector q0;
  q0 << 0.6, 0.3, 0.0, -1.8, 0.0, 1.0, 0.0;
  Config c = base_config();
  hitflux::HittingController<Robot> controller(model);
  start(controller, c);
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
  REQUIRE(hitflux::succeeded(controller.step(state, 1e-3, command)));
  Eigen::Matrix3d R;
  Eigen::Vector3d x;
  Robot::tool_pose(q0, R, x);
  CHECK(command.task_velocity.dot(stop - x) > 0.0);
}

namespace {

hitflux::RobotState<Robot> approach_state() {
  hitflux::RobotState<Robot> state;
  state.q << 0.6, 0.3, 0.0, -1.8, 0.0, 1.0, 0.0;
  return state;
}

bool same_command(const hitflux::JointCommand<Robot>& a, const hitflux::JointCommand<Robot>& b) {
  return std::memcmp(a.velocity.data(), b.velocity.data(), sizeof(double) * 7) == 0 &&
         std::memcmp(a.task_velocity.data(), b.task_velocity.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(&a.hitting_speed, &b.hitting_speed, sizeof(double)) == 0;
}

}  // namespace

TEST_CASE("lifecycle: each transition from a wrong state is refused with its own status") {
  using hitflux::LifecycleState;
  using hitflux::Status;
  hitflux::Model<Robot> model;
  hitflux::HittingController<Robot> controller(model);
  hitflux::JointCommand<Robot> command;
  const hitflux::RobotState<Robot> state = approach_state();

  // Unconfigured: only configure.
  CHECK(controller.lifecycle_state() == LifecycleState::kUnconfigured);
  CHECK(controller.activate() == Status::kNotConfigured);
  CHECK(controller.deactivate() == Status::kNotActive);
  CHECK(controller.cleanup() == Status::kNotConfigured);
  CHECK(controller.step(state, 1e-3, command) == Status::kNotActive);
  const hitflux::ConfigureResult early =
      controller.set_target(Eigen::Vector3d(0.5, 0.2, 0.35), Eigen::Vector3d::UnitX(), 0.6);
  CHECK(early.status == Status::kNotConfigured);
  CHECK(std::string(early.field).empty());
  CHECK(controller.lifecycle_state() == LifecycleState::kUnconfigured);

  // configure leaves the controller inactive: step holds with kNotActive.
  REQUIRE(controller.configure(base_config()).succeeded());
  CHECK(controller.lifecycle_state() == LifecycleState::kInactive);
  command.velocity.setConstant(1.0);
  CHECK(controller.step(state, 1e-3, command) == Status::kNotActive);
  CHECK(command.velocity.isZero(0.0));
  CHECK(controller.update(state, 1e-3, command) == Status::kNotActive);
  CHECK(controller.deactivate() == Status::kNotActive);
  CHECK(controller.lifecycle_state() == LifecycleState::kInactive);

  // Active: steps; configure, activate and cleanup are refused and change nothing.
  REQUIRE(controller.activate() == Status::kOk);
  CHECK(controller.lifecycle_state() == LifecycleState::kActive);
  hitflux::JointCommand<Robot> first, second;
  REQUIRE(hitflux::succeeded(controller.step(state, 1e-3, first)));
  CHECK(first.velocity.norm() > 0.0);
  Config other = base_config();
  other.hit_point = Eigen::Vector3d(0.5, -0.2, 0.5);
  const hitflux::ConfigureResult while_active = controller.configure(other);
  CHECK(while_active.status == Status::kActive);
  CHECK(controller.activate() == Status::kActive);
  CHECK(controller.cleanup() == Status::kActive);
  CHECK(controller.lifecycle_state() == LifecycleState::kActive);
  CHECK(controller.config().hit_point == base_config().hit_point);
  REQUIRE(hitflux::succeeded(controller.step(state, 1e-3, second)));
  CHECK(same_command(first, second));

  // Bad dt has its own code, distinct from the lifecycle's.
  CHECK(controller.step(state, 0.0, command) == Status::kInvalidTimeStep);
  CHECK(controller.step(state, -1e-3, command) == Status::kInvalidTimeStep);
  CHECK(controller.step(state, NAN, command) == Status::kInvalidTimeStep);
  CHECK(controller.step(state, INFINITY, command) == Status::kInvalidTimeStep);
  CHECK(command.velocity.isZero(0.0));

  // Active -> inactive -> unconfigured.
  REQUIRE(controller.deactivate() == Status::kOk);
  CHECK(controller.step(state, 1e-3, command) == Status::kNotActive);
  REQUIRE(controller.cleanup() == Status::kOk);
  CHECK(controller.lifecycle_state() == LifecycleState::kUnconfigured);
  CHECK(!controller.configured());
  CHECK(controller.activate() == Status::kNotConfigured);

  // The lifecycle statuses are failures with messages of their own.
  for (const Status s :
       {Status::kNotConfigured, Status::kNotActive, Status::kActive, Status::kInvalidTimeStep}) {
    CHECK(hitflux::failed(s));
    CHECK(!hitflux::succeeded(s));
    CHECK(hitflux::message(s) != hitflux::message(Status::kInvalidArgument));
  }
}

TEST_CASE("deactivate clears the contact latch; contacts are ignored unless active") {
  hitflux::Model<Robot> model;
  hitflux::HittingController<Robot> controller(model);
  REQUIRE(controller.configure(base_config()).succeeded());
  controller.notify_contact(Eigen::Vector3d(0.55, 0.2, 0.35));
  CHECK(!controller.in_contact());
  REQUIRE(controller.activate() == hitflux::Status::kOk);
  controller.notify_contact(Eigen::Vector3d(0.55, 0.2, 0.35));
  CHECK(controller.in_contact());
  REQUIRE(controller.deactivate() == hitflux::Status::kOk);
  CHECK(!controller.in_contact());
}

TEST_CASE("succeeded, nominal and failed tell the three tiers apart") {
  using hitflux::Status;
  CHECK(hitflux::succeeded(Status::kOk));
  CHECK(hitflux::nominal(Status::kOk));
  CHECK(!hitflux::failed(Status::kOk));
  CHECK(hitflux::succeeded(Status::kCommandLimited));
  CHECK(!hitflux::nominal(Status::kCommandLimited));
  CHECK(!hitflux::failed(Status::kCommandLimited));
  CHECK(!hitflux::succeeded(Status::kSingularConfiguration));
  CHECK(!hitflux::nominal(Status::kSingularConfiguration));
  CHECK(hitflux::failed(Status::kSingularConfiguration));
}

TEST_CASE("configure's refusal names the field, its index and the value") {
  hitflux::Model<Robot> model;
  hitflux::HittingController<Robot> controller(model);
  Config c = base_config();
  c.desired_flux = -0.25;
  hitflux::ConfigureResult r = controller.configure(c);
  CHECK(r.status == hitflux::Status::kInvalidArgument);
  CHECK(std::string(r.field) == "desired_flux");
  CHECK(r.index == -1);
  CHECK(r.value == -0.25);
  CHECK(std::string(r.message()) ==
        "HittingController::configure: desired_flux = -0.25: must be > 0 m/s");

  c = base_config();
  Robot::JointVector posture = c.q_m_seed;
  posture(2) = 4.0;  // joint 3 of the iiwa 7 is limited to +-2.97 rad
  c.null_space_posture = posture;
  r = controller.configure(c);
  CHECK(r.status == hitflux::Status::kInvalidArgument);
  CHECK(std::string(r.field) == "null_space_posture");
  CHECK(r.index == 3);
  CHECK(r.value == 4.0);
  CHECK(std::string(r.message()).find("joint 3 rad outside its limits") != std::string::npos);

  c = base_config();
  c.direction(2) = INFINITY;
  r = controller.configure(c);
  CHECK(r.status == hitflux::Status::kNonFiniteInput);
  CHECK(std::string(r.field) == "direction");
  CHECK(r.index == 2);
  CHECK(std::isinf(r.value));

  c = base_config();
  c.mode = hitflux::ControlMode::kInertiaQp;
  Eigen::Matrix3d asymmetric = Eigen::Matrix3d::Identity();
  asymmetric(0, 2) = 0.5;
  c.desired_inertia_matrix = asymmetric;
  r = controller.configure(c);
  CHECK(std::string(r.field) == "desired_inertia_matrix");
  CHECK(r.index == 2);
  CHECK(r.value == 0.5);
  CHECK(std::string(r.message()).find("not symmetric: entry (0, 2) differs from (2, 0) = 0") !=
        std::string::npos);
  CHECK(!controller.configured());

  // A flat striker's face axis: finite and non-zero.
  c = base_config();
  c.face_axis = Eigen::Vector3d(0.0, NAN, 1.0);
  r = controller.configure(c);
  CHECK(r.status == hitflux::Status::kNonFiniteInput);
  CHECK(std::string(r.field) == "face_axis");
  CHECK(r.index == 1);
  c.face_axis = Eigen::Vector3d::Zero();
  r = controller.configure(c);
  CHECK(r.status == hitflux::Status::kInvalidArgument);
  CHECK(std::string(r.field) == "face_axis");
  c.face_axis = Eigen::Vector3d::UnitZ();
  c.face_alignment_rate = 0.0;
  r = controller.configure(c);
  CHECK(std::string(r.field) == "face_alignment_rate");
  CHECK(std::string(r.message()).find("must be > 0 1/s") != std::string::npos);
  c.face_alignment_rate = 10.0;
  c.mode = hitflux::ControlMode::kInertiaQp;
  c.desired_inertia_matrix = Eigen::Matrix3d::Identity();
  CHECK(controller.configure(c).succeeded());  // the face task runs in every mode
  // Without a face axis its rate is not used, so not checked.
  c = base_config();
  c.face_alignment_rate = -1.0;
  CHECK(controller.configure(c).succeeded());
}

TEST_CASE("each mode validates only the parameters it uses; non-finite values always refused") {
  hitflux::Model<Robot> model;
  hitflux::HittingController<Robot> controller(model);
  // Baseline mode (eq. 25) runs at baseline_speed: phi*, m_o and beta2 are unused.
  Config c = base_config();
  c.mode = hitflux::ControlMode::kHighSpeedBaseline;
  c.desired_flux = 0.0;
  c.object_mass = 0.0;
  c.beta2 = -1.0;
  c.desired_inertia = 0.0;
  c.qp_weights.velocity = 0.0;
  CHECK_MESSAGE(controller.configure(c).succeeded(), controller.configure(c).message());
  REQUIRE(controller.activate() == hitflux::Status::kOk);
  hitflux::JointCommand<Robot> command;
  CHECK(hitflux::succeeded(controller.step(approach_state(), 1e-3, command)));
  CHECK(command.hitting_speed == c.baseline_speed);
  REQUIRE(controller.deactivate() == hitflux::Status::kOk);
  // ... but a NaN there is still a refused configuration.
  c.desired_flux = NAN;
  CHECK(controller.configure(c).status == hitflux::Status::kNonFiniteInput);
  // The flux modes do not use baseline_speed; the QP mode not the eq. 13 damping.
  c = base_config();
  c.baseline_speed = 0.0;
  c.desired_inertia = -1.0;
  c.qp_weights.velocity = 0.0;
  CHECK(controller.configure(c).succeeded());
  c.mode = hitflux::ControlMode::kInertiaQp;
  c.qp_weights.velocity = 1e-3;
  c.desired_inertia_matrix = Eigen::Matrix3d(Eigen::Vector3d(4.0, 3.0, 2.0).asDiagonal());
  c.singular_threshold = -1.0;
  c.max_damping = -1.0;
  c.beta1 = -1.0;
  c.beta2 = -1.0;
  CHECK(controller.configure(c).succeeded());
  // Reaching (linear DS) does not use the hitting DS's shape or the post-impact distance.
  c = base_config();
  c.motion = hitflux::TaskMotion::kReach;
  c.sigma = 0.0;
  c.ds_tube = -1.0;
  c.post_impact_distance = -1.0;
  CHECK(controller.configure(c).succeeded());
  // The specific mode uses desired_inertia; the inverse-kinematics mode does not use beta1.
  c = base_config();
  c.mode = hitflux::ControlMode::kSpecificInertia;
  c.desired_inertia = 0.0;
  CHECK(std::string(controller.configure(c).field) == "desired_inertia");
  c.mode = hitflux::ControlMode::kInverseKinematics;
  c.beta1 = -1.0;
  CHECK(controller.configure(c).succeeded());
  c.mode = hitflux::ControlMode::kIncreasingInertia;
  CHECK(std::string(controller.configure(c).field) == "beta1");
}

TEST_CASE("set_target moves the next command toward the new point; a refused one changes nothing") {
  hitflux::Model<Robot> model;
  for (const auto mode :
       {hitflux::ControlMode::kIncreasingInertia, hitflux::ControlMode::kInertiaQp,
        hitflux::ControlMode::kHighSpeedBaseline}) {
    CAPTURE(static_cast<int>(mode));
    Config c = base_config();
    c.mode = mode;
    c.desired_inertia_matrix = Eigen::Matrix3d(Eigen::Vector3d(4.0, 3.0, 2.0).asDiagonal());
    const hitflux::RobotState<Robot> state = approach_state();
    Eigen::Matrix3d R;
    Eigen::Vector3d x;
    Robot::tool_pose(state.q, R, x);

    // Reference: the next command with no set_target call at all.
    hitflux::HittingController<Robot> reference(model), controller(model);
    start(reference, c);
    start(controller, c);
    hitflux::JointCommand<Robot> expected, command;
    REQUIRE(hitflux::succeeded(reference.step(state, 1e-3, expected)));
    REQUIRE(hitflux::succeeded(controller.step(state, 1e-3, command)));
    REQUIRE(hitflux::succeeded(reference.step(state, 1e-3, expected)));

    // Refused targets, one per rule: the next command is bitwise the reference's.
    struct Bad {
      Eigen::Vector3d point, direction;
      double flux;
      const char* field;
      int index;
      double value;
    };
    const Eigen::Vector3d p = c.hit_point, h = c.direction;
    std::vector<Bad> bad = {
        {Eigen::Vector3d(p.x(), NAN, p.z()), h, 0.6, "hit_point", 1, NAN},
        {Eigen::Vector3d(3.0, 0.0, 0.5), h, 0.6, "hit_point", -1,
         Eigen::Vector3d(3, 0, 0.5).norm()},
        {p, Eigen::Vector3d::Zero(), 0.6, "direction", -1, 0.0},
        {p, Eigen::Vector3d(1.0, 0.0, -INFINITY), 0.6, "direction", 2, -INFINITY},
        {p, h, NAN, "desired_flux", -1, NAN},
    };
    if (mode != hitflux::ControlMode::kHighSpeedBaseline)
      bad.push_back({p, h, -0.5, "desired_flux", -1, -0.5});
    for (const Bad& b : bad) {
      const hitflux::ConfigureResult r = controller.set_target(b.point, b.direction, b.flux);
      CAPTURE(r.message());
      CHECK(hitflux::failed(r.status));
      CHECK(std::string(r.field) == b.field);
      CHECK(r.index == b.index);
      CHECK((r.value == b.value || (std::isnan(r.value) && std::isnan(b.value))));
      CHECK(std::string(r.message()).rfind("HittingController::set_target: ", 0) == 0);
    }
    CHECK(controller.config().hit_point == c.hit_point);
    REQUIRE(hitflux::succeeded(controller.step(state, 1e-3, command)));
    CHECK(same_command(command, expected));

    // A valid target 15 cm to the side: the DS now pulls towards it, q_m stays.
    const Robot::JointVector q_m = controller.manipulability_configuration();
    const Eigen::Vector3d moved = c.hit_point + Eigen::Vector3d(0.0, -0.15, 0.05);
    const Eigen::Vector3d tilted = Eigen::Vector3d(1.0, 0.2, 0.0);
    const hitflux::ConfigureResult accepted = controller.set_target(moved, tilted, 0.4);
    REQUIRE_MESSAGE(accepted.succeeded(), accepted.message());
    CHECK(controller.config().direction.isApprox(tilted.normalized(), 1e-15));
    CHECK(controller.manipulability_configuration() == q_m);
    REQUIRE(hitflux::succeeded(controller.step(state, 1e-3, command)));
    REQUIRE(hitflux::succeeded(reference.step(state, 1e-3, expected)));
    const Eigen::Vector3d towards = (moved - x).normalized();
    CHECK(command.task_velocity.normalized().dot(towards) >
          expected.task_velocity.normalized().dot(towards));
    // It is the hitting DS (eqs. 8-9, 22) through the new x* along the new h.
    hitflux::HittingDs ds;
    ds.target = moved;
    ds.hitting_velocity = command.hitting_speed * tilted.normalized();
    ds.gain = -c.ds_rate * Eigen::Matrix3d::Identity();
    ds.sigma = c.sigma;
    ds.form = c.ds_form;
    ds.tube = c.ds_tube;
    CHECK((command.task_velocity - hitflux::hitting_ds_velocity(ds, x)).norm() < 1e-9);
    // The tool velocity the joint command produces turns the same way.
    Robot::Jacobian J;
    Robot::tool_jacobian(state.q, J);
    const Eigen::Vector3d v_new = J.topRows<3>() * command.velocity;
    const Eigen::Vector3d v_old = J.topRows<3>() * expected.velocity;
    CHECK(v_new.normalized().dot(towards) > v_old.normalized().dot(towards));
    if (mode != hitflux::ControlMode::kHighSpeedBaseline) {
      // The hitting speed follows the new phi* (eq. 22).
      CHECK(command.hitting_speed == doctest::Approx(hitflux::hitting_speed_for_flux(
                                         command.impact_inertia, c.object_mass, 0.4)));
    }
    // Inactive too; the reference controller's target is still the configured one.
    REQUIRE(controller.deactivate() == hitflux::Status::kOk);
    CHECK(controller.set_target(c.hit_point, c.direction, 0.6).succeeded());
    CHECK(reference.config().hit_point == c.hit_point);
  }
}

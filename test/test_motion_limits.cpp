// Acceleration and jerk limits: the shipped robots' values follow the rule
// their codegen config states, the tracking filter keeps any command sequence
// within them, the independent check names the joint and the bound, and the
// hitting controller's commands stay within them from activation to contact
// while the hit still delivers the desired flux.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "hitflux/hitting_controller.hpp"
#include "hitflux/model.hpp"
#include "hitflux/motion_limits.hpp"
#include "support/robots.hpp"

using namespace hitflux::test;

namespace {

/// The rule of codegen/robots/*.codegen, recomputed from the generated model
/// over a uniform sample of the joint ranges: min((effort - max |g|) /
/// (2 max M_ii), velocity / 0.1 s) for the acceleration, that / 0.02 s for the jerk.
template <class Robot>
void check_stated_rule() {
  constexpr int N = Robot::kDof;
  const hitflux::Model<Robot> model;
  std::mt19937_64 rng(7);
  typename Robot::JointVector max_mass = Robot::JointVector::Zero();
  typename Robot::JointVector max_gravity = Robot::JointVector::Zero();
  for (int s = 0; s < 20000; ++s) {
    typename Robot::JointVector q;
    for (int i = 0; i < N; ++i) {
      const double lo = std::isfinite(model.lower_limits()(i)) ? model.lower_limits()(i) : -M_PI;
      const double hi = std::isfinite(model.upper_limits()(i)) ? model.upper_limits()(i) : M_PI;
      q(i) = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    typename Robot::Jacobian J;
    typename Robot::MassMatrix M;
    Robot::jacobian_and_mass_matrix(q, J, M);
    typename Robot::JointVector g;
    Robot::gravity_torques(q, g);
    for (int i = 0; i < N; ++i) {
      max_mass(i) = std::fmax(max_mass(i), M(i, i));
      max_gravity(i) = std::fmax(max_gravity(i), std::fabs(g(i)));
    }
  }
  for (int i = 0; i < N; ++i) {
    CAPTURE(i + 1);
    const double rule =
        std::fmin((model.effort_limits()(i) - max_gravity(i)) / (2.0 * max_mass(i)),
                  model.velocity_limits()(i) / 0.1);
    const double a = model.acceleration_limits()(i);
    // Rounded down to 0.1 (the sample's maximum of M_ii is itself a lower bound).
    CHECK(a <= rule * 1.01);
    CHECK(a >= rule - 0.11);
    CHECK(model.jerk_limits()(i) == doctest::Approx(a / 0.02).epsilon(1e-12));
  }
}

using Robot = Iiwa7;
using Vector = Robot::JointVector;

/// Every step of `commands` (the first from rest) within the model's limits, checked here directly.
void check_sequence(const hitflux::Model<Robot>& model, const Vector& previous,
                    const Vector& previous_acceleration, const Vector& next, double dt,
                    int& violations) {
  for (int i = 0; i < Robot::kDof; ++i) {
    const double a = (next(i) - previous(i)) / dt;
    const double j = (a - previous_acceleration(i)) / dt;
    if (std::fabs(a) > model.acceleration_limits()(i) * (1.0 + 1e-9) ||
        std::fabs(j) > model.jerk_limits()(i) * (1.0 + 1e-9)) {
      ++violations;
    }
  }
}

/// The default hit at (0.55, 0.2, 0.35) m with limit_motion on.
hitflux::HittingControllerConfig<Robot> shaped_hit_config() {
  hitflux::HittingControllerConfig<Robot> c;
  c.hit_point = Eigen::Vector3d(0.55, 0.2, 0.35);
  c.q_m_seed << 0.3, 0.7, 0.0, -1.8, 0.0, 0.9, 0.0;
  c.limit_motion = true;
  return c;
}

}  // namespace

TEST_CASE("the shipped robots' acceleration and jerk limits follow their stated rule") {
  check_stated_rule<Iiwa7>();
  check_stated_rule<Iiwa14Pybullet>();
  check_stated_rule<Testarm6>();
}

TEST_CASE("the tracking filter keeps random targets within the acceleration and jerk limits") {
  const hitflux::Model<Robot> model;
  hitflux::JointMotionLimiter<Robot::kDof> limiter;
  limiter.start(Vector::Zero());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double dt = 1e-3;
  Vector target = Vector::Zero(), v = Vector::Zero(), a = Vector::Zero();
  int violations = 0;
  for (int k = 0; k < 20000; ++k) {
    if (k % 400 == 0) {
      for (int i = 0; i < Robot::kDof; ++i) target(i) = model.velocity_limits()(i) * u(rng);
    }
    Vector out;
    static_cast<void>(limiter.track(target, model.acceleration_limits(), model.jerk_limits(), dt,
                                    out));
    check_sequence(model, v, a, out, dt, violations);
    CHECK(!hitflux::check_joint_motion<Robot::kDof>(v, a, out, model.acceleration_limits(),
                                                    model.jerk_limits(), dt));
    limiter.commit(out, dt);
    a = (out - v) / dt;
    v = out;
    // 400 cycles reach any target: no overshoot past it at the end of a hold.
    if (k % 400 == 399) CHECK((v - target).cwiseAbs().maxCoeff() < 1e-12);
  }
  CHECK(violations == 0);
}

TEST_CASE("the tracking filter stops within the braking bound's distance") {
  // The speed the bound lets through while the command accelerates at a towards the limit
  // (bound(s) = s); from there the filter, told to stop, ramps its acceleration down at j_max
  // and brakes within a_max. It ends within d plus a third of the controller's braking margin
  // (the half of a_max kept for the ramp falls short where the ramp is most of the stop), and
  // it is no crawl: at least 40 % of d for d >= 10 mrad.
  const double dt = 1e-3;
  using One = Eigen::Matrix<double, 1, 1>;
  const double margin = hitflux::HittingController<Robot>::kBrakingMargin;
  int cases = 0;
  double excess = -INFINITY;  // rad past d
  for (const double a_max : {12.7, 17.1, 31.4}) {
    const double j_max = a_max / 0.02;  // the shipped robots' rule
    for (const double d : {1e-4, 1e-3, 3e-3, 0.01, 0.03, 0.1, 0.3, 1.0}) {
      for (const double a : {0.0, 5.0, 0.5 * a_max, a_max}) {
        CAPTURE(a_max);
        CAPTURE(d);
        CAPTURE(a);
        double lo = 0.0, hi = 10.0;
        for (int k = 0; k < 60; ++k) {
          const double s = 0.5 * (lo + hi);
          (hitflux::braking_speed_bound(d, s, a, a_max, j_max) >= s ? lo : hi) = s;
        }
        if (lo < 1e-3) continue;  // already too late to brake: the bound asks for rest
        hitflux::JointMotionLimiter<1> filter;
        filter.start(One::Constant(lo), One::Constant(a));
        double travel = 0.0;
        for (int k = 0; k < 100000; ++k) {
          One out;
          static_cast<void>(
              filter.track(One::Zero(), One::Constant(a_max), One::Constant(j_max), dt, out));
          filter.commit(out, dt);
          travel += out(0) * dt;
          if (out(0) <= 0.0) break;
        }
        CHECK(travel <= d + margin / 3.0);
        if (d >= 0.01) CHECK(travel >= 0.4 * d);
        excess = std::fmax(excess, travel - d);
        ++cases;
      }
    }
  }
  MESSAGE(cases << " stops, at most " << excess * 1e3 << " mrad past d");
  CHECK(cases >= 60);
  // Without an acceleration towards the limit it is sqrt(a_max d).
  CHECK(hitflux::braking_speed_bound(0.1, 1.0, -3.0, 10.0, 500.0) == doctest::Approx(1.0));
  CHECK(hitflux::braking_speed_bound(-1e-3, 1.0, 0.0, 10.0, 500.0) == 0.0);
}

TEST_CASE("a lagging joint driven into its position limit at full speed stops before it") {
  // The controller's rule on one joint of the iiwa7 (joint 6: 31.4 rad/s^2, 1,570 rad/s^3):
  // the filter asked for v_max towards the limit, bounded by braking_speed_bound from its own
  // state, the joint following the command through a first-order lag of up to 20 ms (the
  // simulated torque loop) and the margin growing with its speed, as with tracking_lag.
  const hitflux::Model<Robot> model;
  const int joint = 5;
  const double a_max = model.acceleration_limits()(joint), j_max = model.jerk_limits()(joint);
  const double limit = model.upper_limits()(joint), dt = 1e-3, lag = 0.02;
  using One = Eigen::Matrix<double, 1, 1>;
  const One a_bound = One::Constant(a_max), j_bound = One::Constant(j_max);
  double deepest = -INFINITY;
  int steps = 0;
  for (double start = limit - 0.05; start > limit - 1.5; start -= 0.01) {
    for (const double tau : {0.0, 0.01, 0.02}) {
      hitflux::JointMotionLimiter<1> filter;
      filter.start(One::Zero());
      double q = start, speed = 0.0;
      One previous = One::Zero(), previous_acceleration = One::Zero();
      for (int k = 0; k < 3000; ++k) {
        const double margin = hitflux::HittingController<Robot>::kBrakingMargin + lag * speed;
        const double bound = hitflux::braking_speed_bound(limit - margin - q, filter.velocity()(0),
                                                          filter.acceleration()(0), a_max, j_max);
        const double hard = (limit - q) / dt;
        One target = One::Constant(std::fmin(model.velocity_limits()(joint), bound));
        One out;
        static_cast<void>(filter.track(target, a_bound, j_bound, dt, out));
        out(0) = std::fmin(out(0), hard);
        if (hitflux::check_joint_motion<1>(previous, previous_acceleration, out, a_bound, j_bound,
                                           dt)) {
          ++steps;
        }
        filter.commit(out, dt);
        previous_acceleration = (out - previous) / dt;
        previous = out;
        speed = tau > 0.0 ? speed + (out(0) - speed) * dt / tau : out(0);
        q += speed * dt;
        deepest = std::fmax(deepest, q - limit);
      }
    }
  }
  MESSAGE("closest approach " << -deepest * 1e3 << " mrad before the limit");
  CHECK(deepest < 0.0);
  CHECK(steps == 0);
}

TEST_CASE("check_joint_motion names the joint and the bound") {
  const hitflux::Model<Robot> model;
  const double dt = 1e-3;
  Vector next = Vector::Zero();
  next(3) = 2.0 * model.acceleration_limits()(3) * dt;
  const hitflux::MotionLimitViolation v = hitflux::check_joint_motion<Robot::kDof>(
      Vector::Zero(), Vector::Zero(), next, model.acceleration_limits(), model.jerk_limits(), dt);
  CHECK(v.limit == hitflux::MotionLimit::kAcceleration);
  CHECK(v.joint == 3);
  CHECK(v.value == doctest::Approx(2.0 * model.acceleration_limits()(3)));
  Vector small = Vector::Zero();
  small(1) = 0.5 * model.acceleration_limits()(1) * dt;  // within a_max, jerk 0.5 a_max / dt
  const hitflux::MotionLimitViolation w = hitflux::check_joint_motion<Robot::kDof>(
      Vector::Zero(), Vector::Zero(), small, model.acceleration_limits(), model.jerk_limits(), dt);
  CHECK(w.limit == hitflux::MotionLimit::kJerk);
  CHECK(w.joint == 1);
}

TEST_CASE("controller commands stay within the acceleration and jerk limits and the hit keeps its flux") {
  const hitflux::Model<Robot> model;
  Vector q0;
  q0 << 0.6, 0.3, 0.0, -1.8, 0.0, 1.0, 0.0;
  for (const auto mode :
       {hitflux::ControlMode::kInverseKinematics, hitflux::ControlMode::kIncreasingInertia,
        hitflux::ControlMode::kSpecificInertia, hitflux::ControlMode::kInertiaQp}) {
    CAPTURE(static_cast<int>(mode));
    hitflux::HittingControllerConfig<Robot> c;
    c.mode = mode;
    c.hit_point = Eigen::Vector3d(0.55, 0.2, 0.35);
    c.direction = Eigen::Vector3d::UnitX();
    c.q_m_seed << 0.3, 0.7, 0.0, -1.8, 0.0, 0.9, 0.0;
    c.desired_inertia_matrix = Eigen::Matrix3d(Eigen::Vector3d(4.0, 3.0, 2.0).asDiagonal());
    c.limit_motion = true;
    hitflux::HittingController<Robot> controller(model);
    REQUIRE(controller.configure(c).succeeded());
    REQUIRE(controller.activate() == hitflux::Status::kOk);
    const double dt = 1e-3;
    hitflux::RobotState<Robot> state;
    state.q = q0;
    Vector previous = Vector::Zero(), previous_acceleration = Vector::Zero();
    int violations = 0;
    double flux = 0.0;
    bool crossed = false;
    hitflux::Data<Robot> data(model);
    for (int k = 0; k < 5000 && !crossed; ++k) {
      hitflux::JointCommand<Robot> command;
      REQUIRE(!hitflux::failed(controller.step(state, dt, command)));
      check_sequence(model, previous, previous_acceleration, command.velocity, dt, violations);
      for (int i = 0; i < Robot::kDof; ++i) {
        CHECK(std::fabs(command.velocity(i)) <= model.velocity_limits()(i));
        const double next = state.q(i) + command.velocity(i) * dt;
        CHECK(next >= model.lower_limits()(i));
        CHECK(next <= model.upper_limits()(i));
      }
      previous_acceleration = (command.velocity - previous) / dt;
      previous = command.velocity;
      state.q += command.velocity * dt;
      state.qd = command.velocity;
      REQUIRE(hitflux::succeeded(
          hitflux::compute_translational_task_inertia(model, data, state.q)));
      if ((data.tool_position - c.hit_point).dot(c.direction) >= 0.0) {
        crossed = true;
        const double v = (data.jacobian.topRows<3>() * state.qd).dot(c.direction);
        flux = hitflux::hitting_flux(hitflux::effective_mass(data, c.direction), c.object_mass, v);
      }
    }
    REQUIRE(crossed);
    MESSAGE("flux " << flux << " of " << c.desired_flux << ", " << violations
                    << " joint steps beyond the limits");
    CHECK(violations == 0);
    if (mode == hitflux::ControlMode::kSpecificInertia) {
      // Here the descent towards lambda* takes the arm where the task's own
      // joint accelerations exceed the limits in the last 30 ms: the tool
      // leaves the line and arrives slow (0.551 of 0.6 m/s). A known shortfall
      // of the shaping (docs/controller.md), bounded here so that it cannot grow.
      CHECK(flux == doctest::Approx(c.desired_flux).epsilon(0.08));
    } else {
      CHECK(flux == doctest::Approx(c.desired_flux).epsilon(0.01));
    }
  }
}

TEST_CASE("with the motion limits the increasing-inertia ascent settles on its maximum and the reach holds") {
  // Experiment 1's reach (x* = (0.5, 0.5, 0.5) m, f = -1.5 (x - x*), beta1 = 0.05, beta2 = 10),
  // kinematic. Near the maximum of m_h the ascent's rate beta2 |c| reaches 10^2 to 10^3 1/s,
  // which the acceleration-limited joints cannot reverse: uncapped it cycles, m_h swings between
  // 6 and 9 kg and the tool stays 20 to 120 mm off x*. Unshaped the same run ends 1.3 mm off with
  // m_h 9.86 kg.
  const hitflux::Model<Robot> model;
  for (const auto inertia :
       {hitflux::ImpactInertia::kEffectiveMass, hitflux::ImpactInertia::kDirectionalInertia}) {
    CAPTURE(static_cast<int>(inertia));
    hitflux::HittingControllerConfig<Robot> c;
    c.mode = hitflux::ControlMode::kIncreasingInertia;
    c.motion = hitflux::TaskMotion::kReach;
    c.impact_inertia = inertia;
    c.hit_point = Eigen::Vector3d(0.5, 0.5, 0.5);
    c.ds_rate = 1.5;
    c.beta1 = 0.05;
    c.beta2 = 10.0;
    c.q_m_seed << 0.0, 1.0, 0.0, -1.4, 0.0, -0.8, 0.0;
    c.limit_motion = true;
    hitflux::HittingController<Robot> controller(model);
    REQUIRE(controller.configure(c).succeeded());
    REQUIRE(controller.activate() == hitflux::Status::kOk);
    const double dt = 1e-3;
    hitflux::RobotState<Robot> state;
    state.q << -0.6, 0.5, 0.0, -1.9, 0.0, 0.6, 0.0;
    Vector previous = Vector::Zero(), previous_acceleration = Vector::Zero();
    int violations = 0;
    double inertia_low = 1e9, inertia_high = 0.0;
    hitflux::JointCommand<Robot> command;
    for (int k = 0; k < 5000; ++k) {
      REQUIRE(!hitflux::failed(controller.step(state, dt, command)));
      check_sequence(model, previous, previous_acceleration, command.velocity, dt, violations);
      previous_acceleration = (command.velocity - previous) / dt;
      previous = command.velocity;
      state.q += command.velocity * dt;
      state.qd = command.velocity;
      if (k >= 4000) {
        inertia_low = std::fmin(inertia_low, command.impact_inertia);
        inertia_high = std::fmax(inertia_high, command.impact_inertia);
      }
    }
    Eigen::Matrix3d rotation;
    Eigen::Vector3d tool;
    Robot::tool_pose(state.q, rotation, tool);
    const double miss = (tool - c.hit_point).norm();
    MESSAGE("tool " << miss * 1e3 << " mm off x*; impact inertia " << inertia_low << " to "
                    << inertia_high << " kg over the last second; " << violations
                    << " joint steps beyond the limits");
    CHECK(violations == 0);
    CHECK(miss < 0.005);
    // Settled: the last second's inertia within 3 % of its own mean, and past 8.5 kg.
    CHECK(inertia_high - inertia_low < 0.03 * 0.5 * (inertia_high + inertia_low));
    CHECK(inertia_low > 8.5);
  }
}

TEST_CASE("with the motion limits a joint past its position limit is not thrown back in one cycle") {
  // A torque loop can carry a joint a little past its limit. Unshaped, q + qd dt back inside
  // needs qd = (lower - q) / dt: 0.1 rad/s from rest for 0.1 mrad, 100 rad/s^2 in one cycle.
  const hitflux::Model<Robot> model;
  hitflux::HittingController<Robot> controller(model);
  REQUIRE(controller.configure(shaped_hit_config()).succeeded());
  REQUIRE(controller.activate() == hitflux::Status::kOk);
  hitflux::RobotState<Robot> state;
  state.q << 0.6, 0.3, 0.0, -1.8, 0.0, 1.0, 0.0;
  state.q(3) = model.lower_limits()(3) - 1e-4;
  const double dt = 1e-3;
  hitflux::JointCommand<Robot> command;
  Vector previous = Vector::Zero(), previous_acceleration = Vector::Zero();
  int violations = 0;
  for (int k = 0; k < 200; ++k) {
    REQUIRE(!hitflux::failed(controller.step(state, dt, command)));
    check_sequence(model, previous, previous_acceleration, command.velocity, dt, violations);
    CHECK(command.velocity(3) >= 0.0);  // never deeper
    previous_acceleration = (command.velocity - previous) / dt;
    previous = command.velocity;
    state.q += command.velocity * dt;
    state.qd = command.velocity;
  }
  CHECK(violations == 0);
}

TEST_CASE("start_motion_from hands a moving arm over within the acceleration and jerk limits") {
  const hitflux::Model<Robot> model;
  hitflux::HittingController<Robot> controller(model);
  REQUIRE(controller.configure(shaped_hit_config()).succeeded());
  Vector velocity, acceleration;
  velocity << 0.2, -0.1, 0.05, 0.3, 0.0, -0.2, 0.1;
  acceleration << 1.0, -2.0, 0.5, 3.0, 0.0, -1.0, 0.5;
  CHECK(controller.start_motion_from(velocity) == hitflux::Status::kNotActive);
  REQUIRE(controller.activate() == hitflux::Status::kOk);
  Vector bad = velocity;
  bad(2) = NAN;
  CHECK(controller.start_motion_from(bad) == hitflux::Status::kNonFiniteInput);
  CHECK(controller.start_motion_from(velocity, acceleration) == hitflux::Status::kOk);
  hitflux::RobotState<Robot> state;
  state.q << 0.6, 0.3, 0.0, -1.8, 0.0, 1.0, 0.0;
  state.qd.setZero();  // a measured velocity that lags the command: not where the filter starts
  const double dt = 1e-3;
  hitflux::JointCommand<Robot> command;
  REQUIRE(!hitflux::failed(controller.step(state, dt, command)));
  int violations = 0;
  check_sequence(model, velocity, acceleration, command.velocity, dt, violations);
  CHECK(violations == 0);
  CHECK(controller.start_motion_from(velocity) == hitflux::Status::kNotActive);  // after a step
}

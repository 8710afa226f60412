// Acceleration and jerk limits: the shipped robots' values follow the rule
// their codegen config states, the tracking filter keeps any command sequence
// within them, and the independent check names the joint and the bound.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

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

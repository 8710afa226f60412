// Planning one placing hit (hitflux/hit_plan.hpp) on the iiwa7 model: the
// minimum-norm speed capacity against a direct computation, a feasible plan checked against
// closed-form geometry, eq. 22, eq. 34 and forward kinematics, the rejection of a target beyond
// one hit with the needed and achievable flux in the message, and the errors of bad requests.
#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <string>

#include "hitflux/hit_plan.hpp"
#include "hitflux/joint_approach.hpp"
#include "hitflux/robots/iiwa7.hpp"

namespace {

using Robot = hitflux::robots::iiwa7::Robot;
using JointVector = Robot::JointVector;

// The scenario of sim/scenarios/place_default.toml, turned to face the target.
hitflux::PlacementRequest<7> request_for(const Eigen::Vector3d& target) {
  hitflux::PlacementRequest<7> r;
  r.box_centre = Eigen::Vector3d(0.45, 0.3, 0.25);
  r.box_half_size = Eigen::Vector3d::Constant(0.05);
  r.box_yaw = std::atan2(target.y() - 0.3, target.x() - 0.45);
  r.object_mass = 0.4;
  r.target = target;
  r.striker_radius = 0.03;
  r.placement_gain = hitflux::placement_gain({1.6, 0.07, 9.81});
  return r;
}

Eigen::Vector3d tool_point(const JointVector& q) {
  Eigen::Matrix3d R;
  Eigen::Vector3d x;
  Robot::Jacobian J;
  Robot::tool_pose_and_jacobian(q, R, x, J);
  return x;
}

hitflux::PlacementPlanOptions fast_options() {
  hitflux::PlacementPlanOptions o;
  o.feasibility.seeds = 30;
  return o;
}

}  // namespace

TEST_CASE("minimum-norm speed capacity: the scaled pseudo-inverse direction to its first bound") {
  std::mt19937_64 generator(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix<double, 3, 7> Jv;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 7; ++j) Jv(i, j) = 0.5 * normal(generator);
    }
    Eigen::Vector3d h(normal(generator), normal(generator), normal(generator));
    h.normalize();
    Eigen::Matrix<double, 7, 1> hi, lo;
    for (int j = 0; j < 7; ++j) {
      hi(j) = 0.5 + std::fabs(normal(generator));
      lo(j) = -(0.5 + std::fabs(normal(generator)));
    }
    // Above the damping threshold the damped pseudo-inverse is the exact one.
    if (std::sqrt((Jv * Jv.transpose()).determinant()) < 0.05) continue;
    ++checked;
    const Eigen::Matrix<double, 7, 1> direction =
        Jv.transpose() * (Jv * Jv.transpose()).ldlt().solve(h);
    double scale = INFINITY;
    for (int j = 0; j < 7; ++j) {
      scale = std::fmin(scale, direction(j) > 0 ? hi(j) / direction(j) : lo(j) / direction(j));
    }
    double speed = 0.0, lp_speed = 0.0;
    Eigen::Matrix<double, 7, 1> qd, lp_qd;
    REQUIRE(hitflux::max_speed_minimum_norm<7>(Jv, h, lo, hi, speed, qd) == hitflux::Status::kOk);
    REQUIRE(hitflux::max_speed_along<7>(Jv, h, lo, hi, lp_speed, lp_qd) == hitflux::Status::kOk);
    CHECK(speed == doctest::Approx(scale).epsilon(1e-9));
    CHECK((qd - scale * direction).norm() < 1e-9 * (1.0 + scale));
    CHECK((qd.array() <= hi.array() + 1e-12).all());
    CHECK((qd.array() >= lo.array() - 1e-12).all());
    CHECK(speed <= lp_speed + 1e-9);  // the LP optimises over every feasible qd
  }
  CHECK(checked > 100);
}

TEST_CASE("placement plan: geometry, flux, impact and start configurations, sigma, controller") {
  const hitflux::Model<Robot> model;
  const Eigen::Vector3d target(1.55, 0.5, 0.0);
  const hitflux::PlacementRequest<7> request = request_for(target);
  hitflux::PlacementPlan<Robot> plan;
  const hitflux::PlacementPlanOptions options = fast_options();
  REQUIRE(hitflux::plan_placement(model, request, options, plan) == hitflux::Status::kOk);
  INFO(hitflux::describe(plan));

  // The box faces the target: h is the unit vector to it, the contact is the face centre and the
  // tool point the striker radius behind it.
  const Eigen::Vector3d to_target = Eigen::Vector3d(1.55 - 0.45, 0.5 - 0.3, 0.0);
  const Eigen::Vector3d h = to_target.normalized();
  CHECK((plan.geometry.direction - h).norm() < 1e-12);
  CHECK((plan.contact_tool_point - (request.box_centre - 0.08 * h)).norm() < 1e-12);
  CHECK(plan.geometry.face_normal_angle < 1e-6);

  // d = theta phi^2, phi = sqrt(d / theta), within what the arm can deliver there.
  const double needed = std::sqrt(to_target.norm() / request.placement_gain);
  CHECK(plan.flux.needed_flux == doctest::Approx(needed).epsilon(1e-12));
  CHECK(plan.desired_flux == doctest::Approx(needed).epsilon(1e-12));
  CHECK_FALSE(plan.clipped);
  CHECK(plan.desired_flux <= plan.feasibility.best_flux.flux);
  // Eq. 22: the speed at the impact inertia that gives the desired flux (eq. 7 inverted).
  CHECK(plan.impact_speed ==
        doctest::Approx(plan.desired_flux * (1.0 + 0.4 / plan.impact_inertia)).epsilon(1e-12));

  // Impact configuration at the contact tool point; start configuration behind it along h,
  // both within the position limits.
  CHECK((tool_point(plan.impact_q) - plan.contact_tool_point).norm() < 1e-5);
  CHECK((plan.start_point - tool_point(plan.start_q)).norm() < 1e-12);
  CHECK((plan.contact_tool_point - plan.start_point).dot(h) > 0.05);
  CHECK((plan.start_q.array() >= model.lower_limits().array()).all());
  CHECK((plan.start_q.array() <= model.upper_limits().array()).all());

  // Eq. 34, written out: sigma < sqrt(eps / ln(1 + v / (k l0) ln(d0 / eps))).
  const double l0 = (plan.contact_tool_point - plan.start_point).dot(h);
  const Eigen::Vector3d off_line = (plan.start_point - plan.contact_tool_point) -
                                   (plan.start_point - plan.contact_tool_point).dot(h) * h;
  const double d0 = off_line.norm(), eps = options.alignment_tolerance;
  REQUIRE(d0 > eps);  // the ready point is above the line: the bound is finite
  const double bound = std::sqrt(
      eps / std::log(1.0 + plan.impact_speed / (options.ds_rate * l0) * std::log(d0 / eps)));
  CHECK(plan.sigma_bound == doctest::Approx(bound).epsilon(1e-12));
  CHECK(plan.sigma < bound);
  CHECK(plan.aligned);

  // Handed to the controller unchanged; the controller accepts it.
  CHECK(plan.controller.desired_flux == plan.desired_flux);
  CHECK(plan.controller.sigma == plan.sigma);
  CHECK((plan.controller.direction - h).norm() < 1e-12);
  REQUIRE(plan.controller.null_space_posture.has_value());
  CHECK(*plan.controller.null_space_posture == plan.impact_q);
  hitflux::HittingController<Robot> controller(model);
  CHECK(controller.configure(plan.controller).succeeded());
  CHECK(controller.manipulability_configuration() == plan.impact_q);

  SUBCASE("an execution ratio scales the commanded flux") {
    hitflux::PlacementRequest<7> scaled = request;
    scaled.flux_execution_ratio = 1.05;
    hitflux::PlacementPlan<Robot> p;
    REQUIRE(hitflux::plan_placement(model, scaled, options, p) == hitflux::Status::kOk);
    CHECK(p.desired_flux == doctest::Approx(needed / 1.05).epsilon(1e-12));
  }
}

TEST_CASE(
    "placement plan: a target beyond one hit is rejected with the needed and achievable flux") {
  const hitflux::Model<Robot> model;
  const Eigen::Vector3d target(3.6, 0.6, 0.0);
  const hitflux::PlacementRequest<7> request = request_for(target);
  hitflux::PlacementPlan<Robot> plan;
  REQUIRE(hitflux::plan_placement(model, request, fast_options(), plan) ==
          hitflux::Status::kTargetOutOfReach);
  const double distance = (target - request.box_centre).head<2>().norm();
  const double needed = std::sqrt(distance / request.placement_gain);
  CHECK(plan.flux.needed_flux == doctest::Approx(needed).epsilon(1e-12));
  CHECK(plan.flux.achievable_flux == plan.feasibility.best_flux.flux);
  CHECK(plan.flux.achievable_flux < needed);
  char needed_text[32], achievable_text[32];
  std::snprintf(needed_text, sizeof needed_text, "needs flux %.4g m/s", needed);
  std::snprintf(achievable_text, sizeof achievable_text, "at most %.4g m/s",
                plan.feasibility.best_flux.flux);
  const std::string text = hitflux::describe(plan);
  CHECK(text.find(needed_text) != std::string::npos);
  CHECK(text.find(achievable_text) != std::string::npos);

  SUBCASE("a flux given directly is checked the same way") {
    hitflux::PlacementRequest<7> given = request;
    given.flux = 2.0 * plan.flux.achievable_flux;
    hitflux::PlacementPlan<Robot> p;
    REQUIRE(hitflux::plan_placement(model, given, fast_options(), p) ==
            hitflux::Status::kTargetOutOfReach);
    char text_given[64];
    std::snprintf(text_given, sizeof text_given, "flux %.4g m/s is not achievable: at most %.4g",
                  *given.flux, p.flux.achievable_flux);
    CHECK(hitflux::describe(p).find(text_given) != std::string::npos);
    given.flux = 0.5 * p.flux.achievable_flux;
    REQUIRE(hitflux::plan_placement(model, given, fast_options(), p) == hitflux::Status::kOk);
    CHECK(p.desired_flux == *given.flux);
  }
  SUBCASE("clipped to the achievable flux on request") {
    hitflux::PlacementPlanOptions o = fast_options();
    o.clip_to_achievable = true;
    REQUIRE(hitflux::plan_placement(model, request, o, plan) == hitflux::Status::kOk);
    CHECK(plan.clipped);
    CHECK(plan.desired_flux == plan.feasibility.best_flux.flux);
  }
}

TEST_CASE("placement plan: bad requests and options are named") {
  const hitflux::Model<Robot> model;
  hitflux::PlacementPlan<Robot> plan;
  hitflux::PlacementRequest<7> request = request_for(Eigen::Vector3d(1.55, 0.5, 0.0));

  SUBCASE("a box not facing the target") {
    request.box_yaw += 0.5;
    REQUIRE(hitflux::plan_placement(model, request, fast_options(), plan) ==
            hitflux::Status::kInvalidArgument);
    CHECK(hitflux::describe(plan).find("turn the box to face the target") != std::string::npos);
    CHECK(plan.geometry.face_normal_angle == doctest::Approx(0.5).epsilon(1e-9));
  }
  SUBCASE("a box out of reach") {
    request.box_centre = Eigen::Vector3d(1.4, 0.3, 0.25);
    request.target = Eigen::Vector3d(2.4, 0.3, 0.0);
    request.box_yaw = 0.0;
    CHECK(hitflux::plan_placement(model, request, fast_options(), plan) ==
          hitflux::Status::kIterationLimit);
    CHECK(hitflux::describe(plan).find("reaches the contact point") != std::string::npos);
  }
  SUBCASE("options and request fields") {
    hitflux::PlacementPlanOptions o = fast_options();
    o.sigma_fraction = 1.5;
    CHECK_THROWS_WITH_AS(static_cast<void>(hitflux::plan_placement(model, request, o, plan)),
                         doctest::Contains("PlacementPlanOptions.sigma_fraction = 1.5"),
                         std::invalid_argument);
    request.placement_gain = NAN;
    CHECK_THROWS_WITH_AS(
        static_cast<void>(hitflux::plan_placement(model, request, fast_options(), plan)),
        doctest::Contains("PlacementRequest.placement_gain"), std::invalid_argument);
  }
  SUBCASE("the controller names a posture joint outside its limits") {
    hitflux::HittingControllerConfig<Robot> config;
    config.hit_point = Eigen::Vector3d(0.5, 0.2, 0.3);
    config.null_space_posture = JointVector::Zero();
    (*config.null_space_posture)(3) = -3.0;
    hitflux::HittingController<Robot> controller(model);
    const hitflux::ConfigureResult r = controller.configure(config);
    CHECK(std::string(r.field) == "null_space_posture");
    CHECK(r.index == 4);
    CHECK(r.value == -3.0);
  }
}

TEST_CASE("joint-space approach: a straight joint-space line within the velocity limits, to rest") {
  const hitflux::Model<Robot> model;
  hitflux::JointApproach<Robot> approach;
  approach.goal << 0.3, 0.6, -0.2, -1.6, 0.4, 0.9, -0.5;
  JointVector q;
  q << -1.5, -0.4, 1.2, -0.3, -1.0, -1.2, 2.0;
  const JointVector start = q;
  const JointVector direction = (approach.goal - start).normalized();
  JointVector qd = JointVector::Zero();
  const double dt = 1e-3;
  int steps = 0;
  double worst_ratio = 0.0, worst_off_line = 0.0;
  while (!approach.arrived(q, qd) && steps < 20000) {
    REQUIRE(approach.command(model, q, qd) == hitflux::Status::kOk);
    worst_ratio =
        std::fmax(worst_ratio, (qd.array().abs() / model.velocity_limits().array()).maxCoeff());
    q += qd * dt;
    ++steps;
    const JointVector from_start = q - start;
    worst_off_line =
        std::fmax(worst_off_line, (from_start - from_start.dot(direction) * direction).norm());
  }
  MESSAGE("arrived after " << steps * dt << " s, largest |qd| / limit " << worst_ratio);
  CHECK(approach.arrived(q, qd));
  CHECK(worst_ratio <= approach.velocity_fraction + 1e-12);
  CHECK(worst_off_line < 1e-9);  // every joint arrives together: q stays on the segment
  CHECK(worst_ratio == doctest::Approx(approach.velocity_fraction).epsilon(1e-9));  // saturated
  JointVector untouched = JointVector::Constant(7.0);
  q(2) = NAN;
  CHECK(approach.command(model, q, untouched) == hitflux::Status::kNonFiniteInput);
  CHECK(untouched == JointVector::Constant(7.0));
}

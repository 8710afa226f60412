// Placement in the simulator: a planned hit with the true contact parameters lands the
// box on its target, the box leaves at the speed eq. 6 gives and slides the distance Coulomb
// friction gives (closed forms); a box's yaw is honoured by ODE; and the calibration loop, started
// from e = 0 and mu off by a factor of 2, places within 3 cm by the third hit.
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "hitflux/sim/placement.hpp"
#include "hitflux/robots/iiwa7.hpp"

using Iiwa7 = hitflux::robots::iiwa7::Robot;

namespace {

hitflux::sim::Scenario place_scenario(const Eigen::Vector3d& target) {
  hitflux::sim::Scenario s =
      hitflux::sim::load_scenario(std::string(HITFLUX_SIM_SCENARIO_DIR) + "/place_default.toml");
  hitflux::sim::BoxSpec& box = s.boxes.at(0);
  box.yaw = std::atan2(target.y() - box.position.y(), target.x() - box.position.x());
  return s;
}

hitflux::PlacementPlanOptions fast_options() {
  hitflux::PlacementPlanOptions o;
  o.feasibility.seeds = 30;
  return o;
}

}  // namespace

TEST_CASE("placement: with the true contact parameters the box stops on its target") {
  const Eigen::Vector3d target(1.55, 0.5, 0.0);
  const hitflux::sim::Scenario s = place_scenario(target);
  const hitflux::sim::BoxSpec& box = s.target_box();
  const double g = 9.81;
  const hitflux::SlidingContact truth{1.0 + box.restitution, box.friction, g};
  const hitflux::Model<Iiwa7> model;
  hitflux::PlacementPlan<Iiwa7> plan;
  REQUIRE(hitflux::plan_placement(
              model, hitflux::sim::placement_request<Iiwa7>(s, target, placement_gain(truth)),
              fast_options(), plan) == hitflux::Status::kOk);
  const hitflux::sim::PlacementOutcome outcome = hitflux::sim::run_placement(s, plan, target);
  const hitflux::sim::HitSummary& r = outcome.run.summary;
  MESSAGE("planned flux " << plan.desired_flux << " m/s, achieved " << r.achieved_flux << "; box "
                          << r.simulated_box_speed << " m/s (eq. 6 " << r.predicted_box_speed
                          << "); travel " << outcome.travel << " m of " << plan.flux.target_distance
                          << "; error " << outcome.error << " m");
  REQUIRE(r.contact);
  CHECK(r.controller_failures == 0);
  CHECK(r.box_stopped);
  CHECK(r.achieved_flux == doctest::Approx(plan.desired_flux).epsilon(0.01));
  // Eq. 6 from the achieved flux, and v^2 / (2 mu g) from the simulated leave speed.
  CHECK(r.simulated_box_speed ==
        doctest::Approx((1.0 + box.restitution) * r.achieved_flux).epsilon(0.01));
  CHECK(outcome.travel ==
        doctest::Approx(r.simulated_box_speed * r.simulated_box_speed / (2.0 * box.friction * g))
            .epsilon(0.01));
  CHECK(outcome.error < 0.01);
}

TEST_CASE("placement: ODE honours the box yaw (a frictionless hit pushes along the face normal)") {
  // A box turned by 30 degrees, struck along +x through its centre line by the sphere: the
  // impulse is along the struck face's normal, so the box leaves at 30 degrees, not along +x.
  const Eigen::Vector3d target(1.55, 0.3, 0.0);
  hitflux::sim::Scenario s = place_scenario(target);
  const hitflux::Model<Iiwa7> model;
  hitflux::PlacementPlan<Iiwa7> plan;
  REQUIRE(hitflux::plan_placement(model, hitflux::sim::placement_request<Iiwa7>(s, target, 1.8),
                                  fast_options(), plan) == hitflux::Status::kOk);
  s.boxes.at(0).yaw = std::numbers::pi / 6.0;
  s.duration = 1.5;
  const hitflux::sim::HitRun run =
      hitflux::sim::run_hit<Iiwa7>(hitflux::sim::placement_scenario(s, plan));
  REQUIRE(run.summary.contact);
  double angle = NAN;
  for (const hitflux::sim::HitSample& sample : run.samples) {
    if (sample.after_contact && sample.time > run.summary.contact_time + 0.02) {
      angle = std::atan2(sample.box_velocity.y(), sample.box_velocity.x());
      break;
    }
  }
  MESSAGE("box leaves at " << angle * 180.0 / std::numbers::pi << " deg");
  CHECK(angle == doctest::Approx(std::numbers::pi / 6.0).epsilon(0.03));
}

TEST_CASE("placement: calibration from e = 0 and mu x 2 places within 3 cm by the third hit") {
  const hitflux::Model<Iiwa7> model;
  for (const Eigen::Vector3d& target :
       {Eigen::Vector3d(1.5, 0.2, 0.0), Eigen::Vector3d(1.8, 0.5, 0.0)}) {
    const hitflux::sim::Scenario s = place_scenario(target);
    const hitflux::sim::BoxSpec& box = s.target_box();
    hitflux::CalibrationPrior prior;
    prior.nominal = {1.0, 2.0 * box.friction, 9.81};
    hitflux::PlacementCalibration calibration(prior);
    hitflux::sim::FluxExecution execution;
    double errors[3] = {0.0, 0.0, 0.0};
    for (int hit = 0; hit < 3; ++hit) {
      const hitflux::sim::CalibratedHit<Iiwa7> result = hitflux::sim::calibrated_hit(
          model, s, target, fast_options(), calibration, execution, [](double d) { return d; });
      REQUIRE(hitflux::succeeded(result.status));
      REQUIRE(result.observed);
      errors[hit] = result.outcome.error;
      if (hit == 0) {
        // The prior is wide (theta 5x too small, log-sd log 3): the first hit is exploratory
        // and stops short of the target.
        CHECK(result.exploratory);
        CHECK(result.outcome.error_along < 0.0);
      }
    }
    MESSAGE("target (" << target.x() << ", " << target.y() << "): errors " << errors[0] << ", "
                       << errors[1] << ", " << errors[2] << " m; theta "
                       << calibration.gain().median() << " s^2/m (true "
                       << hitflux::placement_gain({1.0 + box.restitution, box.friction, 9.81})
                       << ")");
    CHECK(errors[2] < 0.03);
    CHECK(errors[2] < errors[0]);
  }
}

TEST_CASE("placement scenario fields: box yaw and controller posture are checked and named") {
  std::ifstream in(std::string(HITFLUX_SIM_SCENARIO_DIR) + "/place_default.toml");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string base = text.str();
  std::string yaw = base;
  yaw.replace(yaw.find("restitution = 0.6"), 17, "restitution = 0.6\nyaw = 20.0");
  CHECK_THROWS_WITH_AS(hitflux::sim::parse_scenario(yaw, "yaw.toml"),
                       doctest::Contains("box[0].yaw must be a finite angle"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(
      hitflux::sim::parse_scenario(base + "posture = [0.0, 0.0, 0.0, -3.0, 0.0, 0.0, 0.0]\n",
                                   "posture.toml"),
      doctest::Contains("controller.posture[3] = -3"), std::invalid_argument);
  const hitflux::sim::Scenario ok_posture = hitflux::sim::parse_scenario(
      base + "posture = [0.0, 0.5, 0.0, -1.5, 0.0, 0.5, 0.0]\n", "posture.toml");
  CHECK(ok_posture.controller.posture.size() == 7);
  const hitflux::HittingControllerConfig<Iiwa7> config =
      hitflux::sim::controller_config<Iiwa7>(ok_posture);
  REQUIRE(config.null_space_posture.has_value());
  CHECK((*config.null_space_posture)(3) == -1.5);
}

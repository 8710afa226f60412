// Placing hits in the simulator (issue 6): a scenario's target box and a target point become a
// PlacementRequest (hitflux/hit_plan.hpp); the plan becomes the scenario's controller and start;
// the run's box rest position gives the placement error.
#pragma once

#include <Eigen/Core>
#include <stdexcept>
#include <string>

#include "hitflux/hit_plan.hpp"
#include "hitflux/sim/hit_run.hpp"
#include "hitflux/sim/scenario.hpp"

namespace hitflux::sim {

/// The request to send scenario `base`'s target box to `target` (3, m; z ignored) with placement
/// gain theta (s^2/m). The striker must be a sphere (its radius separates the tool point from the
/// contact); the mass is the one the scenario's controller assumes.
template <class Robot>
PlacementRequest<Robot::kDof> placement_request(const Scenario& base, const Eigen::Vector3d& target,
                                                double placement_gain) {
  if (base.striker.shape != StrikerSpec::Shape::kSphere) {
    throw std::invalid_argument(base.source +
                                ": placement needs a spherical striker ([striker] shape = "
                                "\"sphere\"), whose contact lies on the hit direction");
  }
  const BoxSpec& box = base.target_box();
  PlacementRequest<Robot::kDof> r;
  r.box_centre = box.position;
  r.box_half_size = 0.5 * box.size;
  r.box_yaw = box.yaw;
  r.object_mass = base.controller.object_mass;
  r.target = target;
  r.striker_radius = base.striker.radius;
  r.placement_gain = placement_gain;
  return r;
}

/// Scenario `base` with the plan's controller configuration and start configuration (the arm at
/// rest at plan.start_q). Checked with check_scenario (std::invalid_argument).
template <class Robot>
Scenario placement_scenario(const Scenario& base, const PlacementPlan<Robot>& plan) {
  Scenario s = base;
  const HittingControllerConfig<Robot>& c = plan.controller;
  ControllerSpec& spec = s.controller;
  spec.mode = c.mode;
  spec.motion = c.motion;
  spec.target.reset();
  spec.release_point.reset();
  spec.direction = c.direction;
  spec.desired_flux = c.desired_flux;
  spec.object_mass = c.object_mass;
  spec.impact_inertia = c.impact_inertia;
  spec.ds_rate = c.ds_rate;
  spec.sigma = c.sigma;
  spec.ds_tube = c.ds_tube;
  spec.beta1 = c.beta1;
  spec.beta2 = c.beta2;
  spec.post_impact_distance = c.post_impact_distance;
  const auto to_std = [](const typename Robot::JointVector& q) {
    return std::vector<double>(q.data(), q.data() + Robot::kDof);
  };
  spec.q_m_seed = to_std(c.q_m_seed);
  spec.posture = c.null_space_posture ? to_std(*c.null_space_posture) : std::vector<double>{};
  spec.initial_q = to_std(plan.start_q);
  check_scenario(s);
  return s;
}

/// Where the box came to rest against the target.
struct PlacementOutcome {
  HitRun run;
  Eigen::Vector3d rest = Eigen::Vector3d::Zero();  ///< box centre at the end, m
  double travel = 0.0;                             ///< horizontal distance from the start, m
  double error = 0.0;                              ///< horizontal distance from the target, m
  /// m: signed error along h (> 0 beyond the target) and across it.
  double error_along = 0.0, error_across = 0.0;
};

/// Runs the plan's scenario (placement_scenario) and measures the placement.
template <class Robot>
PlacementOutcome run_placement(const Scenario& base, const PlacementPlan<Robot>& plan,
                               const Eigen::Vector3d& target, std::FILE* progress = nullptr) {
  PlacementOutcome out;
  out.run = run_hit<Robot>(placement_scenario(base, plan), progress);
  const HitSummary& summary = out.run.summary;
  out.rest = summary.box_end;
  out.travel = summary.box_travel;
  Eigen::Vector3d miss = summary.box_end - target;
  miss.z() = 0.0;
  out.error = miss.norm();
  const Eigen::Vector3d& h = plan.geometry.direction;
  out.error_along = miss.dot(h);
  out.error_across = (miss - out.error_along * h).norm();
  return out;
}

}  // namespace hitflux::sim

// Placing hits in the simulator: a scenario's target box and a target point become a
// PlacementRequest (hitflux/hit_plan.hpp); the plan becomes the scenario's controller and start;
// the run's box rest position gives the placement error.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hitflux/calibration.hpp"
#include "hitflux/hit_plan.hpp"
#include "hitflux/sim/hit_run.hpp"
#include "hitflux/sim/scenario.hpp"

namespace hitflux::sim {

/// The request to send scenario `base`'s target box to `target` (3, m; z ignored) with placement
/// gain theta (s^2/m). The striker must be a sphere (its radius separates the tool point from the
/// contact) or a block with a face_axis (the face kept along h, half the block's extent along
/// that axis behind it); the mass is the one the scenario's controller assumes.
template <class Robot>
PlacementRequest<Robot::kDof> placement_request(const Scenario& base, const Eigen::Vector3d& target,
                                                double placement_gain) {
  const bool flat = base.striker.shape == StrikerSpec::Shape::kBlock && base.striker.face_axis;
  if (base.striker.shape != StrikerSpec::Shape::kSphere && !flat) {
    throw std::invalid_argument(base.source +
                                ": placement needs a spherical striker ([striker] shape = "
                                "\"sphere\") or a block whose face is kept square ([striker] "
                                "face_axis), so that the contact lies on the hit direction");
  }
  const BoxSpec& box = base.target_box();
  PlacementRequest<Robot::kDof> r;
  r.box_centre = box.position;
  r.box_half_size = 0.5 * box.size;
  r.box_yaw = box.yaw;
  r.object_mass = base.controller.object_mass;
  r.target = target;
  if (flat) {
    const Eigen::Vector3d a = base.striker.face_axis->normalized();
    r.striker_radius = 0.5 * a.cwiseAbs().dot(base.striker.size);
    r.face_axis = a;
  } else {
    r.striker_radius = base.striker.radius;
  }
  r.placement_gain = placement_gain;
  return r;
}

/// Scenario `base` with the plan's controller configuration and start configuration (the arm at
/// rest at plan.start_q). Checked with check_scenario<Robot> (std::invalid_argument).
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
  spec.ds_form = c.ds_form;
  spec.ds_tube = c.ds_tube;
  spec.qp_task_priority = c.qp_weights.task_priority;
  spec.limit_motion = base.controller.limit_motion;  // the robot's setting: the plan leaves it
  spec.beta1 = c.beta1;
  spec.beta2 = c.beta2;
  spec.post_impact_distance = c.post_impact_distance;
  const auto to_std = [](const typename Robot::JointVector& q) {
    return std::vector<double>(q.data(), q.data() + Robot::kDof);
  };
  spec.q_m_seed = to_std(c.q_m_seed);
  spec.posture = c.null_space_posture ? to_std(*c.null_space_posture) : std::vector<double>{};
  spec.initial_q = to_std(plan.start_q);
  check_scenario<Robot>(s);
  return s;
}

/// Scenario `s` with the plan of a hit of its box along +x at flux `desired_flux` (m/s;
/// plan_placement from `seeds` IK seeds, the striker's face held along h when it has one): the
/// plan's controller, the arm at rest at the plan's ready configuration. Throws
/// std::invalid_argument with the plan's verdict when there is no plan.
template <class Robot>
Scenario planned_flux_hit(const Scenario& s, double desired_flux, int seeds,
                          PlacementPlan<Robot>& plan) {
  const Model<Robot> model;
  PlacementRequest<Robot::kDof> request =
      placement_request<Robot>(s, s.target_box().position + Eigen::Vector3d::UnitX(), 1.0);
  request.flux = desired_flux;
  PlacementPlanOptions options;
  options.feasibility.seeds = seeds;
  options.post_impact_distance = s.controller.post_impact_distance;
  if (failed(plan_placement(model, request, options, plan))) {
    throw std::invalid_argument(describe(plan));
  }
  return placement_scenario(s, plan);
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

/// Running mean of log(achieved / desired flux) of the controller over past hits: its inverse
/// scales the next desired flux (PlacementRequest::flux_execution_ratio).
struct FluxExecution {
  double log_ratio = 0.0;
  int hits = 0;
  [[nodiscard]] double ratio() const { return std::exp(log_ratio); }
  void observe(double achieved_flux, double desired_flux) {
    log_ratio += (std::log(achieved_flux / desired_flux) - log_ratio) / ++hits;
  }
};

/// One hit of a calibrated placement sequence.
template <class Robot>
struct CalibratedHit {
  Status status = Status::kInvalidArgument;  ///< the plan's
  PlacementPlan<Robot> plan;
  PlacementOutcome outcome;      ///< when status is ok
  double planned_gain = 0.0;     ///< theta the plan used, s^2/m
  double measured_travel = 0.0;  ///< m, what the calibration was given
  bool observed = false;         ///< the calibration accepted the hit
  /// Planned with the cautious theta (wide belief, or the target beyond one hit at the median).
  bool exploratory = false;
};

/// Plans the next hit of scenario `scenario`'s box to `target` from the calibration's median
/// theta and the execution ratio, runs it, and updates both with the achieved flux and
/// `measure(travel)` (the observed travel, m; a box that did not come to rest on the table is not
/// observed). While the belief is wide (log-sd of theta above `cautious_log_std`: before the
/// first observation with the defaults) or puts the target beyond one hit, the hit is
/// exploratory: planned with theta two standard deviations above the median, so that the box
/// stops short of the target even if theta is that much larger, instead of flying past it.
template <class Robot, class Measure>
CalibratedHit<Robot> calibrated_hit(const Model<Robot>& model, const Scenario& scenario,
                                    const Eigen::Vector3d& target, PlacementPlanOptions options,
                                    PlacementCalibration& calibration, FluxExecution& execution,
                                    Measure&& measure, double cautious_log_std = 0.25) {
  CalibratedHit<Robot> out;
  options.clip_to_achievable = true;
  out.planned_gain = calibration.gain().median();
  PlacementRequest<Robot::kDof> request =
      placement_request<Robot>(scenario, target, out.planned_gain);
  request.flux_execution_ratio = execution.ratio();
  out.status = plan_placement(model, request, options, out.plan);
  if (succeeded(out.status) &&
      (out.plan.clipped || calibration.gain().log_std() > cautious_log_std)) {
    out.exploratory = true;
    out.planned_gain *= std::exp(2.0 * calibration.gain().log_std());
    request.placement_gain = out.planned_gain;
    out.status = plan_placement(model, request, options, out.plan);
  }
  if (failed(out.status)) return out;
  out.outcome = run_placement(scenario, out.plan, target);
  const HitSummary& r = out.outcome.run.summary;
  out.measured_travel = measure(out.outcome.travel);
  // The sliding model holds only for a box that came to rest on the table.
  out.observed = r.contact && r.box_stopped && !r.box_left_table &&
                 succeeded(calibration.observe_hit(r.achieved_flux, out.measured_travel));
  if (out.observed) execution.observe(r.achieved_flux, out.plan.desired_flux);
  return out;
}

/// Smallest clearance (m) between the striker (a sphere of `radius` about the tool point) and the
/// scenario's boxes and table top along the straight joint-space segment from q0 to q1 (N each,
/// rad), sampled every 0.01 rad of the largest joint change.
template <class Robot>
double approach_clearance(const Scenario& s, const typename Robot::JointVector& q0,
                          const typename Robot::JointVector& q1, double radius) {
  const int samples =
      std::max(2, static_cast<int>(std::ceil((q1 - q0).cwiseAbs().maxCoeff() / 0.01)) + 1);
  double clearance = INFINITY;
  for (int k = 0; k < samples; ++k) {
    const typename Robot::JointVector q = q0 + (q1 - q0) * (static_cast<double>(k) / (samples - 1));
    Eigen::Matrix3d R;
    Eigen::Vector3d x;
    typename Robot::Jacobian J;
    Robot::tool_pose_and_jacobian(q, R, x, J);
    for (const BoxSpec& b : s.boxes) {
      const Eigen::Vector3d d =
          Eigen::AngleAxisd(-b.yaw, Eigen::Vector3d::UnitZ()) * (x - b.position);
      const Eigen::Vector3d outside = (d.cwiseAbs() - 0.5 * b.size).cwiseMax(0.0);
      clearance = std::fmin(clearance, outside.norm() - radius);
    }
    const Eigen::Vector3d lo = s.table.position - 0.5 * s.table.size;
    const Eigen::Vector3d hi = s.table.position + 0.5 * s.table.size;
    if (x.x() > lo.x() && x.x() < hi.x() && x.y() > lo.y() && x.y() < hi.y()) {
      clearance = std::fmin(clearance, x.z() - s.table.top() - radius);
    }
  }
  return clearance;
}

/// Waypoints (rad, N each) of a joint-space approach from `start` to `ready` along which the
/// striker clears the boxes and the table by `margin` (m): straight when that segment is clear,
/// otherwise through configurations 0.25 or 0.45 m above the ready point, the start point or
/// both (position IK). The last waypoint is always `ready`; when no candidate is clear the
/// one with the largest clearance is returned.
template <class Robot>
std::vector<typename Robot::JointVector> clear_approach(const Scenario& s,
                                                        const typename Robot::JointVector& start,
                                                        const typename Robot::JointVector& ready,
                                                        double margin = 0.02) {
  using JointVector = typename Robot::JointVector;
  const Model<Robot> model;
  const double radius = s.striker.shape == StrikerSpec::Shape::kSphere
                            ? s.striker.radius
                            : 0.5 * s.striker.size.norm();
  const auto raised = [&](const JointVector& q, double height) -> std::optional<JointVector> {
    Eigen::Matrix3d R;
    Eigen::Vector3d x;
    typename Robot::Jacobian J;
    Robot::tool_pose_and_jacobian(q, R, x, J);
    JointVector up = q;
    if (succeeded(solve_position(model, Eigen::Vector3d(x + height * Eigen::Vector3d::UnitZ()), 500,
                                 1e-6, 0.05, up))) {
      return up;
    }
    return std::nullopt;
  };
  std::vector<std::vector<JointVector>> candidates{{ready}};
  for (const double height : {0.25, 0.45}) {
    const std::optional<JointVector> above_ready = raised(ready, height);
    const std::optional<JointVector> above_start = raised(start, height);
    if (above_ready) candidates.push_back({*above_ready, ready});
    if (above_start) candidates.push_back({*above_start, ready});
    if (above_ready && above_start) candidates.push_back({*above_start, *above_ready, ready});
  }
  std::vector<JointVector> best;
  double best_clearance = -INFINITY;
  for (const std::vector<JointVector>& path : candidates) {
    double clearance = INFINITY;
    JointVector from = start;
    for (const JointVector& to : path) {
      clearance = std::fmin(clearance, approach_clearance<Robot>(s, from, to, radius));
      from = to;
    }
    if (clearance >= margin) return path;
    if (clearance > best_clearance) {
      best_clearance = clearance;
      best = path;
    }
  }
  return best;
}

}  // namespace hitflux::sim

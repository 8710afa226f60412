// Planning one placing hit: from a box on the table and a target for its centre, the
// hit point and direction (placement.hpp), the flux the target needs (eq. 6 and sliding), the
// impact configuration that can deliver the most flux there (feasibility.hpp), a ready
// configuration to start from, the DS width sigma from the alignment bound (eq. 34), and the
// hitting controller's configuration, handed over unchanged.
//
// Choices (a demanding user's, documented in the issue note):
// - The flux a configuration can deliver is the speed LP's (SpeedCapacity::kJointVelocityLp) at
//   90 % of the velocity limits: the controller's saturation-aware resolution (joints at a bound
//   held, the task re-solved with the others) reaches speeds close to the LP optimum (measured:
//   0.77 to 0.81 m/s on iiwa14_pybullet where the plain pseudo-inverse direction gives 0.58), and
//   the 10 % margin leaves room for the arm not being exactly at the planned configuration.
//   SpeedCapacity::kMinimumNormResolution is the conservative alternative.
// - The impact configuration is handed to the controller as its null-space attractor q_m
//   (HittingControllerConfig::null_space_posture) of eq. 18, whose speed along h is the
//   flux-regulated one of eq. 22, so the arm arrives near it.
// - The ready point lies behind the contact along -h and off the hitting line, sideways (so the
//   DS does not press a box on a table into it at the contact) or else above (candidates from
//   run_up and offset, the one closest in joint space to the impact configuration), so eq. 34
//   has a finite bound: sigma is sigma_fraction times it (capped), then halved until the DS form in
//   use is guaranteed to align before the contact (aligns_before_target).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>

#include "hitflux/feasibility.hpp"
#include "hitflux/flux.hpp"
#include "hitflux/hitting_controller.hpp"
#include "hitflux/hitting_ds.hpp"
#include "hitflux/placement.hpp"
#include "hitflux/setup_error.hpp"
#include "hitflux/status.hpp"

namespace hitflux {

/// What the user asks: put this box's centre there.
template <int N>
struct PlacementRequest {
  Eigen::Vector3d box_centre = Eigen::Vector3d::Zero();             ///< m, resting on the table
  Eigen::Vector3d box_half_size = Eigen::Vector3d::Constant(0.05);  ///< m, along the box axes
  double box_yaw = 0.0;                                             ///< rad, about world z
  double object_mass = 0.4;                                         ///< kg, > 0
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< m, for the box centre (z ignored)
  /// m, >= 0: the tool point is this far behind the contact point along h (a spherical striker's
  /// radius about the tool point).
  double striker_radius = 0.0;
  /// A flat striker's face normal in the tool frame (non-zero): the impact and the ready
  /// configurations have it along h (FeasibilityOptions::face_axis) and the planned controller
  /// keeps it square (HittingControllerConfig::face_axis). striker_radius is then the tool
  /// point's distance behind the face. Empty: a spherical striker.
  std::optional<Eigen::Vector3d> face_axis;
  /// theta = (1 + e)^2 / (2 mu g), s^2/m, > 0: the placement model's gain (placement_gain of
  /// known contact parameters, or a calibration's estimate).
  double placement_gain = 0.0;
  /// m/s, > 0, if set: the flux to command, given directly (a flux experiment), instead of the
  /// one the target's distance needs; the target then only sets the direction, and
  /// placement_gain and flux_execution_ratio are not used.
  std::optional<double> flux;
  /// Achieved / desired flux of the controller in past hits (> 0; 1 when unknown): the desired
  /// flux handed to the controller is the needed one divided by it.
  double flux_execution_ratio = 1.0;
  /// rad: the arm's configuration at the start, if given; otherwise the plan computes a ready
  /// configuration.
  std::optional<Eigen::Matrix<double, N, 1>> start_q;
};

struct PlacementPlanOptions {
  PlacementPlanOptions() {
    feasibility.speed_capacity = SpeedCapacity::kJointVelocityLp;
    feasibility.velocity_fraction = 0.9;
    feasibility.limit_margin = 0.05;
  }
  /// Sampling of the self-motion manifold at the contact point; by default the speed LP at 90 %
  /// of the velocity limits, 0.05 rad from the position limits.
  FeasibilityOptions feasibility;
  double max_face_normal_angle =
      0.035;  ///< rad, largest angle between h and the struck face normal
  /// m, ready point behind the contact point along -h (no start_q; also tried: x 0.5, x 1.5)
  double run_up = 0.2;
  /// m, ready point off the hitting line (no start_q; also x 2): sideways (horizontal, across
  /// h), or above the line when neither side is reachable.
  double offset = 0.05;
  double ds_rate = 6.0;                ///< k of the DS, 1/s
  double ds_tube = 0.005;              ///< m, the DS's exact-speed tube
  double alignment_tolerance = 0.005;  ///< m, epsilon of eq. 34
  double sigma_fraction = 0.9;         ///< sigma = this times the eq. 34 bound, in (0, 1)
  double max_sigma = 0.1;              ///< sqrt(m), cap on sigma
  double posture_gain = 3.0;           ///< beta1 toward the impact configuration, 1/s
  /// beta2 of eq. 18 (>= 0): 0 by default, as the impact configuration already trades the
  /// impact inertia against the speed the joints allow.
  double inertia_gain = 0.0;
  double post_impact_distance = 0.05;  ///< m
  /// When the target needs more flux than achievable: false fails with kTargetOutOfReach; true
  /// plans the largest achievable flux instead (an exploratory hit, e.g. while calibrating).
  bool clip_to_achievable = false;
};

template <class Robot>
struct PlacementPlan {
  static constexpr int N = Robot::kDof;
  using JointVector = typename Robot::JointVector;
  Status status = Status::kInvalidArgument;
  /// Static text saying which step failed (empty when status is ok).
  const char* failure = "";
  HitGeometry geometry;
  Eigen::Vector3d contact_tool_point = Eigen::Vector3d::Zero();  ///< tool point at contact, m
  FeasibilityResult<N> feasibility;                              ///< at contact_tool_point along h
  /// The flux to command for the target (placement_gain, flux_execution_ratio) against
  /// feasibility.best_flux.flux.
  FluxRequirement flux;
  double desired_flux = 0.0;  ///< handed to the controller, m/s
  bool clipped = false;       ///< desired_flux is the achievable, not the needed, flux
  bool flux_given = false;    ///< the flux came from PlacementRequest::flux, not a distance
  JointVector impact_q = JointVector::Zero();  ///< rad, feasibility.best_flux_q
  double impact_inertia = 0.0;                 ///< kg, at impact_q (config impact inertia)
  double impact_speed = 0.0;  ///< eq. 22 speed along h for desired_flux at impact_q, m/s
  JointVector start_q = JointVector::Zero();  ///< rad: request.start_q or the ready configuration
  Eigen::Vector3d start_point = Eigen::Vector3d::Zero();  ///< m, FK(start_q)
  double sigma_bound = 0.0;  ///< eq. 34's bound on sigma from the start, sqrt(m) (+inf aligned)
  double sigma = 0.0;        ///< sqrt(m)
  bool aligned = false;      ///< aligns_before_target from the start with this sigma
  HittingControllerConfig<Robot> controller;  ///< the plan as the controller's configuration
};

namespace detail {
inline void require_plan(bool condition, const char* field, double value, const char* rule) {
  if (!condition) {
    throw_invalid_argument(std::string("PlacementPlanOptions.") + field + " = " +
                           std::to_string(value) + ": " + rule);
  }
}
}  // namespace detail

/// Plans one hit that sends the box of `request` to its target (see the file comment), into
/// `plan` (every field that a step reached is filled, also on failure, for describe()). Throws
/// std::invalid_argument naming a bad option or request field (set-up code). Returns kOk;
/// kTargetOutOfReach when the needed flux exceeds the achievable one (unless
/// clip_to_achievable); kInvalidArgument when h is more than max_face_normal_angle off the
/// struck face's normal or the start is not behind the contact along h; kIterationLimit when no
/// configuration reaches the contact (or ready) point; the geometry's status on bad geometry.
template <class Robot>
Status plan_placement(const Model<Robot>& model, const PlacementRequest<Robot::kDof>& request,
                      const PlacementPlanOptions& options, PlacementPlan<Robot>& plan) {
  using JointVector = typename Robot::JointVector;
  detail::require_plan(options.max_face_normal_angle >= 0.0, "max_face_normal_angle",
                       options.max_face_normal_angle, "must be >= 0 rad");
  detail::require_plan(options.run_up > 0.0, "run_up", options.run_up, "must be > 0 m");
  detail::require_plan(options.offset >= 0.0, "offset", options.offset, "must be >= 0 m");
  detail::require_plan(options.ds_rate > 0.0, "ds_rate", options.ds_rate, "must be > 0 1/s");
  detail::require_plan(options.ds_tube >= 0.0, "ds_tube", options.ds_tube, "must be >= 0 m");
  detail::require_plan(options.alignment_tolerance > 0.0, "alignment_tolerance",
                       options.alignment_tolerance, "must be > 0 m");
  detail::require_plan(options.sigma_fraction > 0.0 && options.sigma_fraction < 1.0,
                       "sigma_fraction", options.sigma_fraction, "must be in (0, 1)");
  detail::require_plan(options.max_sigma > 0.0, "max_sigma", options.max_sigma, "must be > 0");
  detail::require_plan(options.posture_gain >= 0.0, "posture_gain", options.posture_gain,
                       "must be >= 0 1/s");
  detail::require_plan(options.inertia_gain >= 0.0, "inertia_gain", options.inertia_gain,
                       "must be >= 0");
  detail::require_plan(options.post_impact_distance >= 0.0, "post_impact_distance",
                       options.post_impact_distance, "must be >= 0 m");
  if (!(std::isfinite(request.object_mass) && request.object_mass > 0.0)) {
    throw_invalid_argument("PlacementRequest.object_mass = " + std::to_string(request.object_mass) +
                           " kg: must be finite and > 0");
  }
  if (!(std::isfinite(request.striker_radius) && request.striker_radius >= 0.0)) {
    throw_invalid_argument("PlacementRequest.striker_radius = " +
                           std::to_string(request.striker_radius) + " m: must be finite and >= 0");
  }
  if (request.face_axis && !(request.face_axis->allFinite() && request.face_axis->norm() > 1e-9)) {
    throw_invalid_argument("PlacementRequest.face_axis: must be finite and non-zero, got norm " +
                           std::to_string(request.face_axis->norm()));
  }
  if (request.flux && !(std::isfinite(*request.flux) && *request.flux > 0.0)) {
    throw_invalid_argument("PlacementRequest.flux = " + std::to_string(*request.flux) +
                           " m/s: must be finite and > 0");
  }
  if (!request.flux && !(std::isfinite(request.placement_gain) && request.placement_gain > 0.0)) {
    throw_invalid_argument(
        "PlacementRequest.placement_gain = " + std::to_string(request.placement_gain) +
        " s^2/m: must be finite and > 0");
  }

  if (!(std::isfinite(request.flux_execution_ratio) && request.flux_execution_ratio > 0.0)) {
    throw_invalid_argument(
        "PlacementRequest.flux_execution_ratio = " + std::to_string(request.flux_execution_ratio) +
        ": must be finite and > 0");
  }

  PlacementPlan<Robot> out;
  const auto finish = [&](Status s, const char* failure) {
    out.status = s;
    out.failure = succeeded(s) ? "" : failure;
    plan = std::move(out);
    return s;
  };
  Status s = plan_hit_geometry(request.box_centre, request.box_half_size, request.box_yaw,
                               request.target, out.geometry);
  if (failed(s)) return finish(s, "no hit geometry (box size, yaw or target)");
  const Eigen::Vector3d h = out.geometry.direction;
  if (out.geometry.face_normal_angle > options.max_face_normal_angle) {
    return finish(Status::kInvalidArgument,
                  "the direction to the target is off the struck face's normal: the box would "
                  "leave along the normal (turn the box to face the target)");
  }
  out.contact_tool_point = out.geometry.hit_point - request.striker_radius * h;

  FeasibilityOptions feasibility = options.feasibility;
  if (request.face_axis) feasibility.face_axis = request.face_axis->normalized();
  SquareFace face;
  const bool square = detail::square_face(feasibility, h, face);
  s = plan_feasibility(model, out.contact_tool_point, h, request.object_mass, feasibility,
                       out.feasibility);
  if (failed(s))
    return finish(s, "no configuration within the joint limits reaches the contact point");
  if (request.flux) {
    out.flux_given = true;
    out.flux.target_distance = out.geometry.travel_distance;
    out.flux.needed_flux = *request.flux;
    out.flux.achievable_flux = out.feasibility.best_flux.flux;
    out.flux.status =
        out.flux.needed_flux <= out.flux.achievable_flux ? Status::kOk : Status::kTargetOutOfReach;
  } else {
    // The requirement is on the flux commanded: the needed flux over the execution ratio.
    out.flux = required_flux(
        out.geometry.travel_distance,
        request.placement_gain * request.flux_execution_ratio * request.flux_execution_ratio,
        out.feasibility.best_flux.flux);
  }
  if (out.flux.status == Status::kTargetOutOfReach && !options.clip_to_achievable) {
    return finish(out.flux.status,
                  "the target needs more flux than achievable from this hit point");
  }
  if (failed(out.flux.status) && out.flux.status != Status::kTargetOutOfReach) {
    return finish(out.flux.status, "no flux requirement (target distance or gain)");
  }
  out.clipped = out.flux.status == Status::kTargetOutOfReach;
  out.desired_flux = out.clipped ? out.flux.achievable_flux : out.flux.needed_flux;
  out.impact_q = out.feasibility.best_flux_q;
  out.impact_inertia = out.feasibility.best_flux.impact_inertia;
  out.impact_speed =
      hitting_speed_for_flux(out.impact_inertia, request.object_mass, out.desired_flux);

  if (request.start_q) {
    out.start_q = *request.start_q;
  } else {
    // Candidate ready points (run_up x {1, 0.5, 1.5} behind, offset x {1, 2} off the line), each
    // reached by marching back from the impact configuration in 1 cm steps of position IK with
    // self-motion toward it after each step, so the ready configuration stays on the impact
    // configuration's branch. The reachable one closest to it in joint space is kept.
    const JointVector lo = model.lower_limits().array() + options.feasibility.limit_margin;
    const JointVector hi = model.upper_limits().array() - options.feasibility.limit_margin;
    const auto march = [&](const Eigen::Vector3d& ready, JointVector& q) {
      q = out.impact_q;
      const int steps =
          std::max(1, static_cast<int>(std::ceil((ready - out.contact_tool_point).norm() / 0.01)));
      Status m = Status::kOk;
      for (int i = 1; i <= steps && succeeded(m); ++i) {
        const Eigen::Vector3d point = out.contact_tool_point + (static_cast<double>(i) / steps) *
                                                                   (ready - out.contact_tool_point);
        const auto reach_point = [&] {
          return square ? solve_square_pose(model, point, face, options.feasibility.ik_iterations,
                                            options.feasibility.position_tolerance,
                                            feasibility.face_tolerance,
                                            options.feasibility.limit_margin, q)
                        : solve_position(model, point, options.feasibility.ik_iterations,
                                         options.feasibility.position_tolerance,
                                         options.feasibility.limit_margin, q);
        };
        m = reach_point();
        // With a square face two joints' worth of self-motion is left, and each step starts
        // from the last one's configuration: no pull.
        for (int pull = 0; pull < 10 && succeeded(m) && !square; ++pull) {
          Eigen::Matrix3d R;
          Eigen::Vector3d x;
          typename Robot::Jacobian J;
          Robot::tool_pose_and_jacobian(q, R, x, J);
          const Eigen::Matrix<double, 3, Robot::kDof> Jv = J.template topRows<3>();
          Eigen::Matrix<double, Robot::kDof, 3> pinv;
          if (!damped_pseudo_inverse<Robot::kDof>(Jv, 0.02, 0.05, pinv)) break;
          const JointVector before = q;
          q = (q + 0.5 * null_space_projector<Robot::kDof>(Jv, pinv) * (out.impact_q - q))
                  .cwiseMax(lo)
                  .cwiseMin(hi);
          if (failed(reach_point())) {
            q = before;
            m = reach_point();
            break;
          }
        }
      }
      return m;
    };
    // Offsets sideways first (horizontal, across h, either side): the DS then converges onto
    // the line horizontally and does not press a box on a table into it at the contact; above
    // the line only when neither side is reachable.
    Eigen::Vector3d side = h.cross(Eigen::Vector3d::UnitZ());
    side = side.norm() > 1e-6 ? Eigen::Vector3d(side.normalized()) : h.unitOrthogonal();
    s = Status::kIterationLimit;
    const std::array<std::array<Eigen::Vector3d, 2>, 2> offsets{
        {{side, -side}, {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ()}}};
    for (const auto& directions : offsets) {
      double closest = INFINITY;
      for (const Eigen::Vector3d& across : directions) {
        for (const double run_up : {1.0, 0.5, 1.5}) {
          for (const double offset : {1.0, 2.0}) {
            const Eigen::Vector3d ready = out.contact_tool_point - run_up * options.run_up * h +
                                          offset * options.offset * across;
            JointVector q;
            if (succeeded(march(ready, q)) && (q - out.impact_q).norm() < closest) {
              closest = (q - out.impact_q).norm();
              out.start_q = q;
              s = Status::kOk;
            }
          }
        }
      }
      if (succeeded(s)) break;
    }
    if (failed(s))
      return finish(s, "no configuration within the joint limits reaches the ready point");
  }
  {
    Eigen::Matrix3d R;
    typename Robot::Jacobian J;
    Robot::tool_pose_and_jacobian(out.start_q, R, out.start_point, J);
  }
  HittingDs ds;
  ds.target = out.contact_tool_point;
  ds.hitting_velocity = out.impact_speed * h;
  ds.gain = -options.ds_rate * Eigen::Matrix3d::Identity();
  ds.tube = options.ds_tube;
  ds.form = out.controller.ds_form;
  const double along = (out.contact_tool_point - out.start_point).dot(h);
  if (!(along > options.alignment_tolerance)) {
    return finish(Status::kInvalidArgument,
                  "the start is not behind the contact point along the hit direction");
  }
  out.sigma_bound =
      max_sigma_for_alignment(along, distance_to_hitting_line(ds, out.start_point),
                              out.impact_speed, options.ds_rate, options.alignment_tolerance);
  out.sigma = std::fmin(options.max_sigma, options.sigma_fraction * out.sigma_bound);
  ds.sigma = out.sigma;
  for (int halving = 0;
       halving < 30 && !aligns_before_target(ds, out.start_point, options.alignment_tolerance);
       ++halving) {
    ds.sigma *= 0.5;
  }
  out.sigma = ds.sigma;
  out.aligned = aligns_before_target(ds, out.start_point, options.alignment_tolerance);

  HittingControllerConfig<Robot>& c = out.controller;
  c.mode = ControlMode::kIncreasingInertia;
  c.motion = TaskMotion::kHit;
  c.hit_point = request.box_centre;
  c.direction = h;
  c.object_mass = request.object_mass;
  c.desired_flux = out.desired_flux;
  c.impact_inertia = options.feasibility.impact_inertia;
  c.ds_rate = options.ds_rate;
  c.sigma = out.sigma;
  c.ds_tube = options.ds_tube;
  c.beta1 = options.posture_gain;
  c.beta2 = options.inertia_gain;
  c.post_impact_distance = options.post_impact_distance;
  c.q_m_seed = out.impact_q;
  c.null_space_posture = JointVector(out.impact_q);
  if (square) c.face_axis = face.axis;
  if (!out.aligned) {
    return finish(Status::kInvalidArgument,
                  "no sigma guarantees alignment with the hitting line before the contact");
  }
  return finish(Status::kOk, "");
}

/// One line on a plan for tools and logs (allocates; not for the real-time path): on success
/// the flux, speed and sigma; on failure which step failed, and for a flux shortfall the target
/// distance, the needed and the achievable flux.
template <class Robot>
std::string describe(const PlacementPlan<Robot>& plan) {
  char buffer[512];
  if (plan.status == Status::kTargetOutOfReach && plan.flux_given) {
    std::snprintf(buffer, sizeof buffer,
                  "flux %.4g m/s is not achievable: at most %.4g m/s from the hit point (%.3f, "
                  "%.3f, %.3f) m along (%.3f, %.3f, %.3f)",
                  plan.flux.needed_flux, plan.flux.achievable_flux, plan.contact_tool_point.x(),
                  plan.contact_tool_point.y(), plan.contact_tool_point.z(),
                  plan.geometry.direction.x(), plan.geometry.direction.y(),
                  plan.geometry.direction.z());
  } else if (plan.status == Status::kTargetOutOfReach) {
    std::snprintf(buffer, sizeof buffer,
                  "target out of reach of one hit: it is %.4g m away and needs flux %.4g m/s, "
                  "but at most %.4g m/s is achievable from the hit point (%.3f, %.3f, %.3f) m "
                  "along (%.3f, %.3f, %.3f)",
                  plan.flux.target_distance, plan.flux.needed_flux, plan.flux.achievable_flux,
                  plan.contact_tool_point.x(), plan.contact_tool_point.y(),
                  plan.contact_tool_point.z(), plan.geometry.direction.x(),
                  plan.geometry.direction.y(), plan.geometry.direction.z());
  } else if (failed(plan.status)) {
    std::snprintf(buffer, sizeof buffer, "no plan: %s (%s)", plan.failure,
                  std::string(message(plan.status)).c_str());
  } else {
    std::snprintf(buffer, sizeof buffer,
                  "travel %.4g m: flux %.4g m/s%s (needed %.4g, achievable %.4g), impact speed "
                  "%.4g m/s at impact inertia %.4g kg, sigma %.4g (eq. 34 bound %.4g)",
                  plan.flux.target_distance, plan.desired_flux,
                  plan.clipped ? " clipped to the achievable" : "", plan.flux.needed_flux,
                  plan.flux.achievable_flux, plan.impact_speed, plan.impact_inertia, plan.sigma,
                  plan.sigma_bound);
  }
  return buffer;
}

}  // namespace hitflux

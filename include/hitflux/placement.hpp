// Placing an object by one hit (paper Sections IX-A3 and X): the object's motion after
// impact, the flux a target distance needs, and where and along which direction to hit.
//
// Object motion model: the object leaves at v = (1 + e) phi (eq. 6) and slides on the table under
// Coulomb friction, decelerating at mu g until it stops after d = v^2 / (2 mu g). Hence
// d = theta phi^2 with the placement gain theta = (1 + e)^2 / (2 mu g) (s^2/m), the one lumped
// parameter the calibration (calibration.hpp) estimates. Rolling, tipping and rotation of the
// object are outside this model.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

#include <Eigen/Core>

#include "hitflux/status.hpp"

namespace hitflux {

/// Standard gravity, m/s^2.
inline constexpr double kStandardGravity = 9.80665;

/// Contact parameters of an object sliding on the table after the hit.
struct SlidingContact {
  double restitution_factor = 1.0;    ///< 1 + e, dimensionless, in [1, 2]
  double friction_coefficient = 0.5;  ///< Coulomb mu between object and table, > 0
  double gravity = kStandardGravity;  ///< m/s^2, > 0
};

/// Sliding distance d = v^2 / (2 mu g), m, of an object leaving at speed v (m/s) on a table with
/// friction coefficient mu (> 0) under gravity g (m/s^2).
constexpr double sliding_distance(double object_speed, double friction_coefficient,
                                  double gravity = kStandardGravity) noexcept {
  return object_speed * object_speed / (2.0 * friction_coefficient * gravity);
}

/// Placement gain theta = (1 + e)^2 / (2 mu g), s^2/m: the object travels d = theta phi^2.
constexpr double placement_gain(const SlidingContact& contact) noexcept {
  return contact.restitution_factor * contact.restitution_factor /
         (2.0 * contact.friction_coefficient * contact.gravity);
}

/// Distance d = ((1 + e) phi)^2 / (2 mu g), m, the object travels after a hit with flux phi (m/s)
/// (eq. 6 followed by sliding).
constexpr double placement_distance(double flux, const SlidingContact& contact) noexcept {
  return sliding_distance(contact.restitution_factor * flux, contact.friction_coefficient,
                          contact.gravity);
}

/// Flux phi = sqrt(d / theta), m/s, that sends the object a distance d (m, >= 0) for placement
/// gain theta (s^2/m, > 0).
inline double flux_for_distance(double distance, double gain) noexcept {
  return std::sqrt(distance / gain);
}

/// Flux phi = sqrt(2 mu g d) / (1 + e), m/s, that sends the object a distance d (m, >= 0).
inline double flux_for_distance(double distance, const SlidingContact& contact) noexcept {
  return std::sqrt(2.0 * contact.friction_coefficient * contact.gravity * distance) /
         contact.restitution_factor;
}

/// The flux a target needs, against what the arm can deliver from the hit point.
struct FluxRequirement {
  /// kOk; kTargetOutOfReach when needed_flux > achievable_flux (the target is out of reach of one
  /// hit); kNonFiniteInput or kInvalidArgument for bad inputs (both fluxes then NaN).
  Status status = Status::kInvalidArgument;
  double target_distance = NAN;  ///< m
  double needed_flux = NAN;      ///< m/s
  double achievable_flux = NAN;  ///< m/s
};

/// The flux needed to send the object a target distance (m, >= 0) for placement gain theta
/// (s^2/m, > 0), checked against the largest flux achievable from the hit point (m/s, >= 0, e.g.
/// from the feasibility step; +Inf for no limit).
[[nodiscard]] inline FluxRequirement required_flux(double target_distance, double gain,
                                                   double achievable_flux) noexcept {
  FluxRequirement r;
  r.target_distance = target_distance;
  r.achievable_flux = achievable_flux;
  if (!std::isfinite(target_distance) || !std::isfinite(gain) || std::isnan(achievable_flux)) {
    r.status = Status::kNonFiniteInput;
    return r;
  }
  if (target_distance < 0.0 || !(gain > 0.0) || achievable_flux < 0.0) {
    r.status = Status::kInvalidArgument;
    return r;
  }
  r.needed_flux = flux_for_distance(target_distance, gain);
  r.status = r.needed_flux <= achievable_flux ? Status::kOk : Status::kTargetOutOfReach;
  return r;
}

/// required_flux for known contact parameters ((1 + e) in [1, 2], mu > 0, g > 0).
[[nodiscard]] inline FluxRequirement required_flux(double target_distance,
                                                   const SlidingContact& contact,
                                                   double achievable_flux) noexcept {
  if (!(contact.restitution_factor >= 1.0 && contact.restitution_factor <= 2.0)) {
    FluxRequirement r;
    r.target_distance = target_distance;
    r.achievable_flux = achievable_flux;
    r.status = std::isfinite(contact.restitution_factor) ? Status::kInvalidArgument
                                                         : Status::kNonFiniteInput;
    return r;
  }
  return required_flux(target_distance, placement_gain(contact), achievable_flux);
}

/// Human-readable verdict on a FluxRequirement for tools and logs (allocates: not for the
/// real-time path), naming the target distance, the needed and the achievable flux.
inline std::string describe(const FluxRequirement& r) {
  char buffer[256];
  if (r.status == Status::kOk) {
    std::snprintf(buffer, sizeof buffer,
                  "target at %.4g m needs flux %.4g m/s; achievable %.4g m/s: feasible",
                  r.target_distance, r.needed_flux, r.achievable_flux);
  } else if (r.status == Status::kTargetOutOfReach) {
    std::snprintf(buffer, sizeof buffer,
                  "target at %.4g m is out of reach: it needs flux %.4g m/s but at most %.4g m/s "
                  "is achievable from this hit point",
                  r.target_distance, r.needed_flux, r.achievable_flux);
  } else {
    std::snprintf(buffer, sizeof buffer,
                  "no flux requirement for target distance %.4g m (achievable flux %.4g m/s): %s",
                  r.target_distance, r.achievable_flux, std::string(message(r.status)).c_str());
  }
  return buffer;
}

/// Where and along which direction to hit a box so that it slides to a target.
struct HitGeometry {
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();    ///< h: unit, horizontal, toward target
  Eigen::Vector3d hit_point = Eigen::Vector3d::Zero();    ///< m, on the face facing away from it
  Eigen::Vector3d face_normal = Eigen::Vector3d::Zero();  ///< unit inward normal of that face
  /// rad, between h and face_normal: eq. 6 (a central impact along h) needs 0.
  double face_normal_angle = 0.0;
  double travel_distance = 0.0;  ///< m, horizontal distance the box centre must travel
};

/// Hit geometry for a box with centre c (3, m), half-sizes (3, m, > 0) along its own axes and
/// yaw (rad, rotation about the world z axis; 0: axis-aligned), and a target point (3, m) for
/// the box centre on the horizontal table plane (its z is ignored). Assumptions: the table is
/// the plane z = const with z up; h = the horizontal unit vector from c toward the target; the
/// hit point is where the ray from c along -h leaves the box, at the height of c (for h along a
/// face normal: c - half_size h). Eq. 6 holds for an impact normal along h, i.e. when h is a face
/// normal (face_normal_angle = 0); otherwise the box also turns and leaves along the face
/// normal, and the sliding model is only approximate. Fails (out left unchanged) on non-finite
/// input, a non-positive half-size, or a target less than 1e-9 m from c horizontally.
[[nodiscard]] inline Status plan_hit_geometry(const Eigen::Vector3d& box_centre,
                                              const Eigen::Vector3d& box_half_size, double box_yaw,
                                              const Eigen::Vector3d& target,
                                              HitGeometry& out) noexcept {
  if (!box_centre.allFinite() || !box_half_size.allFinite() || !target.allFinite() ||
      !std::isfinite(box_yaw)) {
    return Status::kNonFiniteInput;
  }
  if (!(box_half_size.minCoeff() > 0.0)) return Status::kInvalidArgument;
  Eigen::Vector3d horizontal = target - box_centre;
  horizontal.z() = 0.0;
  const double travel = horizontal.norm();
  if (!(travel > 1e-9)) return Status::kInvalidArgument;
  const Eigen::Vector3d h = horizontal / travel;
  const double c = std::cos(box_yaw), s = std::sin(box_yaw);
  const Eigen::Vector2d h_box(c * h.x() + s * h.y(), -s * h.x() + c * h.y());  // h in box axes
  double exit_parameter = INFINITY;
  int exit_axis = 0;
  for (int axis = 0; axis < 2; ++axis) {
    if (h_box(axis) != 0.0 && box_half_size(axis) / std::fabs(h_box(axis)) < exit_parameter) {
      exit_parameter = box_half_size(axis) / std::fabs(h_box(axis));
      exit_axis = axis;
    }
  }
  const double sign = h_box(exit_axis) > 0.0 ? 1.0 : -1.0;
  const Eigen::Vector3d normal = exit_axis == 0 ? Eigen::Vector3d(sign * c, sign * s, 0.0)
                                                : Eigen::Vector3d(-sign * s, sign * c, 0.0);
  out.direction = h;
  out.hit_point = box_centre - exit_parameter * h;
  out.face_normal = normal;
  out.face_normal_angle = std::acos(std::fmin(1.0, normal.dot(h)));
  out.travel_distance = travel;
  return Status::kOk;
}

/// plan_hit_geometry for an axis-aligned box (yaw 0).
[[nodiscard]] inline Status plan_hit_geometry(const Eigen::Vector3d& box_centre,
                                              const Eigen::Vector3d& box_half_size,
                                              const Eigen::Vector3d& target,
                                              HitGeometry& out) noexcept {
  return plan_hit_geometry(box_centre, box_half_size, 0.0, target, out);
}

}  // namespace hitflux

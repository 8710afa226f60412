// Hitting flux and impact relations (paper Section III-B and Appendix XI-A, E):
// what the robot controls about the object's post-impact motion.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

namespace hitflux {

/// Directional hitting flux phi = (1 + m_o / lambda_h)^-1 |v_ee| (eq. 7), m/s,
/// for directional inertia lambda_h (kg, > 0), object mass m_o (kg, >= 0) and
/// pre-impact end-effector speed along the hitting direction (m/s).
constexpr double hitting_flux(double directional_inertia, double object_mass,
                              double end_effector_speed) noexcept {
  return end_effector_speed * directional_inertia / (directional_inertia + object_mass);
}

/// End-effector speed |v_ee| = phi (1 + m_o / lambda_h) that gives flux phi (eq. 22), m/s.
constexpr double hitting_speed_for_flux(double directional_inertia, double object_mass,
                                        double desired_flux) noexcept {
  return desired_flux * (directional_inertia + object_mass) / directional_inertia;
}

/// Post-impact object speed (1 + e) phi (eq. 6) for restitution e in [0, 1], m/s.
constexpr double post_impact_object_speed(double flux, double restitution) noexcept {
  return (1.0 + restitution) * flux;
}

/// Restitution projection E = e h h^T (eq. 30) for a unit hitting direction h (3).
inline Eigen::Matrix3d restitution_projection(const Eigen::Vector3d& unit_direction,
                                              double restitution) noexcept {
  return restitution * unit_direction * unit_direction.transpose();
}

/// Hitting flux vector Phi = (I + Lambda^-1 M_o)^-1 (I + E) v_ee (eq. 33), m/s,
/// which is also the predicted post-impact object velocity (eq. 32), from
/// conservation of momentum Lambda v_ee^- = Lambda v_ee^+ + m_o v_o^+ (eq. 27)
/// and restitution along h (eq. 29). Lambda: translational task inertia (3 x 3,
/// SPD, kg); v_ee: pre-impact end-effector velocity (3, m/s). Evaluated as
/// (Lambda + m_o I)^-1 Lambda (I + E) v_ee, which needs no Lambda^-1.
inline Eigen::Vector3d hitting_flux_vector(const Eigen::Matrix3d& translational_inertia,
                                           double object_mass,
                                           const Eigen::Vector3d& unit_direction,
                                           double restitution,
                                           const Eigen::Vector3d& end_effector_velocity) noexcept {
  const Eigen::Matrix3d C =
      Eigen::Matrix3d::Identity() + restitution_projection(unit_direction, restitution);
  const Eigen::Matrix3d shifted = translational_inertia + object_mass * Eigen::Matrix3d::Identity();
  return shifted.inverse() * (translational_inertia * (C * end_effector_velocity));
}

/// Object speed when the controller assumed mass m_k but the object has m_o
/// (eq. 37): (lambda_h + m_k) / (lambda_h + m_o) phi, m/s.
constexpr double object_speed_with_mass_error(double directional_inertia, double true_mass,
                                              double assumed_mass, double flux) noexcept {
  return (directional_inertia + assumed_mass) / (directional_inertia + true_mass) * flux;
}

/// Relative object-speed error Delta m / (lambda_h + m_o) caused by assuming
/// m_k = m_o + Delta m (eqs. 38, 39).
constexpr double relative_speed_error_from_mass_error(double directional_inertia, double true_mass,
                                                      double assumed_mass) noexcept {
  return (assumed_mass - true_mass) / (directional_inertia + true_mass);
}

}  // namespace hitflux

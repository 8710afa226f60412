// Hitting flux (paper Section III-B): the part of the post-impact object speed
// the robot controls, independent of restitution.
#pragma once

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

}  // namespace hitflux

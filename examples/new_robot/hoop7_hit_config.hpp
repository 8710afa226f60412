// The hit both hoop7 examples run: x* in front of the arm, along +x, at 0.6 m/s flux on a
// 0.4 kg object, in the increasing-inertia mode (eq. 18) with q_m searched from a bent posture.
#pragma once

#include <hitflux/hitting_controller.hpp>
#include <hitflux/robots/hoop7.hpp>

namespace hoop7_example {

inline hitflux::HittingControllerConfig<hitflux::robots::hoop7::Robot> hit_config() {
  hitflux::HittingControllerConfig<hitflux::robots::hoop7::Robot> c;
  c.mode = hitflux::ControlMode::kIncreasingInertia;
  c.hit_point = Eigen::Vector3d(0.68, 0.0, 0.3);  // m, base frame
  c.direction = Eigen::Vector3d::UnitX();
  c.object_mass = 0.4;   // kg
  c.desired_flux = 0.6;  // m/s
  c.q_m_seed << 0.2, 0.5, 0.0, -1.6, 0.0, 1.9, 0.0;
  return c;
}

}  // namespace hoop7_example

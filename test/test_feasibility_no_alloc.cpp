// The per-query feasibility functions allocate nothing: Eigen's run-time malloc
// guard is on and the global operator new is counted (this executable only).
#define EIGEN_RUNTIME_NO_MALLOC
#include <doctest/doctest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "hitflux/feasibility.hpp"
#include "hitflux/robots/iiwa14_pybullet.hpp"
#include "support/allocation_counter.hpp"

namespace {

using Robot = hitflux::robots::iiwa14_pybullet::Robot;

/// Runs IK (with `face`: solve_square_pose), max_flux and both refinements from ten or twenty
/// seeds near one configuration with Eigen's malloc guard on; returns how many reached x* and
/// checks that nothing was allocated.
int run_queries(const Eigen::Vector3d& target, const hitflux::FeasibilityOptions& options,
                const hitflux::SquareFace* face, int seeds) {
  const hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  const Eigen::Vector3d h = Eigen::Vector3d::UnitX();
  const Robot::JointVector hi = model.velocity_limits();
  const Robot::JointVector lo = -hi;
  Robot::JointVector seed;
  seed << 0.4, 0.8, 0.1, -1.2, 0.3, 0.9, 0.2;
  int reached = 0;
  const long before = hitflux::test::allocation_count();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < seeds; ++k) {
    Robot::JointVector q = seed;
    q(0) += 0.05 * k;
    const hitflux::Status ik =
        face != nullptr
            ? hitflux::solve_square_pose(model, target, *face, 500, 1e-6, 1e-6, 1e-3, q)
            : hitflux::solve_position(model, target, 500, 1e-6, 1e-3, q);
    if (ik != hitflux::Status::kOk) continue;
    ++reached;
    hitflux::FluxCapacity<7> capacity;
    if (hitflux::failed(hitflux::max_flux(model, data, q, h, 0.4,
                                          hitflux::ImpactInertia::kEffectiveMass, lo, hi, capacity,
                                          hitflux::SpeedCapacity::kJointVelocityLp,
                                          face != nullptr ? &face->axis : nullptr))) {
      continue;
    }
    Robot::JointVector a = q, b = q;
    (void)hitflux::refine_impact_inertia(model, data, target, h, options, a);
    (void)hitflux::refine_flux(model, data, target, h, 0.4, options, b);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(hitflux::test::allocation_count() - before == 0);
  return reached;
}

}  // namespace

TEST_CASE("max_speed_along, max_flux, solve_position and both refinements allocate nothing") {
  hitflux::FeasibilityOptions options;
  options.refine_iterations = 50;
  options.refine_flux_iterations = 20;
  CHECK(run_queries(Eigen::Vector3d(0.5, 0.5, 0.5), options, nullptr, 20) > 0);
}

TEST_CASE("with a flat striker's face the same functions allocate nothing") {
  hitflux::FeasibilityOptions options;
  options.refine_iterations = 30;
  options.refine_flux_iterations = 5;
  options.face_axis = Eigen::Vector3d::UnitZ();  // the optional is filled before the guard
  const hitflux::SquareFace face{Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX()};
  CHECK(run_queries(Eigen::Vector3d(0.5, 0.3, 0.4), options, &face, 10) > 0);
}

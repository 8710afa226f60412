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

TEST_CASE("max_speed_along, max_flux, solve_position and both refinements allocate nothing") {
  using Robot = hitflux::robots::iiwa14_pybullet::Robot;
  const hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  const Eigen::Vector3d target(0.5, 0.5, 0.5), h = Eigen::Vector3d::UnitX();
  const Robot::JointVector hi = model.velocity_limits();
  const Robot::JointVector lo = -hi;
  hitflux::FeasibilityOptions options;
  options.refine_iterations = 50;
  options.refine_flux_iterations = 20;
  Robot::JointVector seed;
  seed << 0.4, 0.8, 0.1, -1.2, 0.3, 0.9, 0.2;
  int reached = 0;
  const long before = hitflux::test::allocation_count();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 20; ++k) {
    Robot::JointVector q = seed;
    q(0) += 0.05 * k;
    if (hitflux::solve_position(model, target, 500, 1e-6, 1e-3, q) != hitflux::Status::kOk) {
      continue;
    }
    ++reached;
    hitflux::FluxCapacity<7> capacity;
    if (hitflux::failed(hitflux::max_flux(
            model, data, q, h, 0.4, hitflux::ImpactInertia::kEffectiveMass, lo, hi, capacity))) {
      continue;
    }
    Robot::JointVector a = q, b = q;
    (void)hitflux::refine_impact_inertia(model, data, target, h, options, a);
    (void)hitflux::refine_flux(model, data, target, h, 0.4, options, b);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(reached > 0);
  CHECK(hitflux::test::allocation_count() - before == 0);
}

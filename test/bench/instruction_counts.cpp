// Repeatable cost figures: runs one model-layer quantity `calls` times on the
// iiwa7 (1,000 random configurations, cycled) so that callgrind's instruction
// count per call can be read off. Driven by instruction_counts.sh.
//   hitflux-instruction-counts QUANTITY CALLS
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "hitflux/model.hpp"
#include "support/robots.hpp"

int main(int argc, char** argv) {
  using Robot = hitflux::test::Iiwa7;
  if (argc != 3) {
    std::fprintf(stderr,
                 "usage: %s QUANTITY CALLS\n  QUANTITY: none jacobian_mass mass lambda lambda6 "
                 "gradient gradient6 gradient_fd directional\n",
                 argv[0]);
    return 2;
  }
  const std::string quantity = argv[1];
  const long calls = std::atol(argv[2]);
  const auto qs = hitflux::test::configurations<Robot>(20261214, 1000);
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  std::array<Eigen::Matrix3d, Robot::kDof> fd;
  const Eigen::Vector3d h = Eigen::Vector3d::UnitX();
  double sink = 0.0;
  int failures = 0;
  for (long i = 0; i < calls; ++i) {
    const auto& q = qs[static_cast<std::size_t>(i % 1000)];
    if (quantity == "jacobian_mass") {
      Robot::jacobian_and_mass_matrix(q, data.jacobian, data.mass);
      sink += data.mass(0, 1);
    } else if (quantity == "mass") {
      Robot::mass_matrix(q, data.mass);
      sink += data.mass(0, 1);
    } else if (quantity == "lambda") {
      failures += !hitflux::ok(hitflux::compute_translational_task_inertia(model, data, q));
      sink += data.translational_inertia(0, 1);
    } else if (quantity == "lambda6") {
      failures += !hitflux::ok(hitflux::compute_task_inertia(model, data, q));
      sink += data.task_inertia(0, 1);
    } else if (quantity == "gradient") {
      failures +=
          !hitflux::ok(hitflux::compute_translational_task_inertia_gradient(model, data, q));
      sink += data.translational_inertia_gradient[1](0, 1);
    } else if (quantity == "gradient6") {
      failures += !hitflux::ok(hitflux::compute_task_inertia_gradient(model, data, q));
      sink += data.task_inertia_gradient[1](0, 1);
    } else if (quantity == "gradient_fd") {
      failures +=
          !hitflux::ok(hitflux::translational_task_inertia_gradient_fd(model, data, q, 1e-3, fd));
      sink += fd[1](0, 1);
    } else if (quantity == "directional") {
      failures += !hitflux::ok(hitflux::compute_directional_inertia_gradient(model, data, q, h));
      sink += data.directional_inertia_gradient(1);
    } else if (quantity != "none") {
      std::fprintf(stderr, "unknown quantity '%s'\n", quantity.c_str());
      return 2;
    }
  }
  std::printf("%s: %ld calls, %d failed, checksum %.6g\n", quantity.c_str(), calls, failures, sink);
  return 0;
}

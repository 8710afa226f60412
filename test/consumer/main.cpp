// Links two generated robots into one binary and prints lambda_h for each.
#include <cstdio>

#include "hitflux/model.hpp"
#include "hitflux/version.hpp"
#include "hitflux/robots/iiwa14_pybullet.hpp"
#include "hitflux/robots/iiwa7.hpp"

template <class Robot>
int report() {
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  typename Robot::JointVector q;
  q << 0.1, 0.6, -0.2, -1.3, 0.3, 0.9, 0.0;
  const hitflux::Status s =
      hitflux::compute_directional_inertia(model, data, q, Eigen::Vector3d::UnitX());
  std::printf("%s: lambda_h = %.4f kg (%s)\n", Robot::kName.data(), data.directional_inertia,
              hitflux::message(s).data());
  return hitflux::succeeded(s) ? 0 : 1;
}

int main() {
  if (hitflux::version() != hitflux::kVersion) return 1;
  return report<hitflux::robots::iiwa7::Robot>() |
         report<hitflux::robots::iiwa14_pybullet::Robot>();
}

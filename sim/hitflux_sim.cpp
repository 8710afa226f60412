// hitflux-sim: the project's main job. Until the ODE simulator lands (issue 4)
// it has one command, `model`, which prints what the generated models say at
// a sample configuration: tool point, translational task-space inertia
// Lambda_t (eq. 12), directional inertia lambda_h along +x (eq. 3), its
// gradient, and the end-effector speed that gives a desired hitting flux
// (eq. 22) for a box of given mass.
#include <cstdio>
#include <cstring>
#include <string>

#include "hitflux/flux.hpp"
#include "hitflux/model.hpp"
#include "hitflux/version.hpp"
#include "iiwa14_pybullet.hpp"
#include "iiwa7.hpp"

namespace {

template <class Robot>
int report(const typename Robot::JointVector& q, double object_mass, double desired_flux) {
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  const Eigen::Vector3d h = Eigen::Vector3d::UnitX();
  const hitflux::Status s = hitflux::compute_directional_inertia_gradient(model, data, q, h);
  std::printf("\n== %s (%d DoF, URDF SHA-256 %.12s...)\n", Robot::kName.data(), Robot::kDof,
              Robot::kUrdfSha256.data());
  if (!hitflux::ok(s)) {
    std::printf("model evaluation failed: %s\n", hitflux::message(s).data());
    return 1;
  }
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  Robot::tool_pose(q, R, p);
  std::printf("q (rad)            :");
  for (int i = 0; i < Robot::kDof; ++i) std::printf(" %7.3f", q(i));
  std::printf("\ntool point (m)     : %7.4f %7.4f %7.4f\n", p.x(), p.y(), p.z());
  std::printf("Lambda_t (kg)      :");
  for (int r = 0; r < 3; ++r) {
    std::printf("%s[%8.4f %8.4f %8.4f]\n", r ? "                     " : " ",
                data.translational_inertia(r, 0), data.translational_inertia(r, 1),
                data.translational_inertia(r, 2));
  }
  const double lambda_h = data.directional_inertia;
  std::printf("lambda_h along +x  : %.4f kg\n", lambda_h);
  std::printf("d lambda_h / dq    :");
  for (int i = 0; i < Robot::kDof; ++i) std::printf(" %7.3f", data.directional_inertia_gradient(i));
  const double speed = hitflux::hitting_speed_for_flux(lambda_h, object_mass, desired_flux);
  std::printf(" kg/rad\nflux %.2f m/s on a %.2f kg box needs |v_ee| = %.4f m/s (eq. 22)\n",
              desired_flux, object_mass, speed);
  std::printf("post-impact box speed: %.4f m/s (e = 0) to %.4f m/s (e = 1) (eq. 6)\n",
              hitflux::post_impact_object_speed(desired_flux, 0.0),
              hitflux::post_impact_object_speed(desired_flux, 1.0));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string command = argc > 1 ? argv[1] : "model";
  if (command == "--help" || command == "-h") {
    std::printf(
        "usage: hitflux-sim [model]\n  model  print the generated models' task-space inertia and "
        "flux figures at a sample configuration\n(the simulated hit arrives with the ODE port)\n");
    return 0;
  }
  if (command != "model") {
    std::fprintf(stderr, "hitflux-sim: unknown command '%s' (try --help)\n", command.c_str());
    return 2;
  }
  const double object_mass = 0.4;
  const double desired_flux = 0.6;
  std::printf("hitflux %s: model figures, box %.1f kg, desired flux %.1f m/s along +x\n",
              hitflux::version().data(), object_mass, desired_flux);
  Eigen::Matrix<double, 7, 1> q;
  q << 0.0, 0.7, 0.0, -1.4, 0.0, 0.9, 0.0;
  return report<hitflux::robots::iiwa7::Robot>(q, object_mass, desired_flux) |
         report<hitflux::robots::iiwa14_pybullet::Robot>(q, object_mass, desired_flux);
}

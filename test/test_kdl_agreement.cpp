// The generated model against orocos-KDL reading the same URDF: tool pose,
// Jacobian, M(q), g(q) and inverse dynamics on 1,000 random configurations
// within limits, for every robot. Error measure: Frobenius norm of the
// difference over the Frobenius norm of KDL's value (vectors: 2-norm).
#include <doctest/doctest.h>

#include <algorithm>

#include "support/robots.hpp"

namespace {

using namespace hitflux::test;
constexpr double kTolerance = 1e-9;
constexpr std::size_t kConfigurations = 1000;

}  // namespace

TEST_CASE_TEMPLATE("generated model agrees with orocos-KDL", Robot, HITFLUX_ALL_ROBOTS) {
  constexpr int N = Robot::kDof;
  KdlReference kdl = kdl_reference<Robot>();
  REQUIRE(kdl.dof() == N);
  const std::vector<std::string> names = kdl.joint_names();
  for (int i = 0; i < N; ++i)
    CHECK(names[static_cast<std::size_t>(i)] ==
          Robot::chain().joints[static_cast<std::size_t>(i)].name);

  const auto qs = configurations<Robot>(20261214, kConfigurations);
  const auto rates = configurations<Robot>(7, kConfigurations);
  double worst_pose = 0, worst_jacobian = 0, worst_mass = 0, worst_gravity = 0, worst_tau = 0;
  for (std::size_t t = 0; t < qs.size(); ++t) {
    const typename Robot::JointVector& q = qs[t];
    const typename Robot::JointVector qd = rates[t];
    const typename Robot::JointVector qdd = rates[(t + 1) % rates.size()] * 3.0;

    Eigen::Matrix3d rotation;
    Eigen::Vector3d position;
    typename Robot::Jacobian J;
    Robot::tool_pose_and_jacobian(q, rotation, position, J);
    Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
    pose.topLeftCorner<3, 3>() = rotation;
    pose.topRightCorner<3, 1>() = position;
    worst_pose = std::max(worst_pose, relative_error(pose, kdl.tool_pose(q).matrix()));
    worst_jacobian = std::max(worst_jacobian, relative_error(J, kdl.jacobian(q)));

    typename Robot::MassMatrix M;
    Robot::mass_matrix(q, M);
    worst_mass = std::max(worst_mass, relative_error(M, kdl.mass_matrix(q)));

    typename Robot::JointVector g, tau;
    Robot::gravity_torques(q, g);
    worst_gravity = std::max(worst_gravity, relative_error(g, kdl.gravity_torques(q)));
    Robot::inverse_dynamics(q, qd, qdd, tau);
    worst_tau = std::max(worst_tau, relative_error(tau, kdl.inverse_dynamics(q, qd, qdd)));
  }
  MESSAGE(Robot::kName << ": worst relative error over " << kConfigurations
                       << " configurations: pose " << worst_pose << ", J " << worst_jacobian
                       << ", M " << worst_mass << ", g " << worst_gravity << ", tau " << worst_tau);
  CHECK(worst_pose < kTolerance);
  CHECK(worst_jacobian < kTolerance);
  CHECK(worst_mass < kTolerance);
  CHECK(worst_gravity < kTolerance);
  CHECK(worst_tau < kTolerance);
}

// The generated models once more, without HITFLUX_TARGET_CLONES, each in
// namespace hitflux::robots::<name>_baseline (the macros rename the namespace;
// nothing else in the generated files is spelled like the robot).
#include "support/baseline_models.hpp"
#include "hitflux/setup_error.hpp"

#include <stdexcept>

#undef HITFLUX_TARGET_CLONES
#define iiwa7 iiwa7_baseline
#include "iiwa7.cpp"
#undef iiwa7
#define iiwa14_pybullet iiwa14_pybullet_baseline
#include "iiwa14_pybullet.cpp"
#undef iiwa14_pybullet
#define testarm6 testarm6_baseline
#include "testarm6.cpp"
#undef testarm6

namespace hitflux::test::baseline {

namespace {

template <class Robot, class F>
bool with(std::string_view name, F&& f) {
  if (name != Robot::kName) return false;
  f(Robot{});
  return true;
}

template <class F>
void with_robot(std::string_view name, F&& f) {
  if (!with<robots::iiwa7_baseline::Robot>(name, f) &&
      !with<robots::iiwa14_pybullet_baseline::Robot>(name, f) &&
      !with<robots::testarm6_baseline::Robot>(name, f))
    throw_invalid_argument("no baseline copy of this robot");
}

}  // namespace

void jacobian_and_mass_matrix(std::string_view name, const Eigen::VectorXd& q,
                              Eigen::MatrixXd& jacobian, Eigen::MatrixXd& mass) {
  with_robot(name, [&](auto robot) {
    using Robot = decltype(robot);
    typename Robot::Jacobian J;
    typename Robot::MassMatrix M;
    Robot::jacobian_and_mass_matrix(q, J, M);
    jacobian = J;
    mass = M;
  });
}

void translational_inertia_gradient(std::string_view name, const Eigen::VectorXd& q,
                                    const Eigen::MatrixXd& trig, const Eigen::MatrixXd& jacobian,
                                    const Eigen::MatrixXd& W, const Eigen::Matrix3d& lambda,
                                    std::vector<Eigen::Matrix3d>& gradient) {
  with_robot(name, [&](auto robot) {
    using Robot = decltype(robot);
    constexpr int N = Robot::kDof;
    std::array<Eigen::Matrix3d, N> g;
    Robot::translational_inertia_gradient(q, Eigen::Matrix<double, N, 2>(trig),
                                          typename Robot::Jacobian(jacobian),
                                          Eigen::Matrix<double, N, 3>(W), lambda, g);
    gradient.assign(g.begin(), g.end());
  });
}

}  // namespace hitflux::test::baseline

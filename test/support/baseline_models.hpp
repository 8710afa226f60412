// Second copies of the generated models compiled without function
// multiversioning (only the baseline-ISA code), in test/support/
// baseline_models.cpp, to check that the version the loader picks for the
// models under test gives bitwise the same results.
#pragma once

#include <Eigen/Core>
#include <string_view>
#include <vector>

namespace hitflux::test::baseline {

/// Robot::jacobian_and_mass_matrix of the baseline copy of robot `name`.
void jacobian_and_mass_matrix(std::string_view name, const Eigen::VectorXd& q,
                              Eigen::MatrixXd& jacobian, Eigen::MatrixXd& mass);

/// Robot::translational_inertia_gradient of the baseline copy of robot `name`.
void translational_inertia_gradient(std::string_view name, const Eigen::VectorXd& q,
                                    const Eigen::MatrixXd& trig, const Eigen::MatrixXd& jacobian,
                                    const Eigen::MatrixXd& W, const Eigen::Matrix3d& lambda,
                                    std::vector<Eigen::Matrix3d>& gradient);

}  // namespace hitflux::test::baseline

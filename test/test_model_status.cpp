// Bad input to the model layer: a clear status, and no result changed.
#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <limits>

#include "hitflux/model.hpp"
#include "support/robots.hpp"

using hitflux::test::Iiwa7;

TEST_CASE("non-finite configurations and directions are rejected without touching results") {
  hitflux::Model<Iiwa7> model;
  hitflux::Data<Iiwa7> data(model);
  Iiwa7::JointVector q;
  q << 0.1, 0.5, -0.2, -1.2, 0.3, 0.8, 0.0;
  REQUIRE(hitflux::compute_directional_inertia_gradient(model, data, q, Eigen::Vector3d::UnitX()) ==
          hitflux::Status::kOk);
  const Eigen::Matrix3d inertia = data.translational_inertia;
  const double lambda_h = data.directional_inertia;
  const Iiwa7::JointVector gradient = data.directional_inertia_gradient;

  for (const double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    for (int joint = 0; joint < Iiwa7::kDof; ++joint) {
      Iiwa7::JointVector qb = q;
      qb(joint) = bad;
      CHECK(hitflux::compute_translational_task_inertia(model, data, qb) ==
            hitflux::Status::kNonFiniteInput);
      CHECK(hitflux::compute_task_inertia(model, data, qb) == hitflux::Status::kNonFiniteInput);
      CHECK(hitflux::compute_directional_inertia_gradient(
                model, data, qb, Eigen::Vector3d::UnitX()) == hitflux::Status::kNonFiniteInput);
      CHECK(hitflux::compute_translational_task_inertia_gradient(model, data, qb) ==
            hitflux::Status::kNonFiniteInput);
    }
    CHECK(hitflux::compute_directional_inertia(model, data, q, Eigen::Vector3d(bad, 0, 0)) ==
          hitflux::Status::kNonFiniteInput);
  }
  CHECK(hitflux::compute_directional_inertia(model, data, q, Eigen::Vector3d::Zero()) ==
        hitflux::Status::kInvalidArgument);
  std::array<Eigen::Matrix3d, Iiwa7::kDof> fd;
  CHECK(hitflux::translational_task_inertia_gradient_fd(model, data, q, 0.0, fd) ==
        hitflux::Status::kInvalidArgument);
  CHECK(data.translational_inertia == inertia);
  CHECK(data.directional_inertia == lambda_h);
  CHECK(data.directional_inertia_gradient == gradient);
}

TEST_CASE("a stretched-out arm is a singular configuration") {
  hitflux::Model<Iiwa7> model;
  hitflux::Data<Iiwa7> data(model);
  // q = 0: every link on the vertical; the tool cannot move along z.
  const Iiwa7::JointVector q = Iiwa7::JointVector::Zero();
  CHECK(hitflux::compute_translational_task_inertia(model, data, q) ==
        hitflux::Status::kSingularConfiguration);
  CHECK(hitflux::tier(hitflux::Status::kSingularConfiguration) == hitflux::StatusTier::kFailed);
  CHECK(hitflux::message(hitflux::Status::kSingularConfiguration).find("singular") !=
        std::string_view::npos);
}

TEST_CASE("directional inertia of the iiwa7 lies between the extreme eigenvalues of Lambda_t") {
  hitflux::Model<Iiwa7> model;
  hitflux::Data<Iiwa7> data(model);
  Iiwa7::JointVector q;
  q << 0.3, 0.7, -0.4, -1.4, 0.2, 0.9, 0.1;
  const Eigen::Vector3d h(0.2, 0.9, -0.1);
  REQUIRE(hitflux::compute_directional_inertia(model, data, q, h) == hitflux::Status::kOk);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(data.translational_inertia);
  CHECK(data.directional_inertia >= eig.eigenvalues().minCoeff());
  CHECK(data.directional_inertia <= eig.eigenvalues().maxCoeff());
  // Along an eigenvector, lambda_h is its eigenvalue.
  REQUIRE(hitflux::compute_directional_inertia(model, data, q, eig.eigenvectors().col(2)) ==
          hitflux::Status::kOk);
  CHECK(data.directional_inertia == doctest::Approx(eig.eigenvalues()(2)).epsilon(1e-12));
}

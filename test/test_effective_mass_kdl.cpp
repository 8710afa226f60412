// Effective mass m_h = (h^T Lambda_t^-1 h)^-1 along a direction against KDL's
// Lambda_t, and the Cauchy-Schwarz bound m_h <= lambda_h with equality on the
// eigenvectors of Lambda_t.
#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "hitflux/model.hpp"
#include "support/robots.hpp"

using namespace hitflux::test;

TEST_CASE_TEMPLATE("effective mass agrees with KDL and is bounded by lambda_h", Robot,
                   HITFLUX_ALL_ROBOTS) {
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  auto kdl = kdl_reference<Robot>();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  double worst = 0.0;
  int checked = 0;
  for (const auto& q : configurations<Robot>(41, 200)) {
    const Eigen::Vector3d h(normal(rng), normal(rng), normal(rng));
    if (hitflux::compute_effective_mass(model, data, q, h) != hitflux::Status::kOk) continue;
    const double m_h = data.effective_mass;
    const Eigen::Matrix3d reference = kdl.translational_task_inertia(q);
    const Eigen::Vector3d unit = h.normalized();
    const double from_kdl = 1.0 / unit.dot(reference.inverse() * unit);
    worst = std::fmax(worst, std::fabs(m_h - from_kdl) / from_kdl);
    REQUIRE(hitflux::compute_directional_inertia(model, data, q, h) == hitflux::Status::kOk);
    CHECK(m_h <= data.directional_inertia * (1.0 + 1e-12));
    // Along an eigenvector of Lambda_t the two coincide.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(data.translational_inertia);
    const Eigen::Vector3d e = eig.eigenvectors().col(2);
    REQUIRE(hitflux::compute_effective_mass(model, data, q, e) == hitflux::Status::kOk);
    CHECK(data.effective_mass == doctest::Approx(eig.eigenvalues()(2)).epsilon(1e-9));
    ++checked;
  }
  MESSAGE(Robot::kName << ": effective mass vs KDL over " << checked
                       << " configurations, worst relative error " << worst);
  CHECK(checked > 150);
  CHECK(worst < 1e-9);
}

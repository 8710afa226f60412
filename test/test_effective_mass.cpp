// Effective mass m_h = (h^T Lambda_t^-1 h)^-1 along a direction: against KDL's
// Lambda_t, the Cauchy-Schwarz bound m_h <= lambda_h with equality on the
// eigenvectors of Lambda_t, and its analytic gradient against finite
// differences.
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

TEST_CASE_TEMPLATE("effective-mass gradient matches finite differences", Robot,
                   HITFLUX_ALL_ROBOTS) {
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  const Eigen::Vector3d h(0.3, -0.8, 0.5);
  double worst = 0.0;
  int checked = 0;
  for (const auto& q : configurations<Robot>(43, 100)) {
    if (hitflux::compute_effective_mass_gradient(model, data, q, h) != hitflux::Status::kOk) {
      continue;
    }
    const typename Robot::JointVector analytic = data.effective_mass_gradient;
    if (data.effective_mass > 1e3) continue;  // near-singular along h: FD meaningless
    typename Robot::JointVector fd;
    hitflux::Data<Robot> d(model);
    for (int k = 0; k < Robot::kDof; ++k) {
      fd(k) = fourth_order_difference<Robot>(q, k, [&](const typename Robot::JointVector& qq) {
        REQUIRE(hitflux::compute_effective_mass(model, d, qq, h) == hitflux::Status::kOk);
        return d.effective_mass;
      });
    }
    worst = std::fmax(worst, relative_error(analytic, fd, 1e-3 * data.effective_mass));
    ++checked;
  }
  MESSAGE(Robot::kName << ": d m_h / dq vs finite differences over " << checked
                       << " configurations, worst relative error " << worst);
  CHECK(checked > 80);
  CHECK(worst < 1e-6);
}

TEST_CASE("effective mass rejects a zero or non-finite direction and changes nothing") {
  using Robot = Iiwa7;
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  const Robot::JointVector q = configurations<Robot>(1, 1)[0];
  REQUIRE(hitflux::compute_effective_mass(model, data, q, Eigen::Vector3d::UnitX()) ==
          hitflux::Status::kOk);
  const double before = data.effective_mass;
  CHECK(hitflux::compute_effective_mass(model, data, q, Eigen::Vector3d::Zero()) ==
        hitflux::Status::kInvalidArgument);
  CHECK(hitflux::compute_effective_mass(model, data, q, Eigen::Vector3d(NAN, 0, 0)) ==
        hitflux::Status::kNonFiniteInput);
  CHECK(data.effective_mass == before);
}

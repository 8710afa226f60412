// Effective mass m_h = (h^T Lambda_t^-1 h)^-1 along a direction: its analytic
// gradient against finite differences and its status handling (against KDL's
// Lambda_t, with the Cauchy-Schwarz bound: test_effective_mass_kdl.cpp).
#include <doctest/doctest.h>

#include "hitflux/model.hpp"
#include "support/robots.hpp"

using namespace hitflux::test;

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

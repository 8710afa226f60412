// q_m of eq. 14 against NLopt's SLSQP (an independent constrained optimiser)
// on 20 hit points, and its gradient against finite differences.
#include <doctest/doctest.h>

#include <nlopt.hpp>

#include "hitflux/manipulability.hpp"
#include "support/robots.hpp"

using namespace hitflux::test;

TEST_CASE_TEMPLATE("manipulability gradient matches finite differences", Robot,
                   HITFLUX_ALL_ROBOTS) {
  const Eigen::Vector3d h = Eigen::Vector3d(0.6, -0.3, 0.74).normalized();
  auto m = [&](const typename Robot::JointVector& q) {
    typename Robot::Jacobian J;
    Robot::tool_jacobian(q, J);
    return (J.template topRows<3>().transpose() * h).squaredNorm();
  };
  double worst = 0.0;
  for (const auto& q : configurations<Robot>(51, 100)) {
    typename Robot::Jacobian J;
    Robot::tool_jacobian(q, J);
    typename Robot::JointVector g;
    hitflux::manipulability_gradient<Robot>(q, h, J, g);
    for (int k = 0; k < Robot::kDof; ++k) {
      const double fd = fourth_order_difference<Robot>(q, k, m);
      worst = std::max(worst, std::abs(fd - g(k)) / (1.0 + std::abs(fd)));
    }
  }
  CHECK(worst < 1e-9);
}

namespace {

using Robot = Iiwa14Pybullet;

struct NloptProblem {
  Eigen::Vector3d target, h;
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  const auto* p = static_cast<const NloptProblem*>(data);
  const Robot::JointVector q = Eigen::Map<const Robot::JointVector>(x, static_cast<int>(n));
  Robot::Jacobian J;
  Robot::tool_jacobian(q, J);
  const double m = (J.topRows<3>().transpose() * p->h).squaredNorm();
  if (grad != nullptr) {
    Robot::JointVector g;
    hitflux::manipulability_gradient<Robot>(q, p->h, J, g);
    for (unsigned i = 0; i < n; ++i) grad[i] = -g(static_cast<int>(i));
  }
  return -m;
}

void position_constraint(unsigned m, double* result, unsigned n, const double* x, double* grad,
                         void* data) {
  const auto* p = static_cast<const NloptProblem*>(data);
  const Robot::JointVector q = Eigen::Map<const Robot::JointVector>(x, static_cast<int>(n));
  Eigen::Matrix3d R;
  Eigen::Vector3d pos;
  Robot::Jacobian J;
  Robot::tool_pose_and_jacobian(q, R, pos, J);
  for (unsigned r = 0; r < m; ++r) {
    result[r] = pos(static_cast<int>(r)) - p->target(static_cast<int>(r));
    if (grad != nullptr) {
      for (unsigned c = 0; c < n; ++c)
        grad[r * n + c] = J(static_cast<int>(r), static_cast<int>(c));
    }
  }
}

}  // namespace

TEST_CASE("q_m agrees with NLopt SLSQP on 20 hit points (iiwa14_pybullet, h = x)") {
  hitflux::Model<Robot> model;
  const Eigen::Vector3d h = Eigen::Vector3d::UnitX();
  Robot::JointVector start;
  start << 0.0, 0.7, 0.0, -1.4, 0.0, 0.8, 0.0;
  int agreed = 0, tested = 0;
  double worst_relative = 0.0;
  for (int t = 0; t < 20; ++t) {
    const Eigen::Vector3d target(0.45 + 0.01 * (t % 5), -0.4 + 0.04 * t, 0.3 + 0.02 * (t % 7));
    hitflux::ManipulabilityOptions options;
    hitflux::ManipulabilityResult<7> ours;
    const hitflux::Status s =
        hitflux::maximise_manipulability(model, start, target, h, options, ours);
    INFO("target " << t << ": " << hitflux::message(s) << " after " << ours.iterations
                   << " iterations, error " << ours.position_error);
    REQUIRE(hitflux::succeeded(s));
    CHECK(ours.position_error < 1e-6);

    NloptProblem problem{target, h};
    nlopt::opt opt(nlopt::LD_SLSQP, 7);
    std::vector<double> lower(7), upper(7), x(7);
    for (int i = 0; i < 7; ++i) {
      lower[static_cast<std::size_t>(i)] = model.lower_limits()(i) + options.limit_margin;
      upper[static_cast<std::size_t>(i)] = model.upper_limits()(i) - options.limit_margin;
      // Same local basin: start NLopt from our optimum, perturbed.
      x[static_cast<std::size_t>(i)] =
          std::clamp(ours.q(i) + 0.05 * std::sin(3.0 * i + t), lower[static_cast<std::size_t>(i)],
                     upper[static_cast<std::size_t>(i)]);
    }
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_min_objective(objective, &problem);
    opt.add_equality_mconstraint(position_constraint, &problem, std::vector<double>(3, 1e-10));
    opt.set_xtol_rel(1e-12);
    opt.set_maxeval(5000);
    double best = 0.0;
    try {
      opt.optimize(x, best);
    } catch (const std::exception&) {
      continue;  // counted as not tested
    }
    ++tested;
    const double theirs = -best;
    const double relative = (theirs - ours.manipulability) / theirs;
    worst_relative = std::max(worst_relative, relative);
    if (relative < 1e-4) ++agreed;
  }
  MESSAGE("q_m vs NLopt SLSQP: " << agreed << " of " << tested << " agree to 1e-4; worst shortfall "
                                 << worst_relative);
  CHECK(tested == 20);
  CHECK(agreed == tested);
}

// Hit feasibility: the speed LP (with a flat striker's face rows too) against an
// independent basis enumeration, closed
// forms and degenerate / infeasible inputs; max flux monotone in the object mass;
// the self-motion sampling against plain random-seed IK (the stored reference of
// test/data/feasibility_reference_iiwa14_pybullet.csv, checked against the model here).
#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "hitflux/feasibility.hpp"
#include "hitflux/robots/iiwa14_pybullet.hpp"
#include "hitflux/robots/iiwa7.hpp"
#include "support/random_seed_ik.hpp"

namespace {

using Iiwa7 = hitflux::robots::iiwa7::Robot;
using Iiwa14 = hitflux::robots::iiwa14_pybullet::Robot;

// Independent reference for max s s.t. J qd = s h, lo <= qd <= hi: the LP in the
// variables (qd, s) with the 3 equalities [J, -h] (qd, s) = 0. Every basic
// solution has s basic and at most 3 joints off their bounds; enumerate all
// free sets of up to 3 joints and bound patterns of the others, solve the
// (dynamic, SVD) least-squares system and keep the consistent ones in the box.
// With `extra` rows E (k x n), also E qd = 0: 3 + k equalities, free sets of
// up to 3 + k joints.
double reference_speed(const Eigen::MatrixXd& J, const Eigen::Vector3d& h,
                       const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                       const Eigen::MatrixXd& extra = Eigen::MatrixXd(0, 0)) {
  const int n = static_cast<int>(J.cols());
  const int rows = 3 + static_cast<int>(extra.rows());
  Eigen::MatrixXd A(rows, n);
  A.topRows(3) = J;
  if (extra.rows() > 0) A.bottomRows(extra.rows()) = extra;
  Eigen::VectorXd direction = Eigen::VectorXd::Zero(rows);
  direction.head(3) = h.normalized();
  double best = 0.0;
  for (int set = 0; set < (1 << n); ++set) {
    std::vector<int> free;
    for (int i = 0; i < n; ++i) {
      if (set >> i & 1) free.push_back(i);
    }
    if (static_cast<int>(free.size()) > rows) continue;
    std::vector<int> fixed;
    for (int i = 0; i < n; ++i) {
      if (!(set >> i & 1)) fixed.push_back(i);
    }
    for (int pattern = 0; pattern < (1 << fixed.size()); ++pattern) {
      Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
      for (std::size_t k = 0; k < fixed.size(); ++k) {
        x(fixed[k]) = (pattern >> k & 1) ? hi(fixed[k]) : lo(fixed[k]);
      }
      Eigen::MatrixXd B(rows, free.size() + 1);
      for (std::size_t k = 0; k < free.size(); ++k) B.col(static_cast<int>(k)) = A.col(free[k]);
      B.col(static_cast<int>(free.size())) = -direction;
      const Eigen::VectorXd rhs = -A * x;
      const Eigen::VectorXd z = B.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(rhs);
      if ((B * z - rhs).norm() > 1e-9) continue;
      bool inside = true;
      for (std::size_t k = 0; k < free.size(); ++k) {
        const double v = z(static_cast<int>(k));
        if (v < lo(free[k]) - 1e-9 || v > hi(free[k]) + 1e-9) inside = false;
        x(free[k]) = v;
      }
      if (!inside) continue;
      best = std::max(best, z(static_cast<int>(free.size())));
    }
  }
  return best;
}

template <int N>
void check_random_lps(std::mt19937_64& rng, int cases) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int c = 0; c < cases; ++c) {
    Eigen::Matrix<double, 3, N> J;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < N; ++j) J(i, j) = normal(rng);
    }
    // Degenerate variants: a repeated column, a zero column, rank-1 J.
    if (c % 5 == 1 && N >= 2) J.col(1) = J.col(0);
    if (c % 5 == 2) J.col(0).setZero();
    if (c % 5 == 3)
      J = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)) *
          Eigen::Matrix<double, 1, N>::Random();
    Eigen::Vector3d h(normal(rng), normal(rng), normal(rng));
    if (c % 5 == 4) h = J.col(0);  // h along one column
    Eigen::Matrix<double, N, 1> lo, hi;
    for (int i = 0; i < N; ++i) {
      lo(i) = -unit(rng) * 2.0;
      hi(i) = unit(rng) * 2.0;
    }
    if (c % 7 == 0) lo(0) = 0.0;                   // one-sided bound
    if (c % 11 == 0) hi(N - 1) = lo(N - 1) = 0.0;  // a locked joint
    double s = -1.0;
    Eigen::Matrix<double, N, 1> qd;
    REQUIRE(hitflux::max_speed_along<N>(J, h, lo, hi, s, qd) == hitflux::Status::kOk);
    const double expected = reference_speed(J, h, lo, hi);
    CAPTURE(N);
    CAPTURE(c);
    CHECK(s == doctest::Approx(expected).epsilon(1e-9).scale(1.0));
    CHECK(s >= 0.0);
    // The returned joint velocity achieves s along h and respects the bounds.
    CHECK((J * qd - s * h.normalized()).norm() < 1e-9);
    CHECK(((qd - lo).minCoeff() >= 0.0));
    CHECK(((hi - qd).minCoeff() >= 0.0));
  }
}

}  // namespace

TEST_CASE("max_speed_along equals an independent basis enumeration, N = 2..7") {
  std::mt19937_64 rng(20261215);
  check_random_lps<2>(rng, 60);
  check_random_lps<3>(rng, 60);
  check_random_lps<4>(rng, 60);
  check_random_lps<5>(rng, 40);
  check_random_lps<6>(rng, 25);
  check_random_lps<7>(rng, 25);
}

TEST_CASE("max_speed_along_square equals the basis enumeration with the face rows, N = 4..7") {
  std::mt19937_64 rng(20261224);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto run = [&]<int N>(std::integral_constant<int, N>, int cases) {
    for (int c = 0; c < cases; ++c) {
      Eigen::Matrix<double, 3, N> J = Eigen::Matrix<double, 3, N>::Zero();
      Eigen::Matrix<double, 2, N> E = Eigen::Matrix<double, 2, N>::Zero();
      for (int j = 0; j < N; ++j) {
        for (int i = 0; i < 3; ++i) J(i, j) = normal(rng);
        for (int i = 0; i < 2; ++i) E(i, j) = normal(rng);
      }
      if (c % 5 == 1) E.col(1) = E.col(0);  // dependent face columns
      if (c % 5 == 2) E.row(1) = E.row(0);  // a repeated face row
      if (c % 5 == 3) E.setZero();          // no face constraint: max_speed_along's answer
      const Eigen::Vector3d h(normal(rng), normal(rng), normal(rng));
      Eigen::Matrix<double, N, 1> lo, hi;
      for (int i = 0; i < N; ++i) {
        lo(i) = -unit(rng) * 2.0;
        hi(i) = unit(rng) * 2.0;
      }
      if (c % 7 == 0) hi(N - 1) = lo(N - 1) = 0.0;  // a locked joint
      double s = -1.0;
      Eigen::Matrix<double, N, 1> qd;
      REQUIRE(hitflux::max_speed_along_square<N>(J, E, h, lo, hi, s, qd) == hitflux::Status::kOk);
      CAPTURE(N);
      CAPTURE(c);
      CHECK(s == doctest::Approx(reference_speed(J, h, lo, hi, E)).epsilon(1e-9).scale(1.0));
      CHECK((J * qd - s * h.normalized()).norm() < 1e-9);
      CHECK((E * qd).norm() < 1e-9);
      CHECK(((qd - lo).minCoeff() >= 0.0));
      CHECK(((hi - qd).minCoeff() >= 0.0));
      if (c % 5 == 3) {
        double free_speed = -1.0;
        Eigen::Matrix<double, N, 1> free_qd;
        REQUIRE(hitflux::max_speed_along<N>(J, h, lo, hi, free_speed, free_qd) ==
                hitflux::Status::kOk);
        CHECK(s == doctest::Approx(free_speed).epsilon(1e-12).scale(1.0));
      }
    }
  };
  run(std::integral_constant<int, 4>{}, 40);
  run(std::integral_constant<int, 5>{}, 30);
  run(std::integral_constant<int, 6>{}, 20);
  run(std::integral_constant<int, 7>{}, 20);
  // Bad input as max_speed_along's, and a non-finite face row.
  Eigen::Matrix<double, 3, 7> J = Eigen::Matrix<double, 3, 7>::Ones();
  Eigen::Matrix<double, 2, 7> E = Eigen::Matrix<double, 2, 7>::Zero();
  const Eigen::Matrix<double, 7, 1> hi = Eigen::Matrix<double, 7, 1>::Ones(), lo = -hi;
  double s = 7.0;
  Eigen::Matrix<double, 7, 1> qd = Eigen::Matrix<double, 7, 1>::Constant(7.0);
  E(1, 3) = NAN;
  CHECK(hitflux::max_speed_along_square<7>(J, E, Eigen::Vector3d::UnitX(), lo, hi, s, qd) ==
        hitflux::Status::kNonFiniteInput);
  E(1, 3) = 0.0;
  CHECK(hitflux::max_speed_along_square<7>(J, E, Eigen::Vector3d::Zero(), lo, hi, s, qd) ==
        hitflux::Status::kInvalidArgument);
  CHECK(hitflux::max_speed_along_square<7>(J, E, Eigen::Vector3d::UnitX(), hi, lo, s, qd) ==
        hitflux::Status::kInfeasibleBounds);
  CHECK(s == 7.0);
  CHECK(qd == Eigen::Matrix<double, 7, 1>::Constant(7.0));
}

TEST_CASE("with a flat striker every sampled configuration is at x* with the face along h") {
  const hitflux::Model<Iiwa7> model;
  hitflux::Data<Iiwa7> data(model);
  const Eigen::Vector3d point(0.675, 0.0, 0.25), h = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  hitflux::FeasibilityOptions options;
  options.seeds = 20;
  options.keep_samples = true;
  options.face_axis = 3.0 * axis;  // normalised by the planner
  hitflux::FeasibilityResult<7> square;
  REQUIRE(hitflux::plan_feasibility(model, point, h, 0.4, options, square) ==
          hitflux::Status::kOk);
  options.face_axis.reset();
  hitflux::FeasibilityResult<7> free;
  REQUIRE(hitflux::plan_feasibility(model, point, h, 0.4, options, free) == hitflux::Status::kOk);
  MESSAGE("iiwa7 at (0.675, 0, 0.25), h = x: " << square.reached << " of 20 seeds square, m_h "
          << square.min_effective_mass << ".." << square.max_effective_mass << " kg, phi_max "
          << square.best_flux.flux << " m/s; orientation free: m_h " << free.min_effective_mass
          << ".." << free.max_effective_mass << " kg, phi_max " << free.best_flux.flux << " m/s");
  REQUIRE(square.reached > 0);
  REQUIRE(!square.samples.empty());
  double worst_angle = 0.0, worst_position = 0.0, worst_turn = 0.0;
  for (const auto& sample : square.samples) {
    Eigen::Matrix3d R;
    Eigen::Vector3d x;
    Iiwa7::Jacobian J;
    Iiwa7::tool_pose_and_jacobian(sample.q, R, x, J);
    const Eigen::Vector3d n = R * axis;
    worst_angle = std::max(worst_angle, std::atan2(n.cross(h).norm(), n.dot(h)));
    worst_position = std::max(worst_position, (x - point).norm());
    // At the impact the face does not turn: the angular velocity is along n.
    const Eigen::Vector3d omega = J.bottomRows<3>() * sample.capacity.joint_velocity;
    worst_turn = std::max(worst_turn, (omega - omega.dot(n) * n).norm());
    CHECK((J.topRows<3>() * sample.capacity.joint_velocity - sample.capacity.speed * h).norm() <
          1e-9);
    for (int i = 0; i < 7; ++i) {
      CHECK(sample.q(i) >= model.lower_limits()(i));
      CHECK(sample.q(i) <= model.upper_limits()(i));
    }
  }
  CHECK(worst_angle < options.face_tolerance);
  CHECK(worst_position < options.position_tolerance);
  CHECK(worst_turn < 1e-9);
  // Two constraints more on the same manifold: the free sampling reaches at least as far.
  CHECK(free.max_effective_mass >= square.max_effective_mass * 0.99);
}

TEST_CASE("with the face square along h the elbow ends the run-up: iiwa7 at (0.425, +-0.2, 0.6)") {
  // Experiment 3's flat striker meets the boxes at (0.5, +-0.2, 0.6) with the tool at x = 0.425 m
  // and runs up along h = +x before that. Square along h, the wrist centre follows from the tool
  // position alone, and 0.05 m further back the elbow (joint 4) would have to bend past its
  // limit (in the closed-loop hit it stops there, and the face turns): no seed finds a square
  // configuration there, while at the contact most do.
  const hitflux::Model<Iiwa7> model;
  const Eigen::Vector3d h = Eigen::Vector3d::UnitX();
  hitflux::FeasibilityOptions options;
  options.seeds = 40;
  options.face_axis = Eigen::Vector3d::UnitZ();
  for (const double y : {-0.2, 0.2}) {
    hitflux::FeasibilityResult<7> contact, run_up;
    REQUIRE(hitflux::plan_feasibility(model, Eigen::Vector3d(0.425, y, 0.6), h, 0.4, options,
                                      contact) == hitflux::Status::kOk);
    const hitflux::Status s =
        hitflux::plan_feasibility(model, Eigen::Vector3d(0.375, y, 0.6), h, 0.4, options, run_up);
    MESSAGE("y = " << y << ": " << contact.reached << " of 40 seeds square at the contact, "
                   << run_up.reached << " 0.05 m before it");
    CHECK(contact.reached > 0);
    CHECK(run_up.reached == 0);
    CHECK(s != hitflux::Status::kOk);
  }
}

TEST_CASE("a flat striker's face axis is refused when zero, not finite, or with min-norm speeds") {
  const hitflux::Model<Iiwa7> model;
  hitflux::FeasibilityResult<7> result;
  const auto refusal = [&](const hitflux::FeasibilityOptions& o) {
    try {
      static_cast<void>(hitflux::plan_feasibility(model, Eigen::Vector3d(0.5, 0.2, 0.4),
                                                  Eigen::Vector3d::UnitX(), 0.4, o, result));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  hitflux::FeasibilityOptions o;
  o.face_axis = Eigen::Vector3d::Zero();
  CHECK(refusal(o).find("FeasibilityOptions.face_axis = 0") != std::string::npos);
  o.face_axis = Eigen::Vector3d(0.0, INFINITY, 1.0);
  CHECK(refusal(o).find("FeasibilityOptions.face_axis = inf: not finite") != std::string::npos);
  o.face_axis = Eigen::Vector3d::UnitZ();
  o.speed_capacity = hitflux::SpeedCapacity::kMinimumNormResolution;
  CHECK(refusal(o).find("FeasibilityOptions.speed_capacity") != std::string::npos);
  o.speed_capacity = hitflux::SpeedCapacity::kJointVelocityLp;
  o.face_tolerance = 0.0;
  CHECK(refusal(o).find("FeasibilityOptions.face_tolerance = 0") != std::string::npos);
}

TEST_CASE("max_speed_along closed forms: every column along h, every column normal to h") {
  const Eigen::Vector3d h(0.0, 0.0, 2.0);
  Eigen::Matrix<double, 3, 4> J = Eigen::Matrix<double, 3, 4>::Zero();
  J.row(2) << 1.0, -2.0, 0.5, 0.0;
  Eigen::Vector4d lo(-1.0, -0.5, -2.0, -1.0), hi(2.0, 1.0, 0.0, 1.0);
  double s = 0.0;
  Eigen::Vector4d qd;
  REQUIRE(hitflux::max_speed_along<4>(J, h, lo, hi, s, qd) == hitflux::Status::kOk);
  // Each joint moves the tool along h only: s = sum_i max(c_i lo_i, c_i hi_i).
  CHECK(s == doctest::Approx(1.0 * 2.0 + 2.0 * 0.5 + 0.0 + 0.0));
  J.setZero();
  J.row(0) << 1.0, 2.0, 3.0, 4.0;
  J.row(1) << 1.0, -1.0, 0.0, 2.0;
  REQUIRE(hitflux::max_speed_along<4>(J, h, lo, hi, s, qd) == hitflux::Status::kOk);
  CHECK(s == 0.0);
  CHECK(qd.isZero());
}

TEST_CASE("max_speed_along rejects bad input and leaves its outputs untouched") {
  const Eigen::Matrix<double, 3, 3> J = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d h = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d lo(-1.0, -1.0, -1.0), hi(1.0, 1.0, 1.0);
  double s = 42.0;
  Eigen::Vector3d qd = Eigen::Vector3d::Constant(7.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK(hitflux::max_speed_along<3>(J, Eigen::Vector3d(nan, 0, 0), lo, hi, s, qd) ==
        hitflux::Status::kNonFiniteInput);
  Eigen::Matrix3d Jn = J;
  Jn(1, 2) = nan;
  CHECK(hitflux::max_speed_along<3>(Jn, h, lo, hi, s, qd) == hitflux::Status::kNonFiniteInput);
  CHECK(hitflux::max_speed_along<3>(J, h, Eigen::Vector3d(-1, 2, -1), Eigen::Vector3d(1, 1, 1), s,
                                    qd) == hitflux::Status::kInfeasibleBounds);
  CHECK(hitflux::max_speed_along<3>(J, Eigen::Vector3d::Zero(), lo, hi, s, qd) ==
        hitflux::Status::kInvalidArgument);
  CHECK(hitflux::max_speed_along<3>(J, h, Eigen::Vector3d(0.5, -1, -1), hi, s, qd) ==
        hitflux::Status::kInvalidArgument);
  CHECK(hitflux::max_speed_along<3>(J, h, lo,
                                    Eigen::Vector3d(1, 1, std::numeric_limits<double>::infinity()),
                                    s, qd) == hitflux::Status::kNonFiniteInput);
  CHECK(s == 42.0);
  CHECK(qd == Eigen::Vector3d::Constant(7.0));
}

TEST_CASE("max flux is eq. 7 at the LP speed and decreases with the object mass") {
  const hitflux::Model<Iiwa7> model;
  hitflux::Data<Iiwa7> data(model);
  Iiwa7::JointVector q;
  q << 0.3, 0.6, -0.2, -1.4, 0.1, 0.9, 0.0;
  const Eigen::Vector3d h(1.0, 0.2, 0.0);
  const Iiwa7::JointVector hi = model.velocity_limits();
  for (const auto inertia :
       {hitflux::ImpactInertia::kEffectiveMass, hitflux::ImpactInertia::kDirectionalInertia}) {
    double previous = std::numeric_limits<double>::infinity();
    for (double m = 0.0; m <= 5.0; m += 0.25) {
      hitflux::FluxCapacity<7> cap;
      REQUIRE(hitflux::max_flux(model, data, q, h, m, inertia, Iiwa7::JointVector(-hi), hi, cap) ==
              hitflux::Status::kOk);
      CHECK(cap.flux < previous);
      previous = cap.flux;
      const double lambda = inertia == hitflux::ImpactInertia::kEffectiveMass
                                ? cap.effective_mass
                                : cap.directional_inertia;
      CHECK(cap.flux == doctest::Approx(cap.speed / (1.0 + m / lambda)).epsilon(1e-12));
      CHECK(cap.effective_mass <= cap.directional_inertia * (1.0 + 1e-12));
    }
  }
}

TEST_CASE_TEMPLATE("the dual crossings give the bases' optimum on the arms' Jacobians", Robot,
                   Iiwa7, Iiwa14) {
  // Both solvers of max_speed_along's LP on 2,000 arm Jacobians and directions: the dual's
  // minimum (the value max_speed_gradient's dual stands for) and the joint rates recovered from
  // it against the full basis enumeration.
  constexpr int N = Robot::kDof;
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  int resolved = 0;
  double worst = 0.0;
  constexpr int kCases = 2000;
  for (int c = 0; c < kCases; ++c) {
    typename Robot::JointVector q;
    for (int i = 0; i < N; ++i) q(i) = -2.0 + 4.0 * unit(rng);
    Eigen::Matrix3d R;
    Eigen::Vector3d x;
    typename Robot::Jacobian J;
    Robot::tool_pose_and_jacobian(q, R, x, J);
    const Eigen::Vector3d h = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    typename Robot::JointVector lo, hi;
    for (int i = 0; i < N; ++i) {
      hi(i) = 0.5 + 2.0 * unit(rng);
      lo(i) = -(0.5 + 2.0 * unit(rng));
    }
    hitflux::detail::SpeedLp<N> lp;
    hitflux::detail::speed_lp<N>(J.template topRows<3>(), h, lo, hi, lp);
    double by_bases = -1.0, by_crossings = -1.0;
    typename Robot::JointVector x_bases, x_crossings;
    hitflux::detail::max_speed_by_bases<N>(lp, by_bases, x_bases);
    CAPTURE(c);
    Eigen::Vector2d y;
    int i = -1, j = -1;
    REQUIRE(hitflux::detail::dual_crossing<N>(lp, hitflux::detail::negligible_columns<N>(lp), y,
                                              i, j));
    double dual = 0.0;
    for (int k = 0; k < N; ++k) {
      const double r = lp.c(k) - lp.A.col(k).dot(y);
      dual += r > 0.0 ? hi(k) * r : lo(k) * r;
    }
    CHECK(dual == doctest::Approx(by_bases).epsilon(1e-9));
    if (!hitflux::detail::max_speed_by_dual_crossings<N>(lp, by_crossings, x_crossings)) continue;
    ++resolved;
    // The bases accept a residual within the tolerance, so they may exceed the exact
    // optimum by as much; the crossings' qd satisfies A qd = 0 to rounding.
    worst = std::max(worst, std::fabs(by_crossings - by_bases) / std::max(by_bases, 1e-300));
    CHECK(by_crossings == doctest::Approx(by_bases).epsilon(1e-9));
    CHECK((lp.A * x_crossings).cwiseAbs().maxCoeff() <= lp.residual_tolerance);
    CHECK((x_crossings - lp.lo).minCoeff() >= 0.0);
    CHECK((lp.hi - x_crossings).minCoeff() >= 0.0);
  }
  MESSAGE(std::string(Robot::kName) << ": the dual crossings resolved " << resolved << " of "
                                    << kCases << " LPs (the rest went to the basis enumeration), "
                                    << "values within " << worst << " of the enumeration's");
  CHECK(resolved >= kCases * 99 / 100);
}

TEST_CASE("the flux gradient equals central differences of max_flux where the LP basis holds") {
  // Reference: central differences (1e-5 rad) of max_flux (its LP values, not its dual);
  // where the optimal basis changes inside the stencil the two one-sided differences disagree
  // and the joint is not compared.
  const auto check = [](auto robot_tag, const char* name) {
    using Robot = typename decltype(robot_tag)::type;
    const hitflux::Model<Robot> model;
    hitflux::Data<Robot> data(model);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const typename Robot::JointVector hi = model.velocity_limits(), lo = -hi;
    int compared = 0;
    double worst = 0.0;
    for (int t = 0; t < 200; ++t) {
      typename Robot::JointVector q;
      for (int i = 0; i < Robot::kDof; ++i) {
        const double l = model.lower_limits()(i), u = model.upper_limits()(i);
        q(i) = l + 0.1 + (u - l - 0.2) * unit(rng);
      }
      const Eigen::Vector3d h =
          Eigen::Vector3d(2.0 * unit(rng) - 1.0, 2.0 * unit(rng) - 1.0, unit(rng) - 0.5)
              .normalized();
      const auto inertia = t % 2 == 0 ? hitflux::ImpactInertia::kEffectiveMass
                                      : hitflux::ImpactInertia::kDirectionalInertia;
      const double mass = 0.2 + 2.0 * unit(rng);
      hitflux::FluxCapacity<Robot::kDof> at, plain;
      typename Robot::JointVector gradient;
      if (hitflux::max_flux_gradient(model, data, q, h, mass, inertia, lo, hi, at, gradient) !=
          hitflux::Status::kOk) {
        continue;
      }
      REQUIRE(hitflux::max_flux(model, data, q, h, mass, inertia, lo, hi, plain) ==
              hitflux::Status::kOk);
      CHECK(at.flux == plain.flux);
      CHECK(at.joint_velocity == plain.joint_velocity);
      constexpr double kStep = 1e-5;
      for (int k = 0; k < Robot::kDof; ++k) {
        typename Robot::JointVector up = q, down = q;
        up(k) += kStep;
        down(k) -= kStep;
        hitflux::FluxCapacity<Robot::kDof> fu, fd;
        REQUIRE(hitflux::max_flux(model, data, up, h, mass, inertia, lo, hi, fu) ==
                hitflux::Status::kOk);
        REQUIRE(hitflux::max_flux(model, data, down, h, mass, inertia, lo, hi, fd) ==
                hitflux::Status::kOk);
        const double forward = (fu.flux - at.flux) / kStep, backward = (at.flux - fd.flux) / kStep;
        const double scale = std::fabs(forward) + std::fabs(backward) + 1e-3;
        if (std::fabs(forward - backward) > 1e-4 * scale) continue;
        const double central = (fu.flux - fd.flux) / (2.0 * kStep);
        const double error = std::fabs(gradient(k) - central) / (std::fabs(central) + 1e-3);
        worst = std::fmax(worst, error);
        CAPTURE(t);
        CAPTURE(k);
        CHECK(error < 1e-5);
        ++compared;
      }
    }
    MESSAGE(std::string(name) << ": " << compared
                              << " partial derivatives compared, worst relative error " << worst);
    CHECK(compared > 1000);
  };
  check(std::type_identity<Iiwa7>{}, "iiwa7");
  check(std::type_identity<Iiwa14>{}, "iiwa14_pybullet");
}

TEST_CASE("self-motion sampling: monotone in mass, configurations at x* within limits") {
  const hitflux::Model<Iiwa7> model;
  const Eigen::Vector3d target(0.5, 0.2, 0.4), h = Eigen::Vector3d::UnitX();
  hitflux::FeasibilityOptions options;
  options.seeds = 20;
  double previous = std::numeric_limits<double>::infinity();
  for (const double m : {0.1, 0.4, 1.0, 2.0, 5.0}) {
    hitflux::FeasibilityResult<7> result;
    REQUIRE(hitflux::plan_feasibility(model, target, h, m, options, result) ==
            hitflux::Status::kOk);
    CHECK(result.reached > 0);
    CHECK(result.best_flux.flux < previous);
    previous = result.best_flux.flux;
    Eigen::Matrix3d R;
    Eigen::Vector3d x;
    Iiwa7::tool_pose(result.best_flux_q, R, x);
    CHECK((x - target).norm() < 1e-6);
    CHECK((result.best_flux_q - model.lower_limits()).minCoeff() >= 0.0);
    CHECK((model.upper_limits() - result.best_flux_q).minCoeff() >= 0.0);
    CHECK(result.min_directional_inertia <= result.max_directional_inertia);
  }
  options.seeds = 0;
  hitflux::FeasibilityResult<7> result;
  CHECK_THROWS_WITH((void)hitflux::plan_feasibility(model, target, h, 0.4, options, result),
                    doctest::Contains("FeasibilityOptions.seeds = 0"));
}

TEST_CASE("iiwa14_pybullet at (0.5, 0.5, 0.5), h = x: planner >= 98 % of 10,000 random IK seeds") {
  // The reference is stored (the 10,000-seed recomputation is the opt-in build target
  // hitflux_feasibility_reference); its best configuration is checked against the model here:
  // at x*, within the joint limits, with the stored lambda_h.
  const hitflux::Model<Iiwa14> model;
  hitflux::Data<Iiwa14> data(model);
  const Eigen::Vector3d target = hitflux::test::kReferenceHitPoint;
  const Eigen::Vector3d h = hitflux::test::kReferenceDirection;
  const auto stored = hitflux::test::read_reference<7>(HITFLUX_TEST_DATA_DIR
                                                       "/data/feasibility_reference_iiwa14_pybullet.csv");
  REQUIRE(stored.seeds == hitflux::test::kReferenceSeeds);
  {
    Eigen::Matrix3d R;
    Eigen::Vector3d x;
    Iiwa14::tool_pose(stored.best_q, R, x);
    CHECK((x - target).norm() < 1e-6);
    CHECK((stored.best_q - model.lower_limits()).minCoeff() >= 0.0);
    CHECK((model.upper_limits() - stored.best_q).minCoeff() >= 0.0);
    REQUIRE(hitflux::compute_directional_inertia(model, data, stored.best_q, h) ==
            hitflux::Status::kOk);
    CHECK(data.directional_inertia ==
          doctest::Approx(stored.best_directional_inertia).epsilon(1e-9));
  }
  const int reached = stored.reached;
  const double reference = stored.best_directional_inertia;
  MESSAGE("reference: " << reached << " of 10000 seeds reached x*, best lambda_h " << reference
                        << " kg");
  hitflux::FeasibilityOptions options;
  options.seeds = 50;
  options.impact_inertia = hitflux::ImpactInertia::kDirectionalInertia;
  hitflux::FeasibilityResult<7> result;
  REQUIRE(hitflux::plan_feasibility(model, target, h, 0.4, options, result) ==
          hitflux::Status::kOk);
  MESSAGE("planner (50 seeds): lambda_h " << result.min_directional_inertia << " to "
                                          << result.max_directional_inertia << " kg, max flux "
                                          << result.best_flux.flux << " m/s");
  CHECK(reached > 1000);
  CHECK(result.max_directional_inertia >= 0.98 * reference);
  REQUIRE(hitflux::compute_directional_inertia(model, data, result.max_directional_inertia_q, h) ==
          hitflux::Status::kOk);
  CHECK(data.directional_inertia == doctest::Approx(result.max_directional_inertia));
  Eigen::Matrix3d R;
  Eigen::Vector3d x;
  Iiwa14::tool_pose(result.max_directional_inertia_q, R, x);
  CHECK((x - target).norm() < 1e-6);
}

TEST_CASE("the null-space refinements never lower their objective and keep the tool at x*") {
  using Origin = hitflux::FeasibilitySample<7>::Origin;
  const hitflux::Model<Iiwa14> model;
  const Eigen::Vector3d target(0.5, 0.5, 0.5), h = Eigen::Vector3d::UnitX();
  for (const auto inertia :
       {hitflux::ImpactInertia::kEffectiveMass, hitflux::ImpactInertia::kDirectionalInertia}) {
    const bool effective = inertia == hitflux::ImpactInertia::kEffectiveMass;
    hitflux::FeasibilityOptions options;
    options.seeds = 50;
    options.impact_inertia = inertia;
    options.keep_samples = true;
    hitflux::FeasibilityResult<7> refined;
    REQUIRE(hitflux::plan_feasibility(model, target, h, 0.4, options, refined) ==
            hitflux::Status::kOk);
    options.refine_iterations = 0;
    options.refine_flux_iterations = 0;
    hitflux::FeasibilityResult<7> plain;
    REQUIRE(hitflux::plan_feasibility(model, target, h, 0.4, options, plain) ==
            hitflux::Status::kOk);
    const std::string name = effective ? "m_h" : "lambda_h";
    MESSAGE(name << ", 50 seeds: best "
                 << (effective ? plain.max_effective_mass : plain.max_directional_inertia)
                 << " kg without refinement, "
                 << (effective ? refined.max_effective_mass : refined.max_directional_inertia)
                 << " kg with it; max flux for 0.4 kg " << plain.best_flux.flux << " / "
                 << refined.best_flux.flux << " m/s");
    CHECK(plain.reached == refined.reached);
    CHECK(refined.best_flux.flux >= plain.best_flux.flux);
    const hitflux::FeasibilitySample<7>* from_ik = nullptr;
    int inertia_ascents = 0, flux_ascents = 0;
    for (const auto& sample : refined.samples) {
      Eigen::Matrix3d R;
      Eigen::Vector3d x;
      Iiwa14::tool_pose(sample.q, R, x);
      CHECK((x - target).norm() < 1e-6);
      if (sample.origin == Origin::kIk) {
        from_ik = &sample;
        continue;
      }
      REQUIRE(from_ik != nullptr);
      if (sample.origin == Origin::kInertiaAscent) {
        ++inertia_ascents;
        CHECK(sample.capacity.impact_inertia >= from_ik->capacity.impact_inertia);
      } else {
        ++flux_ascents;
        CHECK(sample.capacity.flux >= from_ik->capacity.flux);
      }
    }
    CHECK(inertia_ascents == refined.reached);
    CHECK(flux_ascents == refined.reached);
  }
}

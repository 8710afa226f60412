// Stein divergence (eq. 23), its joint-space gradient (eq. 36), SPD validation
// and the nearest-SPD projection, against closed forms and finite differences.
#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "hitflux/inertia_metrics.hpp"
#include "support/robots.hpp"

namespace {

using namespace hitflux::test;

Eigen::Matrix3d random_spd(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix3d X;
  for (int i = 0; i < 9; ++i) X(i) = u(rng);
  return scale * (X * X.transpose() + 0.1 * Eigen::Matrix3d::Identity());
}

// The two desired inertias printed in the paper.
Eigen::Matrix3d paper_section_viii_c() {
  Eigen::Matrix3d A;
  A << 3.2, 3.07, -0.32, 3.07, 3.0, -0.31, -0.32, -0.31, 0.03;
  return A;
}
Eigen::Matrix3d paper_section_ix_c() {
  Eigen::Matrix3d A;
  A << 4.0, 1.0, 3.0, 3.0, 3.0, 2.0, 3.0, 2.0, 3.0;
  return A;
}

}  // namespace

TEST_CASE("Stein divergence of diagonal matrices matches the closed form") {
  Eigen::Matrix3d A = Eigen::Vector3d(2.0, 5.0, 0.5).asDiagonal();
  Eigen::Matrix3d B = Eigen::Vector3d(1.0, 7.0, 3.0).asDiagonal();
  double expected = 0.0;
  for (int i = 0; i < 3; ++i) {
    expected += std::log((A(i, i) + B(i, i)) / 2.0) - 0.5 * std::log(A(i, i) * B(i, i));
  }
  CHECK(hitflux::stein_divergence(hitflux::SpdInertia(A), B) ==
        doctest::Approx(expected).epsilon(1e-14));
}

TEST_CASE(
    "Stein divergence is a divergence: zero at equality, positive, symmetric, "
    "congruence-invariant") {
  std::mt19937_64 rng(5);
  for (int t = 0; t < 1000; ++t) {
    const Eigen::Matrix3d A = random_spd(rng, 3.0);
    const Eigen::Matrix3d B = random_spd(rng, 3.0);
    const hitflux::SpdInertia a(A), b(B);
    CHECK(std::abs(hitflux::stein_divergence(a, A)) < 1e-12);
    const double s = hitflux::stein_divergence(a, B);
    CHECK(s > 0.0);
    CHECK(s == doctest::Approx(hitflux::stein_divergence(b, A)).epsilon(1e-10));
    Eigen::Matrix3d X = random_spd(rng, 1.0) + Eigen::Matrix3d::Identity();
    X(0, 1) += 0.7;  // not symmetric: a general invertible congruence
    const hitflux::SpdInertia xa(X * A * X.transpose());
    CHECK(hitflux::stein_divergence(xa, X * B * X.transpose()) == doctest::Approx(s).epsilon(1e-8));
  }
}

TEST_CASE("the paper's two printed desired inertias are rejected with the reason") {
  const auto viii = hitflux::spd_violation(paper_section_viii_c());
  REQUIRE(viii.has_value());
  CHECK(viii->find("not positive definite") != std::string::npos);
  const auto ix = hitflux::spd_violation(paper_section_ix_c());
  REQUIRE(ix.has_value());
  CHECK(ix->find("not symmetric") != std::string::npos);
  CHECK_THROWS_WITH_AS(hitflux::SpdInertia{paper_section_viii_c()},
                       doctest::Contains("desired inertia rejected: not positive definite"),
                       std::invalid_argument);
  CHECK_THROWS_AS(hitflux::SpdInertia{paper_section_ix_c()}, std::invalid_argument);
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity();
  nan(2, 1) = NAN;
  CHECK(hitflux::spd_violation(nan)->find("(2, 1) is not finite") != std::string::npos);
  CHECK(!hitflux::spd_violation(Eigen::Matrix3d::Identity()).has_value());
}

TEST_CASE("nearest_spd is SPD, leaves SPD matrices alone and is the Frobenius-nearest") {
  std::mt19937_64 rng(6);
  for (const Eigen::Matrix3d& A : {paper_section_viii_c(), paper_section_ix_c()}) {
    const Eigen::Matrix3d P = hitflux::nearest_spd(A, 1e-3);
    REQUIRE(!hitflux::spd_violation(P).has_value());
    CHECK(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(P).eigenvalues().minCoeff() >=
          1e-3 - 1e-12);
    const double d = (P - A).norm();
    for (int t = 0; t < 2000; ++t) {
      Eigen::Matrix3d S = random_spd(rng, 1.0);
      S = 0.5 * (S + S.transpose()) + 1e-3 * Eigen::Matrix3d::Identity();
      CHECK(d <= (S - A).norm() + 1e-12);
      const Eigen::Matrix3d nearby = P + 0.01 * (S - P);  // still SPD, eigenvalues >= 1e-3
      CHECK(d <= (nearby - A).norm() + 1e-12);
    }
  }
  const Eigen::Matrix3d spd = random_spd(rng, 2.0);
  CHECK((hitflux::nearest_spd(spd, 1e-6) - spd).norm() < 1e-12 * spd.norm());
  CHECK_THROWS_AS(hitflux::nearest_spd(spd, 0.0), std::invalid_argument);
}

TEST_CASE_TEMPLATE("Stein-divergence gradient matches finite differences", Robot,
                   HITFLUX_ALL_ROBOTS) {
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  std::mt19937_64 rng(7);
  double worst = 0.0;
  int tested = 0;
  for (const auto& q : configurations<Robot>(31, 100)) {
    const hitflux::SpdInertia target(random_spd(rng, 3.0));
    double g = 0.0;
    typename Robot::JointVector gradient;
    if (hitflux::failed(
            hitflux::compute_stein_divergence_gradient(model, data, q, target, g, gradient)))
      continue;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(data.translational_inertia);
    if (eig.eigenvalues().maxCoeff() > 1e4 * eig.eigenvalues().minCoeff()) continue;
    ++tested;
    auto divergence = [&](const typename Robot::JointVector& qq) {
      hitflux::Data<Robot> d(model);
      REQUIRE(hitflux::compute_translational_task_inertia(model, d, qq) == hitflux::Status::kOk);
      return hitflux::stein_divergence(target, d.translational_inertia);
    };
    CHECK(g == doctest::Approx(divergence(q)).epsilon(1e-12));
    for (int k = 0; k < Robot::kDof; ++k) {
      const double fd = fourth_order_difference<Robot>(q, k, divergence);
      worst = std::max(worst, std::abs(fd - gradient(k)) / std::max(1.0, std::abs(fd)));
    }
  }
  MESSAGE(Robot::kName << ": Stein gradient vs finite differences, " << tested
                       << " configurations, worst " << worst);
  CHECK(tested >= 50);
  CHECK(worst < 1e-7);
}

TEST_CASE("Table II: the paper's Stein divergence at its IK configuration, with and without |.|") {
  // iiwa14_pybullet at the paper's Table II IK configuration, against the
  // Section VIII-C desired inertia (which is not SPD: det < 0).
  using Robot = Iiwa14Pybullet;
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  Robot::JointVector q;
  q << -0.96, 2.06, -0.17, -2.06, -1.63, 1.06, 2.97;
  for (int i = 0; i < 7; ++i) {
    REQUIRE(q(i) >= model.lower_limits()(i));
    REQUIRE(q(i) <= model.upper_limits()(i));
  }
  REQUIRE(hitflux::compute_translational_task_inertia(model, data, q) == hitflux::Status::kOk);
  const Eigen::Matrix3d& L = data.translational_inertia;
  const Eigen::Matrix3d A = paper_section_viii_c();
  // Eq. 23 term by term from determinants (independent of stein_divergence).
  const double det_mean = (0.5 * (A + L)).determinant();
  const double det_product = A.determinant() * L.determinant();
  CHECK(A.determinant() < 0.0);
  const double with_abs =
      std::fabs(std::log(std::fabs(det_mean)) - 0.5 * std::log(std::fabs(det_product)));
  const double without_abs = std::log(det_mean) - 0.5 * std::log(det_product);
  // The desired inertia projected onto the SPD cone (opt-in nearest_spd), and
  // an independent route to eq. 23: with mu_i the generalised eigenvalues of
  // (A_spd, L), g = sum_i log((1 + mu_i) / 2) - 1/2 log mu_i.
  const Eigen::Matrix3d A_spd = hitflux::nearest_spd(A, 1e-3);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix3d> gen(A_spd, L);
  double from_eigenvalues = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double mu = gen.eigenvalues()(i);
    from_eigenvalues += std::log(0.5 * (1.0 + mu)) - 0.5 * std::log(mu);
  }
  const double projected = hitflux::stein_divergence(hitflux::SpdInertia(A_spd), L);
  MESSAGE("Table II IK configuration on iiwa14_pybullet: lambda_t diag "
          << L(0, 0) << ", " << L(1, 1) << ", " << L(2, 2) << "; det(Lambda*) = " << A.determinant()
          << "; eq. 23 with |.| (|log|det((A+L)/2)| - 1/2 log|det(A L)||) = " << with_abs
          << ", without |.| = " << without_abs << " (log of a negative determinant), "
          << "with nearest_spd(Lambda*, 1e-3) = " << projected << "; paper: 4.04");
  CHECK(std::isnan(without_abs));
  CHECK(std::isfinite(with_abs));
  CHECK(projected == doctest::Approx(from_eigenvalues).epsilon(1e-10));
  CHECK(projected > 0.0);
}

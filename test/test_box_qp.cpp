// The box QP solver against brute-force enumeration of all 3^n active sets on
// random strictly convex QPs (n = 1..7), including ill-conditioned Hessians,
// equal, tight and infinite bounds, degenerate (zero-multiplier) solutions and
// infeasible bounds.
#include <doctest/doctest.h>

#include <Eigen/Cholesky>
#include <limits>
#include <random>

#include "hitflux/box_qp.hpp"

namespace {

template <int N>
using Vec = Eigen::Matrix<double, N, 1>;

/// KKT residual of x for the box QP: stationarity on free variables, sign of
/// the multipliers on active bounds, and primal feasibility, scaled by the data.
template <int N>
double kkt_residual(const Eigen::Matrix<double, N, N>& H, const Vec<N>& g, const Vec<N>& l,
                    const Vec<N>& u, const Vec<N>& x) {
  const Vec<N> grad = H * x + g;
  const double scale =
      1.0 + H.cwiseAbs().maxCoeff() * (1.0 + x.cwiseAbs().maxCoeff()) + g.cwiseAbs().maxCoeff();
  double r = 0.0;
  for (int i = 0; i < N; ++i) {
    r = std::max({r, l(i) - x(i), x(i) - u(i)});
    const double tol = 1e-12 * (1.0 + std::fabs(x(i)));
    const bool at_lower = x(i) <= l(i) + tol;
    const bool at_upper = x(i) >= u(i) - tol;
    if (at_lower && at_upper) continue;  // fixed: any multiplier
    if (at_lower) {
      r = std::max(r, -grad(i) / scale);
    } else if (at_upper) {
      r = std::max(r, grad(i) / scale);
    } else {
      r = std::max(r, std::fabs(grad(i)) / scale);
    }
  }
  return r;
}

/// The unique KKT point, by trying every assignment of each variable to its
/// lower bound, its upper bound or free.
template <int N>
bool brute_force(const Eigen::Matrix<double, N, N>& H, const Vec<N>& g, const Vec<N>& l,
                 const Vec<N>& u, Vec<N>& best) {
  int total = 1;
  for (int i = 0; i < N; ++i) total *= 3;
  double best_residual = INFINITY;
  for (int code = 0; code < total; ++code) {
    int c = code;
    std::array<int, N> choice{};
    bool valid = true;
    for (int i = 0; i < N; ++i) {
      choice[static_cast<std::size_t>(i)] = c % 3;
      c /= 3;
      if (choice[static_cast<std::size_t>(i)] == 0 && !std::isfinite(l(i))) valid = false;
      if (choice[static_cast<std::size_t>(i)] == 1 && !std::isfinite(u(i))) valid = false;
    }
    if (!valid) continue;
    Vec<N> x = Vec<N>::Zero();
    std::vector<int> free;
    for (int i = 0; i < N; ++i) {
      const int ch = choice[static_cast<std::size_t>(i)];
      if (ch == 0) x(i) = l(i);
      if (ch == 1) x(i) = u(i);
      if (ch == 2) free.push_back(i);
    }
    const int m = static_cast<int>(free.size());
    if (m > 0) {
      Eigen::MatrixXd Hff(m, m);
      Eigen::VectorXd rhs(m);
      for (int a = 0; a < m; ++a) {
        rhs(a) = -g(free[a]);
        for (int j = 0; j < N; ++j) {
          if (choice[static_cast<std::size_t>(j)] != 2) rhs(a) -= H(free[a], j) * x(j);
        }
        for (int b = 0; b < m; ++b) Hff(a, b) = H(free[a], free[b]);
      }
      const Eigen::VectorXd xf = Hff.ldlt().solve(rhs);
      for (int a = 0; a < m; ++a) x(free[a]) = xf(a);
    }
    const double r = kkt_residual<N>(H, g, l, u, x);
    if (r < best_residual) {
      best_residual = r;
      best = x;
    }
  }
  return best_residual < 1e-9;
}

template <int N>
void random_problem(std::mt19937_64& rng, Eigen::Matrix<double, N, N>& H, Vec<N>& g, Vec<N>& l,
                    Vec<N>& u) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Eigen::Matrix<double, N, N> A;
  for (int i = 0; i < N * N; ++i) A(i) = U(rng);
  const double shift[] = {1.0, 1e-2, 1e-4, 1e-6};
  H = A * A.transpose() + shift[rng() % 4] * Eigen::Matrix<double, N, N>::Identity();
  for (int i = 0; i < N; ++i) g(i) = 3.0 * U(rng);
  for (int i = 0; i < N; ++i) {
    const double a = U(rng);
    const double b = U(rng);
    switch (rng() % 7) {
      case 0:  // equal bounds
        l(i) = u(i) = a;
        break;
      case 1:  // tight
        l(i) = a;
        u(i) = a + 1e-9;
        break;
      case 2:
        l(i) = -INFINITY;
        u(i) = a;
        break;
      case 3:
        l(i) = a;
        u(i) = INFINITY;
        break;
      case 4:
        l(i) = -INFINITY;
        u(i) = INFINITY;
        break;
      default:
        l(i) = std::min(a, b);
        u(i) = std::max(a, b);
        break;
    }
  }
  if (rng() % 5 == 0) {
    // Degenerate: the solution sits on a bound with a zero multiplier. Put the
    // unconstrained minimiser exactly on a finite bound of some variable.
    Vec<N> x_star;
    for (int i = 0; i < N; ++i) {
      x_star(i) = std::isfinite(l(i)) ? l(i) : (std::isfinite(u(i)) ? u(i) : 0.3 * U(rng));
    }
    g = -H * x_star;
  }
}

template <int N>
void check_size(std::mt19937_64& rng, int problems, int& solved, int& max_iterations,
                double& worst_kkt, double& worst_difference) {
  for (int t = 0; t < problems; ++t) {
    Eigen::Matrix<double, N, N> H;
    Vec<N> g, l, u;
    random_problem<N>(rng, H, g, l, u);
    hitflux::BoxQpResult<N> r;
    const hitflux::Status s = hitflux::solve_box_qp<N>(H, g, l, u, Vec<N>::Zero(), r);
    REQUIRE(s == hitflux::Status::kOk);
    Vec<N> reference = Vec<N>::Zero();
    REQUIRE(brute_force<N>(H, g, l, u, reference));
    worst_kkt = std::max(worst_kkt, kkt_residual<N>(H, g, l, u, r.x));
    worst_difference = std::max(worst_difference, (r.x - reference).cwiseAbs().maxCoeff() /
                                                      (1.0 + reference.cwiseAbs().maxCoeff()));
    max_iterations = std::max(max_iterations, r.iterations);
    CHECK(r.iterations <= hitflux::box_qp_default_budget<N>());
    ++solved;
  }
}

template <int N>
double objective(const Eigen::Matrix<double, N, N>& H, const Vec<N>& g, const Vec<N>& x) {
  return 0.5 * x.dot(H * x) + g.dot(x);
}

/// For every budget below the iterations a problem needs: the degraded status, a feasible
/// iterate whose reported bound states match it, an objective that never rises with the
/// budget and never falls below the brute-force minimum; at the needed budget, the minimiser.
template <int N>
void check_budgets(std::mt19937_64& rng, int problems, int& truncated) {
  for (int t = 0; t < problems; ++t) {
    Eigen::Matrix<double, N, N> H;
    Vec<N> g, l, u;
    random_problem<N>(rng, H, g, l, u);
    // A cold start far from the minimiser, so that the solver needs several iterations.
    Vec<N> start;
    for (int i = 0; i < N; ++i) start(i) = (t + i) % 2 == 0 ? 5.0 : -5.0;
    hitflux::BoxQpResult<N> full;
    REQUIRE(hitflux::solve_box_qp<N>(H, g, l, u, start, full) == hitflux::Status::kOk);
    Vec<N> reference = Vec<N>::Zero();
    REQUIRE(brute_force<N>(H, g, l, u, reference));
    const double f_min = objective<N>(H, g, reference);
    const double f_tol = 1e-9 * (1.0 + std::fabs(f_min));
    double previous = INFINITY;
    for (int budget = 1; budget < full.iterations; ++budget) {
      CAPTURE(budget);
      hitflux::BoxQpResult<N> r;
      REQUIRE(hitflux::solve_box_qp<N>(H, g, l, u, start, r, budget) ==
              hitflux::Status::kQpBudgetExhausted);
      CHECK(r.iterations == budget);
      for (int i = 0; i < N; ++i) {
        REQUIRE(r.x(i) >= l(i));
        REQUIRE(r.x(i) <= u(i));
        const hitflux::BoundState b = r.state[static_cast<std::size_t>(i)];
        if (b == hitflux::BoundState::kLower) CHECK(r.x(i) == l(i));
        if (b == hitflux::BoundState::kUpper) CHECK(r.x(i) == u(i));
        if (b == hitflux::BoundState::kFixed) CHECK(l(i) == u(i));
      }
      const double f = objective<N>(H, g, r.x);
      CHECK(f >= f_min - f_tol);
      CHECK(f <= previous + f_tol);
      previous = f;
      ++truncated;
    }
    hitflux::BoxQpResult<N> exact;
    REQUIRE(hitflux::solve_box_qp<N>(H, g, l, u, start, exact, full.iterations) ==
            hitflux::Status::kOk);
    CHECK(exact.x == full.x);
    CHECK(kkt_residual<N>(H, g, l, u, exact.x) < 1e-9);
  }
}

}  // namespace

TEST_CASE("box QP equals brute-force KKT enumeration on 10,500 random problems") {
  std::mt19937_64 rng(2026);
  int solved = 0, max_iterations = 0;
  double worst_kkt = 0.0, worst_difference = 0.0;
  int most[8] = {};
  check_size<1>(rng, 1500, solved, most[1], worst_kkt, worst_difference);
  check_size<2>(rng, 1500, solved, most[2], worst_kkt, worst_difference);
  check_size<3>(rng, 1500, solved, most[3], worst_kkt, worst_difference);
  check_size<4>(rng, 1500, solved, most[4], worst_kkt, worst_difference);
  check_size<5>(rng, 1500, solved, most[5], worst_kkt, worst_difference);
  check_size<6>(rng, 1500, solved, most[6], worst_kkt, worst_difference);
  check_size<7>(rng, 1500, solved, most[7], worst_kkt, worst_difference);
  for (int n = 1; n <= 7; ++n) max_iterations = std::max(max_iterations, most[n]);
  MESSAGE("box QP: " << solved << " problems, worst KKT residual " << worst_kkt
                     << ", worst difference to enumeration " << worst_difference
                     << ", most iterations for N = 1..7: " << most[1] << " " << most[2] << " "
                     << most[3] << " " << most[4] << " " << most[5] << " " << most[6] << " "
                     << most[7]);
  CHECK(solved == 10500);
  CHECK(worst_kkt < 1e-9);
  // Ill-conditioned Hessians (shift 1e-6) make the minimiser itself sensitive;
  // the KKT residual above is the exactness criterion, the distance a sanity check.
  CHECK(worst_difference < 1e-6);
}

TEST_CASE("infeasible or non-finite box QPs are reported and change nothing") {
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  Vec<3> g(1.0, -2.0, 0.5), l(-1.0, 0.5, -1.0), u(1.0, 0.4, 1.0);
  hitflux::BoxQpResult<3> r;
  r.x = Vec<3>(7.0, 7.0, 7.0);
  CHECK(hitflux::solve_box_qp<3>(H, g, l, u, Vec<3>::Zero(), r) ==
        hitflux::Status::kInfeasibleBounds);
  CHECK(r.x == Vec<3>(7.0, 7.0, 7.0));
  u(1) = 1.0;
  g(2) = NAN;
  CHECK(hitflux::solve_box_qp<3>(H, g, l, u, Vec<3>::Zero(), r) ==
        hitflux::Status::kNonFiniteInput);
  g(2) = 0.5;
  H(0, 0) = -1.0;
  CHECK(hitflux::solve_box_qp<3>(H, g, l, u, Vec<3>::Zero(), r) ==
        hitflux::Status::kNotPositiveDefinite);
  CHECK(r.x == Vec<3>(7.0, 7.0, 7.0));
}

TEST_CASE("box QP hand case: a diagonal Hessian clips the unconstrained minimiser") {
  const Eigen::Matrix3d H = Eigen::Vector3d(2.0, 1.0, 4.0).asDiagonal();
  const Vec<3> g(-4.0, 1.0, -2.0);  // unconstrained minimiser (2, -1, 0.5)
  const Vec<3> l(-1.0, -0.5, -1.0), u(1.0, 0.5, 1.0);
  hitflux::BoxQpResult<3> r;
  REQUIRE(hitflux::solve_box_qp<3>(H, g, l, u, Vec<3>::Zero(), r) == hitflux::Status::kOk);
  CHECK((r.x - Vec<3>(1.0, -0.5, 0.5)).norm() < 1e-15);
  CHECK(r.state[0] == hitflux::BoundState::kUpper);
  CHECK(r.state[1] == hitflux::BoundState::kLower);
  CHECK(r.state[2] == hitflux::BoundState::kFree);
}

TEST_CASE("box QP with magnitudes near DBL_MAX: inside the box or a reported overflow") {
  // Three problems found by fuzz_box_qp (test/fuzz/regressions/fuzz_box_qp), each
  // written out; diagonal Hessians, so the minimiser is the clipped -g_i / H_ii.
  constexpr double kMax = std::numeric_limits<double>::max();
  {
    // A variable fixed at -DBL_MAX once made every finite step look negligible.
    const Vec<2> H_diag(1.8786769692216249e-4, 0.07050250056763073);
    const Vec<2> g(4.3988345922899512, -7.3065367846997775);
    const Vec<2> l(-3.7348220936802266, -kMax), u(0.75876489881397369, -kMax);
    hitflux::BoxQpResult<2> r;
    REQUIRE(hitflux::solve_box_qp<2>(H_diag.asDiagonal(), g, l, u, Vec<2>(3.6, 2.5), r) ==
            hitflux::Status::kOk);
    CHECK(r.x(0) == l(0));  // -g0 / H00 = -23414 is below the bound
    CHECK(r.x(1) == -kMax);
  }
  {
    // From an upper bound at 2.6e151 the ratio test rounded the blocking bound away.
    Eigen::Matrix<double, 1, 1> H, g, l, u, start;
    H << 6.3970178643018807;
    g << 2.2400272974074649e151;
    l << -1.2745098039215685;
    u << 2.5673651839074117e151;
    start << 1.486021930512272e281;
    hitflux::BoxQpResult<1> r;
    REQUIRE(hitflux::solve_box_qp<1>(H, g, l, u, start, r) == hitflux::Status::kOk);
    CHECK(r.x(0) == l(0));
    CHECK(r.iterations <= hitflux::box_qp_iteration_cap<1>());
  }
  {
    // The subspace minimiser -g / H = -1e310 overflows: reported, the result untouched.
    const Eigen::Matrix<double, 2, 2> H = 1e-300 * Eigen::Matrix<double, 2, 2>::Identity();
    hitflux::BoxQpResult<2> r;
    r.x << 7.0, 7.0;
    const hitflux::Status s = hitflux::solve_box_qp<2>(H, Vec<2>(1e10, 1e10), Vec<2>(-1.0, -1.0),
                                                       Vec<2>(1.0, 1.0), Vec<2>(0.5, 0.5), r);
    CHECK(s == hitflux::Status::kNumericalOverflow);
    CHECK(r.x == Vec<2>(7.0, 7.0));
  }
}

TEST_CASE("an exhausted iteration budget gives the degraded status and a feasible iterate") {
  std::mt19937_64 rng(4242);
  int truncated = 0;
  check_budgets<2>(rng, 200, truncated);
  check_budgets<4>(rng, 200, truncated);
  check_budgets<7>(rng, 200, truncated);
  MESSAGE("solves stopped by their budget: " << truncated);
  CHECK(truncated > 100);
  CHECK(hitflux::tier(hitflux::Status::kQpBudgetExhausted) == hitflux::StatusTier::kDegraded);
  // A budget below one iteration is refused and changes nothing.
  hitflux::BoxQpResult<2> r;
  r.x << 7.0, 7.0;
  CHECK(hitflux::solve_box_qp<2>(Eigen::Matrix2d::Identity(), Vec<2>(1.0, 1.0),
                                 Vec<2>(-1.0, -1.0), Vec<2>(1.0, 1.0), Vec<2>::Zero(), r,
                                 0) == hitflux::Status::kInvalidArgument);
  CHECK(r.x == Vec<2>(7.0, 7.0));
}

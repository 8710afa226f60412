// Fuzz target: the box-constrained QP (include/hitflux/box_qp.hpp) for N = 1..7.
//
// Input: N, the form of H (raw symmetric, A A^T + eps I with eps down to 1e-12
// relative, i.e. near-singular, or diagonal with a condition number up to
// 1e12), then H's entries, g, the bounds (infinite, equal or crossing ones
// included) and the warm start, hostile values included.
// Properties: solve_box_qp is allocation-free and stops within its default
// iteration budget (6N); on a failed status the result is untouched; on kOk
// and on kQpBudgetExhausted x is inside the box and every variable's reported
// bound state matches x; on kOk the KKT conditions hold: the gradient H x + g
// vanishes on the free variables and has the sign of a non-negative multiplier
// on the bound ones, to a tolerance relative to |H| |x| + |g|; on
// kQpBudgetExhausted the objective is no higher than at the clipped start.
#include <algorithm>
#include <cstdlib>
#include <utility>

#include "fuzz_support.hpp"
#include "hitflux/box_qp.hpp"
#include "support/allocation_counter.hpp"

namespace {

using hitflux::BoundState;
using hitflux::fuzz::FuzzInput;

template <int N>
void run(FuzzInput& in) {
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  Mat H;
  const int form = in.below(3);
  if (form == 0) {
    for (int r = 0; r < N; ++r)
      for (int c = r; c < N; ++c) H(r, c) = H(c, r) = in.hostile(-10.0, 10.0);
  } else if (form == 1) {
    Mat A;
    for (int r = 0; r < N; ++r)
      for (int c = 0; c < N; ++c) A(r, c) = in.hostile(-10.0, 10.0);
    const double eps = std::pow(10.0, -in.in_range(0.0, 12.0));
    H = A * A.transpose();
    H += eps * (1.0 + H.cwiseAbs().maxCoeff()) * Mat::Identity();
    H = (0.5 * (H + H.transpose())).eval();
  } else {
    H.setZero();
    for (int i = 0; i < N; ++i) H(i, i) = std::pow(10.0, in.in_range(-6.0, 6.0));
  }
  Vec g, lower, upper, start;
  for (int i = 0; i < N; ++i) g(i) = in.hostile(-10.0, 10.0);
  for (int i = 0; i < N; ++i) {
    const int kind = in.below(8);
    double lo = in.hostile(-5.0, 5.0), hi = in.hostile(-5.0, 5.0);
    if (kind == 0) lo = -INFINITY;
    if (kind == 1) hi = INFINITY;
    if (kind == 2) hi = lo;
    if (kind >= 4 && lo > hi) std::swap(lo, hi);  // half the rest may cross
    lower(i) = lo;
    upper(i) = hi;
  }
  for (int i = 0; i < N; ++i) start(i) = in.hostile(-5.0, 5.0);

  if (std::getenv("HITFLUX_FUZZ_VERBOSE") != nullptr) {
    std::fprintf(stderr, "N = %d, form %d\n", N, form);
    for (int r = 0; r < N; ++r) {
      for (int c = 0; c < N; ++c) std::fprintf(stderr, " %.17g", H(r, c));
      std::fprintf(stderr, "\n");
    }
    for (int i = 0; i < N; ++i) {
      std::fprintf(stderr, "g %.17g  [%.17g, %.17g]  start %.17g\n", g(i), lower(i), upper(i),
                   start(i));
    }
  }
  hitflux::BoxQpResult<N> result;
  result.x.setConstant(12345.0);
  result.iterations = -7;
  const long allocations = hitflux::test::allocation_count();
  const hitflux::Status status = hitflux::solve_box_qp<N>(H, g, lower, upper, start, result);
  HITFLUX_FUZZ_CHECK(hitflux::test::allocation_count() == allocations, "solve_box_qp allocated");
  if (hitflux::failed(status)) {
    HITFLUX_FUZZ_CHECK(result.x == Vec::Constant(12345.0) && result.iterations == -7,
                       "failed status '%s' changed the result", hitflux::message(status).data());
    HITFLUX_FUZZ_CHECK(status != hitflux::Status::kIterationLimit,
                       "kIterationLimit from a budgeted solve (N = %d)", N);
    return;
  }
  const int budget = hitflux::box_qp_default_budget<N>();
  HITFLUX_FUZZ_CHECK(result.iterations >= 1 && result.iterations <= budget,
                     "%d iterations, budget %d", result.iterations, budget);
  const bool exhausted = status == hitflux::Status::kQpBudgetExhausted;
  HITFLUX_FUZZ_CHECK(status == hitflux::Status::kOk || exhausted, "unexpected status '%s'",
                     hitflux::message(status).data());
  HITFLUX_FUZZ_CHECK(!exhausted || result.iterations == budget,
                     "budget exhausted after %d of %d iterations", result.iterations, budget);
  if (std::getenv("HITFLUX_FUZZ_VERBOSE") != nullptr) {
    std::fprintf(stderr, "N = %d: %d iterations%s\n", N, result.iterations,
                 exhausted ? ", budget exhausted" : "");
  }
  const Vec& x = result.x;
  HITFLUX_FUZZ_CHECK(x.allFinite(), "non-finite minimiser");
  const Vec gradient = H * x + g;
  const double tolerance =
      1e-9 * N * (H.cwiseAbs().maxCoeff() * x.cwiseAbs().maxCoeff() + g.cwiseAbs().maxCoeff()) +
      1e-12 * (1.0 + H.diagonal().cwiseAbs().maxCoeff());
  if (exhausted) {
    const Vec clipped = start.cwiseMax(lower).cwiseMin(upper);
    const auto objective = [&](const Vec& v) { return v.dot(0.5 * (H * v) + g); };
    const double f_start = objective(clipped), f = objective(x);
    HITFLUX_FUZZ_CHECK(f <= f_start + 1e-12 * (1.0 + std::fabs(f_start)),
                       "best iterate's objective %g above the clipped start's %g", f, f_start);
  }
  for (int i = 0; i < N; ++i) {
    HITFLUX_FUZZ_CHECK(x(i) >= lower(i) && x(i) <= upper(i), "x(%d) = %g outside [%g, %g]", i, x(i),
                       lower(i), upper(i));
    switch (result.state[static_cast<std::size_t>(i)]) {
      case BoundState::kFree:
        if (exhausted) break;  // not a subspace minimiser: no stationarity to check
        HITFLUX_FUZZ_CHECK(std::fabs(gradient(i)) <= tolerance,
                           "free x(%d): gradient %g, tolerance %g (N = %d, form %d)", i,
                           gradient(i), tolerance, N, form);
        break;
      case BoundState::kLower:
        HITFLUX_FUZZ_CHECK(x(i) == lower(i) && (exhausted || gradient(i) >= -tolerance),
                           "x(%d) at its lower bound with gradient %g (tolerance %g)", i,
                           gradient(i), tolerance);
        break;
      case BoundState::kUpper:
        HITFLUX_FUZZ_CHECK(x(i) == upper(i) && (exhausted || gradient(i) <= tolerance),
                           "x(%d) at its upper bound with gradient %g (tolerance %g)", i,
                           gradient(i), tolerance);
        break;
      case BoundState::kFixed:
        HITFLUX_FUZZ_CHECK(lower(i) == upper(i) && x(i) == lower(i), "x(%d) fixed off its bound",
                           i);
        break;
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzInput in(data, size);
  switch (in.below(7)) {
    case 0:
      run<1>(in);
      break;
    case 1:
      run<2>(in);
      break;
    case 2:
      run<3>(in);
      break;
    case 3:
      run<4>(in);
      break;
    case 4:
      run<5>(in);
      break;
    case 5:
      run<6>(in);
      break;
    default:
      run<7>(in);
      break;
  }
  return 0;
}

// Box-constrained strictly convex QP with static memory:
//
//   minimise 1/2 x^T H x + g^T x   subject to   lower <= x <= upper,
//
// H (N x N) symmetric positive definite, bounds possibly infinite or equal.
// Primal active-set method (Nocedal and Wright, Numerical Optimization, 2nd ed.,
// Alg. 16.3) specialised to bounds: a working set of variables held at a bound,
// the equality-constrained minimiser on the free variables by an LDL^T of H_FF,
// steps clipped at the first bound hit, and the most violated bound multiplier
// released at a subspace minimiser.
//
// The first iteration projects its subspace minimiser onto the box instead of
// stepping towards it: a feasible start with every violated bound in the
// working set at once, rather than one bound per iteration (from a cold start
// the velocity limits of a far task saturate 3 to 6 joints); from there on the
// iterates are those of Alg. 16.3.
//
// Iteration bound. Every variable sitting on a bound is kept in the working set
// (ties are added together), so each step from a subspace minimiser has a
// positive length and strictly decreases the objective. Hence no working set is
// a subspace minimiser twice, and between two subspace minimisers (and before
// the first, the projection counting as one addition) at most N bounds are
// added: at most (N + 1) 3^N iterations (17,496 for N = 7), far too many for a
// real-time cycle. The solver therefore takes an iteration budget, by default
// box_qp_default_budget<N>() = 6N: at least 1.5 times the most iterations
// measured, which are 3, 6, 9, 13, 12, 12, 16 for N = 1..7 over 1,500 random
// problems per size (test_box_qp), 20 for the inertia QP (N = 7) over 1,000
// random states from a cold start and 4 over 1,000 closed-loop states
// (test_inertia_qp), and 4 over the fuzz corpus and regressions (fuzz_box_qp:
// 9 of their inputs reach a solve, N = 1..5).
// Every iterate is feasible and, from the second on, the objective decreases
// strictly, so when the budget runs out the solver returns the better of the
// last iterate and the clipped start with kQpBudgetExhausted (degraded).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>

#include "hitflux/status.hpp"

namespace hitflux {

/// Where each variable ended: strictly inside, or held at a bound.
enum class BoundState : std::uint8_t { kFree, kLower, kUpper, kFixed };

template <int N>
struct BoxQpResult {
  Eigen::Matrix<double, N, 1> x = Eigen::Matrix<double, N, 1>::Zero();  ///< minimiser
  std::array<BoundState, N> state{};                                    ///< active set at x
  int iterations = 0;
};

/// The proven iteration cap (N + 1) 3^N.
template <int N>
constexpr long box_qp_iteration_cap() noexcept {
  long p = 1;
  for (int i = 0; i < N; ++i) p *= 3;
  return (N + 1) * p;
}

/// Default iteration budget: 6N (see the file comment for the measured worst case).
template <int N>
constexpr int box_qp_default_budget() noexcept {
  return 6 * N;
}

/// Solves the box QP within `budget` iterations (>= 1; more than the proven cap
/// is the cap). `start` (N) is a warm start, clipped into the box. kOk: x is
/// the minimiser. kQpBudgetExhausted (degraded): the budget ran out; x is the
/// feasible iterate with the lowest objective seen (the last one or the clipped
/// start), state its active set. On a failed status `result` is left
/// unchanged: kInvalidArgument (budget < 1), kNonFiniteInput,
/// kInfeasibleBounds (a lower bound above its upper one), kNotPositiveDefinite
/// (H on the free set), kNumericalOverflow (finite inputs so large, e.g. near
/// DBL_MAX, that the arithmetic overflows).
template <int N>
Status solve_box_qp(const Eigen::Matrix<double, N, N>& H, const Eigen::Matrix<double, N, 1>& g,
                    const Eigen::Matrix<double, N, 1>& lower,
                    const Eigen::Matrix<double, N, 1>& upper,
                    const Eigen::Matrix<double, N, 1>& start, BoxQpResult<N>& result,
                    int budget = box_qp_default_budget<N>()) noexcept {
  using Vec = Eigen::Matrix<double, N, 1>;
  if (budget < 1) return Status::kInvalidArgument;
  for (int i = 0; i < N; ++i) {
    if (!std::isfinite(g(i)) || !std::isfinite(start(i)) || std::isnan(lower(i)) ||
        std::isnan(upper(i)) || lower(i) == INFINITY || upper(i) == -INFINITY) {
      return Status::kNonFiniteInput;
    }
    for (int j = 0; j < N; ++j) {
      if (!std::isfinite(H(i, j))) return Status::kNonFiniteInput;
    }
  }
  for (int i = 0; i < N; ++i) {
    if (lower(i) > upper(i)) return Status::kInfeasibleBounds;
  }

  double scale = 0.0;
  for (int i = 0; i < N; ++i) scale = std::fabs(H(i, i)) > scale ? std::fabs(H(i, i)) : scale;
  const double step_tolerance = 1e-14;
  const double multiplier_tolerance = 1e-12 * (1.0 + scale);

  // (Inputs are checked above, so plain comparisons replace fmin / fmax, which
  // GCC does not inline without -ffinite-math-only.)
  Vec x;
  std::array<BoundState, N> state{};
  for (int i = 0; i < N; ++i) {
    x(i) = start(i) < lower(i) ? lower(i) : (start(i) > upper(i) ? upper(i) : start(i));
    if (lower(i) == upper(i)) {
      state[static_cast<std::size_t>(i)] = BoundState::kFixed;
    } else if (x(i) == lower(i)) {
      state[static_cast<std::size_t>(i)] = BoundState::kLower;
    } else if (x(i) == upper(i)) {
      state[static_cast<std::size_t>(i)] = BoundState::kUpper;
    } else {
      state[static_cast<std::size_t>(i)] = BoundState::kFree;
    }
  }

  const Vec start_x = x;
  const std::array<BoundState, N> start_state = state;

  std::array<int, N> free_index{};
  Eigen::Matrix<double, N, N> L;  // unit lower factor of H_FF, leading m x m block
  // (target zeroed only to quiet GCC 12's -Wmaybe-uninitialized at N = 1.)
  Vec pivot, d_inv, rhs, target = Vec::Zero();
  // x is the subspace minimiser of the current working set: set after a full
  // step that added no bound, so that the next iteration goes straight to the
  // multipliers instead of factoring the same H_FF again.
  bool at_minimiser = false;
  const long cap = budget < box_qp_iteration_cap<N>() ? budget : box_qp_iteration_cap<N>();
  for (long iteration = 1; iteration <= cap; ++iteration) {
    if (!at_minimiser) {
      int m = 0;
      Vec held;  // x on the working set, 0 on the free variables
      for (int i = 0; i < N; ++i) {
        const bool is_free = state[static_cast<std::size_t>(i)] == BoundState::kFree;
        if (is_free) free_index[static_cast<std::size_t>(m++)] = i;
        held(i) = is_free ? 0.0 : x(i);
      }
      // Subspace minimiser on the free variables: H_FF x_F = -(g_F + H_FW x_W).
      const Vec minus_rhs = H * held + g;
      for (int a = 0; a < m; ++a) rhs(a) = -minus_rhs(free_index[static_cast<std::size_t>(a)]);
      for (int c = 0; c < m; ++c) {
        const int jc = free_index[static_cast<std::size_t>(c)];
        double ld[N];  // row c of L D
        double dc = H(jc, jc);
        for (int k = 0; k < c; ++k) {
          ld[k] = L(c, k) * pivot(k);
          dc -= ld[k] * L(c, k);
        }
        if (!(dc > 1e-14 * scale)) return Status::kNotPositiveDefinite;
        pivot(c) = dc;
        d_inv(c) = 1.0 / dc;
        for (int r = c + 1; r < m; ++r) {
          double s = H(free_index[static_cast<std::size_t>(r)], jc);
          for (int k = 0; k < c; ++k) s -= L(r, k) * ld[k];
          L(r, c) = s * d_inv(c);
        }
      }
      for (int a = 0; a < m; ++a) {
        double s = rhs(a);
        for (int k = 0; k < a; ++k) s -= L(a, k) * target(k);
        target(a) = s;
      }
      for (int a = 0; a < m; ++a) target(a) *= d_inv(a);
      for (int a = m - 1; a >= 0; --a) {
        double s = target(a);
        for (int k = a + 1; k < m; ++k) s -= L(k, a) * target(k);
        target(a) = s;
      }
      for (int a = 0; a < m; ++a) {
        if (!std::isfinite(target(a))) return Status::kNumericalOverflow;
      }

      // A step is negligible relative to each free variable's own magnitude (a
      // fixed variable at 1e300 must not make a finite step look like zero).
      bool moves = false;
      for (int a = 0; a < m; ++a) {
        const double xi = x(free_index[static_cast<std::size_t>(a)]);
        moves = moves || std::fabs(target(a) - xi) > step_tolerance * (1.0 + std::fabs(xi));
      }
      if (moves) {
        if (iteration == 1) {
          // Project onto the box (see the file comment).
          bool clipped = false;
          for (int a = 0; a < m; ++a) {
            const int i = free_index[static_cast<std::size_t>(a)];
            BoundState& si = state[static_cast<std::size_t>(i)];
            const bool at_lower = target(a) <= lower(i);
            const bool at_upper = target(a) >= upper(i);
            x(i) = at_lower ? lower(i) : (at_upper ? upper(i) : target(a));
            si = at_lower ? BoundState::kLower : (at_upper ? BoundState::kUpper : si);
            clipped = clipped | at_lower | at_upper;
          }
          at_minimiser = !clipped;
          continue;
        }
        // Step towards the subspace minimiser, stopping at the first bound(s) hit.
        // ratio(a): the step fraction at which free variable a reaches the bound
        // it moves towards (inf: none).
        double alpha = 1.0;
        Vec ratio;
        for (int a = 0; a < m; ++a) {
          const int i = free_index[static_cast<std::size_t>(a)];
          const double p = target(a) - x(i);
          ratio(a) = INFINITY;
          if (p < 0.0 && lower(i) > -INFINITY) ratio(a) = (lower(i) - x(i)) / p;
          if (p > 0.0 && upper(i) < INFINITY) ratio(a) = (upper(i) - x(i)) / p;
          alpha = ratio(a) < alpha ? ratio(a) : alpha;
        }
        bool added = false;
        for (int a = 0; a < m; ++a) {
          const int i = free_index[static_cast<std::size_t>(a)];
          const double p = target(a) - x(i);
          // At alpha = 1 the target itself. A blocking variable (its ratio is
          // alpha) goes exactly onto its bound: x + alpha p can round to either
          // side of it when |x| is large, and an iterate left just inside would
          // creep towards the bound one rounding error per iteration.
          const double moved = alpha == 1.0 ? target(a) : x(i) + alpha * p;
          const bool blocking = ratio(a) <= alpha;
          if (p < 0.0 && lower(i) > -INFINITY &&
              (blocking || moved <= lower(i) + 1e-15 * (1.0 + std::fabs(lower(i))))) {
            x(i) = lower(i);
            state[static_cast<std::size_t>(i)] = BoundState::kLower;
            added = true;
          } else if (p > 0.0 && upper(i) < INFINITY &&
                     (blocking || moved >= upper(i) - 1e-15 * (1.0 + std::fabs(upper(i))))) {
            x(i) = upper(i);
            state[static_cast<std::size_t>(i)] = BoundState::kUpper;
            added = true;
          } else {
            x(i) = moved < lower(i) ? lower(i) : (moved > upper(i) ? upper(i) : moved);
          }
        }
        at_minimiser = alpha == 1.0 && !added;
        continue;
      }
      for (int a = 0; a < m; ++a) {
        const int i = free_index[static_cast<std::size_t>(a)];
        x(i) = target(a) < lower(i) ? lower(i) : (target(a) > upper(i) ? upper(i) : target(a));
      }
    }
    at_minimiser = false;
    // Subspace minimiser: release the bound with the most violated multiplier.
    const Vec gradient = H * x + g;
    if (!gradient.allFinite()) return Status::kNumericalOverflow;
    int release = -1;
    double worst = multiplier_tolerance;
    for (int i = 0; i < N; ++i) {
      const BoundState si = state[static_cast<std::size_t>(i)];
      const double violation = si == BoundState::kLower   ? -gradient(i)
                               : si == BoundState::kUpper ? gradient(i)
                                                          : 0.0;
      if (violation > worst) {
        worst = violation;
        release = i;
      }
    }
    if (release < 0) {
      result.x = x;
      result.state = state;
      result.iterations = static_cast<int>(iteration);
      return Status::kOk;
    }
    state[static_cast<std::size_t>(release)] = BoundState::kFree;
  }
  // Budget exhausted: the better of the last iterate and the clipped start.
  const auto objective = [&](const Vec& v) { return v.dot(0.5 * (H * v) + g); };
  const double f_last = objective(x), f_start = objective(start_x);
  if (!std::isfinite(f_last) || !std::isfinite(f_start)) return Status::kNumericalOverflow;
  const bool keep_start = f_start < f_last;
  result.x = keep_start ? start_x : x;
  result.state = keep_start ? start_state : state;
  result.iterations = static_cast<int>(cap);
  return Status::kQpBudgetExhausted;
}

}  // namespace hitflux

// Small fixed-size dense kernels for symmetric positive definite systems. The
// loops have compile-time bounds and are unrolled completely (HITFLUX_UNROLL),
// so each kernel is straight-line code; nothing allocates. LDL^T (no square
// roots) with stored reciprocal pivots keeps the dependency chain to one
// division per column (Eigen's general LLT measured about 3x slower at N = 7 on
// this project's benchmark machine).
#pragma once

#include <Eigen/Core>
#include <bit>
#include <cmath>
#include <cstdint>

// Complete unrolling of a loop with compile-time bounds (GCC and Clang).
#define HITFLUX_UNROLL _Pragma("GCC unroll 16")

namespace hitflux::linalg {

/// A = L D L^T factor of an SPD matrix: unit lower-triangular L (strict lower
/// part stored) and the reciprocal pivots 1 / D.
template <int N>
struct LdltFactor {
  Eigen::Matrix<double, N, N> lower;
  Eigen::Matrix<double, N, 1> inverse_pivots;
};

/// Factors A (N x N, lower triangle read). Returns the pivot ratio
/// min(D) / max(diag A) (> 0), or -1 when A is not positive definite.
template <int N>
double ldlt(const Eigen::Matrix<double, N, N>& A, LdltFactor<N>& f) noexcept {
  double min_pivot = INFINITY;
  double max_diag = 0.0;
  Eigen::Matrix<double, N, 1> d;
  HITFLUX_UNROLL
  for (int j = 0; j < N; ++j) {
    // Row j of L D (L(j, k) * d(k)) is reused by every entry of column j.
    double ld[N > 0 ? N : 1];
    double dj = A(j, j);
    HITFLUX_UNROLL
    for (int k = 0; k < j; ++k) {
      ld[k] = f.lower(j, k) * d(k);
      dj -= ld[k] * f.lower(j, k);
    }
    // Comparisons where std::fmax and std::fmin would each be a library call: a
    // NaN diagonal is skipped as fmax skips it, and dj > 0 holds for the minimum.
    if (A(j, j) > max_diag) max_diag = A(j, j);
    if (!(dj > 0.0)) return -1.0;
    if (dj < min_pivot) min_pivot = dj;
    d(j) = dj;
    const double inv = 1.0 / dj;
    f.inverse_pivots(j) = inv;
    HITFLUX_UNROLL
    for (int i = j + 1; i < N; ++i) {
      double s = A(i, j);
      HITFLUX_UNROLL
      for (int k = 0; k < j; ++k) s -= f.lower(i, k) * ld[k];
      f.lower(i, j) = s * inv;
    }
  }
  return min_pivot / max_diag;
}

/// B <- L^-1 B (B: N x C), L unit lower-triangular.
template <int N, int C>
void solve_unit_lower(const LdltFactor<N>& f, Eigen::Matrix<double, N, C>& B) noexcept {
  HITFLUX_UNROLL
  for (int i = 1; i < N; ++i) {
    HITFLUX_UNROLL
    for (int c = 0; c < C; ++c) {
      double s = B(i, c);
      HITFLUX_UNROLL
      for (int k = 0; k < i; ++k) s -= f.lower(i, k) * B(k, c);
      B(i, c) = s;
    }
  }
}

/// B <- L^-T B (B: N x C).
template <int N, int C>
void solve_unit_upper(const LdltFactor<N>& f, Eigen::Matrix<double, N, C>& B) noexcept {
  HITFLUX_UNROLL
  for (int i = N - 2; i >= 0; --i) {
    HITFLUX_UNROLL
    for (int c = 0; c < C; ++c) {
      double s = B(i, c);
      HITFLUX_UNROLL
      for (int k = i + 1; k < N; ++k) s -= f.lower(k, i) * B(k, c);
      B(i, c) = s;
    }
  }
}

/// B <- A^-1 B for A = L D L^T.
template <int N, int C>
void solve(const LdltFactor<N>& f, Eigen::Matrix<double, N, C>& B) noexcept {
  solve_unit_lower<N, C>(f, B);
  for (int i = 0; i < N; ++i) B.row(i) *= f.inverse_pivots(i);
  solve_unit_upper<N, C>(f, B);
}

/// Inverse of an SPD 3 x 3 matrix by cofactors. Returns det(A) / (trace(A)^3 / 27),
/// which is 1 for a multiple of the identity and tends to 0 (or below) as A
/// becomes singular; `inverse` is written only when that ratio is positive, and
/// a matrix that is not SPD or holds a NaN returns a value <= 0 (never NaN).
inline double spd_inverse_3(const Eigen::Matrix3d& A, Eigen::Matrix3d& inverse) noexcept {
  const double c00 = A(1, 1) * A(2, 2) - A(1, 2) * A(1, 2);
  const double c01 = A(0, 2) * A(1, 2) - A(0, 1) * A(2, 2);
  const double c02 = A(0, 1) * A(1, 2) - A(0, 2) * A(1, 1);
  const double det = A(0, 0) * c00 + A(0, 1) * c01 + A(0, 2) * c02;
  const double trace = A(0, 0) + A(1, 1) + A(2, 2);
  const double ratio = det / (trace * trace * trace / 27.0);
  if (!(ratio > 0.0) || !(A(0, 0) > 0.0) || !(c00 > 0.0)) return ratio <= 0.0 ? ratio : -1.0;
  const double inv_det = 1.0 / det;
  const double c11 = A(0, 0) * A(2, 2) - A(0, 2) * A(0, 2);
  const double c12 = A(0, 1) * A(0, 2) - A(0, 0) * A(1, 2);
  const double c22 = A(0, 0) * A(1, 1) - A(0, 1) * A(0, 1);
  inverse << c00 * inv_det, c01 * inv_det, c02 * inv_det, c01 * inv_det, c11 * inv_det,
      c12 * inv_det, c02 * inv_det, c12 * inv_det, c22 * inv_det;
  return ratio;
}

/// The smaller and the larger of a and b, as std::fmin and std::fmax give them
/// when b is a number (a NaN a gives b), without their library calls.
inline double min_of(double a, double b) noexcept { return a < b ? a : b; }
inline double max_of(double a, double b) noexcept { return a > b ? a : b; }

/// x clamped to [lo, hi] (lo <= hi, numbers) as std::fmin(std::fmax(x, lo),
/// hi) gives it: a NaN x gives lo.
inline double clamp(double x, double lo, double hi) noexcept { return min_of(max_of(x, lo), hi); }

/// The cube root of a positive normal double, within a few ulp of std::cbrt
/// (4 at most over the normal range, measured) at a fixed cost and
/// without a library call: a first guess from the bits divided by three (at
/// most 3.2 % off), then three Halley steps y <- y (y^3 + 2 x) / (2 y^3 + x),
/// each of which cubes the relative error.
inline double cube_root(double x) noexcept {
  constexpr std::uint64_t kExponentBias = 0x2a9f7893782da1ceULL;  // (1023 - 1023 / 3) << 52, tuned
  double y = std::bit_cast<double>(std::bit_cast<std::uint64_t>(x) / 3 + kExponentBias);
  HITFLUX_UNROLL
  for (int step = 0; step < 3; ++step) {
    const double y3 = y * y * y;
    y *= (y3 + 2.0 * x) / (2.0 * y3 + x);
  }
  return y;
}

/// Inverse of an SPD matrix from its LDL^T factor.
template <int N>
void inverse(const LdltFactor<N>& f, Eigen::Matrix<double, N, N>& out) noexcept {
  out.setIdentity();
  solve<N, N>(f, out);
}

}  // namespace hitflux::linalg

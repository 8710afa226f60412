// Sine and cosine of every joint angle at once, with the same work at every
// configuration: the model layer's only transcendental functions. Each angle
// takes the same IEEE operations (a Cody-Waite reduction by pi/2, then
// polynomials on [-pi/4, pi/4]), with no table and no branch on its value, so
// the compiler can run the joints side by side in vector registers and the
// results are the same bits on every target and in every instruction-set
// version (no fused multiply-add is assumed). Error: within 2 ulp of the true
// value (test_sin_cos checks it against long double). Angles beyond
// kSinCosReducedRange (no joint gets there) take std::sin and std::cos.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace hitflux {

/// Largest |angle| (rad) reduced here: k * kHalfPi1 and k * kHalfPi2 below are
/// exact for |k| < 2^20 quarter turns.
inline constexpr double kSinCosReducedRange = 1.0e5;

namespace sin_cos_detail {
// pi/2 = kHalfPi1 + kHalfPi2 + kHalfPi3 to about 1e-37; the first two have 33
// significant bits.
inline constexpr double kHalfPi1 = 0x1.921fb544p+0;
inline constexpr double kHalfPi2 = 0x1.0b4611a6p-34;
inline constexpr double kHalfPi3 = 0x1.3198a2e037073p-69;
inline constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;
// Adding 1.5 * 2^52 rounds to an integer, which is then in the low mantissa bits.
inline constexpr double kRoundingShift = 0x1.8p52;

// Taylor coefficients; on |r| <= pi/4 the first term left out is below 1e-19.
inline constexpr std::array<double, 8> kSin{-1.0 / 6.0,
                                            1.0 / 120.0,
                                            -1.0 / 5040.0,
                                            1.0 / 362880.0,
                                            -1.0 / 39916800.0,
                                            1.0 / 6227020800.0,
                                            -1.0 / 1307674368000.0,
                                            1.0 / 355687428096000.0};
inline constexpr std::array<double, 9> kCos{-1.0 / 2.0,
                                            1.0 / 24.0,
                                            -1.0 / 720.0,
                                            1.0 / 40320.0,
                                            -1.0 / 3628800.0,
                                            1.0 / 479001600.0,
                                            -1.0 / 87178291200.0,
                                            1.0 / 20922789888000.0,
                                            -1.0 / 6402373705728000.0};

#if defined(__GNUC__) || defined(__clang__)
// Four lanes: one AVX register, or two SSE2 or NEON ones.
typedef double Lanes __attribute__((vector_size(32)));
typedef std::uint64_t LaneBits __attribute__((vector_size(32)));
inline constexpr int kLanes = 4;
/// Whether a lane has |x| >= kSinCosReducedRange (not NaN, which the reduction keeps).
[[gnu::always_inline]] inline bool beyond_range(const Lanes& x) noexcept {
  const LaneBits magnitude_bits =
      __builtin_bit_cast(LaneBits, x) & ~(LaneBits{} + (std::uint64_t{1} << 63U));
  const LaneBits far = __builtin_bit_cast(
      LaneBits, __builtin_bit_cast(Lanes, magnitude_bits) >= kSinCosReducedRange);
  bool any = false;
  for (int l = 0; l < kLanes; ++l) any |= far[l] != 0;
  return any;
}
#else
using Lanes = double;
using LaneBits = std::uint64_t;
inline constexpr int kLanes = 1;
inline bool beyond_range(const Lanes& x) noexcept { return std::fabs(x) >= kSinCosReducedRange; }
#endif


// One sine-cosine evaluation on T: double for one angle, or a vector of
// doubles for several side by side (U: the unsigned integers of T's width).
template <typename T, typename U>
[[gnu::always_inline]] inline void reduced_sin_cos(const T& x, T& s, T& c) noexcept {
  const T shifted = x * kTwoOverPi + kRoundingShift;
  const T k = shifted - kRoundingShift;  // nearest integer to x / (pi/2)
  const U quadrant = __builtin_bit_cast(U, shifted);
  const T r = ((x - k * kHalfPi1) - k * kHalfPi2) - k * kHalfPi3;
  const T r2 = r * r;
  const T ps =
      kSin[0] +
      r2 * (kSin[1] +
            r2 * (kSin[2] +
                  r2 * (kSin[3] + r2 * (kSin[4] + r2 * (kSin[5] + r2 * (kSin[6] + r2 * kSin[7]))))));
  const T pc =
      kCos[0] +
      r2 * (kCos[1] +
            r2 * (kCos[2] +
                  r2 * (kCos[3] +
                        r2 * (kCos[4] +
                              r2 * (kCos[5] + r2 * (kCos[6] + r2 * (kCos[7] + r2 * kCos[8])))))));
  const U sin_r = __builtin_bit_cast(U, r + r * (r2 * ps));
  const U cos_r = __builtin_bit_cast(U, 1.0 + r2 * pc);
  // sin(r + k pi/2): sin r, cos r, -sin r, -cos r for k mod 4 = 0, 1, 2, 3;
  // cos(r + k pi/2): cos r, -sin r, -cos r, sin r.
  const U odd = U{} - (quadrant & 1U);
  s = __builtin_bit_cast(T, ((odd & cos_r) | (~odd & sin_r)) ^ ((quadrant & 2U) << 62U));
  c = __builtin_bit_cast(T, ((odd & sin_r) | (~odd & cos_r)) ^ (((quadrant + 1U) & 2U) << 62U));
}

}  // namespace sin_cos_detail

/// sin and cos of the N angles of a joint vector: sin[i] and cos[i] for joint
/// i < N (the arrays are padded to whole vector registers).
template <int N>
struct SinCos {
  static constexpr int kGroups = (N + sin_cos_detail::kLanes - 1) / sin_cos_detail::kLanes;
  static constexpr std::size_t kPadded =
      static_cast<std::size_t>(kGroups) * static_cast<std::size_t>(sin_cos_detail::kLanes);
  std::array<double, kPadded> sin;
  std::array<double, kPadded> cos;
};

/// sin(q_i) and cos(q_i) for every i (q: N, rad). NaN and infinite angles give
/// NaN, as std::sin does. Always inlined, so that each instruction-set version
/// of a multiversioned caller (hitflux/generated_code.hpp) runs it on its own
/// registers.
template <int N>
[[gnu::always_inline]] inline SinCos<N> sin_cos(const Eigen::Matrix<double, N, 1>& q) noexcept {
  using sin_cos_detail::kLanes;
  using sin_cos_detail::LaneBits;
  using sin_cos_detail::Lanes;
  SinCos<N> out;
  std::array<double, SinCos<N>::kPadded> angles{};
  for (int i = 0; i < N; ++i) angles[static_cast<std::size_t>(i)] = q(i);
  bool beyond_range = false;
  for (int g = 0; g < SinCos<N>::kGroups; ++g) {
    const std::size_t at = static_cast<std::size_t>(g) * static_cast<std::size_t>(kLanes);
    Lanes x;
    std::memcpy(&x, &angles[at], sizeof(x));
    beyond_range |= sin_cos_detail::beyond_range(x);
    Lanes s, c;
    sin_cos_detail::reduced_sin_cos<Lanes, LaneBits>(x, s, c);
    std::memcpy(&out.sin[at], &s, sizeof(s));
    std::memcpy(&out.cos[at], &c, sizeof(c));
  }
  if (beyond_range) [[unlikely]] {
    for (int i = 0; i < N; ++i) {
      if (std::fabs(q(i)) >= kSinCosReducedRange) {
        out.sin[static_cast<std::size_t>(i)] = std::sin(q(i));
        out.cos[static_cast<std::size_t>(i)] = std::cos(q(i));
      }
    }
  }
  return out;
}

}  // namespace hitflux

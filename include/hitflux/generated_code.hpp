// What the generated robot models (generated/<robot>/<robot>.cpp) need beyond
// Eigen: the LaneVector type of their lane versions and the function
// multiversioning attributes they are defined with.
#pragma once

// LaneVector: three doubles computed side by side (lane l = column l of a
// joint-rate matrix), padded to four so that one x86 AVX register or two
// SSE2 / NEON registers hold it. Operators act lane by lane (a double operand
// is used in every lane), [l] reads lane l, LaneVector{a, b, c, c} builds one
// (the fourth lane is never read), and HITFLUX_LANE_ROTATE(v, s) (s = 1, 2)
// has lane l = v[(l + s) % 3].
// The arithmetic is that of the scalar code lane by lane, so the results do
// not depend on how the compiler maps it to instructions.
#if defined(__GNUC__)  // GCC and Clang vector extension
namespace hitflux {
typedef double LaneVector __attribute__((vector_size(32)));
}  // namespace hitflux
#if defined(__clang__) || __GNUC__ >= 12
#define HITFLUX_LANE_ROTATE(v, s) \
  __builtin_shufflevector((v), (v), (s) % 3, ((s) + 1) % 3, ((s) + 2) % 3, 3)
#else
namespace hitflux {
typedef long long LaneIndex __attribute__((vector_size(32)));
}  // namespace hitflux
#define HITFLUX_LANE_ROTATE(v, s) \
  __builtin_shuffle((v), ::hitflux::LaneIndex{(s) % 3, ((s) + 1) % 3, ((s) + 2) % 3, 3})
#endif
#else  // any other C++20 compiler: a plain struct
namespace hitflux {
struct LaneVector {
  double lane[4];
  constexpr double operator[](int l) const { return lane[l]; }
  template <class F>
  static constexpr LaneVector map(F f) {
    return {f(0), f(1), f(2), f(3)};
  }
  friend constexpr LaneVector operator+(const LaneVector& a, const LaneVector& b) {
    return map([&](int l) { return a.lane[l] + b.lane[l]; });
  }
  friend constexpr LaneVector operator-(const LaneVector& a, const LaneVector& b) {
    return map([&](int l) { return a.lane[l] - b.lane[l]; });
  }
  friend constexpr LaneVector operator*(const LaneVector& a, const LaneVector& b) {
    return map([&](int l) { return a.lane[l] * b.lane[l]; });
  }
  friend constexpr LaneVector operator-(const LaneVector& a) {
    return map([&](int l) { return -a.lane[l]; });
  }
  friend constexpr LaneVector operator+(double a, const LaneVector& b) {
    return LaneVector{a, a, a, a} + b;
  }
  friend constexpr LaneVector operator+(const LaneVector& a, double b) {
    return a + LaneVector{b, b, b, b};
  }
  friend constexpr LaneVector operator-(double a, const LaneVector& b) {
    return LaneVector{a, a, a, a} - b;
  }
  friend constexpr LaneVector operator-(const LaneVector& a, double b) {
    return a - LaneVector{b, b, b, b};
  }
  friend constexpr LaneVector operator*(double a, const LaneVector& b) {
    return LaneVector{a, a, a, a} * b;
  }
  friend constexpr LaneVector operator*(const LaneVector& a, double b) {
    return a * LaneVector{b, b, b, b};
  }
  constexpr LaneVector rotated(int s) const {
    return {lane[s % 3], lane[(s + 1) % 3], lane[(s + 2) % 3], lane[3]};
  }
};
}  // namespace hitflux
#define HITFLUX_LANE_ROTATE(v, s) ((v).rotated(s))
#endif

// Function multiversioning. With HITFLUX_TARGET_CLONES defined (the CMake
// option of that name, where the toolchain targets x86-64 with ifunc support),
// each generated function is compiled for AVX2 and for the baseline ISA and the
// loader picks one per process from the CPU (GCC/Clang function
// multiversioning): HITFLUX_GENERATED_FUNCTION clones the scalar functions,
// and functions with a LaneVector version get it for AVX2
// (HITFLUX_LANE_VERSION, with HITFLUX_LANE_VERSIONS 1), where one ymm register
// holds a LaneVector, and keep the scalar code for the baseline ISA
// (HITFLUX_BASELINE_VERSION), whose 16-byte registers would hold half of one.
// "avx2" does not enable FMA, so every version does the same IEEE operations
// and the results are bitwise the same whichever the loader picks. Elsewhere
// (e.g. ARM cross-compiles) there is one plain scalar version of each.
#if defined(HITFLUX_TARGET_CLONES) && defined(__x86_64__) && \
    (defined(__clang__) ? __clang_major__ >= 14 : defined(__GNUC__))
#define HITFLUX_GENERATED_FUNCTION __attribute__((target_clones("avx2", "default")))
#define HITFLUX_LANE_VERSIONS 1
#define HITFLUX_BASELINE_VERSION __attribute__((target("default")))
#define HITFLUX_LANE_VERSION __attribute__((target("avx2")))
#else
#define HITFLUX_GENERATED_FUNCTION
#define HITFLUX_LANE_VERSIONS 0
#define HITFLUX_BASELINE_VERSION
#endif

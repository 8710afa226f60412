// hitflux::sin_cos, the model layer's trigonometry, against the C library's
// long double sinl and cosl (an independent, more precise reference).
#include <doctest/doctest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "hitflux/sin_cos.hpp"

namespace {

/// |value - reference| in units in the last place of the double nearest the reference.
double ulp_error(double value, long double reference) {
  const double nearest = static_cast<double>(reference);
  const double magnitude = std::fabs(nearest);
  const double ulp = std::nextafter(magnitude, std::numeric_limits<double>::infinity()) - magnitude;
  return static_cast<double>(std::fabs(static_cast<long double>(value) - reference) / ulp);
}

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

/// The largest error in ulp over `count` random joint vectors with angles in [-range, range].
template <int N>
double largest_error(double range, int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-range, range);
  double worst = 0.0;
  for (int t = 0; t < count; ++t) {
    Eigen::Matrix<double, N, 1> q;
    for (int i = 0; i < N; ++i) q(i) = angle(rng);
    const hitflux::SinCos<N> sc = hitflux::sin_cos(q);
    for (int i = 0; i < N; ++i) {
      const auto u = static_cast<std::size_t>(i);
      const long double x = q(i);
      worst = std::fmax(worst, ulp_error(sc.sin[u], sinl(x)));
      worst = std::fmax(worst, ulp_error(sc.cos[u], cosl(x)));
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("sin_cos is within 1.5 ulp over the joint range and 2.5 ulp up to its reduced range") {
  // Measured: 1.41 ulp on [-4, 4] rad, 2.25 ulp on [-1e4, 1e4] rad (the
  // reduction's last two roundings grow with the quarter turn).
  CHECK(largest_error<7>(4.0, 30000, 1) <= 1.5);
  CHECK(largest_error<6>(4.0, 5000, 2) <= 1.5);
  CHECK(largest_error<7>(1.0e4, 10000, 3) <= 2.5);
  CHECK(largest_error<1>(hitflux::kSinCosReducedRange, 20000, 4) <= 2.5);
}

TEST_CASE("sin_cos at exact points, beyond its reduced range and at non-finite angles") {
  Eigen::Matrix<double, 7, 1> q;
  q << 0.0, 1.0e-300, M_PI_2, M_PI, -2.5, 3.0e7, -1.0e5;
  const hitflux::SinCos<7> sc = hitflux::sin_cos(q);
  CHECK(sc.sin[0] == 0.0);
  CHECK(sc.cos[0] == 1.0);
  CHECK(sc.sin[1] == 1.0e-300);
  CHECK(sc.cos[1] == 1.0);
  CHECK(sc.sin[2] == 1.0);
  // Beyond kSinCosReducedRange (and at it) the C library's values, bit for bit.
  for (int i = 5; i < 7; ++i) {
    CHECK(same_bits(sc.sin[static_cast<std::size_t>(i)], std::sin(q(i))));
    CHECK(same_bits(sc.cos[static_cast<std::size_t>(i)], std::cos(q(i))));
  }
  Eigen::Matrix<double, 3, 1> bad(std::numeric_limits<double>::quiet_NaN(),
                                  std::numeric_limits<double>::infinity(),
                                  -std::numeric_limits<double>::infinity());
  const hitflux::SinCos<3> nan = hitflux::sin_cos(bad);
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(std::isnan(nan.sin[i]));
    CHECK(std::isnan(nan.cos[i]));
  }
}

TEST_CASE("sin_cos's vector lanes do the arithmetic of one angle at a time, bit for bit") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> angle(-10.0, 10.0);
  for (int t = 0; t < 2000; ++t) {
    Eigen::Matrix<double, 7, 1> q;
    for (int i = 0; i < 7; ++i) q(i) = angle(rng);
    const hitflux::SinCos<7> sc = hitflux::sin_cos(q);
    for (int i = 0; i < 7; ++i) {
      double s = 0.0;
      double c = 0.0;
      hitflux::sin_cos_detail::reduced_sin_cos<double, std::uint64_t>(q(i), s, c);
      REQUIRE(same_bits(sc.sin[static_cast<std::size_t>(i)], s));
      REQUIRE(same_bits(sc.cos[static_cast<std::size_t>(i)], c));
    }
  }
}

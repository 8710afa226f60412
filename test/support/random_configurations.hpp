// Deterministic random joint configurations shared by tests and benchmarks, so that KDL and
// the generated code are fed exactly the same inputs.
//
// Sequence: one std::mt19937_64 seeded with `seed`; configuration i, joint j is the
// (i * n + j)-th draw, std::uniform_real_distribution<double>(lower[j], upper[j]). The
// fixed-size and the run-time-size overloads therefore return identical values for equal
// limits and seed (bitwise, with the same standard library).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "hitflux/setup_error.hpp"

namespace hitflux::test {

/// Number of configurations the benchmarks use.
inline constexpr std::size_t kDefaultConfigurationCount = 1000;

namespace detail {

inline void check_limits(const double* lower, const double* upper, std::size_t n) {
  for (std::size_t j = 0; j < n; ++j) {
    if (!std::isfinite(lower[j]) || !std::isfinite(upper[j]) || !(lower[j] <= upper[j])) {
      throw_invalid_argument("random_configurations: joint " + std::to_string(j) +
                             " needs finite limits with lower <= upper, got [" +
                             std::to_string(lower[j]) + ", " + std::to_string(upper[j]) + "]");
    }
  }
}

template <typename Vector>
void draw_configuration(std::mt19937_64& rng, const double* lower, const double* upper, Vector& q) {
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    q[j] = std::uniform_real_distribution<double>(lower[j], upper[j])(rng);
  }
}

}  // namespace detail

/// `count` configurations of N joints, joint j uniform in [lower[j], upper[j]) (rad or m).
/// Throws std::invalid_argument for a non-finite limit or lower > upper.
template <std::size_t N>
std::vector<Eigen::Matrix<double, static_cast<int>(N), 1>> random_configurations(
    const std::array<double, N>& lower, const std::array<double, N>& upper, std::uint64_t seed,
    std::size_t count = kDefaultConfigurationCount) {
  static_assert(N > 0, "random_configurations needs at least one joint");
  detail::check_limits(lower.data(), upper.data(), N);
  std::mt19937_64 rng(seed);
  std::vector<Eigen::Matrix<double, static_cast<int>(N), 1>> configurations(count);
  for (auto& q : configurations) detail::draw_configuration(rng, lower.data(), upper.data(), q);
  return configurations;
}

/// Run-time-size counterpart: lower.size() joints, same sequence as the fixed-size overload.
/// Throws std::invalid_argument if the limit vectors differ in size or are invalid.
inline std::vector<Eigen::VectorXd> random_configurations(
    const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, std::uint64_t seed,
    std::size_t count = kDefaultConfigurationCount) {
  if (lower.size() != upper.size()) {
    throw_invalid_argument("random_configurations: " + std::to_string(lower.size()) +
                           " lower limits but " + std::to_string(upper.size()) + " upper limits");
  }
  detail::check_limits(lower.data(), upper.data(), static_cast<std::size_t>(lower.size()));
  std::mt19937_64 rng(seed);
  std::vector<Eigen::VectorXd> configurations(count, Eigen::VectorXd(lower.size()));
  for (auto& q : configurations) detail::draw_configuration(rng, lower.data(), upper.data(), q);
  return configurations;
}

}  // namespace hitflux::test

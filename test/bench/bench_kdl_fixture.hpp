// Benchmark inputs for the KDL side: the same configurations that
// random_configurations<N>(lower, upper, seed) gives the generated code, as Eigen::VectorXd
// sized for a KdlReference.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/kdl_reference.hpp"
#include "support/random_configurations.hpp"

namespace hitflux::test {

/// `count` (default 1000) configurations of kdl.dof() joints, joint j uniform in
/// [lower(j), upper(j)) (rad or m), deterministic in `seed`. Throws std::invalid_argument if
/// the limits do not have kdl.dof() entries or are invalid.
inline std::vector<Eigen::VectorXd> kdl_bench_configurations(
    const KdlReference& kdl, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
    std::uint64_t seed, std::size_t count = kDefaultConfigurationCount) {
  if (lower.size() != kdl.dof() || upper.size() != kdl.dof()) {
    throw std::invalid_argument("kdl_bench_configurations: limits have " +
                                std::to_string(lower.size()) + " and " +
                                std::to_string(upper.size()) + " entries, the chain has " +
                                std::to_string(kdl.dof()) + " joints");
  }
  return random_configurations(lower, upper, seed, count);
}

/// Same, with the limits as the generated code's std::array.
template <std::size_t N>
std::vector<Eigen::VectorXd> kdl_bench_configurations(
    const KdlReference& kdl, const std::array<double, N>& lower, const std::array<double, N>& upper,
    std::uint64_t seed, std::size_t count = kDefaultConfigurationCount) {
  const auto n = static_cast<Eigen::Index>(N);
  return kdl_bench_configurations(kdl, Eigen::Map<const Eigen::VectorXd>(lower.data(), n),
                                  Eigen::Map<const Eigen::VectorXd>(upper.data(), n), seed, count);
}

}  // namespace hitflux::test

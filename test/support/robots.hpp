// The generated robots the tests run on, and what every test needs about them.
#pragma once

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <type_traits>

#include "hitflux/hitting_controller.hpp"
#include "hitflux/robots/iiwa14_pybullet.hpp"
#include "hitflux/robots/iiwa7.hpp"
#include "support/kdl_reference.hpp"
#include "support/random_configurations.hpp"
#include "hitflux/robots/testarm6.hpp"

namespace hitflux::test {

using Iiwa7 = ::hitflux::robots::iiwa7::Robot;
using Iiwa14Pybullet = ::hitflux::robots::iiwa14_pybullet::Robot;
using Testarm6 = ::hitflux::robots::testarm6::Robot;

#define HITFLUX_ALL_ROBOTS \
  ::hitflux::test::Iiwa7, ::hitflux::test::Iiwa14Pybullet, ::hitflux::test::Testarm6

template <class Robot>
std::string urdf_path() {
  return std::string(HITFLUX_ROBOTS_DIR) + "/" + std::string(Robot::kUrdfFile);
}

/// Joint limits for sampling: the position limits, with [-pi, pi] for
/// continuous joints.
template <class Robot>
std::array<double, Robot::kDof> sampling_lower() {
  std::array<double, Robot::kDof> out{};
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double l = Robot::chain().joints[i].lower;
    out[i] = std::isfinite(l) ? l : -std::numbers::pi;
  }
  return out;
}
template <class Robot>
std::array<double, Robot::kDof> sampling_upper() {
  std::array<double, Robot::kDof> out{};
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double u = Robot::chain().joints[i].upper;
    out[i] = std::isfinite(u) ? u : std::numbers::pi;
  }
  return out;
}

template <class Robot>
auto configurations(std::uint64_t seed, std::size_t count) {
  return random_configurations<Robot::kDof>(sampling_lower<Robot>(), sampling_upper<Robot>(), seed,
                                            count);
}

/// The KDL reference reading the same URDF, chain and tool offset.
template <class Robot>
KdlReference kdl_reference() {
  return KdlReference(urdf_path<Robot>(), std::string(Robot::kBaseLink),
                      std::string(Robot::kTipLink),
                      Eigen::Vector3d(Robot::kToolXyz[0], Robot::kToolXyz[1], Robot::kToolXyz[2]),
                      Eigen::Vector3d(Robot::kToolRpy[0], Robot::kToolRpy[1], Robot::kToolRpy[2]));
}

/// Fourth-order central difference of f along joint k (step 1e-4), for the
/// task-space inertia and what is built on it, whose large condition numbers
/// make the rounding term of the second-order formula visible.
template <class Robot, class F>
auto fourth_order_difference(const typename Robot::JointVector& q, int k, F&& f)
    -> std::decay_t<decltype(f(q))> {
  constexpr double h = 1e-4;
  typename Robot::JointVector q1 = q, q2 = q, q3 = q, q4 = q;
  q1(k) += h;
  q2(k) -= h;
  q3(k) += 2 * h;
  q4(k) -= 2 * h;
  return (8.0 * (f(q1) - f(q2)) - (f(q3) - f(q4))) / (12 * h);
}

/// The iiwa7 controller set-up the benchmarks and the allocation test share:
/// hit point (0.55, 0.2, 0.35) along +x, a diagonal SPD target for the QP mode.
inline hitflux::HittingControllerConfig<Iiwa7> sample_controller_config(hitflux::ControlMode mode) {
  hitflux::HittingControllerConfig<Iiwa7> config;
  config.mode = mode;
  config.hit_point = Eigen::Vector3d(0.55, 0.2, 0.35);
  config.q_m_seed << 0.3, 0.7, 0.0, -1.4, 0.0, 0.9, 0.0;
  config.desired_inertia_matrix = Eigen::Matrix3d(Eigen::Vector3d(4.0, 3.0, 2.0).asDiagonal());
  return config;
}

/// Configures and activates `controller`; a refusal of either is a broken test
/// set-up: its message on stderr, then std::abort().
template <class Robot>
void start_controller(hitflux::HittingController<Robot>& controller,
                      const hitflux::HittingControllerConfig<Robot>& config) {
  const hitflux::ConfigureResult r = controller.configure(config);
  const hitflux::Status a = r.succeeded() ? controller.activate() : r.status;
  if (hitflux::failed(a)) {
    std::fprintf(stderr, "%s\n", r.succeeded() ? hitflux::message(a).data() : r.message());
    std::abort();
  }
}

/// A new run of an active controller: deactivate, then activate (the per-run
/// state is reset). The status of activate.
template <class Robot>
hitflux::Status restart_controller(hitflux::HittingController<Robot>& controller) noexcept {
  static_cast<void>(controller.deactivate());
  return controller.activate();
}

/// ||a - b||_F / max(||b||_F, floor): relative error in the Frobenius norm.
template <class A, class B>
double relative_error(const A& a, const B& b, double floor = 1e-12) {
  return (a - b).norm() / std::fmax(b.norm(), floor);
}

}  // namespace hitflux::test

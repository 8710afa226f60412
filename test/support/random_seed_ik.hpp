// The random-seed IK reference of the self-motion sampling test: plain damped least-squares IK
// from uniformly drawn joint configurations, no refinement, and the largest directional inertia
// lambda_h (eq. 5) among the configurations that reach the hit point. Computed once by
// hitflux-feasibility-reference into test/data/ and read by test_feasibility.
#pragma once

#include <Eigen/Dense>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include "hitflux/feasibility.hpp"

namespace hitflux::test {

/// The case of test_feasibility: iiwa14_pybullet, hit point (0.5, 0.5, 0.5) m, h along x,
/// 10,000 seeds from std::mt19937_64(7).
inline const Eigen::Vector3d kReferenceHitPoint{0.5, 0.5, 0.5};
inline const Eigen::Vector3d kReferenceDirection{1.0, 0.0, 0.0};
inline constexpr int kReferenceSeeds = 10000;
inline constexpr unsigned kReferenceRngSeed = 7;

/// Plain damped least-squares IK to `target` (m), steps capped at 5 cm, clamped to the joint
/// limits; true when the tool is within 1e-6 m of the target within 500 steps.
template <class Robot>
bool plain_ik(const Model<Robot>& model, const Eigen::Vector3d& target,
              typename Robot::JointVector& q) {
  for (int k = 0; k < 500; ++k) {
    Eigen::Matrix3d R;
    Eigen::Vector3d x;
    typename Robot::Jacobian J;
    Robot::tool_pose_and_jacobian(q, R, x, J);
    Eigen::Vector3d e = target - x;
    if (e.norm() < 1e-6) return true;
    if (e.norm() > 0.05) e *= 0.05 / e.norm();
    const Eigen::Matrix<double, 3, Robot::kDof> Jv = J.template topRows<3>();
    const Eigen::Matrix3d JJt = Jv * Jv.transpose() + 1e-6 * Eigen::Matrix3d::Identity();
    q += Jv.transpose() * JJt.ldlt().solve(e);
    q = q.cwiseMax(model.lower_limits()).cwiseMin(model.upper_limits());
  }
  return false;
}

/// The reference: seeds drawn, seeds that reached the target, the best lambda_h (kg) and its
/// configuration (rad).
template <int N>
struct RandomSeedReference {
  int seeds = 0;
  int reached = 0;
  double best_directional_inertia = 0.0;
  Eigen::Matrix<double, N, 1> best_q = Eigen::Matrix<double, N, 1>::Zero();
};

/// `seeds` configurations drawn uniformly within the joint limits from std::mt19937_64(rng_seed).
template <class Robot>
RandomSeedReference<Robot::kDof> random_seed_reference(const Model<Robot>& model,
                                                       const Eigen::Vector3d& target,
                                                       const Eigen::Vector3d& h, int seeds,
                                                       unsigned rng_seed) {
  Data<Robot> data(model);
  std::mt19937_64 rng(rng_seed);
  RandomSeedReference<Robot::kDof> r;
  r.seeds = seeds;
  for (int seed = 0; seed < seeds; ++seed) {
    typename Robot::JointVector q;
    for (int i = 0; i < Robot::kDof; ++i) {
      std::uniform_real_distribution<double> d(model.lower_limits()(i), model.upper_limits()(i));
      q(i) = d(rng);
    }
    if (!plain_ik(model, target, q)) continue;
    ++r.reached;
    if (compute_directional_inertia(model, data, q, h) != Status::kOk) {
      throw std::runtime_error("random_seed_reference: lambda_h failed at seed " +
                               std::to_string(seed));
    }
    if (data.directional_inertia > r.best_directional_inertia) {
      r.best_directional_inertia = data.directional_inertia;
      r.best_q = q;
    }
  }
  return r;
}

/// The CSV file: a header line, then seeds,reached,lambda_h,q1..qN (full precision).
template <int N>
void write_reference(const std::string& path, const RandomSeedReference<N>& r) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << "seeds,reached,lambda_h_kg";
  for (int i = 1; i <= N; ++i) out << ",q" << i << "_rad";
  out << "\n";
  out.precision(17);
  out << r.seeds << "," << r.reached << "," << r.best_directional_inertia;
  for (int i = 0; i < N; ++i) out << "," << r.best_q(i);
  out << "\n";
  if (!out) throw std::runtime_error("cannot write " + path);
}

template <int N>
RandomSeedReference<N> read_reference(const std::string& path) {
  std::ifstream in(path);
  std::string header, row;
  if (!std::getline(in, header) || !std::getline(in, row)) {
    throw std::runtime_error(path + ": expected a header line and one row");
  }
  for (char& c : row) {
    if (c == ',') c = ' ';
  }
  std::istringstream fields(row);
  RandomSeedReference<N> r;
  fields >> r.seeds >> r.reached >> r.best_directional_inertia;
  for (int i = 0; i < N; ++i) fields >> r.best_q(i);
  std::string rest;
  if (!fields || (fields >> rest)) {
    throw std::runtime_error(path + ": expected " + std::to_string(3 + N) + " numbers in the row");
  }
  return r;
}

}  // namespace hitflux::test

// Closed-form partial derivatives of the translational mobility
// A(q) = J_v(q) M(q)^-1 J_v(q)^T contracted with joint-rate vectors, in O(N)
// per vector instead of forming dJ/dq_k and dM/dq_k (N^2 and N^3 entries).
//
// Perturbing q_k moves every link j >= k rigidly: a rotation about joint k's
// axis (revolute) or a translation along it (prismatic). With that, for a
// joint-rate vector y and base-frame axes z_i, joint origins p_i, tool point p_t:
//
//   dJ_v/dq_k y = omega_k(y) x J_v,k + [k revolute] z_k x sum_{i>k} y_i J_v,i
//
// and, with omega_{k-1}, u_k = velocity of the point p_k carried by link k-1,
// P_k and H_k the total linear momentum and the angular momentum about p_k of
// links k..N-1 (all at rates y), the kinetic energy T = 1/2 y^T M y obeys
//
//   dT/dq_k = u_k . (z_k x P_k) + omega_{k-1} . (z_k x H_k)   (revolute)
//   dT/dq_k = omega_{k-1} . (z_k x P_k)                         (prismatic).
//
// Polarising the second (a bilinear form in two rate vectors) gives
// y_a^T dM/dq_k y_b. Both are checked in the tests against the generated
// dM/dq_k and dJ/dq_k to round-off.
#pragma once

#include "hitflux/algorithms/kinematics.hpp"

namespace hitflux::algorithms {

/// For the C columns y_b of Y (N x C) and every joint k:
///   jacobian_term[k] (3 x C) = dJ_v/dq_k Y,
///   mass_term[k]     (C x C) = Y^T dM/dq_k Y,
/// from the base-frame poses of forward_kinematics.
template <typename S, int N, int C>
void mobility_derivative_terms(const ChainModel<N>& chain, const ChainPoses<S, N>& poses,
                               const Eigen::Matrix<S, N, C>& Y,
                               std::array<Eigen::Matrix<S, 3, C>, N>& jacobian_term,
                               std::array<Eigen::Matrix<S, C, C>, N>& mass_term) {
  // Base-frame geometry of joints and links.
  std::array<Vec3<S>, N> z, jv, screw_moment, com;
  std::array<Mat3<S>, N> inertia;
  std::array<bool, N> revolute;
  std::array<S, N> mass;
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
    const JointData& j = chain.joints[i];
    revolute[i] = j.type == JointType::kRevolute;
    z[i] = poses.rotation[i] * constant_vector<S>(j.axis);
    const Vec3<S>& p = poses.translation[i];
    jv[i] = revolute[i] ? Vec3<S>(z[i].cross(Vec3<S>(poses.tool_translation - p))) : z[i];
    // Velocity field of joint i at unit rate: v(x) = z_i x x + screw_moment_i (revolute).
    screw_moment[i] = revolute[i] ? Vec3<S>(p.cross(z[i])) : z[i];
    com[i] = p + poses.rotation[i] * constant_vector<S>(j.com);
    Mat3<S> Ic;
    Ic << S(j.inertia[0]), S(j.inertia[1]), S(j.inertia[2]), S(j.inertia[1]), S(j.inertia[3]),
        S(j.inertia[4]), S(j.inertia[2]), S(j.inertia[4]), S(j.inertia[5]);
    inertia[i] = poses.rotation[i] * Ic * poses.rotation[i].transpose();
    mass[i] = S(j.mass);
  }

  // Per column: link angular velocities, the velocity of each joint origin as a
  // point of the parent link, and the momenta of the subchains.
  std::array<std::array<Vec3<S>, C>, N> omega_parent, origin_velocity, z_cross_p, z_cross_h;
  for (int b = 0; b < C; ++b) {
    const auto ub = static_cast<std::size_t>(b);
    std::array<Vec3<S>, N> omega,
        nu;  // spatial velocity of link i (angular, linear at base origin)
    Vec3<S> w = Vec3<S>::Zero();
    Vec3<S> n = Vec3<S>::Zero();
    for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
      omega_parent[i][ub] = w;
      origin_velocity[i][ub] = w.cross(poses.translation[i]) + n;
      const S yi = Y(static_cast<int>(i), b);
      if (revolute[i]) w = w + z[i] * yi;
      n = n + screw_moment[i] * yi;
      omega[i] = w;
      nu[i] = n;
    }
    Vec3<S> linear_momentum = Vec3<S>::Zero();
    Vec3<S> angular_momentum = Vec3<S>::Zero();  // about the base origin
    Vec3<S> suffix_velocity = Vec3<S>::Zero();   // sum_{i>k} y_i J_v,i
    for (int k = N - 1; k >= 0; --k) {
      const auto uk = static_cast<std::size_t>(k);
      const Vec3<S> com_velocity = omega[uk].cross(com[uk]) + nu[uk];
      const Vec3<S> momentum = com_velocity * mass[uk];
      linear_momentum = linear_momentum + momentum;
      angular_momentum = angular_momentum + com[uk].cross(momentum) + inertia[uk] * omega[uk];
      const Vec3<S> about_joint = angular_momentum - poses.translation[uk].cross(linear_momentum);
      z_cross_p[uk][ub] = z[uk].cross(linear_momentum);
      z_cross_h[uk][ub] = z[uk].cross(about_joint);
      Vec3<S> djv = omega[uk].cross(jv[uk]);
      if (revolute[uk]) djv = djv + z[uk].cross(suffix_velocity);
      jacobian_term[uk].col(b) = djv;
      suffix_velocity = suffix_velocity + jv[uk] * Y(k, b);
    }
  }

  for (std::size_t k = 0; k < static_cast<std::size_t>(N); ++k) {
    // half_bilinear(a, b) + half_bilinear(b, a) = y_a^T dM/dq_k y_b.
    auto half_bilinear = [&](std::size_t a, std::size_t b) -> S {
      if (revolute[k]) {
        return S(origin_velocity[k][a].dot(z_cross_p[k][b]) +
                 omega_parent[k][a].dot(z_cross_h[k][b]));
      }
      return S(omega_parent[k][a].dot(z_cross_p[k][b]));
    };
    for (int a = 0; a < C; ++a) {
      for (int b = a; b < C; ++b) {
        const auto ua = static_cast<std::size_t>(a);
        const auto ub = static_cast<std::size_t>(b);
        mass_term[k](a, b) = half_bilinear(ua, ub) + half_bilinear(ub, ua);
        mass_term[k](b, a) = mass_term[k](a, b);
      }
    }
  }
}

}  // namespace hitflux::algorithms

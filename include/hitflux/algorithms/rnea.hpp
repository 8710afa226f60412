// Recursive Newton-Euler inverse dynamics (Luh, Walker and Paul 1980) in local
// link frames, for any scalar type. Gravity enters as an upward acceleration of
// the base.
#pragma once

#include "hitflux/algorithms/crba.hpp"

namespace hitflux::algorithms {

/// Joint torques tau (N) = M(q) qdd + C(q, qd) qd + g(q) for q, qd, qdd (N each),
/// with the chain's gravity vector; no external wrenches.
template <typename S, int N>
void inverse_dynamics(const ChainModel<N>& chain, const JointTransforms<S, N>& X,
                      const VecN<S, N>& qd, const VecN<S, N>& qdd, VecN<S, N>& tau) {
  std::array<Vec3<S>, N> force;
  std::array<Vec3<S>, N> moment;
  Vec3<S> omega_parent = Vec3<S>::Zero();
  Vec3<S> alpha_parent = Vec3<S>::Zero();
  Vec3<S> accel_parent = -constant_vector<S>(chain.gravity);
  for (int i = 0; i < N; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Mat3<S> Rt = X.rotation[k].transpose();
    const Vec3<S>& p = X.translation[k];
    const Vec3<S> axis = constant_vector<S>(chain.joints[k].axis);
    Vec3<S> omega = Rt * omega_parent;
    Vec3<S> alpha = Rt * alpha_parent;
    Vec3<S> accel = Rt * Vec3<S>(accel_parent + alpha_parent.cross(p) +
                                 omega_parent.cross(omega_parent.cross(p)));
    if (chain.joints[k].type == JointType::kRevolute) {
      const Vec3<S> joint_rate = axis * qd(i);
      alpha += omega.cross(joint_rate) + axis * qdd(i);
      omega += joint_rate;
    } else {
      const Vec3<S> joint_rate = axis * qd(i);
      accel += S(2) * omega.cross(joint_rate) + axis * qdd(i);
    }
    const BodyInertia<S> b = link_inertia<S>(chain, i);
    force[k] = accel * b.mass + alpha.cross(b.moment) + omega.cross(omega.cross(b.moment));
    moment[k] = b.inertia * alpha + omega.cross(Vec3<S>(b.inertia * omega)) + b.moment.cross(accel);
    omega_parent = omega;
    alpha_parent = alpha;
    accel_parent = accel;
  }
  for (int i = N - 1; i >= 0; --i) {
    const auto k = static_cast<std::size_t>(i);
    if (i + 1 < N) {
      const Vec3<S> f_child = X.rotation[k + 1] * force[k + 1];
      force[k] += f_child;
      moment[k] += X.rotation[k + 1] * moment[k + 1] + X.translation[k + 1].cross(f_child);
    }
    const Vec3<S> axis = constant_vector<S>(chain.joints[k].axis);
    tau(i) = chain.joints[k].type == JointType::kRevolute ? S(axis.dot(moment[k]))
                                                          : S(axis.dot(force[k]));
  }
}

}  // namespace hitflux::algorithms

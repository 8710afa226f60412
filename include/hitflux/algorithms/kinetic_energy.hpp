// Kinetic energy of a serial chain, T = 1/2 qd^T M(q) qd, from the O(N)
// velocity recursion, for any scalar type. Its gradient in q (one reverse pass)
// gives qd^T (dM/dq_k) qd for all k at once.
#pragma once

#include "hitflux/algorithms/crba.hpp"
#include "hitflux/algorithms/kinematics.hpp"

namespace hitflux::algorithms {

/// T (J) from link velocities vel (from link_velocities).
template <typename S, int N>
S kinetic_energy(const ChainModel<N>& chain, const ChainVelocities<S, N>& vel) {
  S twice_energy = S(0);
  for (int i = 0; i < N; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const BodyInertia<S> b = link_inertia<S>(chain, i);
    const Vec3<S>& w = vel.angular[k];
    const Vec3<S>& v = vel.linear[k];
    twice_energy = twice_energy + b.mass * v.dot(v) + S(2) * v.dot(w.cross(b.moment)) +
                   w.dot(Vec3<S>(b.inertia * w));
  }
  return S(0.5) * twice_energy;
}

/// Linear velocity (3) of the tool point in the base frame, from link velocities
/// and base-frame poses: J_v(q) qd.
template <typename S, int N>
Vec3<S> tool_linear_velocity(const ChainModel<N>& chain, const ChainPoses<S, N>& poses,
                             const ChainVelocities<S, N>& vel) {
  const auto last = static_cast<std::size_t>(N - 1);
  const Vec3<S> local =
      vel.linear[last] + vel.angular[last].cross(constant_vector<S>(chain.tool.translation));
  return poses.rotation[last] * local;
}

}  // namespace hitflux::algorithms

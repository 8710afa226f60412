// Composite-rigid-body algorithm (Featherstone, "Rigid Body Dynamics
// Algorithms", 2008, sec. 6.2) in local link frames, for any scalar type.
// Working in local frames makes M(i, j) depend only on q(j+1..N-1), which the
// symbolic generator turns into structural zeros of dM/dq.
#pragma once

#include "hitflux/algorithms/joint_transforms.hpp"

namespace hitflux::algorithms {

/// Mass properties of a body about the origin of the frame they are expressed in.
template <typename S>
struct BodyInertia {
  S mass;           ///< kg
  Vec3<S> moment;   ///< kg m, first moment mass * com
  Mat3<S> inertia;  ///< kg m^2, about the frame origin
};

/// Link i's own inertia about its frame origin (parallel-axis theorem).
template <typename S, int N>
BodyInertia<S> link_inertia(const ChainModel<N>& chain, int i) {
  const JointData& j = chain.joints[static_cast<std::size_t>(i)];
  BodyInertia<S> b;
  b.mass = S(j.mass);
  const Eigen::Vector3d c(j.com[0], j.com[1], j.com[2]);
  Eigen::Matrix3d Ic;
  Ic << j.inertia[0], j.inertia[1], j.inertia[2], j.inertia[1], j.inertia[3], j.inertia[4],
      j.inertia[2], j.inertia[4], j.inertia[5];
  const Eigen::Matrix3d Io =
      Ic + j.mass * (c.dot(c) * Eigen::Matrix3d::Identity() - c * c.transpose());
  const Eigen::Vector3d h = j.mass * c;
  b.moment = Vec3<S>(S(h.x()), S(h.y()), S(h.z()));
  for (int r = 0; r < 3; ++r) {
    for (int col = 0; col < 3; ++col) b.inertia(r, col) = S(Io(r, col));
  }
  return b;
}

/// Expresses body inertia b (given in a child frame) in the parent frame, with
/// x_parent = R x_child + p.
template <typename S>
BodyInertia<S> to_parent(const BodyInertia<S>& b, const Mat3<S>& R, const Vec3<S>& p) {
  BodyInertia<S> out;
  out.mass = b.mass;
  const Vec3<S> h = R * b.moment;
  out.moment = h + p * b.mass;
  const Mat3<S> P = skew<S>(p);
  const Mat3<S> H = skew<S>(h);
  out.inertia = R * b.inertia * R.transpose() - P * H - H * P - b.mass * (P * P);
  return out;
}

/// Joint-space mass matrix M(q) (N x N, symmetric) from the joint transforms X.
template <typename S, int N>
void mass_matrix(const ChainModel<N>& chain, const JointTransforms<S, N>& X,
                 Eigen::Matrix<S, N, N>& M) {
  std::array<BodyInertia<S>, N> composite;
  for (int i = 0; i < N; ++i) composite[static_cast<std::size_t>(i)] = link_inertia<S>(chain, i);
  for (int i = N - 1; i > 0; --i) {
    const auto k = static_cast<std::size_t>(i);
    const BodyInertia<S> up = to_parent(composite[k], X.rotation[k], X.translation[k]);
    auto& parent = composite[k - 1];
    parent.mass = parent.mass + up.mass;
    parent.moment = parent.moment + up.moment;
    parent.inertia = parent.inertia + up.inertia;
  }
  for (int i = N - 1; i >= 0; --i) {
    const auto k = static_cast<std::size_t>(i);
    const Vec3<S> axis = constant_vector<S>(chain.joints[k].axis);
    const BodyInertia<S>& c = composite[k];
    // Spatial force (moment n about the origin, force f) needed to give the
    // composite body i the unit motion of joint i.
    Vec3<S> n;
    Vec3<S> f;
    if (chain.joints[k].type == JointType::kRevolute) {
      n = c.inertia * axis;
      f = axis.cross(c.moment);
    } else {
      n = c.moment.cross(axis);
      f = axis * c.mass;
    }
    auto project = [&](int j) -> S {
      const auto jk = static_cast<std::size_t>(j);
      const Vec3<S> aj = constant_vector<S>(chain.joints[jk].axis);
      return chain.joints[jk].type == JointType::kRevolute ? S(aj.dot(n)) : S(aj.dot(f));
    };
    M(i, i) = project(i);
    for (int j = i; j > 0; --j) {
      const auto jk = static_cast<std::size_t>(j);
      f = X.rotation[jk] * f;
      n = X.rotation[jk] * n + X.translation[jk].cross(f);
      M(j - 1, i) = project(j - 1);
      M(i, j - 1) = M(j - 1, i);
    }
  }
}

}  // namespace hitflux::algorithms

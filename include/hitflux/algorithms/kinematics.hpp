// Forward kinematics and the geometric Jacobian at the tool point, for any
// scalar type.
#pragma once

#include "hitflux/algorithms/joint_transforms.hpp"

namespace hitflux::algorithms {

/// Poses of every link frame and of the tool frame in the base frame.
template <typename S, int N>
struct ChainPoses {
  std::array<Mat3<S>, N> rotation;     ///< base_R_link i
  std::array<Vec3<S>, N> translation;  ///< m, origin of link i (on joint i's axis)
  Mat3<S> tool_rotation;               ///< base_R_tool
  Vec3<S> tool_translation;            ///< m, tool point
};

/// Composes the joint transforms X (from joint_transforms) into base-frame poses.
template <typename S, int N>
void forward_kinematics(const ChainModel<N>& chain, const JointTransforms<S, N>& X,
                        ChainPoses<S, N>& poses) {
  for (std::size_t i = 0; i < static_cast<std::size_t>(N); ++i) {
    if (i == 0) {
      poses.rotation[0] = X.rotation[0];
      poses.translation[0] = X.translation[0];
    } else {
      poses.rotation[i] = poses.rotation[i - 1] * X.rotation[i];
      poses.translation[i] = poses.translation[i - 1] + poses.rotation[i - 1] * X.translation[i];
    }
  }
  const auto last = static_cast<std::size_t>(N - 1);
  poses.tool_rotation = poses.rotation[last] * constant_rotation<S>(chain.tool.rotation);
  poses.tool_translation =
      poses.translation[last] + poses.rotation[last] * constant_vector<S>(chain.tool.translation);
}

/// Geometric Jacobian (6 x N) of the tool point in the base frame, rows
/// [linear velocity; angular velocity], from base-frame poses.
template <typename S, int N>
void tool_jacobian(const ChainModel<N>& chain, const ChainPoses<S, N>& poses,
                   Eigen::Matrix<S, 6, N>& J) {
  for (int i = 0; i < N; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Vec3<S> axis = poses.rotation[k] * constant_vector<S>(chain.joints[k].axis);
    if (chain.joints[k].type == JointType::kRevolute) {
      J.template block<3, 1>(0, i) =
          axis.cross(Vec3<S>(poses.tool_translation - poses.translation[k]));
      J.template block<3, 1>(3, i) = axis;
    } else {
      J.template block<3, 1>(0, i) = axis;
      J.template block<3, 1>(3, i) = Vec3<S>::Zero();
    }
  }
}

/// Link velocities in each link's own frame for joint rates qd (N): angular
/// velocity omega[i] and linear velocity v[i] of link i's origin.
template <typename S, int N>
struct ChainVelocities {
  std::array<Vec3<S>, N> angular;
  std::array<Vec3<S>, N> linear;
};

/// Forward velocity recursion in local frames (O(N)).
template <typename S, int N>
void link_velocities(const ChainModel<N>& chain, const JointTransforms<S, N>& X,
                     const VecN<S, N>& qd, ChainVelocities<S, N>& vel) {
  Vec3<S> omega_parent = Vec3<S>::Zero();
  Vec3<S> v_parent = Vec3<S>::Zero();
  for (int i = 0; i < N; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Mat3<S> Rt = X.rotation[k].transpose();
    const Vec3<S> axis = constant_vector<S>(chain.joints[k].axis);
    Vec3<S> omega = Rt * omega_parent;
    Vec3<S> v = Rt * Vec3<S>(v_parent + omega_parent.cross(X.translation[k]));
    if (chain.joints[k].type == JointType::kRevolute) {
      omega += axis * qd(i);
    } else {
      v += axis * qd(i);
    }
    vel.angular[k] = omega;
    vel.linear[k] = v;
    omega_parent = omega;
    v_parent = v;
  }
}

}  // namespace hitflux::algorithms

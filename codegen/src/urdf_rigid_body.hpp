// Rigid-body geometry for the URDF front end: URDF roll-pitch-yaw rotations,
// composition of fixed transforms, and re-expression and merging of mass
// properties (lumping rigidly attached links into one body).
#pragma once

#include <Eigen/Core>

#include "chain_description.hpp"

namespace hitflux::codegen {

/// Pose of a child frame in a parent frame: a point with child coordinates p
/// has parent coordinates rotation * p + translation (m).
struct RigidTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  /// Pose of `child_in_this`'s frame in this transform's parent frame.
  RigidTransform operator*(const RigidTransform& child_in_this) const {
    return {rotation * child_in_this.rotation, rotation * child_in_this.translation + translation};
  }
};

/// URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll), angles in rad (fixed-axis
/// X-Y-Z rotations applied in that order).
Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& roll_pitch_yaw);

/// Mass properties given in a body frame B, re-expressed in a frame F where
/// `body_in_frame` is B's pose in F. The mass is unchanged, the centre of mass
/// is moved and the inertia about the centre of mass is rotated (R I R^T).
LumpedInertial express_in_frame(const LumpedInertial& body, const RigidTransform& body_in_frame);

/// Mass properties of two bodies, both expressed in the same frame, welded
/// together: total mass, mass-weighted centre of mass, and inertia about the
/// combined centre of mass by the parallel-axis theorem. Total mass must be > 0.
LumpedInertial combine_inertials(const LumpedInertial& a, const LumpedInertial& b);

/// Eigenvalues of a symmetric 3x3 inertia tensor (kg m^2), ascending.
Eigen::Vector3d principal_moments(const Eigen::Matrix3d& inertia);

}  // namespace hitflux::codegen

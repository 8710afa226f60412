#include "urdf_rigid_body.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace hitflux::codegen {

Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& roll_pitch_yaw) {
  return (Eigen::AngleAxisd(roll_pitch_yaw.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(roll_pitch_yaw.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_pitch_yaw.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

LumpedInertial express_in_frame(const LumpedInertial& body, const RigidTransform& body_in_frame) {
  LumpedInertial out;
  out.mass = body.mass;
  out.com = body_in_frame.rotation * body.com + body_in_frame.translation;
  out.inertia = body_in_frame.rotation * body.inertia * body_in_frame.rotation.transpose();
  return out;
}

namespace {

// Inertia of a point mass m at offset d from the reference point: m (|d|^2 E - d d^T).
Eigen::Matrix3d point_mass_inertia(double mass, const Eigen::Vector3d& offset) {
  return mass * (offset.squaredNorm() * Eigen::Matrix3d::Identity() - offset * offset.transpose());
}

}  // namespace

LumpedInertial combine_inertials(const LumpedInertial& a, const LumpedInertial& b) {
  LumpedInertial out;
  out.mass = a.mass + b.mass;
  out.com = (a.mass * a.com + b.mass * b.com) / out.mass;
  out.inertia = a.inertia + point_mass_inertia(a.mass, a.com - out.com) + b.inertia +
                point_mass_inertia(b.mass, b.com - out.com);
  out.inertia = 0.5 * (out.inertia + out.inertia.transpose()).eval();
  return out;
}

Eigen::Vector3d principal_moments(const Eigen::Matrix3d& inertia) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(inertia, Eigen::EigenvaluesOnly);
  return solver.eigenvalues();
}

}  // namespace hitflux::codegen

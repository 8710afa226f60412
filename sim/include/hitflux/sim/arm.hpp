// The arm in ODE, rebuilt from a generated robot's chain constants
// (Robot::chain(): joint origins, axes, limits, lumped link inertials, tool
// offset) with no URDF parser: one body per moving link, centred on the link's
// centre of mass, a hinge (or slider) per joint with its position limits, the
// first joint attached to the static world (fixed base), and the hitting block
// as a box geom centred on the tool point in tool axes. Its mass is already
// lumped into the last link by the generator, so the geom carries none.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "hitflux/chain_model.hpp"
#include "hitflux/sim/environment.hpp"

namespace hitflux::sim {

struct StrikerSpec {
  enum class Shape : std::uint8_t {
    kBlock,   ///< box of `size`: the real block; a tilted face touches at an edge, off the box's
              ///< centre
    kSphere,  ///< sphere of `radius`: the paper's point contact through the object's centre
              ///< (Section III-B)
  };
  Shape shape = Shape::kBlock;
  Eigen::Vector3d size{0.06, 0.06, 0.05};  ///< m, in tool-frame axes, centred on the tool point
  double radius = 0.03;                    ///< m
  /// Block only: the struck face's outward normal in the tool frame (unit). When
  /// set, the controller keeps that face square to h (its face_axis).
  std::optional<Eigen::Vector3d> face_axis;
};

/// Link frames of a chain at q: what the bodies, anchors and axes are placed by.
template <int N>
struct ChainPose {
  std::array<Eigen::Isometry3d, N> joint;  ///< joint frame (before the joint motion), base frame
  std::array<Eigen::Isometry3d, N> link;   ///< moving link frame, base frame
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
};

inline Eigen::Isometry3d to_isometry(const FrameData& f) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(f.rotation.data());
  T.translation() = Eigen::Vector3d(f.translation[0], f.translation[1], f.translation[2]);
  return T;
}

inline Eigen::Vector3d to_vector(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

template <int N, class JointVector>
ChainPose<N> chain_pose(const ChainModel<N>& chain, const JointVector& q) {
  ChainPose<N> pose;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < N; ++i) {
    const JointData& j = chain.joints[static_cast<std::size_t>(i)];
    T = T * to_isometry(j.origin);
    pose.joint[static_cast<std::size_t>(i)] = T;
    const Eigen::Vector3d axis = to_vector(j.axis);
    if (j.type == JointType::kRevolute) {
      T = T * Eigen::AngleAxisd(q(i), axis);
    } else {
      T = T * Eigen::Translation3d(q(i) * axis);
    }
    pose.link[static_cast<std::size_t>(i)] = T;
  }
  pose.tool = T * to_isometry(chain.tool);
  return pose;
}

template <class Robot>
class Arm {
 public:
  static constexpr int N = Robot::kDof;
  using JointVector = typename Robot::JointVector;

  /// Builds the arm at q = 0 (where ODE's joint positions read zero), then
  /// moves it to q0 at rest.
  Arm(Environment& env, const StrikerSpec& striker, const JointVector& q0) {
    const ChainModel<N>& chain = Robot::chain();
    const ChainPose<N> zero = chain_pose(chain, JointVector::Zero().eval());
    for (int i = 0; i < N; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const JointData& j = chain.joints[k];
      if (!(j.mass > 0.0)) {
        throw std::invalid_argument("Arm: link of joint '" + std::string(j.name) + "' has mass " +
                                    std::to_string(j.mass) + " kg; ODE needs > 0");
      }
      bodies_[k] = dBodyCreate(env.world());
      dMass m;
      // Inertia about the centre of mass in link axes (chain order xx xy xz yy yz zz).
      dMassSetParameters(&m, j.mass, 0, 0, 0, j.inertia[0], j.inertia[3], j.inertia[5],
                         j.inertia[1], j.inertia[2], j.inertia[4]);
      dBodySetMass(bodies_[k], &m);
      dBodySetAutoDisableFlag(bodies_[k], 0);
      const Eigen::Vector3d anchor = zero.joint[k].translation();
      const Eigen::Vector3d axis = zero.joint[k].linear() * to_vector(j.axis);
      place_body(k, zero.link[k]);
      const dBodyID parent = i == 0 ? nullptr : bodies_[k - 1];
      if (j.type == JointType::kRevolute) {
        joints_[k] = dJointCreateHinge(env.world(), nullptr);
        dJointAttach(joints_[k], bodies_[k], parent);
        dJointSetHingeAnchor(joints_[k], anchor.x(), anchor.y(), anchor.z());
        dJointSetHingeAxis(joints_[k], axis.x(), axis.y(), axis.z());
      } else {
        joints_[k] = dJointCreateSlider(env.world(), nullptr);
        dJointAttach(joints_[k], bodies_[k], parent);
        dJointSetSliderAxis(joints_[k], axis.x(), axis.y(), axis.z());
      }
      if (std::isfinite(j.lower)) set_param(i, dParamLoStop, j.lower);
      if (std::isfinite(j.upper)) set_param(i, dParamHiStop, j.upper);
    }
    // Tool point relative to the last body's origin (its centre of mass), body axes.
    const JointData& last = chain.joints[N - 1];
    tool_offset_ = to_isometry(chain.tool).translation() - to_vector(last.com);
    striker_ = striker.shape == StrikerSpec::Shape::kBlock
                   ? dCreateBox(env.space(), striker.size.x(), striker.size.y(), striker.size.z())
                   : dCreateSphere(env.space(), striker.radius);
    dGeomSetBody(striker_, bodies_[N - 1]);
    dGeomSetOffsetPosition(striker_, tool_offset_.x(), tool_offset_.y(), tool_offset_.z());
    dMatrix3 R;
    to_ode_rotation(to_isometry(chain.tool).linear(), R);
    dGeomSetOffsetRotation(striker_, R);
    env.set_striker(striker_);
    set_state(q0, JointVector::Zero());
  }
  Arm(const Arm&) = delete;
  Arm& operator=(const Arm&) = delete;

  /// Places every body at the pose and rigid-body velocity of joint state (q, qd).
  void set_state(const JointVector& q, const JointVector& qd) {
    const ChainModel<N>& chain = Robot::chain();
    const ChainPose<N> pose = chain_pose(chain, q);
    std::array<Eigen::Vector3d, N> anchor, axis;
    for (int i = 0; i < N; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const JointData& j = chain.joints[k];
      anchor[k] = pose.joint[k].translation();
      axis[k] = pose.joint[k].linear() * to_vector(j.axis);
      place_body(k, pose.link[k]);
      const Eigen::Vector3d com = from_ode(dBodyGetPosition(bodies_[k]));
      Eigen::Vector3d v = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
      for (int p = 0; p <= i; ++p) {
        const auto r = static_cast<std::size_t>(p);
        if (chain.joints[r].type == JointType::kRevolute) {
          w += axis[r] * qd(p);
          v += axis[r].cross(com - anchor[r]) * qd(p);
        } else {
          v += axis[r] * qd(p);
        }
      }
      dBodySetLinearVel(bodies_[k], v.x(), v.y(), v.z());
      dBodySetAngularVel(bodies_[k], w.x(), w.y(), w.z());
    }
  }

  JointVector positions() const {
    JointVector q;
    for (int i = 0; i < N; ++i) {
      const dJointID j = joints_[static_cast<std::size_t>(i)];
      q(i) = revolute(i) ? dJointGetHingeAngle(j) : dJointGetSliderPosition(j);
    }
    return q;
  }
  JointVector velocities() const {
    JointVector qd;
    for (int i = 0; i < N; ++i) {
      const dJointID j = joints_[static_cast<std::size_t>(i)];
      qd(i) = revolute(i) ? dJointGetHingeAngleRate(j) : dJointGetSliderPositionRate(j);
    }
    return qd;
  }

  /// Joint torques (forces for sliders) for the next step; ODE clears them after it.
  void apply_torques(const JointVector& tau) {
    for (int i = 0; i < N; ++i) {
      const dJointID j = joints_[static_cast<std::size_t>(i)];
      if (revolute(i)) {
        dJointAddHingeTorque(j, tau(i));
      } else {
        dJointAddSliderForce(j, tau(i));
      }
    }
  }

  /// Joint velocity motors: each joint is driven to qd_target with at most
  /// max_effort (N m or N). Zero max_effort releases the motors.
  void set_velocity_motors(const JointVector& qd_target, const JointVector& max_effort) {
    for (int i = 0; i < N; ++i) {
      set_param(i, dParamVel, qd_target(i));
      set_param(i, dParamFMax, max_effort(i));
    }
  }

  Eigen::Vector3d tool_position() const {
    dVector3 p;
    dBodyGetRelPointPos(bodies_[N - 1], tool_offset_.x(), tool_offset_.y(), tool_offset_.z(), p);
    return from_ode(p);
  }
  Eigen::Vector3d tool_velocity() const {
    dVector3 v;
    dBodyGetRelPointVel(bodies_[N - 1], tool_offset_.x(), tool_offset_.y(), tool_offset_.z(), v);
    return from_ode(v);
  }
  Eigen::Matrix3d tool_rotation() const {
    return from_ode_rotation(dBodyGetRotation(bodies_[N - 1])) *
           to_isometry(Robot::chain().tool).linear();
  }
  dBodyID body(int i) const { return bodies_[static_cast<std::size_t>(i)]; }
  dGeomID striker() const { return striker_; }

 private:
  static bool revolute(int i) {
    return Robot::chain().joints[static_cast<std::size_t>(i)].type == JointType::kRevolute;
  }
  void set_param(int i, int parameter, double value) {
    const dJointID j = joints_[static_cast<std::size_t>(i)];
    if (revolute(i)) {
      dJointSetHingeParam(j, parameter, value);
    } else {
      dJointSetSliderParam(j, parameter, value);
    }
  }
  /// Body origin at the link's centre of mass, body axes = link axes.
  void place_body(std::size_t k, const Eigen::Isometry3d& link) {
    const Eigen::Vector3d com = link * to_vector(Robot::chain().joints[k].com);
    dBodySetPosition(bodies_[k], com.x(), com.y(), com.z());
    dMatrix3 R;
    to_ode_rotation(link.linear(), R);
    dBodySetRotation(bodies_[k], R);
  }

  std::array<dBodyID, N> bodies_{};
  std::array<dJointID, N> joints_{};
  dGeomID striker_ = nullptr;
  Eigen::Vector3d tool_offset_ = Eigen::Vector3d::Zero();
};

}  // namespace hitflux::sim

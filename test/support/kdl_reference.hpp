// Independent orocos-KDL reference for the kinematics and dynamics of a serial chain read
// from a URDF. Tests cross-check the generated code against it and benchmarks use it as the
// "KDL" side, so every per-call method reuses solvers and buffers built in the constructor.
//
// Units: SI throughout (m, rad, kg, s, N, N m). Joint vectors have dof() entries, ordered base
// to tip. Task-space quantities are expressed in the base link frame with the tool point as
// reference point; twist-like rows are ordered [v; omega] (linear first, as KDL does).
//
// Each method returning a dynamic-size Eigen type has an overload writing into caller-provided
// storage that does not touch the heap (given inputs and outputs of the right size, e.g.
// fixed-size Eigen::Matrix<double, 7, 1> / Eigen::Matrix<double, 6, 7>); tool_pose and
// translational_task_inertia return fixed-size types and never allocate. Inputs are taken as
// Eigen::Ref<const Eigen::VectorXd> so fixed-size vectors bind without a copy. Size mismatches
// throw std::invalid_argument.
//
// Not thread-safe: the methods write shared internal buffers. Use one instance per thread.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

namespace hitflux::test {

class KdlReference {
 public:
  /// Step of the forward difference in the paper's Algorithm 1, rad.
  static constexpr double kPaperFdStep = 1e-3;

  /// Parses `urdf_path` with kdl_parser (the file's text through kdl_parser::treeFromString,
  /// which unlike treeFromFile survives a file urdfdom rejects), extracts the chain `base_link` ->
  /// `tip_link` with KDL::Tree::getChain and appends a fixed, massless tool segment.
  /// `tool_xyz` (m) and `tool_rpy` (rad, URDF convention R = Rz(yaw) Ry(pitch) Rx(roll)) give
  /// the tool frame in the `tip_link` frame. `gravity` (m/s^2) is expressed in the base frame.
  /// Fixed URDF joints become KDL::Joint::None segments and do not count as degrees of freedom.
  /// getChain keeps only the links on the base-to-tip path; links attached to a chain link
  /// through fixed joints only (side branches such as a sensor, links beyond the tip) have
  /// their inertia added to that chain link with KDL's rigid-body algebra, so the dynamics are
  /// those of the whole rigid assembly. Subtrees behind a movable joint off the path are left
  /// out.
  /// Throws std::runtime_error naming the file and links if the URDF cannot be parsed, a link
  /// is missing, `base_link` is not a proper ancestor of `tip_link`, or the chain has no
  /// movable joint.
  KdlReference(const std::string& urdf_path, const std::string& base_link,
               const std::string& tip_link, const Eigen::Vector3d& tool_xyz,
               const Eigen::Vector3d& tool_rpy,
               const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81));
  ~KdlReference();
  /// A moved-from KdlReference may only be destroyed or assigned to.
  KdlReference(KdlReference&&) noexcept;
  KdlReference& operator=(KdlReference&&) noexcept;
  KdlReference(const KdlReference&) = delete;
  KdlReference& operator=(const KdlReference&) = delete;

  /// Number of movable joints n.
  int dof() const;
  /// URDF names of the n movable joints, base to tip.
  std::vector<std::string> joint_names() const;

  /// base_T_tool at q (n).
  Eigen::Isometry3d tool_pose(const Eigen::Ref<const Eigen::VectorXd>& q);
  void tool_pose(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Isometry3d& out);

  /// Geometric Jacobian, 6 x n, rows [v (m/s); omega (rad/s)] of the tool point in the base
  /// frame per unit joint rate (KDL::ChainJntToJacSolver on the chain ending at the tool).
  Eigen::MatrixXd jacobian(const Eigen::Ref<const Eigen::VectorXd>& q);
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::MatrixXd> out);

  /// Joint-space inertia matrix M(q), n x n, kg m^2 (KDL::ChainDynParam::JntToMass).
  Eigen::MatrixXd mass_matrix(const Eigen::Ref<const Eigen::VectorXd>& q);
  void mass_matrix(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::MatrixXd> out);

  /// Joint torques that hold the chain still against gravity, g(q) = dV/dq, n, N m
  /// (KDL::ChainDynParam::JntToGravity).
  Eigen::VectorXd gravity_torques(const Eigen::Ref<const Eigen::VectorXd>& q);
  void gravity_torques(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> out);

  /// tau = M(q) qdd + C(q, qd) qd + g(q), n, N m, from KDL::ChainIdSolver_RNE with gravity
  /// and no external wrenches. qd in rad/s, qdd in rad/s^2.
  Eigen::VectorXd inverse_dynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& qd,
                                   const Eigen::Ref<const Eigen::VectorXd>& qdd);
  void inverse_dynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qd,
                        const Eigen::Ref<const Eigen::VectorXd>& qdd,
                        Eigen::Ref<Eigen::VectorXd> tau);

  /// Task-space inertia Lambda = (J M^-1 J^T)^-1, 6 x 6, blocks [kg, kg m; kg m, kg m^2].
  /// Throws std::runtime_error if J M^-1 J^T is not numerically positive definite (fewer
  /// than 6 independent task directions: n < 6 or a singular configuration).
  Eigen::MatrixXd task_inertia(const Eigen::Ref<const Eigen::VectorXd>& q);
  void task_inertia(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::MatrixXd> out);

  /// Translational task inertia Lambda_t = (J_t M^-1 J_t^T)^-1, 3 x 3, kg, with J_t the top
  /// three (linear) rows of the Jacobian. Throws std::runtime_error if J_t M^-1 J_t^T is not
  /// numerically positive definite (n < 3 or a positional singularity).
  Eigen::Matrix3d translational_task_inertia(const Eigen::Ref<const Eigen::VectorXd>& q);

  /// The paper's Algorithm 1 evaluated with KDL dynamics: forward-difference gradient of
  /// Lambda_t, n + 1 evaluations of J and M. out[k] (3 x 3, kg/rad) =
  /// (Lambda_t(q + step e_k) - Lambda_t(q)) / step, step in rad. Algorithm 1 as printed
  /// computes (Lambda(q) - Lambda(q + dq)) / dq, the negative of the derivative; this is the
  /// derivative itself. `out` is resized to n, so it allocates only when its size changes.
  void translational_task_inertia_fd_gradient(const Eigen::Ref<const Eigen::VectorXd>& q,
                                              double step, std::vector<Eigen::Matrix3d>& out);
  /// Same with step = kPaperFdStep.
  void translational_task_inertia_fd_gradient(const Eigen::Ref<const Eigen::VectorXd>& q,
                                              std::vector<Eigen::Matrix3d>& out);

 private:
  // KDL solvers keep references to the chain, so chain, solvers and buffers live together on
  // the heap where moving a KdlReference cannot invalidate them; this also keeps KDL and
  // kdl_parser headers out of this header.
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hitflux::test

#include "kdl_reference.hpp"

#include <Eigen/Cholesky>
#include <fstream>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <kdl/segment.hpp>
#include <kdl/solveri.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace hitflux::test {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

[[noreturn]] void throw_size_mismatch(const char* what, Eigen::Index rows, Eigen::Index cols,
                                      Eigen::Index expected_rows, Eigen::Index expected_cols) {
  throw std::invalid_argument("KdlReference: " + std::string(what) + " is " + std::to_string(rows) +
                              " x " + std::to_string(cols) + ", expected " +
                              std::to_string(expected_rows) + " x " +
                              std::to_string(expected_cols));
}

void require_shape(const char* what, Eigen::Index rows, Eigen::Index cols,
                   Eigen::Index expected_rows, Eigen::Index expected_cols) {
  if (rows != expected_rows || cols != expected_cols) {
    throw_size_mismatch(what, rows, cols, expected_rows, expected_cols);
  }
}

void check_kdl(int status, const KDL::SolverI& solver, const char* call) {
  if (status < 0) {
    throw std::runtime_error("KdlReference: " + std::string(call) +
                             " failed: " + solver.strError(status));
  }
}

KDL::Vector to_kdl(const Eigen::Vector3d& v) { return KDL::Vector(v.x(), v.y(), v.z()); }

// True if `ancestor` is on the path from `descendant` (exclusive) up to the tree root.
bool is_proper_ancestor(const KDL::Tree& tree, const std::string& ancestor,
                        const std::string& descendant) {
  const std::string& root = tree.getRootSegment()->first;
  auto it = tree.getSegment(descendant);
  // The root element has no valid parent iterator, so stop by name before following it.
  while (it->first != root) {
    it = GetTreeElementParent(it->second);
    if (it->first == ancestor) return true;
  }
  return false;
}

// Inertia of `element`'s segment plus every segment attached below it through fixed joints
// only, expressed in that segment's frame. Subtrees behind a movable joint are left out.
KDL::RigidBodyInertia rigid_subtree_inertia(const KDL::TreeElementType& element) {
  KDL::RigidBodyInertia total = GetTreeElementSegment(element).getInertia();
  for (const auto& child : GetTreeElementChildren(element)) {
    const KDL::Segment& segment = GetTreeElementSegment(child->second);
    if (segment.getJoint().getType() == KDL::Joint::None) {
      total = total + segment.pose(0.0) * rigid_subtree_inertia(child->second);
    }
  }
  return total;
}

// KDL::Tree::getChain keeps only the segments on the path, so links fixed to a chain link
// off that path (side branches, links beyond the tip) would lose their mass. Adds each such
// rigidly attached subtree to the inertia of the chain segment that carries it.
void lump_rigid_attachments(const KDL::Tree& tree, KDL::Chain& chain) {
  std::set<std::string> on_chain;
  for (const KDL::Segment& segment : chain.segments) on_chain.insert(segment.getName());
  for (KDL::Segment& segment : chain.segments) {
    KDL::RigidBodyInertia inertia = segment.getInertia();
    for (const auto& child : GetTreeElementChildren(tree.getSegment(segment.getName())->second)) {
      const KDL::Segment& attached = GetTreeElementSegment(child->second);
      if (on_chain.count(attached.getName()) == 0 &&
          attached.getJoint().getType() == KDL::Joint::None) {
        inertia = inertia + attached.pose(0.0) * rigid_subtree_inertia(child->second);
      }
    }
    segment.setInertia(inertia);
  }
}

KDL::Chain load_chain(const std::string& urdf_path, const std::string& base_link,
                      const std::string& tip_link, const Eigen::Vector3d& tool_xyz,
                      const Eigen::Vector3d& tool_rpy) {
  const std::string where = " (URDF '" + urdf_path + "')";
  // Same parse as kdl_parser::treeFromFile, which in kdl_parser 1.14 (Debian 12) dereferences
  // a null model, and crashes, when urdfdom rejects or cannot open the file; treeFromString
  // checks for it.
  std::ifstream file(urdf_path, std::ios::binary);
  std::ostringstream xml;
  if (!file || !(xml << file.rdbuf())) {
    throw std::runtime_error("KdlReference: cannot read" + where);
  }
  KDL::Tree tree;
  if (!kdl_parser::treeFromString(xml.str(), tree)) {
    throw std::runtime_error("KdlReference: kdl_parser could not build a KDL tree" + where);
  }
  const auto& segments = tree.getSegments();
  if (tree.getSegment(base_link) == segments.end()) {
    throw std::runtime_error("KdlReference: base link '" + base_link + "' not found" + where);
  }
  if (tree.getSegment(tip_link) == segments.end()) {
    throw std::runtime_error("KdlReference: tip link '" + tip_link + "' not found" + where);
  }
  // KDL::Tree::getChain also accepts tip-to-root and cross-branch paths, whose segments it
  // inverts; such a chain is not the robot's dynamics from a fixed base, so reject it.
  if (!is_proper_ancestor(tree, base_link, tip_link)) {
    throw std::runtime_error("KdlReference: base link '" + base_link +
                             "' is not an ancestor of tip link '" + tip_link + "'" + where);
  }
  KDL::Chain chain;
  if (!tree.getChain(base_link, tip_link, chain)) {
    throw std::runtime_error("KdlReference: KDL::Tree::getChain('" + base_link + "', '" + tip_link +
                             "') failed" + where);
  }
  lump_rigid_attachments(tree, chain);
  // KDL::Rotation::RPY(r, p, y) is Rz(y) Ry(p) Rx(r), the URDF convention.
  const KDL::Frame tip_T_tool(KDL::Rotation::RPY(tool_rpy.x(), tool_rpy.y(), tool_rpy.z()),
                              to_kdl(tool_xyz));
  chain.addSegment(
      KDL::Segment("hitflux_tool", KDL::Joint("hitflux_tool_joint", KDL::Joint::None), tip_T_tool));
  if (chain.getNrOfJoints() == 0) {
    throw std::runtime_error("KdlReference: chain '" + base_link + "' -> '" + tip_link +
                             "' has no movable joint" + where);
  }
  return chain;
}

}  // namespace

struct KdlReference::Impl {
  Impl(const KDL::Chain& chain_in, const Eigen::Vector3d& gravity)
      : chain(chain_in),
        n(chain.getNrOfJoints()),
        fk_solver(chain),
        jac_solver(chain),
        dyn_param(chain, to_kdl(gravity)),
        id_solver(chain, to_kdl(gravity)),
        q(n),
        qd(n),
        qdd(n),
        torques(n),
        jac(n),
        mass(static_cast<int>(n)),
        no_wrenches(chain.getNrOfSegments(), KDL::Wrench::Zero()),
        mass_llt(n),
        minv_jt(n, 6),
        minv_jt_linear(n, 3) {}

  void set(KDL::JntArray& dst, const Eigen::Ref<const Eigen::VectorXd>& src, const char* what) {
    require_shape(what, src.rows(), src.cols(), n, 1);
    dst.data = src;
  }

  // J and the Cholesky factor of M at the configuration in `q`.
  void factor_jacobian_and_mass() {
    check_kdl(jac_solver.JntToJac(q, jac), jac_solver, "ChainJntToJacSolver::JntToJac");
    check_kdl(dyn_param.JntToMass(q, mass), dyn_param, "ChainDynParam::JntToMass");
    mass_llt.compute(mass.data);
    if (mass_llt.info() != Eigen::Success) {
      throw std::runtime_error("KdlReference: M(q) is not positive definite");
    }
  }

  Matrix6d task_inertia() {
    factor_jacobian_and_mass();
    minv_jt = jac.data.transpose();
    mass_llt.solveInPlace(minv_jt);
    Matrix6d inverse_inertia;
    inverse_inertia.noalias() = jac.data * minv_jt;
    task_llt.compute(inverse_inertia);
    if (task_llt.info() != Eigen::Success) {
      throw std::runtime_error(
          "KdlReference: J M^-1 J^T is not positive definite (fewer than 6 independent task "
          "directions)");
    }
    return task_llt.solve(Matrix6d::Identity());
  }

  Eigen::Matrix3d translational_task_inertia() {
    factor_jacobian_and_mass();
    minv_jt_linear = jac.data.topRows<3>().transpose();
    mass_llt.solveInPlace(minv_jt_linear);
    Eigen::Matrix3d inverse_inertia;
    inverse_inertia.noalias() = jac.data.topRows<3>() * minv_jt_linear;
    linear_task_llt.compute(inverse_inertia);
    if (linear_task_llt.info() != Eigen::Success) {
      throw std::runtime_error(
          "KdlReference: J_t M^-1 J_t^T is not positive definite (fewer than 3 independent "
          "translational directions)");
    }
    return linear_task_llt.solve(Eigen::Matrix3d::Identity());
  }

  // Declared first: every solver below holds a reference to it.
  KDL::Chain chain;
  unsigned int n;
  KDL::ChainFkSolverPos_recursive fk_solver;
  KDL::ChainJntToJacSolver jac_solver;
  KDL::ChainDynParam dyn_param;
  KDL::ChainIdSolver_RNE id_solver;
  KDL::JntArray q;
  KDL::JntArray qd;
  KDL::JntArray qdd;
  KDL::JntArray torques;
  KDL::Frame tool_frame;
  KDL::Jacobian jac;
  KDL::JntSpaceInertiaMatrix mass;
  KDL::Wrenches no_wrenches;
  Eigen::LLT<Eigen::MatrixXd> mass_llt;
  Eigen::MatrixXd minv_jt;         // n x 6, M^-1 J^T
  Eigen::MatrixXd minv_jt_linear;  // n x 3, M^-1 J_t^T
  Eigen::LLT<Matrix6d> task_llt;
  Eigen::LLT<Eigen::Matrix3d> linear_task_llt;
};

KdlReference::KdlReference(const std::string& urdf_path, const std::string& base_link,
                           const std::string& tip_link, const Eigen::Vector3d& tool_xyz,
                           const Eigen::Vector3d& tool_rpy, const Eigen::Vector3d& gravity)
    : impl_(std::make_unique<Impl>(load_chain(urdf_path, base_link, tip_link, tool_xyz, tool_rpy),
                                   gravity)) {}

KdlReference::~KdlReference() = default;
KdlReference::KdlReference(KdlReference&&) noexcept = default;
KdlReference& KdlReference::operator=(KdlReference&&) noexcept = default;

int KdlReference::dof() const { return static_cast<int>(impl_->n); }

std::vector<std::string> KdlReference::joint_names() const {
  std::vector<std::string> names;
  names.reserve(impl_->n);
  for (const KDL::Segment& segment : impl_->chain.segments) {
    if (segment.getJoint().getType() != KDL::Joint::None) {
      names.push_back(segment.getJoint().getName());
    }
  }
  return names;
}

Eigen::Isometry3d KdlReference::tool_pose(const Eigen::Ref<const Eigen::VectorXd>& q) {
  Eigen::Isometry3d out;
  tool_pose(q, out);
  return out;
}

void KdlReference::tool_pose(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Isometry3d& out) {
  Impl& d = *impl_;
  d.set(d.q, q, "tool_pose: q");
  check_kdl(d.fk_solver.JntToCart(d.q, d.tool_frame), d.fk_solver,
            "ChainFkSolverPos_recursive::JntToCart");
  out.linear() =
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d.tool_frame.M.data);
  out.translation() = Eigen::Map<const Eigen::Vector3d>(d.tool_frame.p.data);
  out.makeAffine();
}

Eigen::MatrixXd KdlReference::jacobian(const Eigen::Ref<const Eigen::VectorXd>& q) {
  Eigen::MatrixXd out(6, impl_->n);
  jacobian(q, out);
  return out;
}

void KdlReference::jacobian(const Eigen::Ref<const Eigen::VectorXd>& q,
                            Eigen::Ref<Eigen::MatrixXd> out) {
  Impl& d = *impl_;
  d.set(d.q, q, "jacobian: q");
  require_shape("jacobian: output", out.rows(), out.cols(), 6, d.n);
  check_kdl(d.jac_solver.JntToJac(d.q, d.jac), d.jac_solver, "ChainJntToJacSolver::JntToJac");
  out = d.jac.data;
}

Eigen::MatrixXd KdlReference::mass_matrix(const Eigen::Ref<const Eigen::VectorXd>& q) {
  Eigen::MatrixXd out(impl_->n, impl_->n);
  mass_matrix(q, out);
  return out;
}

void KdlReference::mass_matrix(const Eigen::Ref<const Eigen::VectorXd>& q,
                               Eigen::Ref<Eigen::MatrixXd> out) {
  Impl& d = *impl_;
  d.set(d.q, q, "mass_matrix: q");
  require_shape("mass_matrix: output", out.rows(), out.cols(), d.n, d.n);
  check_kdl(d.dyn_param.JntToMass(d.q, d.mass), d.dyn_param, "ChainDynParam::JntToMass");
  out = d.mass.data;
}

Eigen::VectorXd KdlReference::gravity_torques(const Eigen::Ref<const Eigen::VectorXd>& q) {
  Eigen::VectorXd out(impl_->n);
  gravity_torques(q, out);
  return out;
}

void KdlReference::gravity_torques(const Eigen::Ref<const Eigen::VectorXd>& q,
                                   Eigen::Ref<Eigen::VectorXd> out) {
  Impl& d = *impl_;
  d.set(d.q, q, "gravity_torques: q");
  require_shape("gravity_torques: output", out.rows(), out.cols(), d.n, 1);
  check_kdl(d.dyn_param.JntToGravity(d.q, d.torques), d.dyn_param, "ChainDynParam::JntToGravity");
  out = d.torques.data;
}

Eigen::VectorXd KdlReference::inverse_dynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                               const Eigen::Ref<const Eigen::VectorXd>& qd,
                                               const Eigen::Ref<const Eigen::VectorXd>& qdd) {
  Eigen::VectorXd tau(impl_->n);
  inverse_dynamics(q, qd, qdd, tau);
  return tau;
}

void KdlReference::inverse_dynamics(const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const Eigen::Ref<const Eigen::VectorXd>& qd,
                                    const Eigen::Ref<const Eigen::VectorXd>& qdd,
                                    Eigen::Ref<Eigen::VectorXd> tau) {
  Impl& d = *impl_;
  d.set(d.q, q, "inverse_dynamics: q");
  d.set(d.qd, qd, "inverse_dynamics: qd");
  d.set(d.qdd, qdd, "inverse_dynamics: qdd");
  require_shape("inverse_dynamics: output", tau.rows(), tau.cols(), d.n, 1);
  check_kdl(d.id_solver.CartToJnt(d.q, d.qd, d.qdd, d.no_wrenches, d.torques), d.id_solver,
            "ChainIdSolver_RNE::CartToJnt");
  tau = d.torques.data;
}

Eigen::MatrixXd KdlReference::task_inertia(const Eigen::Ref<const Eigen::VectorXd>& q) {
  Eigen::MatrixXd out(6, 6);
  task_inertia(q, out);
  return out;
}

void KdlReference::task_inertia(const Eigen::Ref<const Eigen::VectorXd>& q,
                                Eigen::Ref<Eigen::MatrixXd> out) {
  Impl& d = *impl_;
  d.set(d.q, q, "task_inertia: q");
  require_shape("task_inertia: output", out.rows(), out.cols(), 6, 6);
  out = d.task_inertia();
}

Eigen::Matrix3d KdlReference::translational_task_inertia(
    const Eigen::Ref<const Eigen::VectorXd>& q) {
  Impl& d = *impl_;
  d.set(d.q, q, "translational_task_inertia: q");
  return d.translational_task_inertia();
}

void KdlReference::translational_task_inertia_fd_gradient(
    const Eigen::Ref<const Eigen::VectorXd>& q, double step, std::vector<Eigen::Matrix3d>& out) {
  Impl& d = *impl_;
  d.set(d.q, q, "translational_task_inertia_fd_gradient: q");
  out.resize(d.n);
  const Eigen::Matrix3d lambda = d.translational_task_inertia();
  for (unsigned int k = 0; k < d.n; ++k) {
    d.q(k) = q(k) + step;
    out[k] = (d.translational_task_inertia() - lambda) / step;
    d.q(k) = q(k);
  }
}

void KdlReference::translational_task_inertia_fd_gradient(
    const Eigen::Ref<const Eigen::VectorXd>& q, std::vector<Eigen::Matrix3d>& out) {
  translational_task_inertia_fd_gradient(q, kPaperFdStep, out);
}

}  // namespace hitflux::test

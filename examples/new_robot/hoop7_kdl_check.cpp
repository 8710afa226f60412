// hoop7's generated model against orocos-KDL on the same URDF: the tool point, the translational
// task-space inertia Lambda_t = (J_v M^-1 J_v^T)^-1 (eq. 12) and the directional inertia
// lambda_h = h^T Lambda_t h (eq. 3) with its gradient, the latter against a fourth-order central
// difference of KDL's lambda_h. Exits non-zero on the first disagreement.
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include <hitflux/model.hpp>
#include <hitflux/robots/hoop7.hpp>

namespace {

using Robot = hitflux::robots::hoop7::Robot;
constexpr int kN = Robot::kDof;
using JointVector = Robot::JointVector;

/// The tool point of hoop7_tool.codegen, in the flange frame (m).
const KDL::Vector kToolOffset(0.0, 0.0, 0.04);

/// The URDF's text with its 9-digit right angle 1.570796327 written as pi/2 to double precision:
/// hitflux-codegen snaps rotations within 1e-8 of a multiple of pi/2 to the exact value (it prints
/// each snap), so KDL reads the same model the generated code is.
std::string with_exact_right_angles(const char* urdf) {
  std::ifstream in(urdf);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string nine_digits = "1.570796327", exact = "1.5707963267948966";
  for (std::size_t at = text.find(nine_digits); at != std::string::npos;
       at = text.find(nine_digits, at + exact.size())) {
    text.replace(at, nine_digits.size(), exact);
  }
  return text;
}

struct KdlArm {
  KDL::Chain chain;

  explicit KdlArm(const char* urdf) {
    KDL::Tree tree;
    if (!kdl_parser::treeFromString(with_exact_right_angles(urdf), tree) ||
        !tree.getChain("hoop7_base", "hoop7_flange", chain)) {
      std::fprintf(stderr, "kdl_parser could not read the chain of %s\n", urdf);
      std::exit(1);
    }
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), KDL::Frame(kToolOffset)));
  }

  /// Tool point (m), J_v (3 x N) and M (N x N) at q.
  void evaluate(const JointVector& q, Eigen::Vector3d& x, Eigen::Matrix<double, 3, kN>& jv,
                Eigen::Matrix<double, kN, kN>& mass) const {
    KDL::JntArray qk(kN);
    for (int i = 0; i < kN; ++i) qk(i) = q(i);
    KDL::Frame frame;
    KDL::ChainFkSolverPos_recursive(chain).JntToCart(qk, frame);
    x = Eigen::Vector3d(frame.p.x(), frame.p.y(), frame.p.z());
    KDL::Jacobian j(kN);
    KDL::ChainJntToJacSolver(chain).JntToJac(qk, j);
    jv = j.data.topRows<3>();
    KDL::JntSpaceInertiaMatrix m(kN);
    KDL::ChainDynParam(chain, KDL::Vector(0.0, 0.0, -9.81)).JntToMass(qk, m);
    mass = m.data;
  }

  Eigen::Matrix3d translational_inertia(const JointVector& q) const {
    Eigen::Vector3d x;
    Eigen::Matrix<double, 3, kN> jv;
    Eigen::Matrix<double, kN, kN> mass;
    evaluate(q, x, jv, mass);
    const Eigen::Matrix3d mobility = jv * mass.ldlt().solve(jv.transpose());
    return mobility.inverse();
  }

  double directional_inertia(const JointVector& q, const Eigen::Vector3d& h) const {
    return h.dot(translational_inertia(q) * h);
  }
};

int failures = 0;

void check(bool good, const char* what, int sample, double error, double bound) {
  if (!good) {
    std::fprintf(stderr, "sample %d: %s differs from KDL by %.3g (bound %.3g)\n", sample, what,
                 error, bound);
    ++failures;
  }
}

}  // namespace

int main() {
  const KdlArm kdl(HOOP7_URDF);
  const hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst_position = 0.0, worst_inertia = 0.0, worst_gradient = 0.0;
  constexpr int kSamples = 40;
  for (int sample = 0; sample < kSamples; ++sample) {
    JointVector q;
    for (int i = 0; i < kN; ++i) {
      const double lo = model.lower_limits()(i), hi = model.upper_limits()(i);
      q(i) = lo + (hi - lo) * unit(random);
    }
    Eigen::Vector3d h(unit(random) - 0.5, unit(random) - 0.5, unit(random) - 0.5);
    h.normalize();

    Eigen::Vector3d x_kdl;
    Eigen::Matrix<double, 3, kN> jv;
    Eigen::Matrix<double, kN, kN> mass;
    kdl.evaluate(q, x_kdl, jv, mass);
    Eigen::Matrix3d rotation;
    Eigen::Vector3d x;
    Robot::tool_pose(q, rotation, x);
    const double position_error = (x - x_kdl).norm();
    check(position_error < 1e-12, "the tool point", sample, position_error, 1e-12);

    // Lambda_t, relative to its largest entry.
    const Eigen::Matrix3d reference = kdl.translational_inertia(q);
    if (hitflux::failed(hitflux::compute_translational_task_inertia(model, data, q))) {
      std::fprintf(stderr, "sample %d: Lambda_t failed\n", sample);
      return 1;
    }
    const double inertia_error = (data.translational_inertia - reference).cwiseAbs().maxCoeff() /
                                 reference.cwiseAbs().maxCoeff();
    check(inertia_error < 1e-9, "Lambda_t", sample, inertia_error, 1e-9);

    // d lambda_h / dq: the analytic gradient against KDL's lambda_h differenced.
    if (hitflux::failed(hitflux::compute_directional_inertia_gradient(model, data, q, h))) {
      std::fprintf(stderr, "sample %d: the lambda_h gradient failed\n", sample);
      return 1;
    }
    const double lambda_error = std::fabs(data.directional_inertia - kdl.directional_inertia(q, h)) /
                                std::fabs(data.directional_inertia);
    check(lambda_error < 1e-9, "lambda_h", sample, lambda_error, 1e-9);
    JointVector difference;
    constexpr double kStep = 1e-3;
    for (int k = 0; k < kN; ++k) {
      auto at = [&](double offset) {
        JointVector shifted = q;
        shifted(k) += offset;
        return kdl.directional_inertia(shifted, h);
      };
      difference(k) = (8.0 * (at(kStep) - at(-kStep)) - (at(2.0 * kStep) - at(-2.0 * kStep))) /
                      (12.0 * kStep);
    }
    const double scale = std::fmax(difference.cwiseAbs().maxCoeff(), 1e-3);
    const double gradient_error =
        (data.directional_inertia_gradient - difference).cwiseAbs().maxCoeff() / scale;
    check(gradient_error < 1e-6, "d lambda_h / dq", sample, gradient_error, 1e-6);

    worst_position = std::fmax(worst_position, position_error);
    worst_inertia = std::fmax(worst_inertia, inertia_error);
    worst_gradient = std::fmax(worst_gradient, gradient_error);
  }
  std::printf("hoop7 against orocos-KDL, %d configurations: tool point %.2g m, Lambda_t %.2g, "
              "d lambda_h / dq %.2g (relative, worst)\n",
              kSamples, worst_position, worst_inertia, worst_gradient);
  return failures == 0 ? 0 : 1;
}

// Sanity checks of the orocos-KDL reference (support/kdl_reference.hpp) against closed-form
// double-pendulum physics (test/urdf/kdl_pendulum.urdf), plus task-inertia consistency on a
// 7-joint arm written to a temporary URDF, and the shared random configurations.
#include <doctest/doctest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "support/kdl_reference.hpp"
#include "support/random_configurations.hpp"

namespace {

using hitflux::test::KdlReference;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

const std::string kPendulumUrdf = HITFLUX_TEST_DATA_DIR "/urdf/kdl_pendulum.urdf";

// Largest entry error over the largest expected entry (plain error when expected is zero).
template <typename A, typename B>
double relative_error(const Eigen::MatrixBase<A>& actual, const Eigen::MatrixBase<B>& expected) {
  const double error = (actual - expected).cwiseAbs().maxCoeff();
  const double scale = expected.cwiseAbs().maxCoeff();
  return scale > 0 ? error / scale : error;
}

Eigen::Matrix3d rot_x(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }
Eigen::Matrix3d rot_y(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix(); }
Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }

Eigen::Matrix3d rpy_matrix(const Eigen::Vector3d& rpy) {
  return rot_z(rpy.z()) * rot_y(rpy.y()) * rot_x(rpy.x());
}

Eigen::Matrix3d urdf_inertia(double ixx, double ixy, double ixz, double iyy, double iyz,
                             double izz) {
  Eigen::Matrix3d inertia;
  inertia << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
  return inertia;
}

// Iyy (kg m^2) in the link frame of a URDF inertia given in an inertial frame rotated by
// `rotation` from the link frame: (R I R^T)_yy.
double link_frame_iyy(const Eigen::Matrix3d& rotation, const Eigen::Matrix3d& inertia) {
  const Eigen::Matrix3d in_link = rotation * inertia * rotation.transpose();
  return in_link(1, 1);
}

// A rigid body carried by pendulum link `link` (1 = upper arm, 2 = forearm): mass (kg), centre
// of mass (m) in that link's frame, and Iyy (kg m^2) about the centre of mass, link-frame axes.
struct Body {
  int link;
  double mass;
  Eigen::Vector3d com;
  double iyy;
};

// d(Ry(a) v)/da.
Eigen::Vector3d rot_y_derivative(double a, const Eigen::Vector3d& v) {
  return Eigen::Vector3d(-std::sin(a) * v.x() + std::cos(a) * v.z(), 0,
                         -std::cos(a) * v.x() - std::sin(a) * v.z());
}

// Closed-form model of test/urdf/kdl_pendulum.urdf (numbers repeated from the file). Both
// joint axes are +y, so every angular velocity is along y and T = 1/2 sum (m |v_com|^2 +
// Iyy w^2), V = -sum m g . p_com.
struct Pendulum {
  Eigen::Vector3d shoulder{0.1, 0.0, 1.0};      // m, shoulder joint origin in the base frame
  Eigen::Vector3d elbow_offset{0, 0, -0.6};     // m, elbow origin in the upper-arm frame
  Eigen::Vector3d mount_offset{0, 0, -0.5};     // m, tool_link origin in the forearm frame
  Eigen::Matrix3d mount_rotation = rot_z(0.4);  // forearm -> tool_link
  std::vector<Body> bodies{
      {1,
       1.5,
       {0, 0, -0.3},
       link_frame_iyy(rot_x(0.3), urdf_inertia(0.004, 0.0002, -0.0003, 0.003, 0.0001, 0.002))},
      // sensor: fixed to the upper arm, off the base-to-tip path.
      {1, 0.3, Eigen::Vector3d(0.05, 0.03, -0.2) + rot_z(0.3) * Eigen::Vector3d(0.01, 0, 0),
       link_frame_iyy(rot_z(0.3), urdf_inertia(1e-4, 0, 0, 2e-4, 0, 3e-4))},
      {2,
       0.8,
       {0, 0, -0.25},
       link_frame_iyy(rot_z(0.5), urdf_inertia(0.002, 0.0, 0.0001, 0.0025, 0.0, 0.001))},
      // tool_link: fixed to the forearm.
      {2, 0.2, {0, 0, -0.5}, 1e-5},
  };

  // Base-frame position (m) of the point `local` of link `link`.
  Eigen::Vector3d point(const Eigen::Vector2d& q, int link, const Eigen::Vector3d& local) const {
    if (link == 1) return shoulder + rot_y(q(0)) * local;
    return shoulder + rot_y(q(0)) * elbow_offset + rot_y(q(0) + q(1)) * local;
  }

  // d point / dq (m/rad), 3 x 2.
  Eigen::Matrix<double, 3, 2> point_jacobian(const Eigen::Vector2d& q, int link,
                                             const Eigen::Vector3d& local) const {
    Eigen::Matrix<double, 3, 2> jac = Eigen::Matrix<double, 3, 2>::Zero();
    if (link == 1) {
      jac.col(0) = rot_y_derivative(q(0), local);
    } else {
      jac.col(1) = rot_y_derivative(q(0) + q(1), local);
      jac.col(0) = rot_y_derivative(q(0), elbow_offset) + jac.col(1);
    }
    return jac;
  }

  // M = sum m J_com^T J_com + Iyy e e^T, e = (1, 0) on the upper arm, (1, 1) on the forearm.
  Eigen::Matrix2d mass_matrix(const Eigen::Vector2d& q) const {
    Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
    for (const Body& b : bodies) {
      const Eigen::Matrix<double, 3, 2> jac = point_jacobian(q, b.link, b.com);
      const Eigen::Vector2d e = b.link == 1 ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(1, 1);
      m += b.mass * jac.transpose() * jac + b.iyy * e * e.transpose();
    }
    return m;
  }

  // dV/dq (N m).
  Eigen::Vector2d gravity_torques(const Eigen::Vector2d& q, const Eigen::Vector3d& g) const {
    Eigen::Vector2d tau = Eigen::Vector2d::Zero();
    for (const Body& b : bodies) tau -= b.mass * point_jacobian(q, b.link, b.com).transpose() * g;
    return tau;
  }

  // C(q, qd) qd (N m). Only M(0, 0) = a + 2 k(q2) and M(0, 1) = b + k(q2) vary, with
  // k = sum over forearm bodies of m l (-c_z cos q2 + c_x sin q2), l = elbow distance, so with
  // h = -dk/dq2: C qd = (-h (2 qd1 qd2 + qd2^2), h qd1^2).
  Eigen::Vector2d coriolis(const Eigen::Vector2d& q, const Eigen::Vector2d& qd) const {
    const double l = -elbow_offset.z();
    double h = 0;
    for (const Body& b : bodies) {
      if (b.link == 2) h -= b.mass * l * (b.com.z() * std::sin(q(1)) + b.com.x() * std::cos(q(1)));
    }
    return Eigen::Vector2d(-h * (2 * qd(0) * qd(1) + qd(1) * qd(1)), h * qd(0) * qd(0));
  }

  Eigen::Isometry3d tool_pose(const Eigen::Vector2d& q, const Eigen::Vector3d& tool_xyz,
                              const Eigen::Vector3d& tool_rpy) const {
    const Eigen::Matrix3d forearm_rotation = rot_y(q(0) + q(1));
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = point(q, 2, mount_offset) + forearm_rotation * mount_rotation * tool_xyz;
    pose.linear() = forearm_rotation * mount_rotation * rpy_matrix(tool_rpy);
    return pose;
  }

  // Geometric Jacobian [v; omega] of the tool point: column k = [y x (p - o_k); y].
  Eigen::Matrix<double, 6, 2> jacobian(const Eigen::Vector2d& q, const Eigen::Vector3d& tool_xyz,
                                       const Eigen::Vector3d& tool_rpy) const {
    const Eigen::Vector3d p = tool_pose(q, tool_xyz, tool_rpy).translation();
    const std::array<Eigen::Vector3d, 2> joint_origins{shoulder, point(q, 1, elbow_offset)};
    Eigen::Matrix<double, 6, 2> jac;
    for (int k = 0; k < 2; ++k) {
      jac.col(k) << Eigen::Vector3d::UnitY().cross(p - joint_origins[k]), Eigen::Vector3d::UnitY();
    }
    return jac;
  }
};

const Eigen::Vector3d kToolXyz(0.05, 0.02, -0.1);
const Eigen::Vector3d kToolRpy(0.3, -0.2, 0.5);

std::vector<Eigen::Vector2d> pendulum_configurations() {
  std::vector<Eigen::Vector2d> qs{Eigen::Vector2d(0, 0), Eigen::Vector2d(0.3, -0.7),
                                  Eigen::Vector2d(-1.2, 2.1), Eigen::Vector2d(2.5, 0.4),
                                  Eigen::Vector2d(-2.9, -3.0)};
  for (const auto& q : hitflux::test::random_configurations<2>({-3, -3}, {3, 3}, 7, 10)) {
    qs.push_back(q);
  }
  return qs;
}

KdlReference make_pendulum(const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81)) {
  return KdlReference(kPendulumUrdf, "base", "tool_link", kToolXyz, kToolRpy, gravity);
}

// A 7-joint arm with iiwa-like kinematics and made-up inertials, written to a temporary URDF
// (the pendulum has too few joints for a full-rank task inertia).
struct ArmJoint {
  Eigen::Vector3d xyz;
  Eigen::Vector3d rpy;
  double mass;
  Eigen::Vector3d com;
  std::array<double, 6> inertia;  // ixx, ixy, ixz, iyy, iyz, izz
};

std::string arm_urdf() {
  constexpr double kPi = 3.14159265358979323846;
  // clang-format off
  const std::array<ArmJoint, 7> joints{{
      {{0, 0, 0.1575}, {0, 0, 0}, 4.0, {0, -0.03, 0.12}, {0.10, 0.001, 0, 0.09, 0.002, 0.02}},
      {{0, 0, 0.2025}, {kPi / 2, 0, kPi}, 4.0, {0.0003, 0.059, 0.042},
       {0.05, 0, 0.001, 0.018, 0, 0.044}},
      {{0, 0.2045, 0}, {kPi / 2, 0, kPi}, 3.0, {0, 0.03, 0.13}, {0.08, 0, 0, 0.075, 0.001, 0.01}},
      {{0, 0, 0.2155}, {kPi / 2, 0, 0}, 2.7, {0, 0.067, 0.034}, {0.03, 0, 0, 0.01, 0, 0.029}},
      {{0, 0.1845, 0}, {-kPi / 2, kPi, 0}, 1.7, {0.0001, 0.021, 0.076},
       {0.02, 0, 0, 0.018, 0.0005, 0.005}},
      {{0, 0, 0.2155}, {kPi / 2, 0, 0}, 1.8, {0, 0.0006, 0.0004}, {0.005, 0, 0, 0.0036, 0, 0.0047}},
      {{0, 0.081, 0}, {-kPi / 2, kPi, 0}, 0.3, {0, 0, 0.02}, {0.001, 0, 0, 0.001, 0, 0.001}},
  }};
  // clang-format on
  std::ostringstream xml;
  xml << std::setprecision(17) << "<?xml version=\"1.0\"?>\n<robot name=\"arm7\">\n"
      << "  <link name=\"link_0\"/>\n";
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const ArmJoint& j = joints[i];
    const auto& in = j.inertia;
    xml << "  <joint name=\"joint_" << i + 1 << "\" type=\"revolute\">\n"
        << "    <parent link=\"link_" << i << "\"/><child link=\"link_" << i + 1 << "\"/>\n"
        << "    <origin xyz=\"" << j.xyz.transpose() << "\" rpy=\"" << j.rpy.transpose() << "\"/>\n"
        << "    <axis xyz=\"0 0 1\"/>\n"
        << "    <limit lower=\"-2.9\" upper=\"2.9\" effort=\"100\" velocity=\"2\"/>\n"
        << "  </joint>\n"
        << "  <link name=\"link_" << i + 1 << "\">\n"
        << "    <inertial>\n"
        << "      <origin xyz=\"" << j.com.transpose() << "\" rpy=\"0 0 0\"/>\n"
        << "      <mass value=\"" << j.mass << "\"/>\n"
        << "      <inertia ixx=\"" << in[0] << "\" ixy=\"" << in[1] << "\" ixz=\"" << in[2]
        << "\" iyy=\"" << in[3] << "\" iyz=\"" << in[4] << "\" izz=\"" << in[5] << "\"/>\n"
        << "    </inertial>\n"
        << "  </link>\n";
  }
  xml << "</robot>\n";
  return xml.str();
}

// Writes `contents` to a uniquely named temporary file, removed on destruction.
class TemporaryUrdf {
 public:
  explicit TemporaryUrdf(const std::string& contents) {
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    path_ = std::filesystem::temp_directory_path() /
            ("hitflux_kdl_reference_" + std::to_string(std::random_device{}()) + "_" +
             std::to_string(stamp) + ".urdf");
    std::ofstream(path_) << contents;
  }
  ~TemporaryUrdf() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  TemporaryUrdf(const TemporaryUrdf&) = delete;
  TemporaryUrdf& operator=(const TemporaryUrdf&) = delete;
  std::string path() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

std::vector<Eigen::Matrix<double, 7, 1>> arm_configurations() {
  std::array<double, 7> lower;
  std::array<double, 7> upper;
  lower.fill(-2.0);
  upper.fill(2.0);
  return hitflux::test::random_configurations(lower, upper, 2024, 5);
}

}  // namespace

TEST_SUITE("kdl_reference") {
  TEST_CASE("pendulum chain: fixed joints are not degrees of freedom") {
    KdlReference kdl = make_pendulum();
    CHECK(kdl.dof() == 2);
    CHECK(kdl.joint_names() == std::vector<std::string>{"shoulder", "elbow"});

    KdlReference to_forearm(kPendulumUrdf, "base", "forearm", Eigen::Vector3d::Zero(),
                            Eigen::Vector3d::Zero());
    CHECK(to_forearm.dof() == 2);

    KdlReference elbow_only(kPendulumUrdf, "upper_arm", "tool_link", Eigen::Vector3d::Zero(),
                            Eigen::Vector3d::Zero());
    CHECK(elbow_only.joint_names() == std::vector<std::string>{"elbow"});
  }

  TEST_CASE("pendulum mass matrix matches the closed form and is symmetric positive definite") {
    const Pendulum model;
    KdlReference kdl = make_pendulum();
    for (const Eigen::Vector2d& q : pendulum_configurations()) {
      CAPTURE(q.transpose());
      const Eigen::MatrixXd m = kdl.mass_matrix(q);
      REQUIRE(m.rows() == 2);
      REQUIRE(m.cols() == 2);
      CHECK(relative_error(m, model.mass_matrix(q)) <= 1e-12);
      CHECK(m == m.transpose());
      CHECK(Eigen::LLT<Eigen::MatrixXd>(m).info() == Eigen::Success);
      CHECK(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m).eigenvalues().minCoeff() > 0);
    }
  }

  TEST_CASE("pendulum gravity torques match dV/dq") {
    const Pendulum model;
    for (const Eigen::Vector3d& g :
         {Eigen::Vector3d(0, 0, -9.81), Eigen::Vector3d(2.0, 0.5, -9.0)}) {
      CAPTURE(g.transpose());
      KdlReference kdl = make_pendulum(g);
      for (const Eigen::Vector2d& q : pendulum_configurations()) {
        CAPTURE(q.transpose());
        CHECK(relative_error(kdl.gravity_torques(q), model.gravity_torques(q, g)) <= 1e-12);
      }
    }
  }

  TEST_CASE("pendulum inverse dynamics is M qdd + C qd + g") {
    const Pendulum model;
    const Eigen::Vector3d g(0, 0, -9.81);
    KdlReference kdl = make_pendulum(g);
    const Eigen::Vector2d qd(0.7, -1.3);
    const Eigen::Vector2d qdd(-2.0, 0.9);
    for (const Eigen::Vector2d& q : pendulum_configurations()) {
      CAPTURE(q.transpose());
      const Eigen::Vector2d expected =
          model.mass_matrix(q) * qdd + model.coriolis(q, qd) + model.gravity_torques(q, g);
      CHECK(relative_error(kdl.inverse_dynamics(q, qd, qdd), expected) <= 1e-12);
      const Eigen::Vector2d zero = Eigen::Vector2d::Zero();
      CHECK(relative_error(kdl.inverse_dynamics(q, zero, zero), kdl.gravity_torques(q)) <= 1e-12);
    }
  }

  TEST_CASE("pendulum tool pose and Jacobian match the closed form") {
    const Pendulum model;
    KdlReference kdl = make_pendulum();
    for (const Eigen::Vector2d& q : pendulum_configurations()) {
      CAPTURE(q.transpose());
      const Eigen::Isometry3d pose = kdl.tool_pose(q);
      const Eigen::Isometry3d expected = model.tool_pose(q, kToolXyz, kToolRpy);
      CHECK(relative_error(pose.translation(), expected.translation()) <= 1e-12);
      CHECK((pose.linear() - expected.linear()).cwiseAbs().maxCoeff() <= 1e-12);
      CHECK(pose.matrix().row(3) == Eigen::RowVector4d(0, 0, 0, 1));
      CHECK(relative_error(kdl.jacobian(q), model.jacobian(q, kToolXyz, kToolRpy)) <= 1e-12);
    }
  }

  TEST_CASE("links fixed to the chain off the base-to-tip path keep their mass") {
    // The sensor hangs off the upper arm; with tip = forearm, tool_link lies beyond the tip.
    KdlReference to_tool_link = make_pendulum();
    KdlReference to_forearm(kPendulumUrdf, "base", "forearm", Eigen::Vector3d::Zero(),
                            Eigen::Vector3d::Zero());
    Pendulum without_sensor;
    without_sensor.bodies.erase(without_sensor.bodies.begin() + 1);
    const Eigen::Vector2d qd(0.7, -1.3);
    const Eigen::Vector2d qdd(-2.0, 0.9);
    for (const Eigen::Vector2d& q : pendulum_configurations()) {
      CAPTURE(q.transpose());
      const Eigen::MatrixXd m = to_tool_link.mass_matrix(q);
      CHECK(relative_error(to_forearm.mass_matrix(q), m) <= 1e-12);
      CHECK(relative_error(to_forearm.gravity_torques(q), to_tool_link.gravity_torques(q)) <=
            1e-12);
      CHECK(relative_error(to_forearm.inverse_dynamics(q, qd, qdd),
                           to_tool_link.inverse_dynamics(q, qd, qdd)) <= 1e-12);
      CHECK(relative_error(m, without_sensor.mass_matrix(q)) > 1e-3);
    }
  }

  TEST_CASE("allocation-free overloads agree with the returning ones") {
    KdlReference kdl = make_pendulum();
    const Eigen::Vector2d q(0.4, -1.1);
    const Eigen::Vector2d qd(0.2, 0.3);
    const Eigen::Vector2d qdd(-0.5, 1.5);
    Eigen::Isometry3d pose;
    Eigen::Matrix<double, 6, 2> jac;
    Eigen::Matrix2d mass;
    Eigen::Vector2d gravity;
    Eigen::Vector2d tau;
    kdl.tool_pose(q, pose);
    kdl.jacobian(q, jac);
    kdl.mass_matrix(q, mass);
    kdl.gravity_torques(q, gravity);
    kdl.inverse_dynamics(q, qd, qdd, tau);
    CHECK(pose.matrix() == kdl.tool_pose(q).matrix());
    CHECK(jac == kdl.jacobian(q));
    CHECK(mass == kdl.mass_matrix(q));
    CHECK(gravity == kdl.gravity_torques(q));
    CHECK(tau == kdl.inverse_dynamics(q, qd, qdd));
  }

  TEST_CASE("size mismatches and bad chains are reported") {
    KdlReference kdl = make_pendulum();
    const Eigen::Vector3d q3(0, 0, 0);
    const Eigen::Vector2d q(0, 0);
    Eigen::Matrix<double, 6, 3> wrong_jac;
    Eigen::Vector3d wrong_tau;
    CHECK_THROWS_AS(kdl.mass_matrix(q3), std::invalid_argument);
    CHECK_THROWS_AS(kdl.jacobian(q, wrong_jac), std::invalid_argument);
    CHECK_THROWS_AS(kdl.inverse_dynamics(q, q3, q), std::invalid_argument);
    CHECK_THROWS_AS(kdl.gravity_torques(q, wrong_tau), std::invalid_argument);

    const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
    CHECK_THROWS_AS(KdlReference(HITFLUX_TEST_DATA_DIR "/urdf/no_such_file.urdf", "base",
                                 "tool_link", zero, zero),
                    std::runtime_error);
    const TemporaryUrdf malformed("<robot name=\"broken\"><link name=\"a\"/><joint/></robot>");
    CHECK_THROWS_AS(KdlReference(malformed.path(), "a", "b", zero, zero), std::runtime_error);
    CHECK_THROWS_AS(KdlReference(kPendulumUrdf, "base", "no_such_link", zero, zero),
                    std::runtime_error);
    CHECK_THROWS_AS(KdlReference(kPendulumUrdf, "forearm", "upper_arm", zero, zero),
                    std::runtime_error);
    CHECK_THROWS_AS(KdlReference(kPendulumUrdf, "forearm", "forearm", zero, zero),
                    std::runtime_error);
    // forearm -> tool_link crosses only the fixed tool_mount joint.
    CHECK_THROWS_AS(KdlReference(kPendulumUrdf, "forearm", "tool_link", zero, zero),
                    std::runtime_error);
  }

  TEST_CASE("pendulum effective mass along a direction in its plane, task inertia undefined") {
    const Pendulum model;
    KdlReference kdl = make_pendulum();
    const Eigen::Vector2d q(0.3, -0.7);
    const Eigen::Matrix<double, 3, 2> jt = model.jacobian(q, kToolXyz, kToolRpy).topRows<3>();
    const Eigen::Matrix3d expected_inverse_inertia =
        jt * model.mass_matrix(q).inverse() * jt.transpose();
    const Eigen::MatrixXd j = kdl.jacobian(q);
    const Eigen::Matrix3d inverse_inertia =
        j.topRows<3>() * kdl.mass_matrix(q).llt().solve(j.topRows<3>().transpose());
    const Eigen::Vector3d u = Eigen::Vector3d(0.6, 0.0, -0.8);
    const double expected_mass = 1.0 / (u.transpose() * expected_inverse_inertia * u).value();
    CHECK(std::abs(1.0 / (u.transpose() * inverse_inertia * u).value() - expected_mass) <=
          1e-12 * expected_mass);
    // Two joints span at most two task directions, so neither inverse exists.
    CHECK_THROWS_AS(kdl.task_inertia(q), std::runtime_error);
    CHECK_THROWS_AS(kdl.translational_task_inertia(q), std::runtime_error);
  }

  TEST_CASE("7-joint arm: task inertias invert J M^-1 J^T") {
    const TemporaryUrdf urdf(arm_urdf());
    KdlReference kdl(urdf.path(), "link_0", "link_7", Eigen::Vector3d(0, 0, 0.045),
                     Eigen::Vector3d::Zero());
    REQUIRE(kdl.dof() == 7);
    std::mt19937_64 rng(11);
    std::normal_distribution<double> normal;
    for (const auto& q : arm_configurations()) {
      CAPTURE(q.transpose());
      const Eigen::MatrixXd j = kdl.jacobian(q);
      REQUIRE(Eigen::JacobiSVD<Eigen::MatrixXd>(j).singularValues().minCoeff() > 1e-3);
      const Eigen::MatrixXd m = kdl.mass_matrix(q);
      const Matrix6d inverse_inertia = j * m.llt().solve(j.transpose());
      const Eigen::Matrix3d inverse_linear_inertia = inverse_inertia.topLeftCorner<3, 3>();

      const Eigen::MatrixXd lambda = kdl.task_inertia(q);
      const Eigen::Matrix3d lambda_t = kdl.translational_task_inertia(q);
      REQUIRE(lambda.rows() == 6);
      REQUIRE(lambda.cols() == 6);
      CHECK((lambda * inverse_inertia - Matrix6d::Identity()).cwiseAbs().maxCoeff() <= 1e-8);
      CHECK(
          (lambda_t * inverse_linear_inertia - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <=
          1e-10);
      CHECK(relative_error(lambda, lambda.transpose()) <= 1e-10);
      CHECK(relative_error(lambda_t, lambda_t.transpose()) <= 1e-12);
      CHECK(Eigen::LLT<Eigen::MatrixXd>(lambda).info() == Eigen::Success);
      CHECK(Eigen::LLT<Eigen::Matrix3d>(lambda_t).info() == Eigen::Success);
      // Lambda_t is not the top-left block of Lambda but the inverse of that block of Lambda^-1.
      const Matrix6d lambda_inverse = lambda.inverse();
      const Eigen::Matrix3d linear_block = lambda_inverse.topLeftCorner<3, 3>();
      CHECK(relative_error(lambda_t, linear_block.inverse()) <= 1e-8);

      // Effective mass along a direction u: 1 / (u^T Lambda^-1 u) = 1 / (u^T J M^-1 J^T u).
      for (int trial = 0; trial < 4; ++trial) {
        Vector6d u;
        for (auto& x : u) x = normal(rng);
        u.normalize();
        const double expected = 1.0 / (u.transpose() * inverse_inertia * u).value();
        const double from_lambda = 1.0 / (u.transpose() * lambda_inverse * u).value();
        CHECK(std::abs(from_lambda - expected) <= 1e-8 * expected);
        const Eigen::Vector3d v = u.head<3>().normalized();
        const double expected_linear = 1.0 / (v.transpose() * inverse_linear_inertia * v).value();
        const double from_lambda_t = 1.0 / (v.transpose() * lambda_t.inverse() * v).value();
        CHECK(std::abs(from_lambda_t - expected_linear) <= 1e-10 * expected_linear);
      }

      // RNE and the composite-rigid-body mass matrix agree: tau(q, 0, qdd) = M qdd + g.
      const Eigen::Matrix<double, 7, 1> qdd = Eigen::Matrix<double, 7, 1>::LinSpaced(-1.0, 2.0);
      const Eigen::Matrix<double, 7, 1> zero = Eigen::Matrix<double, 7, 1>::Zero();
      CHECK(relative_error(kdl.inverse_dynamics(q, zero, qdd), m * qdd + kdl.gravity_torques(q)) <=
            1e-12);
    }
  }

  TEST_CASE("7-joint arm: Algorithm 1 gradient is the forward difference, close to central") {
    const TemporaryUrdf urdf(arm_urdf());
    KdlReference kdl(urdf.path(), "link_0", "link_7", Eigen::Vector3d(0, 0, 0.045),
                     Eigen::Vector3d::Zero());
    std::vector<Eigen::Matrix3d> gradient;
    std::vector<Eigen::Matrix3d> paper_step_gradient;
    for (const auto& q : arm_configurations()) {
      CAPTURE(q.transpose());
      kdl.translational_task_inertia_fd_gradient(q, 1e-3, gradient);
      kdl.translational_task_inertia_fd_gradient(q, paper_step_gradient);
      REQUIRE(gradient.size() == 7);
      REQUIRE(paper_step_gradient.size() == 7);

      const Eigen::Matrix3d lambda_t = kdl.translational_task_inertia(q);
      constexpr double kCentralStep = 1e-5;
      std::vector<Eigen::Matrix3d> central(7);
      double largest = 0;
      for (int k = 0; k < 7; ++k) {
        Eigen::Matrix<double, 7, 1> q_plus = q;
        Eigen::Matrix<double, 7, 1> q_minus = q;
        q_plus(k) += 1e-3;
        const Eigen::Matrix3d forward = (kdl.translational_task_inertia(q_plus) - lambda_t) / 1e-3;
        CHECK(gradient[k] == forward);
        CHECK(paper_step_gradient[k] == gradient[k]);

        q_plus(k) = q(k) + kCentralStep;
        q_minus(k) = q(k) - kCentralStep;
        central[k] =
            (kdl.translational_task_inertia(q_plus) - kdl.translational_task_inertia(q_minus)) /
            (2 * kCentralStep);
        largest = std::max(largest, central[k].norm());
      }
      REQUIRE(largest > 0);
      for (int k = 0; k < 7; ++k) {
        CAPTURE(k);
        // O(step) truncation error of the forward difference; the sign is that of dLambda/dq.
        CHECK((gradient[k] - central[k]).norm() <= 2e-2 * largest);
        if (central[k].norm() > 0.1 * largest) {
          CHECK((gradient[k].array() * central[k].array()).sum() > 0);
        }
      }
    }
  }
}

TEST_SUITE("random_configurations") {
  TEST_CASE("fixed-size and run-time-size draws are identical and within limits") {
    const std::array<double, 3> lower{-1.0, 0.5, -3.0};
    const std::array<double, 3> upper{1.0, 0.75, -2.0};
    const auto fixed = hitflux::test::random_configurations(lower, upper, 42);
    const auto dynamic = hitflux::test::random_configurations(Eigen::Vector3d(-1.0, 0.5, -3.0),
                                                              Eigen::Vector3d(1.0, 0.75, -2.0), 42);
    REQUIRE(fixed.size() == hitflux::test::kDefaultConfigurationCount);
    REQUIRE(dynamic.size() == fixed.size());
    for (std::size_t i = 0; i < fixed.size(); ++i) {
      REQUIRE(dynamic[i].size() == 3);
      CHECK(Eigen::VectorXd(fixed[i]) == dynamic[i]);
      for (int j = 0; j < 3; ++j) {
        CHECK(fixed[i](j) >= lower[static_cast<std::size_t>(j)]);
        CHECK(fixed[i](j) <= upper[static_cast<std::size_t>(j)]);
      }
    }
    CHECK(hitflux::test::random_configurations(lower, upper, 42) == fixed);
    CHECK(hitflux::test::random_configurations(lower, upper, 43)[0] != fixed[0]);
    CHECK(hitflux::test::random_configurations(lower, upper, 42, 5).size() == 5);
  }

  TEST_CASE("invalid limits throw") {
    CHECK_THROWS_AS(hitflux::test::random_configurations<2>({0.0, 1.0}, {1.0, 0.5}, 1),
                    std::invalid_argument);
    CHECK_THROWS_AS(hitflux::test::random_configurations<1>(
                        {-std::numeric_limits<double>::infinity()}, {0.0}, 1),
                    std::invalid_argument);
    CHECK_THROWS_AS(
        hitflux::test::random_configurations(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Ones(3), 1),
        std::invalid_argument);
  }
}

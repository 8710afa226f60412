// The flat striker's orientation task (face_alignment.hpp): its Jacobian
// against central differences of the generated tool rotation, the basis of the
// plane normal to the face, the misalignment angle against constructed
// rotations, the desired rate against the closed-form solution of
// dtheta/dt = -k sin(theta), and its refusals.
#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "hitflux/face_alignment.hpp"
#include "support/robots.hpp"

namespace {

Eigen::Vector3d random_unit(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
}

}  // namespace

TEST_CASE("the basis of the plane normal to n is orthonormal and right-handed for every n") {
  std::mt19937 rng(20261217);
  std::vector<Eigen::Vector3d> normals = {
      Eigen::Vector3d::UnitZ(),        -Eigen::Vector3d::UnitZ(),
      Eigen::Vector3d::UnitX(),        -Eigen::Vector3d::UnitY(),
      Eigen::Vector3d(1.0, 0.0, -0.0), Eigen::Vector3d(0.6, 0.8, 1e-300).normalized()};
  for (int i = 0; i < 1000; ++i) normals.push_back(random_unit(rng));
  for (const Eigen::Vector3d& n : normals) {
    INFO(n.transpose());
    const Eigen::Matrix<double, 3, 2> P = hitflux::normal_plane_basis(n);
    CHECK((P.transpose() * P - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff() < 1e-14);
    CHECK((P.transpose() * n).cwiseAbs().maxCoeff() < 1e-14);
    CHECK((P.col(0).cross(P.col(1)) - n).cwiseAbs().maxCoeff() < 1e-14);
  }
}

TEST_CASE_TEMPLATE("the alignment Jacobian is the angular velocity normal to the face", Robot,
                   HITFLUX_ALL_ROBOTS) {
  constexpr int N = Robot::kDof;
  const auto qs = hitflux::test::configurations<Robot>(31, 200);
  const auto rates = hitflux::test::configurations<Robot>(32, 200);
  std::mt19937 rng(33);
  double worst = 0.0;
  for (std::size_t t = 0; t < qs.size(); ++t) {
    const typename Robot::JointVector& q = qs[t];
    const typename Robot::JointVector qd = rates[t];
    Eigen::Matrix3d R, R_plus, R_minus;
    Eigen::Vector3d x;
    typename Robot::Jacobian J;
    Robot::tool_pose_and_jacobian(q, R, x, J);
    // Angular velocity from central differences of the tool rotation: skew(dR/dt R^T).
    constexpr double kStep = 1e-6;
    Robot::tool_pose(q + kStep * qd, R_plus, x);
    Robot::tool_pose(q - kStep * qd, R_minus, x);
    const Eigen::Matrix3d W = (R_plus - R_minus) / (2.0 * kStep) * R.transpose();
    const Eigen::Vector3d omega(0.5 * (W(2, 1) - W(1, 2)), 0.5 * (W(0, 2) - W(2, 0)),
                                0.5 * (W(1, 0) - W(0, 1)));
    hitflux::FaceAlignmentTask<N> task;
    const Eigen::Vector3d axis = random_unit(rng);
    const Eigen::Vector3d h = random_unit(rng);
    REQUIRE(hitflux::face_alignment_task<N>(R, J, axis, h, 2.0, task) == hitflux::Status::kOk);
    const Eigen::Vector2d expected = task.plane.transpose() * omega;
    worst = std::max(worst, (task.jacobian * qd - expected).norm() / std::max(1.0, omega.norm()));
    // The normal is the face axis seen from the base, and the plane is normal to it.
    CHECK((task.normal - R * axis).norm() < 1e-12);
    CHECK((task.plane.transpose() * task.normal).norm() < 1e-12);
  }
  MESSAGE(Robot::kName << ": worst alignment-rate error against central differences " << worst);
  CHECK(worst < 1e-8);
}

TEST_CASE("the misalignment is the angle between the face normal and h") {
  using Robot = hitflux::test::Iiwa7;
  constexpr int N = Robot::kDof;
  const typename Robot::Jacobian J = Robot::Jacobian::Zero();
  std::mt19937 rng(34);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d axis = random_unit(rng);
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(3.0 * i / 200.0, random_unit(rng)).toRotationMatrix();
    // h: the face normal R a turned by theta about an axis normal to it.
    const double theta = M_PI * (i + 0.5) / 200.0;
    const Eigen::Vector3d n = R * axis;
    const Eigen::Vector3d normal_to_n = n.cross(random_unit(rng)).normalized();
    const Eigen::Vector3d h = Eigen::AngleAxisd(theta, normal_to_n) * n;
    hitflux::FaceAlignmentTask<N> task;
    REQUIRE(hitflux::face_alignment_task<N>(R, J, axis, h, 1.0, task) == hitflux::Status::kOk);
    CHECK(task.misalignment == doctest::Approx(theta).epsilon(1e-12));
  }
}

TEST_CASE("the desired rate turns the face onto h as dtheta/dt = -k sin(theta)") {
  // A free rigid body turned at w = P w_a: its misalignment against the closed form
  // tan(theta / 2) = tan(theta_0 / 2) exp(-k t).
  using Robot = hitflux::test::Iiwa7;
  constexpr int N = Robot::kDof;
  const typename Robot::Jacobian J = Robot::Jacobian::Zero();
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d h = Eigen::Vector3d(1.0, -2.0, 0.5).normalized();
  Eigen::Matrix3d R = Eigen::AngleAxisd(2.5, Eigen::Vector3d(1.0, 1.0, 0.0).normalized()) *
                      Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const double k = 4.0, dt = 1e-4;
  hitflux::FaceAlignmentTask<N> task;
  REQUIRE(hitflux::face_alignment_task<N>(R, J, axis, h, k, task) == hitflux::Status::kOk);
  const double theta0 = task.misalignment;
  double worst = 0.0;
  for (int step = 1; step <= 20000; ++step) {  // 2 s: theta falls by exp(-8)
    // Midpoint rule on the rotation: the rate at R, then at the half step.
    const Eigen::Vector3d w0 = task.plane * task.desired_rate;
    const Eigen::Matrix3d R_half =
        Eigen::AngleAxisd(0.5 * dt * w0.norm(), w0.normalized()).toRotationMatrix() * R;
    REQUIRE(hitflux::face_alignment_task<N>(R_half, J, axis, h, k, task) == hitflux::Status::kOk);
    const Eigen::Vector3d w = task.plane * task.desired_rate;
    R = Eigen::AngleAxisd(dt * w.norm(), w.normalized()).toRotationMatrix() * R;
    REQUIRE(hitflux::face_alignment_task<N>(R, J, axis, h, k, task) == hitflux::Status::kOk);
    const double expected = 2.0 * std::atan(std::tan(0.5 * theta0) * std::exp(-k * step * dt));
    worst = std::max(worst, std::fabs(task.misalignment - expected));
  }
  MESSAGE("from " << theta0 << " rad: worst deviation from the closed form " << worst << " rad");
  CHECK(worst < 1e-7);
  CHECK(task.misalignment < 1e-3);
}

TEST_CASE("a bad axis, direction or gain is refused and the task is left as it was") {
  using Robot = hitflux::test::Iiwa7;
  constexpr int N = Robot::kDof;
  const typename Robot::Jacobian J = Robot::Jacobian::Ones();
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d unit = Eigen::Vector3d::UnitX();
  hitflux::FaceAlignmentTask<N> task;
  REQUIRE(hitflux::face_alignment_task<N>(R, J, unit, Eigen::Vector3d::UnitY(), 1.0, task) ==
          hitflux::Status::kOk);
  const hitflux::FaceAlignmentTask<N> before = task;
  const auto unchanged = [&] {
    return task.normal == before.normal && task.plane == before.plane &&
           task.misalignment == before.misalignment && task.jacobian == before.jacobian &&
           task.desired_rate == before.desired_rate;
  };
  CHECK(hitflux::face_alignment_task<N>(R, J, 2.0 * unit, unit, 1.0, task) ==
        hitflux::Status::kInvalidArgument);
  CHECK(unchanged());
  CHECK(hitflux::face_alignment_task<N>(R, J, unit, Eigen::Vector3d::Zero(), 1.0, task) ==
        hitflux::Status::kInvalidArgument);
  CHECK(unchanged());
  CHECK(hitflux::face_alignment_task<N>(R, J, unit, unit, -1.0, task) ==
        hitflux::Status::kInvalidArgument);
  CHECK(unchanged());
  CHECK(hitflux::face_alignment_task<N>(R, J, unit, Eigen::Vector3d(NAN, 0.0, 0.0), 1.0, task) ==
        hitflux::Status::kNonFiniteInput);
  CHECK(unchanged());
  typename Robot::Jacobian bad = J;
  bad(4, 2) = INFINITY;
  CHECK(hitflux::face_alignment_task<N>(R, bad, unit, unit, 1.0, task) ==
        hitflux::Status::kNonFiniteInput);
  CHECK(unchanged());
}

// The simulator against closed-form physics and the generated model (an
// independent derivation from the same chain constants): ODE's arm dynamics
// against M(q), impacts against eq. 6, sliding against v^2 / (2 mu g).
#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "hitflux/model.hpp"
#include "hitflux/sim/arm.hpp"
#include "hitflux/sim/environment.hpp"
#include "hitflux/robots/iiwa14_pybullet.hpp"
#include "hitflux/robots/iiwa7.hpp"

using hitflux::sim::Arm;
using hitflux::sim::BoxSpec;
using hitflux::sim::Environment;
using hitflux::sim::StrikerSpec;
using hitflux::sim::TableSpec;
using hitflux::sim::WorldSettings;
using Iiwa7 = hitflux::robots::iiwa7::Robot;
using Iiwa14 = hitflux::robots::iiwa14_pybullet::Robot;

namespace {

WorldSettings zero_gravity() {
  WorldSettings w;
  w.gravity.setZero();
  return w;
}

/// Post-impact object speed for a striker of effective mass lambda moving at v
/// onto an object of mass m at rest: (1 + e) (1 + m / lambda)^-1 v (eqs. 6, 7).
double eq6_object_speed(double lambda, double m, double v, double e) {
  return (1.0 + e) * v / (1.0 + m / lambda);
}

template <class Robot>
void check_arm_dynamics(const typename Robot::JointVector& q) {
  Environment env(zero_gravity());
  Arm<Robot> arm(env, StrikerSpec{}, q);
  // The bodies read back the configuration they were placed at, and the tool
  // sits where the generated forward kinematics puts it.
  CHECK((arm.positions() - q).norm() < 1e-9);
  Eigen::Matrix3d R;
  Eigen::Vector3d tool;
  Robot::tool_pose(q, R, tool);
  CHECK((arm.tool_position() - tool).norm() < 1e-9);

  const hitflux::Model<Robot> model;
  typename Robot::JointVector tau;
  for (int i = 0; i < Robot::kDof; ++i)
    tau(i) = (i % 2 == 0 ? 0.05 : -0.04) * model.effort_limits()(i);
  typename Robot::MassMatrix M;
  Robot::mass_matrix(q, M);
  const typename Robot::JointVector expected = M.ldlt().solve(tau);

  const double dt = 1e-3;
  arm.apply_torques(tau);
  env.step(dt);
  const typename Robot::JointVector measured = arm.velocities() / dt;
  const double error = (measured - expected).norm() / expected.norm();
  MESSAGE(Robot::kName << " q = " << q.transpose()
                       << ": |qdd_ode - M^-1 tau| / |M^-1 tau| = " << error);
  CHECK(error < 0.01);
}

}  // namespace

TEST_CASE("ODE arm dynamics from rest without gravity: qdd = M(q)^-1 tau within 1 %") {
  Iiwa7::JointVector q;
  q << 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0;
  check_arm_dynamics<Iiwa7>(q);
  q << 0.3, 0.7, -0.2, -1.4, 0.5, 0.9, -0.3;
  check_arm_dynamics<Iiwa7>(q);
  q << -1.2, -0.4, 1.1, 1.6, -2.0, -1.0, 2.5;
  check_arm_dynamics<Iiwa7>(q);
  q << 1.0, 1.0, 0.0, -1.4, 0.0, -0.8, 0.0;
  check_arm_dynamics<Iiwa7>(q);
  q << 0.5, -1.0, 0.8, -0.6, 1.3, 1.7, -1.1;
  check_arm_dynamics<Iiwa14>(q);
  q << 0.0, 0.6, 0.0, -1.2, 0.0, 1.1, 0.0;
  check_arm_dynamics<Iiwa14>(q);
}

TEST_CASE("ODE gravity on the arm is the generated g(q): tau = g(q) holds it still") {
  Environment env(WorldSettings{});
  Iiwa7::JointVector q;
  q << 0.3, 0.7, -0.2, -1.4, 0.5, 0.9, -0.3;
  Arm<Iiwa7> arm(env, StrikerSpec{}, q);
  Iiwa7::JointVector g;
  Iiwa7::gravity_torques(q, g);
  Iiwa7::MassMatrix M;
  Iiwa7::mass_matrix(q, M);
  const Iiwa7::JointVector free_fall = M.ldlt().solve(-g);  // qdd with no torque
  const double dt = 1e-3;
  arm.apply_torques(g);
  env.step(dt);
  const double residual = (arm.velocities() / dt).norm() / free_fall.norm();
  MESSAGE("|qdd| under tau = g(q), relative to the torque-free fall: " << residual);
  CHECK(residual < 0.01);
}

TEST_CASE("free striker onto a resting box: eq. 6 within 1 % for e = 0, 0.5, 1") {
  const double dt = 1e-3;
  const double v = 1.2, lambda = 3.0;
  for (const double e : {0.0, 0.5, 1.0}) {
    for (const double m : {0.4, 2.0}) {
      WorldSettings w;
      w.surface_layer = 1.5 * v * dt;
      Environment env(w);
      TableSpec table;
      env.add_table(table);
      BoxSpec box;
      box.mass = m;
      box.restitution = e;
      box.position = Eigen::Vector3d(0.8, 0.0, table.top() + 0.5 * box.size.z());
      const int index = env.add_box(box);
      // A free-flying cube of mass lambda (gravity off), face-on, 3 mm short
      // of the box, moving at v along +x.
      const dBodyID striker = dBodyCreate(env.world());
      dMass mass;
      dMassSetBoxTotal(&mass, lambda, 0.06, 0.06, 0.06);
      dBodySetMass(striker, &mass);
      dBodySetGravityMode(striker, 0);
      dBodySetPosition(striker, box.position.x() - 0.5 * box.size.x() - 0.03 - 0.003, 0.0,
                       box.position.z());
      dBodySetLinearVel(striker, v, 0.0, 0.0);
      const dGeomID geom = dCreateBox(env.space(), 0.06, 0.06, 0.06);
      dGeomSetBody(geom, striker);
      env.set_striker(geom);
      bool hit = false;
      double speed_before = 0.0;
      for (int k = 0; k < 100 && !hit; ++k) {
        speed_before = dBodyGetLinearVel(striker)[0];
        env.step(dt);
        hit = env.contacts().striker_box;
      }
      REQUIRE(hit);
      const double expected = eq6_object_speed(lambda, m, speed_before, e);
      const double measured = env.box_state(index).velocity.x();
      MESSAGE("e = " << e << ", m = " << m << " kg: box " << measured << " m/s, eq. 6 "
                     << expected);
      CHECK(std::fabs(measured - expected) < 0.01 * expected);
    }
  }
}

TEST_CASE("torque-free arm onto a box: eq. 6 from lambda_h within 3 %") {
  // iiwa7 reaching forward in the x-z plane with the block face-on to +x:
  // joints 2, 4, 6 turn about y, -y, y, so the tool z axis is pitched by
  // q2 - q4 + q6 from vertical, pi / 2 here. An edge contact would put the
  // impulse off the box's centre, which eq. 6 does not model.
  Iiwa7::JointVector q0;
  q0 << 0.0, 1.0, 0.0, -1.4, 0.0, std::numbers::pi / 2 - 1.0 - 1.4, 0.0;
  const Eigen::Vector3d h = Eigen::Vector3d::UnitX();
  const double dt = 1e-3, v = 0.8;
  const hitflux::Model<Iiwa7> model;
  hitflux::Data<Iiwa7> data(model);
  for (const double e : {0.0, 0.5}) {
    for (const double m : {0.4, 2.0}) {
      WorldSettings w = zero_gravity();
      w.surface_layer = 2.0 * v * dt;
      Environment env(w);
      Arm<Iiwa7> arm(env, StrikerSpec{}, q0);
      Iiwa7::Jacobian J;
      Iiwa7::tool_jacobian(q0, J);
      const Eigen::Matrix<double, 3, 7> Jv = J.topRows<3>();
      REQUIRE(arm.tool_rotation().col(2).dot(h) > 1.0 - 1e-12);
      const Iiwa7::JointVector qd = Jv.transpose() * (Jv * Jv.transpose()).ldlt().solve(v * h);
      arm.set_state(q0, qd);
      // Box floating (no gravity, no table) 2 mm in front of the block's face.
      BoxSpec box;
      box.mass = m;
      box.restitution = e;
      const double block_front = arm.tool_position().x() + 0.5 * 0.05;
      box.position =
          arm.tool_position() +
          Eigen::Vector3d(block_front - arm.tool_position().x() + 0.5 * box.size.x() + 0.002, 0, 0);
      const int index = env.add_box(box);
      bool hit = false;
      double lambda = 0.0, speed_before = 0.0;
      for (int k = 0; k < 100 && !hit; ++k) {
        REQUIRE(hitflux::succeeded(
            hitflux::compute_directional_inertia(model, data, arm.positions(), h)));
        lambda = data.directional_inertia;
        speed_before = arm.tool_velocity().dot(h);
        env.step(dt);
        hit = env.contacts().striker_box;
      }
      REQUIRE(hit);
      const double expected = eq6_object_speed(lambda, m, speed_before, e);
      const double measured = env.box_state(index).velocity.dot(h);
      MESSAGE("e = " << e << ", m = " << m << " kg, lambda_h = " << lambda
                     << " kg, v_h = " << speed_before << " m/s: box " << measured << " m/s, eq. 6 "
                     << expected << " (" << 100.0 * (measured / expected - 1.0) << " %)");
      CHECK(std::fabs(measured - expected) < 0.03 * expected);
    }
  }
}

TEST_CASE("sliding box: distance v^2 / (2 mu g) within 3 % in several directions") {
  const double dt = 1e-3, v = 1.0;
  for (const double mu : {0.3, 0.6}) {
    for (const double degrees : {0.0, 30.0, 45.0, 135.0, 250.0}) {
      WorldSettings w;
      Environment env(w);
      TableSpec table;
      table.size = Eigen::Vector3d(3.0, 3.0, 0.05);
      table.position = Eigen::Vector3d(0.0, 0.0, 0.175);
      env.add_table(table);
      BoxSpec box;
      box.friction = mu;
      box.position = Eigen::Vector3d(0.0, 0.0, table.top() + 0.5 * box.size.z());
      const int index = env.add_box(box);
      for (int k = 0; k < 200; ++k) env.step(dt);  // settle into the surface layer
      const double angle = degrees * std::numbers::pi / 180.0;
      const Eigen::Vector3d direction(std::cos(angle), std::sin(angle), 0.0);
      env.set_box_velocity(index, v * direction);
      const Eigen::Vector3d start = env.box_state(index).position;
      int k = 0;
      for (; k < 5000 && env.box_state(index).velocity.norm() > 1e-6; ++k) env.step(dt);
      const Eigen::Vector3d travel = env.box_state(index).position - start;
      const double expected = v * v / (2.0 * mu * w.gravity.norm());
      MESSAGE("mu = " << mu << ", " << degrees << " deg: slid " << travel.norm() << " m in "
                      << k * dt << " s, v^2/(2 mu g) = " << expected << " m, off the push line by "
                      << (travel - travel.dot(direction) * direction).norm() << " m");
      CHECK(std::fabs(travel.norm() - expected) < 0.03 * expected);
      CHECK((travel - travel.dot(direction) * direction).norm() < 0.01 * expected);
    }
  }
}

TEST_CASE(
    "torque-free arm, general configuration: a frictionless impact meets 1 / (h^T Lambda_t^-1 h)") {
  // Off the symmetric plane h is not an eigenvector of Lambda_t; the normal
  // impulse then meets the mobility's inverse, not lambda_h = h^T Lambda_t h.
  // Sphere striker: the contact stays on the line through the box's centre.
  Iiwa7::JointVector q0;
  q0 << -0.177, 0.776, 0.233, -1.649, 0.216, -0.283, -0.019;
  const Eigen::Vector3d h = Eigen::Vector3d::UnitX();
  const double dt = 1e-3, v = 0.8, m = 0.4, e = 0.5;
  const hitflux::Model<Iiwa7> model;
  hitflux::Data<Iiwa7> data(model);
  WorldSettings w = zero_gravity();
  w.surface_layer = 2.0 * v * dt;
  Environment env(w);
  StrikerSpec sphere;
  sphere.shape = StrikerSpec::Shape::kSphere;
  Arm<Iiwa7> arm(env, sphere, q0);
  Iiwa7::Jacobian J;
  Iiwa7::tool_jacobian(q0, J);
  const Eigen::Matrix<double, 3, 7> Jv = J.topRows<3>();
  arm.set_state(q0, Jv.transpose() * (Jv * Jv.transpose()).ldlt().solve(v * h));
  BoxSpec box;
  box.mass = m;
  box.restitution = e;
  box.position =
      arm.tool_position() + Eigen::Vector3d(sphere.radius + 0.5 * box.size.x() + 0.002, 0, 0);
  const int index = env.add_box(box);
  bool hit = false;
  double speed_before = 0.0;
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 100 && !hit; ++k) {
    REQUIRE(hitflux::succeeded(
        hitflux::compute_translational_task_inertia(model, data, arm.positions())));
    inertia = data.translational_inertia;
    speed_before = arm.tool_velocity().dot(h);
    env.step(dt);
    hit = env.contacts().striker_box;
  }
  REQUIRE(hit);
  const double lambda_h = h.dot(inertia * h);
  const double normal_mass = 1.0 / h.dot(inertia.inverse() * h);
  const double measured = env.box_state(index).velocity.dot(h);
  const double with_normal_mass = eq6_object_speed(normal_mass, m, speed_before, e);
  const double with_lambda_h = eq6_object_speed(lambda_h, m, speed_before, e);
  MESSAGE("lambda_h = " << lambda_h << " kg, 1/(h^T Lambda_t^-1 h) = " << normal_mass << " kg: box "
                        << measured << " m/s, eq. 6 with the latter " << with_normal_mass
                        << " m/s, with lambda_h " << with_lambda_h << " m/s");
  CHECK(std::fabs(measured - with_normal_mass) < 0.01 * with_normal_mass);
  CHECK(lambda_h > 2.0 * normal_mass);
}

// The model layer allocates nothing: Eigen's run-time malloc guard is on
// (EIGEN_RUNTIME_NO_MALLOC, any Eigen heap use asserts) and the global
// operator new is counted over 10,000 evaluations of every function.
#define EIGEN_RUNTIME_NO_MALLOC
#include <doctest/doctest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "hitflux/box_qp.hpp"
#include "hitflux/face_alignment.hpp"
#include "hitflux/hitting_controller.hpp"
#include "hitflux/inertia_metrics.hpp"
#include "hitflux/inertia_qp.hpp"
#include "hitflux/manipulability.hpp"
#include "hitflux/model.hpp"
#include "hitflux/redundancy.hpp"
#include "support/allocation_counter.hpp"
#include "support/robots.hpp"

TEST_CASE_TEMPLATE("model layer performs no heap allocation", Robot, HITFLUX_ALL_ROBOTS) {
  constexpr int N = Robot::kDof;
  const auto qs = hitflux::test::configurations<Robot>(21, 100);
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  std::array<Eigen::Matrix3d, N> fd;
  const Eigen::Vector3d h(1.0, 0.0, 0.0);
  typename Robot::JointVector g;
  int failures = 0;
  double checksum = 0.0;
  const hitflux::SpdInertia target(Eigen::Vector3d(3.0, 4.0, 2.0).asDiagonal());
  double divergence = 0.0;
  typename Robot::JointVector stein_gradient;

  Eigen::internal::set_is_malloc_allowed(false);
  const long before = hitflux::test::allocation_count();
  for (int i = 0; i < 10000; ++i) {
    const auto& q = qs[static_cast<std::size_t>(i) % qs.size()];
    failures += hitflux::failed(hitflux::compute_translational_task_inertia(model, data, q));
    failures += hitflux::failed(hitflux::compute_task_inertia(model, data, q));
    failures += hitflux::failed(hitflux::compute_directional_inertia_gradient(model, data, q, h));
    failures +=
        hitflux::failed(hitflux::compute_translational_task_inertia_gradient(model, data, q));
    failures += hitflux::failed(hitflux::compute_task_inertia_gradient(model, data, q));
    failures +=
        hitflux::failed(hitflux::translational_task_inertia_gradient_fd(model, data, q, 1e-3, fd));
    failures += hitflux::failed(hitflux::compute_stein_divergence_gradient(
        model, data, q, target, divergence, stein_gradient));
    Robot::gravity_torques(q, g);
    Robot::inverse_dynamics(q, g, g, g);
    checksum += data.directional_inertia + g(0) + fd[0](0, 0) + divergence + stein_gradient(0);
  }
  // The box QP on a QP built from the model (H = M + I, g = -tau).
  hitflux::BoxQpResult<N> qp;
  for (int i = 0; i < 1000; ++i) {
    const auto& q = qs[static_cast<std::size_t>(i) % qs.size()];
    Robot::mass_matrix(q, data.mass);
    const typename Robot::MassMatrix H = data.mass + Robot::MassMatrix::Identity();
    failures += hitflux::failed(
        hitflux::solve_box_qp<N>(H, q, -0.1 * q.cwiseAbs(), 0.1 * q.cwiseAbs(), q, qp));
    checksum += qp.x(0);
  }
  // Inertia QP steps and the q_m solver.
  hitflux::InertiaQpStep<N> qp_step;
  for (int i = 0; i < 200; ++i) {
    const auto& q = qs[static_cast<std::size_t>(i) % qs.size()];
    failures += hitflux::failed(
        hitflux::compute_inertia_qp_step(model, data, q, Eigen::Vector3d(0.1, 0.0, -0.1), target,
                                         {}, 1e-3, qp_step.joint_velocity, qp_step));
    checksum += qp_step.joint_velocity(0);
  }
  hitflux::ManipulabilityResult<N> qm;
  Eigen::Matrix3d R;
  Eigen::Vector3d x;
  Robot::tool_pose(qs[0], R, x);
  failures += hitflux::failed(hitflux::maximise_manipulability(model, qs[1], x, h, {}, qm));
  checksum += qm.manipulability;
  hitflux::FaceAlignmentTask<N> alignment;
  for (int i = 0; i < 1000; ++i) {
    const auto& q = qs[static_cast<std::size_t>(i) % qs.size()];
    Robot::tool_pose_and_jacobian(q, R, x, data.jacobian);
    failures += hitflux::failed(hitflux::face_alignment_task<N>(
        R, data.jacobian, Eigen::Vector3d::UnitZ(), h, 5.0, alignment));
    typename Robot::JointVector two_task;
    Eigen::Matrix<double, N, N> both_null;
    failures += hitflux::prioritized_two_task_velocity<N>(
                    data.jacobian.template topRows<3>(), h, alignment.jacobian,
                    alignment.desired_rate, 1e-3, 0.05, two_task, both_null)
                    ? 0
                    : 1;
    checksum += alignment.desired_rate(0) + alignment.jacobian(1, 0) + two_task(0);
  }
  const long after = hitflux::test::allocation_count();
  Eigen::internal::set_is_malloc_allowed(true);

  CHECK(after - before == 0);
  CHECK(failures < 10000);
  CHECK(std::isfinite(checksum));
}

TEST_CASE(
    "10,000 controller steps in every mode, shaped or not, with a flat striker's face task or "
    "not, activate, set_target, deactivate allocate nothing") {
  using Robot = hitflux::test::Iiwa7;
  hitflux::Model<Robot> model;
  const auto qs = hitflux::test::configurations<Robot>(22, 100);
  long allocations = 0;
  int failures = 0;
  double checksum = 0.0;
  for (const bool face : {false, true})
  for (const bool limit_motion : {false, true})
  for (const auto mode :
       {hitflux::ControlMode::kInverseKinematics, hitflux::ControlMode::kIncreasingInertia,
        hitflux::ControlMode::kSpecificInertia, hitflux::ControlMode::kInertiaQp,
        hitflux::ControlMode::kHighSpeedBaseline}) {
    auto config = hitflux::test::sample_controller_config(mode);
    config.limit_motion = limit_motion;
    if (face) config.face_axis = Eigen::Vector3d::UnitZ();
    hitflux::HittingController<Robot> controller(model);
    REQUIRE(controller.configure(config).succeeded());  // setup: may allocate
    hitflux::RobotState<Robot> state;
    hitflux::JointCommand<Robot> command;
    Eigen::internal::set_is_malloc_allowed(false);
    const long before = hitflux::test::allocation_count();
    failures += hitflux::failed(controller.activate());
    for (int i = 0; i < 10000; ++i) {
      state.q = qs[static_cast<std::size_t>(i) % qs.size()];
      if (i % 100 == 50) {
        // A moving target, and a refused one (direction zero).
        const Eigen::Vector3d moved = config.hit_point + Eigen::Vector3d(0.0, 1e-4 * (i % 7), 0.0);
        failures +=
            !controller.set_target(moved, config.direction, config.desired_flux).succeeded();
        failures += controller.set_target(moved, Eigen::Vector3d::Zero(), 0.5).succeeded();
      }
      failures += hitflux::failed(controller.step(state, 1e-3, command));
      checksum += command.velocity(0);
    }
    failures += hitflux::failed(controller.deactivate());
    allocations += hitflux::test::allocation_count() - before;
    Eigen::internal::set_is_malloc_allowed(true);
  }
  CHECK(allocations == 0);
  CHECK(failures < 100000);
  CHECK(std::isfinite(checksum));
}

TEST_CASE("the allocation counter itself counts") {
  const long before = hitflux::test::allocation_count();
  // A direct call of the allocation function, which (unlike a new-expression)
  // the compiler may not elide.
  void* p = ::operator new(sizeof(int));
  ::operator delete(p);
  CHECK(hitflux::test::allocation_count() - before == 1);
}

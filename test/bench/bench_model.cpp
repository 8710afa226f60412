// Model-layer benchmarks for the iiwa7: the generated code against orocos-KDL
// on the same 1,000 random configurations, one call per iteration, median of 5
// repetitions. Ends with a table of per-call medians and the ratios the
// foundation issue asks for. Run: build/test/bench/hitflux-bench-model
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "hitflux/box_qp.hpp"
#include "hitflux/hitting_controller.hpp"
#include "hitflux/inertia_metrics.hpp"
#include "hitflux/model.hpp"
#include "support/robots.hpp"

namespace {

using Robot = hitflux::test::Iiwa7;
constexpr int N = Robot::kDof;

const std::vector<Robot::JointVector>& qs() {
  static const auto configurations = hitflux::test::configurations<Robot>(20261214, 1000);
  return configurations;
}

hitflux::test::KdlReference& kdl() {
  static hitflux::test::KdlReference reference = hitflux::test::kdl_reference<Robot>();
  return reference;
}

struct Fixture {
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data{model};
};

template <class F>
void loop(benchmark::State& state, F&& f) {
  std::size_t i = 0;
  const auto& q = qs();
  for (auto _ : state) {
    f(q[i]);
    i = (i + 1 == q.size()) ? 0 : i + 1;
  }
}

void pose_jacobian(benchmark::State& state) {
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  Robot::Jacobian J;
  loop(state, [&](const Robot::JointVector& q) {
    Robot::tool_pose_and_jacobian(q, R, p, J);
    benchmark::DoNotOptimize(J.data());
  });
}
void pose_jacobian_kdl(benchmark::State& state) {
  Eigen::Isometry3d pose;
  Eigen::Matrix<double, 6, N> J;
  Eigen::Map<Eigen::MatrixXd> Jmap(J.data(), 6, N);
  loop(state, [&](const Robot::JointVector& q) {
    kdl().tool_pose(q, pose);
    kdl().jacobian(q, Jmap);
    benchmark::DoNotOptimize(J.data());
  });
}
void mass_matrix(benchmark::State& state) {
  Robot::MassMatrix M;
  loop(state, [&](const Robot::JointVector& q) {
    Robot::mass_matrix(q, M);
    benchmark::DoNotOptimize(M.data());
  });
}
void mass_matrix_kdl(benchmark::State& state) {
  Robot::MassMatrix M;
  Eigen::Map<Eigen::MatrixXd> Mmap(M.data(), N, N);
  loop(state, [&](const Robot::JointVector& q) {
    kdl().mass_matrix(q, Mmap);
    benchmark::DoNotOptimize(M.data());
  });
}
void translational_inertia(benchmark::State& state) {
  Fixture f;
  loop(state, [&](const Robot::JointVector& q) {
    benchmark::DoNotOptimize(hitflux::compute_translational_task_inertia(f.model, f.data, q));
    benchmark::DoNotOptimize(f.data.translational_inertia.data());
  });
}
void translational_inertia_kdl(benchmark::State& state) {
  Eigen::Matrix3d L;
  loop(state, [&](const Robot::JointVector& q) {
    L = kdl().translational_task_inertia(q);
    benchmark::DoNotOptimize(L.data());
  });
}
void task_inertia_6(benchmark::State& state) {
  Fixture f;
  loop(state, [&](const Robot::JointVector& q) {
    benchmark::DoNotOptimize(hitflux::compute_task_inertia(f.model, f.data, q));
    benchmark::DoNotOptimize(f.data.task_inertia.data());
  });
}
void task_inertia_6_kdl(benchmark::State& state) {
  Eigen::Matrix<double, 6, 6> L;
  Eigen::Map<Eigen::MatrixXd> Lmap(L.data(), 6, 6);
  loop(state, [&](const Robot::JointVector& q) {
    kdl().task_inertia(q, Lmap);
    benchmark::DoNotOptimize(L.data());
  });
}
void inertia_gradient_analytic(benchmark::State& state) {
  Fixture f;
  loop(state, [&](const Robot::JointVector& q) {
    benchmark::DoNotOptimize(
        hitflux::compute_translational_task_inertia_gradient(f.model, f.data, q));
    benchmark::DoNotOptimize(f.data.translational_inertia_gradient[0].data());
  });
}
void inertia_gradient_analytic_6(benchmark::State& state) {
  Fixture f;
  loop(state, [&](const Robot::JointVector& q) {
    benchmark::DoNotOptimize(hitflux::compute_task_inertia_gradient(f.model, f.data, q));
    benchmark::DoNotOptimize(f.data.task_inertia_gradient[0].data());
  });
}
void inertia_gradient_fd(benchmark::State& state) {
  Fixture f;
  std::array<Eigen::Matrix3d, N> g;
  loop(state, [&](const Robot::JointVector& q) {
    benchmark::DoNotOptimize(
        hitflux::translational_task_inertia_gradient_fd(f.model, f.data, q, 1e-3, g));
    benchmark::DoNotOptimize(g[0].data());
  });
}
void inertia_gradient_fd_kdl(benchmark::State& state) {
  std::vector<Eigen::Matrix3d> g(N);
  loop(state, [&](const Robot::JointVector& q) {
    kdl().translational_task_inertia_fd_gradient(q, 1e-3, g);
    benchmark::DoNotOptimize(g[0].data());
  });
}
void directional_gradient(benchmark::State& state) {
  Fixture f;
  const Eigen::Vector3d h = Eigen::Vector3d::UnitX();
  loop(state, [&](const Robot::JointVector& q) {
    benchmark::DoNotOptimize(hitflux::compute_directional_inertia_gradient(f.model, f.data, q, h));
    benchmark::DoNotOptimize(f.data.directional_inertia_gradient.data());
  });
}
// The pass that compute_directional_inertia_gradient makes beyond Lambda_t, on
// the Jacobian and trig of each configuration (evaluated before the timing).
void mobility_gradient_only(benchmark::State& state) {
  const Eigen::Vector3d u(2.0, -1.0, 0.5);
  const auto& configurations = qs();
  std::vector<Robot::Jacobian> jacobians(configurations.size());
  std::vector<Eigen::Matrix<double, Robot::kDof, 2>> trig(configurations.size());
  for (std::size_t i = 0; i < configurations.size(); ++i) {
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    Robot::MassMatrix M;
    Robot::pose_jacobian_mass_matrix_and_trig(configurations[i], R, p, jacobians[i], M, trig[i]);
  }
  Robot::JointVector g;
  loop(state, [&](const Robot::JointVector& q) {
    const auto i = static_cast<std::size_t>(&q - configurations.data());
    Robot::mobility_gradient_from_trig(q, trig[i], jacobians[i], u, q, g);
    benchmark::DoNotOptimize(g.data());
  });
}

void stein_divergence_gradient(benchmark::State& state) {
  Fixture f;
  const hitflux::SpdInertia target(Eigen::Vector3d(3.0, 4.0, 2.0).asDiagonal());
  double g = 0.0;
  Robot::JointVector gradient;
  loop(state, [&](const Robot::JointVector& q) {
    benchmark::DoNotOptimize(
        hitflux::compute_stein_divergence_gradient(f.model, f.data, q, target, g, gradient));
    benchmark::DoNotOptimize(gradient.data());
  });
}

/// 1,000 random 7-variable box QPs whose solutions have 0 to 3 active bounds.
struct QpSet {
  std::vector<Eigen::Matrix<double, 7, 7>> H;
  std::vector<Eigen::Matrix<double, 7, 1>> g, lower, upper;
  QpSet() {
    std::mt19937_64 rng(99);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    while (H.size() < 1000) {
      Eigen::Matrix<double, 7, 7> A;
      for (int i = 0; i < 49; ++i) A(i) = U(rng);
      const Eigen::Matrix<double, 7, 7> h =
          A * A.transpose() + 0.1 * Eigen::Matrix<double, 7, 7>::Identity();
      Eigen::Matrix<double, 7, 1> gg, l, u;
      for (int i = 0; i < 7; ++i) {
        gg(i) = U(rng);
        l(i) = -0.3 - 0.5 * (U(rng) + 1.0);
        u(i) = 0.3 + 0.5 * (U(rng) + 1.0);
      }
      hitflux::BoxQpResult<7> r;
      if (hitflux::solve_box_qp<7>(h, gg, l, u, Eigen::Matrix<double, 7, 1>::Zero(), r) !=
          hitflux::Status::kOk)
        continue;
      int active = 0;
      for (const auto st : r.state) active += st != hitflux::BoundState::kFree;
      if (active > 3) continue;
      H.push_back(h);
      g.push_back(gg);
      lower.push_back(l);
      upper.push_back(u);
    }
  }
};

void box_qp_7(benchmark::State& state) {
  static const QpSet set;
  hitflux::BoxQpResult<7> r;
  std::size_t i = 0;
  long worst = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(hitflux::solve_box_qp<7>(
        set.H[i], set.g[i], set.lower[i], set.upper[i], Eigen::Matrix<double, 7, 1>::Zero(), r));
    benchmark::DoNotOptimize(r.x.data());
    worst = std::max<long>(worst, r.iterations);
    i = (i + 1 == set.H.size()) ? 0 : i + 1;
  }
  state.counters["max_iterations"] = static_cast<double>(worst);
}

/// One full controller step (model, Lambda, gradient, DS, QP where used).
void controller_step(benchmark::State& state, hitflux::ControlMode mode) {
  static const hitflux::Model<Robot> model;
  const auto config = hitflux::test::sample_controller_config(mode);
  hitflux::HittingController<Robot> controller(model);
  hitflux::test::start_controller(controller, config);
  hitflux::RobotState<Robot> robot;
  hitflux::JointCommand<Robot> command;
  loop(state, [&](const Robot::JointVector& q) {
    robot.q = q;
    benchmark::DoNotOptimize(controller.step(robot, 1e-3, command));
    benchmark::DoNotOptimize(command.velocity.data());
  });
}
void step_ik(benchmark::State& s) { controller_step(s, hitflux::ControlMode::kInverseKinematics); }
void step_increasing(benchmark::State& s) {
  controller_step(s, hitflux::ControlMode::kIncreasingInertia);
}
void step_specific(benchmark::State& s) {
  controller_step(s, hitflux::ControlMode::kSpecificInertia);
}
void step_inertia_qp(benchmark::State& s) { controller_step(s, hitflux::ControlMode::kInertiaQp); }
void step_baseline(benchmark::State& s) {
  controller_step(s, hitflux::ControlMode::kHighSpeedBaseline);
}

#define HITFLUX_BENCH(fn) BENCHMARK(fn)->Repetitions(5)->ReportAggregatesOnly(true)
HITFLUX_BENCH(pose_jacobian);
HITFLUX_BENCH(pose_jacobian_kdl);
HITFLUX_BENCH(mass_matrix);
HITFLUX_BENCH(mass_matrix_kdl);
HITFLUX_BENCH(translational_inertia);
HITFLUX_BENCH(translational_inertia_kdl);
HITFLUX_BENCH(task_inertia_6);
HITFLUX_BENCH(task_inertia_6_kdl);
HITFLUX_BENCH(inertia_gradient_analytic);
HITFLUX_BENCH(inertia_gradient_analytic_6);
HITFLUX_BENCH(inertia_gradient_fd);
HITFLUX_BENCH(inertia_gradient_fd_kdl);
HITFLUX_BENCH(directional_gradient);
HITFLUX_BENCH(mobility_gradient_only);
HITFLUX_BENCH(stein_divergence_gradient);
HITFLUX_BENCH(box_qp_7);
HITFLUX_BENCH(step_ik);
HITFLUX_BENCH(step_increasing);
HITFLUX_BENCH(step_specific);
HITFLUX_BENCH(step_inertia_qp);
HITFLUX_BENCH(step_baseline);

/// Console output as usual, plus the per-call medians for the summary.
class MedianCollector : public benchmark::ConsoleReporter {
 public:
  // Tabular without terminal colours: the output goes to files and docs.
  MedianCollector() : benchmark::ConsoleReporter(OO_Tabular) {}
  std::map<std::string, double> median_ns;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name == "median") {
        median_ns[r.run_name.function_name] = r.GetAdjustedRealTime();
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  MedianCollector reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  auto& m = reporter.median_ns;
  auto us = [&](const char* name) { return m.count(name) ? m[name] / 1000.0 : 0.0; };
  auto ratio = [&](const char* a, const char* b) { return us(b) > 0 ? us(a) / us(b) : 0.0; };
  std::printf(
      "\nhitflux model layer, iiwa7, median per call (us) over 1,000 random configurations\n");
  std::printf("%-38s %10s %10s %8s\n", "quantity", "hitflux", "KDL", "KDL/ours");
  auto row = [&](const char* label, const char* ours, const char* theirs) {
    std::printf("%-38s %10.3f %10.3f %8.1f\n", label, us(ours), us(theirs), ratio(theirs, ours));
  };
  row("tool pose + Jacobian", "pose_jacobian", "pose_jacobian_kdl");
  row("M(q)", "mass_matrix", "mass_matrix_kdl");
  row("Lambda_t(q) 3x3", "translational_inertia", "translational_inertia_kdl");
  row("Lambda(q) 6x6", "task_inertia_6", "task_inertia_6_kdl");
  row("dLambda_t/dq analytic vs FD on KDL", "inertia_gradient_analytic", "inertia_gradient_fd_kdl");
  std::printf("%-38s %10.3f\n", "dLambda/dq 6x6 analytic", us("inertia_gradient_analytic_6"));
  std::printf("%-38s %10.3f\n", "dLambda_t/dq FD (Alg. 1), generated", us("inertia_gradient_fd"));
  std::printf("%-38s %10.3f\n", "dlambda_h/dq (from q, incl. Lambda_t)",
              us("directional_gradient"));
  std::printf("%-38s %10.3f\n", "  of which mobility_gradient_from_trig",
              us("mobility_gradient_only"));
  std::printf("%-38s %10.3f\n", "  dlambda_h/dq beyond Lambda_t",
              us("directional_gradient") - us("translational_inertia"));
  std::printf("%-38s %10.3f\n", "Stein divergence + dg/dq (from q)",
              us("stein_divergence_gradient"));
  std::printf("%-38s %10.3f\n", "box QP, 7 variables, <= 3 active", us("box_qp_7"));
  std::printf("controller step (eq. 13 / 18 / 21 / 24 / 25): %.3f / %.3f / %.3f / %.3f / %.3f us\n",
              us("step_ik"), us("step_increasing"), us("step_specific"), us("step_inertia_qp"),
              us("step_baseline"));
  std::printf("\nratios: FD(generated)/analytic %.2f, FD(KDL)/analytic %.2f\n",
              ratio("inertia_gradient_fd", "inertia_gradient_analytic"),
              ratio("inertia_gradient_fd_kdl", "inertia_gradient_analytic"));
  return 0;
}

// Controller benchmarks for the iiwa7:
//
//  1. Per-call latency of one full HittingController::step (model, Lambda_t,
//     gradient, DS, QP where used) in each of the five modes: every call timed
//     on its own with std::chrono::steady_clock over 100,000 states, half along
//     closed-loop kinematic hitting trajectories (20 runs of 2,500 steps at
//     1 kHz from perturbed start configurations, the contact switch included)
//     and half random configurations within the joint limits. Median, 99.9th
//     percentile and maximum as user counters and in the summary. The figures
//     include one steady_clock read (the timer's own cost is measured and
//     printed next to them).
//  2. The inertia QP's iteration count (InertiaQpStep::qp_iterations): worst
//     and mean over 100,000 random states (cold start) and along the
//     closed-loop trajectories (warm start from the previous step), next to
//     the box QP's proven cap (N + 1) 3^N.
//  3. The inertia-QP step (eq. 24) computed with orocos-KDL dynamics (J, M and
//     Lambda_t = (J_v M^-1 J_v^T)^-1 from KDL) and a finite-
//     difference Stein gradient, fed to the same box QP, against hitflux's
//     compute_inertia_qp_step, side by side on the same 1,000 states; central
//     differences (2N + 1 evaluations of J and M) and the paper's forward
//     differences (Algorithm 1, N + 1). Before any benchmark runs the program
//     checks that each gives the same joint velocity as hitflux's (central: to
//     1e-5 relative on every state; forward, truncation-limited: 1e-2) and
//     exits with a message otherwise.
//
// Ends with a summary table. Run: build/test/bench/hitflux-bench-controller
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "hitflux/box_qp.hpp"
#include "hitflux/hitting_controller.hpp"
#include "hitflux/inertia_metrics.hpp"
#include "hitflux/inertia_qp.hpp"
#include "hitflux/model.hpp"
#include "support/robots.hpp"

namespace {

using Robot = hitflux::test::Iiwa7;
constexpr int N = Robot::kDof;
using JointVector = Robot::JointVector;
using Clock = std::chrono::steady_clock;

constexpr double kDt = 1e-3;                     // control period, s
constexpr std::size_t kTrajectories = 20;        // closed-loop runs per mode
constexpr std::size_t kTrajectorySteps = 2500;   // steps per run
constexpr std::size_t kRandomStates = 50000;     // random states per mode
constexpr std::size_t kQpRandomStates = 100000;  // random states for the iteration count
constexpr std::size_t kComparisonStates = 1000;  // states of the KDL + FD comparison
// Floor of the norm the joint-velocity error is relative to, rad/s (about 5 %
// of the iiwa's velocity limits): commands slower than this (a stalled or
// stopping arm) are judged on absolute error, floor x tolerance.
constexpr double kAgreementFloor = 0.1;

const hitflux::Model<Robot>& model() {
  static const hitflux::Model<Robot> m;
  return m;
}

hitflux::test::KdlReference& kdl() {
  static hitflux::test::KdlReference reference = hitflux::test::kdl_reference<Robot>();
  return reference;
}

const char* mode_name(hitflux::ControlMode mode) {
  switch (mode) {
    case hitflux::ControlMode::kInverseKinematics:
      return "IK (eq. 13)";
    case hitflux::ControlMode::kIncreasingInertia:
      return "increasing (eq. 18)";
    case hitflux::ControlMode::kSpecificInertia:
      return "specific (eq. 21)";
    case hitflux::ControlMode::kInertiaQp:
      return "inertia QP (eq. 24)";
    case hitflux::ControlMode::kHighSpeedBaseline:
      return "baseline (eq. 25)";
  }
  return "?";
}

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "hitflux-bench-controller: %s\n", what.c_str());
  std::fflush(stderr);
  std::exit(1);
}

// --- states: closed-loop trajectories and random configurations -------------

/// One recorded controller call: what happens before it, the state it sees and
/// the command it gave when recorded (replays must reproduce it bit for bit).
struct ScriptEntry {
  enum class Event : std::uint8_t { kNone, kActivate, kContact };
  Event event = Event::kNone;
  Eigen::Vector3d contact_point = Eigen::Vector3d::Zero();
  hitflux::RobotState<Robot> state;
  bool closed_loop = false;
  hitflux::Status status = hitflux::Status::kOk;
  JointVector velocity = JointVector::Zero();
  Eigen::Vector3d task_velocity = Eigen::Vector3d::Zero();
};

/// Closed-loop runs whose tool crossed the hit plane, per mode name.
std::map<std::string, std::size_t>& crossings() {
  static std::map<std::string, std::size_t> c;
  return c;
}

/// Start configurations behind the hit point (at least 0.1 m before it along
/// h): the test suite's closed-loop start, each joint perturbed by up to
/// +-0.3 rad, kept 0.05 rad inside the limits.
std::vector<JointVector> trajectory_starts() {
  const auto config = hitflux::test::sample_controller_config(hitflux::ControlMode::kInertiaQp);
  const Eigen::Vector3d h = config.direction.normalized();
  JointVector nominal;
  nominal << 0.6, 0.3, 0.0, -1.8, 0.0, 1.0, 0.0;
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> perturbation(-0.3, 0.3);
  std::vector<JointVector> starts;
  while (starts.size() < kTrajectories) {
    JointVector q = nominal;
    for (int i = 0; i < N; ++i) {
      q(i) = std::clamp(q(i) + perturbation(rng), model().lower_limits()(i) + 0.05,
                        model().upper_limits()(i) - 0.05);
    }
    Eigen::Matrix3d R;
    Eigen::Vector3d x;
    Robot::tool_pose(q, R, x);
    if ((x - config.hit_point).dot(h) < -0.1) starts.push_back(q);
  }
  return starts;
}

/// The 100,000 calls of one mode: kTrajectories closed-loop runs (the state
/// integrated kinematically from the command, q += qd dt; the post-impact DS
/// switched on when the tool crosses the plane through the hit point normal to
/// h), then kRandomStates random configurations, each after an activate().
std::vector<ScriptEntry> record_script(hitflux::ControlMode mode) {
  const auto config = hitflux::test::sample_controller_config(mode);
  const Eigen::Vector3d h = config.direction.normalized();
  hitflux::HittingController<Robot> controller(model());
  hitflux::test::start_controller(controller, config);
  std::vector<ScriptEntry> script;
  script.reserve(kTrajectories * kTrajectorySteps + kRandomStates);
  hitflux::JointCommand<Robot> command;
  for (const JointVector& start : trajectory_starts()) {
    hitflux::RobotState<Robot> state;
    state.q = start;
    ScriptEntry::Event event = ScriptEntry::Event::kActivate;
    Eigen::Vector3d contact_point = Eigen::Vector3d::Zero();
    bool contact = false;
    for (std::size_t t = 0; t < kTrajectorySteps; ++t) {
      ScriptEntry e;
      e.event = event;
      e.contact_point = contact_point;
      e.state = state;
      e.closed_loop = true;
      if (event == ScriptEntry::Event::kActivate)
        static_cast<void>(hitflux::test::restart_controller(controller));
      if (event == ScriptEntry::Event::kContact) controller.notify_contact(contact_point);
      event = ScriptEntry::Event::kNone;
      e.status = controller.step(state, kDt, command);
      e.velocity = command.velocity;
      e.task_velocity = command.task_velocity;
      script.push_back(e);
      Eigen::Matrix3d R;
      Eigen::Vector3d before, after;
      Robot::tool_pose(state.q, R, before);
      state.qd = command.velocity;
      state.q += kDt * command.velocity;
      Robot::tool_pose(state.q, R, after);
      if (!contact && (before - config.hit_point).dot(h) < 0.0 &&
          (after - config.hit_point).dot(h) >= 0.0) {
        contact = true;
        ++crossings()[mode_name(mode)];
        event = ScriptEntry::Event::kContact;
        contact_point = after;
      }
    }
  }
  for (const JointVector& q : hitflux::test::configurations<Robot>(7, kRandomStates)) {
    ScriptEntry e;
    e.event = ScriptEntry::Event::kActivate;
    e.state.q = q;
    static_cast<void>(hitflux::test::restart_controller(controller));
    e.status = controller.step(e.state, kDt, command);
    e.velocity = command.velocity;
    e.task_velocity = command.task_velocity;
    script.push_back(e);
  }
  return script;
}

const std::vector<ScriptEntry>& script(hitflux::ControlMode mode) {
  static std::map<hitflux::ControlMode, std::vector<ScriptEntry>> cache;
  auto it = cache.find(mode);
  if (it == cache.end()) it = cache.emplace(mode, record_script(mode)).first;
  return it->second;
}

// --- per-call percentiles ---------------------------------------------------

/// Nearest-rank percentile (p in [0, 1]) of sorted samples.
double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size(), std::max<std::size_t>(rank, 1)) - 1];
}

struct LatencySummary {
  std::size_t calls = 0, failed = 0;
  double p50 = 0, p99 = 0, p999 = 0, max = 0, mean = 0;  // us
  double p50_closed_loop = 0, p50_random = 0;            // us
};

LatencySummary summarise(const std::vector<double>& ns, const std::vector<bool>& closed_loop) {
  LatencySummary s;
  s.calls = ns.size();
  std::vector<double> all(ns), loop, random;
  for (std::size_t i = 0; i < ns.size(); ++i) {
    (closed_loop[i] ? loop : random).push_back(ns[i]);
    s.mean += ns[i] / static_cast<double>(ns.size());
  }
  std::sort(all.begin(), all.end());
  std::sort(loop.begin(), loop.end());
  std::sort(random.begin(), random.end());
  s.p50 = percentile(all, 0.5) / 1e3;
  s.p99 = percentile(all, 0.99) / 1e3;
  s.p999 = percentile(all, 0.999) / 1e3;
  s.max = all.empty() ? 0.0 : all.back() / 1e3;
  s.mean /= 1e3;
  s.p50_closed_loop = loop.empty() ? NAN : percentile(loop, 0.5) / 1e3;
  s.p50_random = random.empty() ? NAN : percentile(random, 0.5) / 1e3;
  return s;
}

std::map<std::string, LatencySummary>& latency_results() {
  static std::map<std::string, LatencySummary> results;
  return results;
}

void set_latency_counters(benchmark::State& state, const LatencySummary& s) {
  state.counters["p50_us"] = s.p50;
  state.counters["p99_us"] = s.p99;
  state.counters["p99.9_us"] = s.p999;
  state.counters["max_us"] = s.max;
  state.counters["p50_loop_us"] = s.p50_closed_loop;
  state.counters["p50_random_us"] = s.p50_random;
  state.counters["failed"] = static_cast<double>(s.failed);
}

/// Replays the mode's script, one controller step per benchmark iteration, each
/// timed on its own; aborts if a replayed command differs from the recording.
void step_latency(benchmark::State& state, hitflux::ControlMode mode) {
  const auto& entries = script(mode);
  hitflux::HittingController<Robot> controller(model());
  hitflux::test::start_controller(controller, hitflux::test::sample_controller_config(mode));
  hitflux::JointCommand<Robot> command;
  std::vector<double> ns;
  std::vector<bool> closed_loop;
  ns.reserve(entries.size());
  closed_loop.reserve(entries.size());
  std::size_t i = 0, mismatches = 0, failed = 0;
  for (auto _ : state) {
    const ScriptEntry& e = entries[i];
    if (e.event == ScriptEntry::Event::kActivate)
      static_cast<void>(hitflux::test::restart_controller(controller));
    if (e.event == ScriptEntry::Event::kContact) controller.notify_contact(e.contact_point);
    benchmark::ClobberMemory();
    const auto t0 = Clock::now();
    const hitflux::Status s = controller.step(e.state, kDt, command);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(command.velocity.data());
    benchmark::ClobberMemory();
    const auto t1 = Clock::now();
    ns.push_back(
        static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count()));
    closed_loop.push_back(e.closed_loop);
    failed += hitflux::failed(s);
    mismatches += s != e.status || command.velocity != e.velocity;
    i = (i + 1 == entries.size()) ? 0 : i + 1;
  }
  if (mismatches > 0) {
    fail(std::string(mode_name(mode)) + ": " + std::to_string(mismatches) +
         " replayed steps differ from the recorded closed loop (non-deterministic step?)");
  }
  LatencySummary s = summarise(ns, closed_loop);
  s.failed = failed;
  set_latency_counters(state, s);
  latency_results()[mode_name(mode)] = s;
}

/// The cost of the timing itself: two steady_clock reads around nothing.
void timer_overhead(benchmark::State& state) {
  std::vector<double> ns;
  ns.reserve(kTrajectories * kTrajectorySteps + kRandomStates);
  for (auto _ : state) {
    benchmark::ClobberMemory();
    const auto t0 = Clock::now();
    benchmark::ClobberMemory();
    const auto t1 = Clock::now();
    ns.push_back(
        static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count()));
  }
  const LatencySummary s = summarise(ns, std::vector<bool>(ns.size(), true));
  set_latency_counters(state, s);
  latency_results()["timer"] = s;
}

void step_ik(benchmark::State& s) { step_latency(s, hitflux::ControlMode::kInverseKinematics); }
void step_increasing(benchmark::State& s) {
  step_latency(s, hitflux::ControlMode::kIncreasingInertia);
}
void step_specific(benchmark::State& s) { step_latency(s, hitflux::ControlMode::kSpecificInertia); }
void step_inertia_qp(benchmark::State& s) { step_latency(s, hitflux::ControlMode::kInertiaQp); }
void step_baseline(benchmark::State& s) {
  step_latency(s, hitflux::ControlMode::kHighSpeedBaseline);
}

constexpr auto kScriptLength =
    static_cast<benchmark::IterationCount>(kTrajectories * kTrajectorySteps + kRandomStates);
BENCHMARK(timer_overhead)->Iterations(kScriptLength);
BENCHMARK(step_ik)->Iterations(kScriptLength);
BENCHMARK(step_increasing)->Iterations(kScriptLength);
BENCHMARK(step_specific)->Iterations(kScriptLength);
BENCHMARK(step_inertia_qp)->Iterations(kScriptLength);
BENCHMARK(step_baseline)->Iterations(kScriptLength);

// --- QP iteration counts ----------------------------------------------------

struct IterationSummary {
  std::size_t solves = 0, failed = 0;
  int worst = 0;
  double mean = 0.0;
  std::map<int, std::size_t> histogram;
  void add(int iterations) {
    ++solves;
    worst = std::max(worst, iterations);
    mean += iterations;
    ++histogram[iterations];
  }
  void finish() {
    if (solves > 0) mean /= static_cast<double>(solves);
  }
};

struct QpIterationResults {
  bool ran = false;
  IterationSummary random, closed_loop;
};
QpIterationResults& qp_iteration_results() {
  static QpIterationResults results;
  return results;
}

/// The inertia QP as the controller poses it: task velocity f from the hitting
/// DS at the state (the controller's command.task_velocity), the configured
/// target and weights. Random states start cold; along the closed-loop runs the
/// QP is warm-started from the previous step's solution, as the controller does.
void qp_iterations(benchmark::State& state) {
  const auto config = hitflux::test::sample_controller_config(hitflux::ControlMode::kInertiaQp);
  const hitflux::SpdInertia target(*config.desired_inertia_matrix);
  hitflux::HittingController<Robot> controller(model());
  hitflux::test::start_controller(controller, config);
  hitflux::Data<Robot> data(model());
  QpIterationResults r;
  for (auto _ : state) {
    r = QpIterationResults{};
    hitflux::JointCommand<Robot> command;
    hitflux::InertiaQpStep<N> step;
    for (const JointVector& q : hitflux::test::configurations<Robot>(11, kQpRandomStates)) {
      hitflux::RobotState<Robot> robot;
      robot.q = q;
      static_cast<void>(hitflux::test::restart_controller(controller));
      if (hitflux::failed(controller.step(robot, kDt, command)) ||
          hitflux::failed(hitflux::compute_inertia_qp_step(model(), data, q, command.task_velocity,
                                                           target, config.qp_weights, kDt,
                                                           JointVector::Zero(), step))) {
        ++r.random.failed;
        continue;
      }
      r.random.add(step.qp_iterations);
    }
    JointVector warm = JointVector::Zero();
    for (const ScriptEntry& e : script(hitflux::ControlMode::kInertiaQp)) {
      if (!e.closed_loop) continue;
      if (e.event == ScriptEntry::Event::kActivate) warm.setZero();
      if (hitflux::failed(e.status) || hitflux::failed(hitflux::compute_inertia_qp_step(
                                           model(), data, e.state.q, e.task_velocity, target,
                                           config.qp_weights, kDt, warm, step))) {
        ++r.closed_loop.failed;
        continue;
      }
      warm = step.joint_velocity;
      r.closed_loop.add(step.qp_iterations);
    }
    r.random.finish();
    r.closed_loop.finish();
  }
  r.ran = true;
  state.counters["worst_random"] = r.random.worst;
  state.counters["mean_random"] = r.random.mean;
  state.counters["worst_loop"] = r.closed_loop.worst;
  state.counters["mean_loop"] = r.closed_loop.mean;
  state.counters["bound"] = static_cast<double>(hitflux::box_qp_iteration_cap<N>());
  qp_iteration_results() = r;
}
BENCHMARK(qp_iterations)->Iterations(1)->Unit(benchmark::kMillisecond);

// --- the inertia-QP step: hitflux against KDL dynamics + FD gradient ---------

struct QpCase {
  JointVector q;
  Eigen::Vector3d f;
};

/// kComparisonStates cases: half every 100th state of the inertia-QP closed
/// loop, half random configurations, each with the DS velocity the controller
/// computed there; states where hitflux's step fails are left out.
const std::vector<QpCase>& comparison_cases() {
  static const std::vector<QpCase> cases = [] {
    std::vector<QpCase> out;
    const auto& entries = script(hitflux::ControlMode::kInertiaQp);
    for (std::size_t i = 0; i < entries.size() && out.size() < kComparisonStates; i += 100) {
      const ScriptEntry& e = entries[i];
      if (e.closed_loop && out.size() >= kComparisonStates / 2) continue;
      if (!e.closed_loop && out.size() < kComparisonStates / 2) continue;
      if (hitflux::succeeded(e.status)) out.push_back({e.state.q, e.task_velocity});
    }
    return out;
  }();
  return cases;
}

const hitflux::SpdInertia& qp_target() {
  static const hitflux::SpdInertia target(
      *hitflux::test::sample_controller_config(hitflux::ControlMode::kInertiaQp)
           .desired_inertia_matrix);
  return target;
}
/// The comparison's QP is eq. 24 as printed on both sides (the KDL side builds
/// that Hessian and linear term); the task-priority form adds the same
/// null-space projector to both and would not change what is compared.
const hitflux::InertiaQpWeights kWeights = [] {
  hitflux::InertiaQpWeights w =
      hitflux::test::sample_controller_config(hitflux::ControlMode::kInertiaQp).qp_weights;
  w.task_priority = false;
  return w;
}();

/// A finite-difference scheme for the Stein gradient on KDL dynamics, with the
/// agreement with hitflux's analytic step it must reach on every comparison
/// state (checked before the benchmarks run).
struct FdScheme {
  const char* name;
  bool central;      ///< central (2N evaluations + 1) or forward (N + 1, Algorithm 1)
  double step;       ///< rad
  double tolerance;  ///< relative, on the joint velocity
};
/// Central differences: truncation O(h^2), the scheme that reproduces the
/// analytic step to 1e-5. Step chosen where truncation and KDL's rounding
/// balance on these states.
constexpr FdScheme kCentral{"central", true, 2e-5, 1e-5};
/// Forward differences as in the paper's Algorithm 1 (N + 1 evaluations, the
/// cheapest): truncation O(h) limits the agreement to about 1e-3 whatever the
/// step, because the QP divides the gradient's null-space part by 2 k2; timed
/// as the conservative baseline and checked to the looser tolerance only.
constexpr FdScheme kForward{"forward", false, 1e-7, 1e-2};

/// The same step with KDL dynamics: J and M from KDL at q and at the perturbed
/// configurations, Lambda_t = (J_v M^-1 J_v^T)^-1 by fixed-size Cholesky
/// factors, dg/dq_k by differencing the library's Stein divergence of those
/// Lambda_t, then the QP of inertia_qp.hpp built the same way (mirrors
/// inertia_qp_step_at_current_inertia) and solved by the same solve_box_qp.
class KdlFdInertiaQp {
 public:
  explicit KdlFdInertiaQp(const FdScheme& scheme) : scheme_(scheme) {}

  hitflux::Status step(const JointVector& q, const Eigen::Vector3d& f,
                       const hitflux::SpdInertia& target, const hitflux::InertiaQpWeights& weights,
                       double dt, const JointVector& warm_start, hitflux::InertiaQpStep<N>& out) {
    Eigen::Matrix3d lambda;
    if (!translational_inertia(q, lambda)) return hitflux::Status::kSingularConfiguration;
    const Eigen::Matrix<double, 3, N> Jv = jacobian_.topRows<3>();
    const double g = hitflux::stein_divergence(target, lambda);
    const double h = scheme_.step;
    JointVector gradient;
    for (int k = 0; k < N; ++k) {
      JointVector qk = q;
      qk(k) += h;
      Eigen::Matrix3d lambda_k;
      if (!translational_inertia(qk, lambda_k)) return hitflux::Status::kSingularConfiguration;
      const double g_plus = hitflux::stein_divergence(target, lambda_k);
      if (scheme_.central) {
        qk(k) = q(k) - h;
        if (!translational_inertia(qk, lambda_k)) return hitflux::Status::kSingularConfiguration;
        gradient(k) = (g_plus - hitflux::stein_divergence(target, lambda_k)) / (2.0 * h);
      } else {
        gradient(k) = (g_plus - g) / h;
      }
    }
    if (!std::isfinite(g) || !gradient.allFinite()) return hitflux::Status::kSingularConfiguration;
    const Eigen::Matrix<double, N, N> H =
        Jv.transpose() * Jv + 2.0 * weights.velocity * Eigen::Matrix<double, N, N>::Identity();
    const JointVector linear = -(Jv.transpose() * f) + weights.stein * gradient;
    JointVector lower, upper;
    for (int i = 0; i < N; ++i) {
      lower(i) = std::fmax(-model().velocity_limits()(i), (model().lower_limits()(i) - q(i)) / dt);
      upper(i) = std::fmin(model().velocity_limits()(i), (model().upper_limits()(i) - q(i)) / dt);
    }
    hitflux::BoxQpResult<N> qp;
    const hitflux::Status s = hitflux::solve_box_qp<N>(H, linear, lower, upper, warm_start, qp);
    if (hitflux::failed(s)) return s;
    out.joint_velocity = qp.x;
    out.stein_divergence = g;
    out.qp_iterations = qp.iterations;
    return hitflux::Status::kOk;
  }

 private:
  /// Lambda_t at q from KDL's J and M; leaves J in jacobian_.
  bool translational_inertia(const JointVector& q, Eigen::Matrix3d& lambda) {
    kdl().jacobian(q, jacobian_map_);
    kdl().mass_matrix(q, mass_map_);
    const Eigen::LLT<Eigen::Matrix<double, N, N>> mass_llt(mass_);
    if (mass_llt.info() != Eigen::Success) return false;
    const Eigen::Matrix<double, N, 3> X = mass_llt.solve(jacobian_.topRows<3>().transpose());
    const Eigen::LLT<Eigen::Matrix3d> mobility_llt(jacobian_.topRows<3>() * X);
    if (mobility_llt.info() != Eigen::Success) return false;
    lambda = mobility_llt.solve(Eigen::Matrix3d::Identity());
    return true;
  }

  FdScheme scheme_;
  Eigen::Matrix<double, 6, N> jacobian_ = Eigen::Matrix<double, 6, N>::Zero();
  Eigen::Matrix<double, N, N> mass_ = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Map<Eigen::MatrixXd> jacobian_map_{jacobian_.data(), 6, N};
  Eigen::Map<Eigen::MatrixXd> mass_map_{mass_.data(), N, N};
};

struct Agreement {
  std::size_t cases = 0;
  double worst = 0.0, median = 0.0, p99 = 0.0;
};
std::map<std::string, Agreement>& agreements() {
  static std::map<std::string, Agreement> a;
  return a;
}

/// Exits with a message unless the KDL + FD step gives the same joint velocity
/// as hitflux's on every comparison state: |qd_kdl - qd| / max(|qd|, floor)
/// within the scheme's tolerance.
void check_agreement(const FdScheme& scheme) {
  hitflux::Data<Robot> data(model());
  KdlFdInertiaQp reference(scheme);
  std::vector<double> errors;
  for (const QpCase& c : comparison_cases()) {
    hitflux::InertiaQpStep<N> ours, theirs;
    const hitflux::Status a = hitflux::compute_inertia_qp_step(
        model(), data, c.q, c.f, qp_target(), kWeights, kDt, JointVector::Zero(), ours);
    const hitflux::Status b =
        reference.step(c.q, c.f, qp_target(), kWeights, kDt, JointVector::Zero(), theirs);
    if (hitflux::failed(a) || hitflux::failed(b)) {
      fail("inertia-QP comparison: a step failed (hitflux: " + std::string(hitflux::message(a)) +
           ", KDL + " + scheme.name + " FD: " + std::string(hitflux::message(b)) + ")");
    }
    const double error = (theirs.joint_velocity - ours.joint_velocity).norm() /
                         std::fmax(ours.joint_velocity.norm(), kAgreementFloor);
    if (!(error <= scheme.tolerance)) {
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    "inertia-QP comparison: the KDL + %s-difference joint velocity differs from "
                    "hitflux's by %.3g relative (tolerance %.1g) at comparison state %zu; the "
                    "comparison would not be like for like",
                    scheme.name, error, scheme.tolerance, errors.size());
      fail(buf);
    }
    errors.push_back(error);
  }
  std::sort(errors.begin(), errors.end());
  agreements()[scheme.name] = {errors.size(), errors.empty() ? 0.0 : errors.back(),
                               percentile(errors, 0.5), percentile(errors, 0.99)};
}

template <class F>
void loop_cases(benchmark::State& state, F&& f) {
  const auto& cases = comparison_cases();
  std::size_t i = 0;
  for (auto _ : state) {
    f(cases[i]);
    i = (i + 1 == cases.size()) ? 0 : i + 1;
  }
}

void inertia_qp_step_hitflux(benchmark::State& state) {
  hitflux::Data<Robot> data(model());
  hitflux::InertiaQpStep<N> step;
  loop_cases(state, [&](const QpCase& c) {
    benchmark::DoNotOptimize(hitflux::compute_inertia_qp_step(
        model(), data, c.q, c.f, qp_target(), kWeights, kDt, JointVector::Zero(), step));
    benchmark::DoNotOptimize(step.joint_velocity.data());
  });
}
void kdl_fd(benchmark::State& state, const FdScheme& scheme) {
  KdlFdInertiaQp reference(scheme);
  hitflux::InertiaQpStep<N> step;
  loop_cases(state, [&](const QpCase& c) {
    benchmark::DoNotOptimize(
        reference.step(c.q, c.f, qp_target(), kWeights, kDt, JointVector::Zero(), step));
    benchmark::DoNotOptimize(step.joint_velocity.data());
  });
}
void inertia_qp_step_kdl_central_fd(benchmark::State& s) { kdl_fd(s, kCentral); }
void inertia_qp_step_kdl_forward_fd(benchmark::State& s) { kdl_fd(s, kForward); }
BENCHMARK(inertia_qp_step_hitflux)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(inertia_qp_step_kdl_central_fd)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(inertia_qp_step_kdl_forward_fd)->Repetitions(5)->ReportAggregatesOnly(true);

/// Console output as usual, plus the per-call medians of the repeated
/// benchmarks for the summary.
class Collector : public benchmark::ConsoleReporter {
 public:
  // Tabular without terminal colours: the output goes to files and docs.
  Collector() : benchmark::ConsoleReporter(OO_Tabular) {}
  std::map<std::string, double> median_ns, median_cpu_ns;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name == "median") {
        median_ns[r.run_name.function_name] = r.GetAdjustedRealTime();
        median_cpu_ns[r.run_name.function_name] = r.GetAdjustedCPUTime();
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  check_agreement(kCentral);
  check_agreement(kForward);
  Collector reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  std::printf(
      "\nhitflux controller, iiwa7: one full step per call, each call timed with steady_clock\n"
      "(%zu calls per mode: %zu along %zu closed-loop hitting runs at %.0f Hz, then %zu random "
      "states; us)\n",
      static_cast<std::size_t>(kScriptLength), kTrajectories * kTrajectorySteps, kTrajectories,
      1.0 / kDt, kRandomStates);
  std::printf("%-22s %7s %7s %7s %9s %7s %9s %9s %6s %5s\n", "mode", "p50", "p99", "p99.9", "max",
              "mean", "p50 loop", "p50 rand", "failed", "hits");
  auto latency_row = [](const std::string& label, const std::string& key) {
    const auto& r = latency_results();
    const auto it = r.find(key);
    if (it == r.end()) {
      std::printf("%-22s %8s\n", label.c_str(), "not run");
      return;
    }
    const LatencySummary& s = it->second;
    const auto hits = crossings().find(key);
    std::printf("%-22s %7.3f %7.3f %7.3f %9.2f %7.3f %9.3f %9.3f %6zu %5s\n", label.c_str(), s.p50,
                s.p99, s.p999, s.max, s.mean, s.p50_closed_loop, s.p50_random, s.failed,
                hits == crossings().end()
                    ? "-"
                    : (std::to_string(hits->second) + "/" + std::to_string(kTrajectories)).c_str());
  };
  for (const auto mode :
       {hitflux::ControlMode::kInverseKinematics, hitflux::ControlMode::kIncreasingInertia,
        hitflux::ControlMode::kSpecificInertia, hitflux::ControlMode::kInertiaQp,
        hitflux::ControlMode::kHighSpeedBaseline}) {
    latency_row(mode_name(mode), mode_name(mode));
  }
  latency_row("(timer reads alone)", "timer");

  const QpIterationResults& qp = qp_iteration_results();
  std::printf("\ninertia QP iterations (box QP's proven cap (N + 1) 3^N = %ld)\n",
              hitflux::box_qp_iteration_cap<N>());
  if (qp.ran) {
    auto iteration_row = [](const char* label, const IterationSummary& s) {
      std::printf("%-32s worst %3d  mean %6.3f  over %zu solves (%zu failed)\n  histogram:", label,
                  s.worst, s.mean, s.solves, s.failed);
      for (const auto& [iterations, count] : s.histogram) {
        std::printf(" %d:%zu", iterations, count);
      }
      std::printf("\n");
    };
    iteration_row("random states, cold start", qp.random);
    iteration_row("closed-loop states, warm start", qp.closed_loop);
  } else {
    std::printf("not run\n");
  }

  auto median_us = [&](const char* name) {
    const auto it = reporter.median_ns.find(name);
    return it == reporter.median_ns.end() ? 0.0 : it->second / 1e3;
  };
  auto median_cpu_us = [&](const char* name) {
    const auto it = reporter.median_cpu_ns.find(name);
    return it == reporter.median_cpu_ns.end() ? 0.0 : it->second / 1e3;
  };
  const double ours = median_us("inertia_qp_step_hitflux");
  const double ours_cpu = median_cpu_us("inertia_qp_step_hitflux");
  std::printf(
      "\ninertia-QP step (eq. 24) from q, %zu states, median of 5 repetitions, us per call (wall "
      "and CPU time)\n",
      comparison_cases().size());
  std::printf("%-50s %8s %9s %8s %9s %10s %10s\n", "", "wall", "KDL/ours", "CPU", "KDL/ours",
              "worst err", "median err");
  std::printf("%-50s %8.3f %9s %8.3f\n", "hitflux compute_inertia_qp_step", ours, "", ours_cpu);
  auto kdl_row = [&](const char* label, const char* benchmark_name, const FdScheme& scheme) {
    const double theirs = median_us(benchmark_name);
    const double theirs_cpu = median_cpu_us(benchmark_name);
    const Agreement& a = agreements()[scheme.name];
    std::printf("%-50s %8.3f %9.1f %8.3f %9.1f %10.2e %10.2e\n", label, theirs,
                ours > 0 ? theirs / ours : 0.0, theirs_cpu,
                ours_cpu > 0 ? theirs_cpu / ours_cpu : 0.0, a.worst, a.median);
  };
  kdl_row("KDL J, M + central-difference gradient (15 evals)", "inertia_qp_step_kdl_central_fd",
          kCentral);
  kdl_row("KDL J, M + forward-difference gradient (8 evals)", "inertia_qp_step_kdl_forward_fd",
          kForward);
  std::printf(
      "(err: |qd_KDL - qd_hitflux| / max(|qd_hitflux|, %.0e rad/s), checked before the runs: "
      "central <= %.0e, forward <= %.0e; target KDL/ours >= 10)\n",
      kAgreementFloor, kCentral.tolerance, kForward.tolerance);
  return 0;
}

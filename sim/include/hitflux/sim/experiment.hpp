// The paper's experiments reproduced in the ODE port (Section VIII and the
// robot experiments of Section IX run in simulation): each one builds its
// scenarios from the shipped per-robot base scenario, runs its independent
// trajectories on a thread pool, and writes CSV, PNG plots (gnuplot) and a
// Markdown summary that puts our figures beside the paper's.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <type_traits>
#include <vector>

#include "hitflux/manipulability.hpp"
#include "hitflux/model.hpp"
#include "hitflux/redundancy.hpp"
#include "hitflux/sim/hit_run.hpp"
#include "hitflux/sim/scenario.hpp"
#include "hitflux/sim/shipped_robots.hpp"

namespace hitflux::sim {

/// The shipped robots that have a base scenario (base_scenario), in ShippedRobots' order.
const std::vector<std::string>& experiment_robots();

struct ExperimentOptions {
  std::filesystem::path output = "hitflux-out/experiments";  ///< one folder per experiment below
  std::vector<std::string> robots = experiment_robots();
  unsigned threads = 0;  ///< workers for independent trajectories; 0: all cores
  bool quick = false;    ///< the test suite's short version (fewer trajectories)
  /// Every simulated hit with the controller's limit_motion on (commands shaped within the
  /// robot's acceleration and jerk limits), whatever its scenario says.
  bool limit_motion = false;
  std::FILE* progress = nullptr;
};

/// One target of the issue (or a figure of the paper) and whether it held.
struct TargetCheck {
  std::string robot;
  std::string what;      ///< the target, e.g. "mean flux within 1 % of 0.6 m/s"
  std::string measured;  ///< the figure, e.g. "0.5993 m/s (-0.12 %)"
  bool met = false;
};

/// The joint motion before the first contact over an experiment's hits on one
/// robot (HitSummary's checks of each command against the robot's acceleration
/// and jerk limits): what a position-controlled arm would have faulted on.
struct JointMotionTally {
  std::string robot;
  int hits = 0;
  int hits_with_faults = 0;  ///< hits with at least one command step beyond a limit
  long faults = 0;           ///< such command steps in all
  /// The largest peak commanded |qdd| / a_max and |jerk| / j_max over the hits
  /// and joints, with the joint (0-based) and the values behind each ratio.
  double acceleration_ratio = 0.0, peak_acceleration = 0.0, acceleration_limit = 0.0;
  int acceleration_joint = -1;
  double jerk_ratio = 0.0, peak_jerk = 0.0, jerk_limit = 0.0;
  int jerk_joint = -1;
  double effort_ratio = 0.0;  ///< largest max_effort_ratio_before_contact
  /// The first hit with a fault, in the experiment's order: its scenario's source and its first
  /// command step beyond a limit (HitSummary::first_motion_fault); empty without one.
  std::string first_fault;
};

struct ExperimentReport {
  std::string name;
  std::string title;
  std::filesystem::path directory;
  std::vector<TargetCheck> targets;
  std::vector<JointMotionTally> joint_motion;  ///< per robot, in the order first seen
  std::vector<std::filesystem::path> files;  ///< CSV, PNG and Markdown written
  std::vector<std::string> problems;         ///< plots that could not be made, and why
  std::string markdown;                      ///< the summary (also written as summary.md)
};

using ExperimentFunction = ExperimentReport (*)(const ExperimentOptions&);
struct ExperimentEntry {
  std::string_view name;
  std::string_view title;
  ExperimentFunction run;
};

/// The eight experiments in the order.
const std::vector<ExperimentEntry>& experiments();
/// Throws std::invalid_argument listing the known names.
const ExperimentEntry& find_experiment(std::string_view name);

/// Worker count for `requested` (0: std::thread::hardware_concurrency, >= 1).
unsigned worker_count(unsigned requested);

/// job(i) for i in [0, n) on `threads` workers, results in index order, so
/// the output is byte-identical to a serial run whenever each job is a pure
/// function of i (each ODE world is private to its job). Rethrows the first
/// (lowest index) exception after all workers stop.
template <class Job>
auto parallel_map(std::size_t n, unsigned threads, Job job)
    -> std::vector<std::invoke_result_t<Job&, std::size_t>> {
  using Result = std::invoke_result_t<Job&, std::size_t>;
  std::vector<std::optional<Result>> slots(n);
  std::vector<std::exception_ptr> errors(n);
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        slots[i].emplace(job(i));
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  const unsigned workers =
      std::min<std::size_t>(worker_count(threads), std::max<std::size_t>(n, 1));
  if (workers <= 1) {
    worker();
  } else {
    std::vector<std::jthread> pool;
    for (unsigned w = 0; w < workers; ++w) pool.emplace_back(worker);
  }
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  std::vector<Result> out;
  out.reserve(n);
  for (std::optional<Result>& r : slots) out.push_back(std::move(*r));
  return out;
}

/// Calls f(std::type_identity<Robot>{}) for the robot named `name` in `Robots` (the shipped ones
/// unless given); std::invalid_argument listing the names when there is none.
template <class Robots = ShippedRobots, class F>
decltype(auto) with_robot(const std::string& name, F&& f) {
  return Robots::visit(name, std::forward<F>(f));
}

/// Runs every scenario (each names its robot) on the worker pool; results in
/// order. Without `keep_samples` only the summaries are kept. A progress line
/// per finished run goes to options.progress. A run that ODE stops with an
/// error comes back empty with summary.simulator_error set. With `replays` set, each run's
/// replay (replay.hpp) is written there, named after its scenario's source.
std::vector<HitRun> run_scenarios(const std::vector<Scenario>& scenarios,
                                  const ExperimentOptions& options, bool keep_samples = false,
                                  const std::filesystem::path& replays = {});

/// Adds the joint motion before contact of `runs` (of `scenarios`, index by
/// index) to the report's per-robot tallies; finish_report writes them.
void tally_joint_motion(ExperimentReport& report, const std::vector<Scenario>& scenarios,
                        const std::vector<HitRun>& runs);

/// The shipped base scenario of `robot` that the experiments edit: scenario_directory()'s
/// hit_<robot>.toml, or hit_default.toml when that names `robot`.
Scenario base_scenario(const std::string& robot);

/// A table under `box` (its top at the box's bottom face), starting `behind`
/// m behind the box's rear face along -x and running `length` m along +x.
TableSpec table_under(const BoxSpec& box, double behind = 0.0, double length = 1.6,
                      double width = 1.2);

/// base_scenario(robot) with its target box (0.1 m cube unless `size` says
/// otherwise) centred at `centre` with `mass`, the table under it (its rear
/// edge at the box's rear face), the controller's assumed mass the true one.
Scenario scenario_with_box(const std::string& robot, const Eigen::Vector3d& centre, double mass,
                           const Eigen::Vector3d& size = Eigen::Vector3d::Constant(0.1));

/// Joint configuration (rad) putting the tool at `x` (3, m), by damped least
/// squares from `seed` at least `margin` (rad) inside the joint limits (a
/// start at a limit leaves the controller no room), its null-space motion
/// pulling towards the seed. Empty when no configuration within 1e-6 m was found.
template <class Robot>
std::optional<typename Robot::JointVector> position_ik(const typename Robot::JointVector& seed,
                                                       const Eigen::Vector3d& x,
                                                       double margin = 0.1) {
  constexpr int N = Robot::kDof;
  const Model<Robot> model;
  const typename Robot::JointVector lo = model.lower_limits().array() + margin;
  const typename Robot::JointVector hi = model.upper_limits().array() - margin;
  typename Robot::JointVector q = seed.cwiseMax(lo).cwiseMin(hi);
  for (int k = 0; k < 2000; ++k) {
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    typename Robot::Jacobian J;
    Robot::tool_pose_and_jacobian(q, R, p, J);
    const Eigen::Vector3d error = x - p;
    if (error.norm() < 1e-6) return q;
    const Eigen::Matrix<double, 3, N> Jv = J.template topRows<3>();
    Eigen::Matrix<double, N, 3> pinv;
    if (!damped_pseudo_inverse<N>(Jv, 0.02, 0.05, pinv)) return std::nullopt;
    const Eigen::Vector3d step =
        error.norm() > 0.05 ? Eigen::Vector3d(0.05 * error.normalized()) : error;
    q += pinv * step + 0.1 * null_space_projector<N>(Jv, pinv) * (seed - q);
    q = q.cwiseMax(lo).cwiseMin(hi);
  }
  return std::nullopt;
}

/// Sets s.controller.initial_q to a configuration with the tool at `x` (m),
/// by position_ik from the current initial_q. Throws std::invalid_argument
/// naming the point when there is none.
void place_tool(Scenario& s, const Eigen::Vector3d& x);

/// The paper's formulas as printed, for an experiment's `paper` variant: lambda_h = h^T Lambda h
/// as the impact inertia of eqs. 7, 18 and 22, eq. 8 as printed with the authors' sigma
/// (kPaperSigma), and eq. 24 as a weighted QP without the task priority. The source gets
/// " paper as printed".
inline constexpr double kPaperSigma = 0.1;  ///< sqrt(m), the authors' code
void use_paper_as_printed(Scenario& s);

/// The paper-as-printed copy (use_paper_as_printed) of `s` with its tool at `tool_start`
/// (place_tool), checked (check_scenario).
Scenario as_printed_from(Scenario s, const Eigen::Vector3d& tool_start);

/// The paper-as-printed copies (use_paper_as_printed) of scenarios[first], scenarios[first +
/// stride], ...: the runs of an experiment that have a printed counterpart. Each is checked
/// (check_scenario).
std::vector<Scenario> as_printed_copies(const std::vector<Scenario>& scenarios, std::size_t first,
                                        std::size_t stride);

/// m: Table III's sizes of the paper's 0.4 kg and 2.0 kg boxes (its objects 3 and 4; the text
/// calls them 2 and 1), for the paper-as-printed variants.
inline const Eigen::Vector3d kPaperBoxSize04{0.26, 0.25, 0.23};
inline const Eigen::Vector3d kPaperBoxSize20{0.26, 0.26, 0.27};

/// Repeated hits (experiments 4 and 6; the spread of the paper's Fig. 12): repetition k (>= 0)
/// of a hit reads its joints with Gaussian noise of kRepetitionPositionNoise and
/// kRepetitionVelocityNoise, actuates each command kRepetitionDelay periods late, and meets a
/// target box whose mass and friction are drawn uniformly within kRepetitionMassSpread and
/// kRepetitionFrictionSpread of the nominal ones, the controller's assumed mass left as it was.
/// The draws come from k alone, so repetition k meets the same box on every robot and in every
/// experiment; the source gets " repetition k".
inline constexpr double kRepetitionPositionNoise = 1e-4;  ///< rad: a few encoder counts
/// rad/s: a filtered difference of such positions at 1 kHz (FRI sends no measured velocity)
inline constexpr double kRepetitionVelocityNoise = 5e-3;
inline constexpr int kRepetitionDelay = 1;                ///< control periods
inline constexpr double kRepetitionMassSpread = 0.05;     ///< relative, +-
inline constexpr double kRepetitionFrictionSpread = 0.1;  ///< relative, +-
Scenario repeated_hit(Scenario s, int repetition);
/// Repetitions 0 .. repetitions - 1 of each of `hits` (repeated_hit, checked), hit by hit.
std::vector<Scenario> repeated_hits(const std::vector<Scenario>& hits, int repetitions);

/// The perturbations of repeated_hit in words, for an experiment's summary: "the controller
/// reads q and qd with Gaussian noise (...), ..., of the nominal ones".
std::string repeated_hit_perturbations();

/// Why eq. 8 as printed falls short of its flux: the tool at `tool_speed` of
/// v* = `required_speed` (m/s), `context` (e.g. the box) after them.
std::string eq8_shortfall(double tool_speed, double required_speed, const std::string& context);

/// Mean and sample standard deviation (0 for one value; NaN for none).
struct MeanSd {
  double mean = 0.0, sd = 0.0;
};
MeanSd mean_sd(const std::vector<double>& values);

/// As place_tool, with the face `s.striker.face_axis` (which must be set) along
/// s.controller.direction as well: from the configuration place_tool finds, the
/// controller's own orientation task (inverse-kinematics mode, a kinematic
/// reach to x) turns the face square. Throws std::invalid_argument naming the
/// point when the result is more than 1 mm or 0.5 degrees off, or within 0.05
/// rad of a position limit.
void place_tool_square(Scenario& s, const Eigen::Vector3d& x);

/// m: the iiwa's flat block (use_flat_striker): its depth along the struck +z face's normal,
/// and its edges along the tool frame's x, y, z.
inline constexpr double kFlatStrikerDepth = 0.05;
inline const Eigen::Vector3d kFlatStrikerSize{0.06, 0.06, kFlatStrikerDepth};

/// The iiwa's flat hitting block (kFlatStrikerSize) as the striker of `s`, its +z face kept
/// square to h (the controller's face_axis).
inline void use_flat_striker(Scenario& s) {
  s.striker.shape = StrikerSpec::Shape::kBlock;
  s.striker.size = kFlatStrikerSize;
  s.striker.face_axis = Eigen::Vector3d::UnitZ();
}

/// Scenarios prepared one by one, those that cannot be kept with why: `prepare(s)` turns `s`
/// into its runnable form or throws std::invalid_argument saying why there is none.
struct PreparedScenarios {
  std::vector<Scenario> all;             ///< every scenario, prepared or as given
  std::vector<std::string> infeasible;   ///< per scenario: why not runnable, or empty
  template <class Prepare>
  void add(Scenario s, Prepare&& prepare) {
    std::string why;
    try {
      prepare(s);
    } catch (const std::invalid_argument& e) {
      why = e.what();
    }
    all.push_back(std::move(s));
    infeasible.push_back(std::move(why));
  }
  /// The runnable ones, in order.
  std::vector<Scenario> runnable() const {
    std::vector<Scenario> out;
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (infeasible[i].empty()) out.push_back(all[i]);
    }
    return out;
  }
};

/// Experiment 3's box grid (Fig. 8c), m: centres at x = kSameFluxBoxX, y in
/// kSameFluxBoxY, z in kSameFluxBoxZ, on boxes kSameFluxBoxSize wide.
inline constexpr double kSameFluxBoxX = 0.5;
inline constexpr std::array<double, 4> kSameFluxBoxY{-0.4, -0.2, 0.2, 0.4};
inline constexpr std::array<double, 4> kSameFluxBoxZ{0.2, 0.2 + 0.4 / 3, 0.2 + 0.8 / 3, 0.6};
inline constexpr double kSameFluxBoxSize = 0.1;
/// m: the tool point's x when the flat striker's face (use_flat_striker) meets the rear face
/// of a box of experiment 3's grid along +x.
inline constexpr double kSameFluxFlatContactX =
    kSameFluxBoxX - 0.5 * kSameFluxBoxSize - 0.5 * kFlatStrikerDepth;

/// Table: a header and rows of already-formatted cells.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};
/// "%.*g" of v (NaN as "nan").
std::string cell(double v, int digits = 6);
/// Fixed "%.*f".
std::string fixed(double v, int decimals);
/// Writes `table` as CSV; throws std::runtime_error when it cannot.
void write_csv(const Table& table, const std::filesystem::path& path);
/// The table as GitHub Markdown.
std::string markdown(const Table& table);
/// Writes `script` next to `png` and runs gnuplot on it; empty on success,
/// otherwise why it failed. The script's first lines set the PNG terminal and
/// output; `script` adds the rest.
std::string plot(const std::filesystem::path& png, const std::string& script, int width = 1000,
                 int height = 700);
/// Whether `path` is a non-empty file starting with the PNG signature.
bool is_png(const std::filesystem::path& path);

/// A report for the experiment named `name` (its title from experiments()),
/// its folder options.output / name created.
ExperimentReport begin_report(const ExperimentOptions& options, std::string_view name);
/// Adds the plot to report.files, or the reason to report.problems.
void add_plot(ExperimentReport& report, const std::filesystem::path& png, const std::string& script,
              int width = 1000, int height = 700);
/// Writes report.markdown (with the targets table appended) as summary.md.
void finish_report(ExperimentReport& report);

// The experiments (sim/src/experiments/*.cpp).
ExperimentReport run_controller_comparison(const ExperimentOptions& options);  // 1
ExperimentReport run_flux_sweep(const ExperimentOptions& options);             // 2
ExperimentReport run_same_flux_many_places(const ExperimentOptions& options);  // 3
ExperimentReport run_two_masses(const ExperimentOptions& options);             // 4
ExperimentReport run_push_vs_hit(const ExperimentOptions& options);            // 5
ExperimentReport run_mass_error(const ExperimentOptions& options);             // 6
ExperimentReport run_interception(const ExperimentOptions& options);           // 7
ExperimentReport run_inertia_qp_path(const ExperimentOptions& options);        // 8

}  // namespace hitflux::sim

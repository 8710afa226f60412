// hitflux-plan place / calibrate: plan a placing hit and run it in the ODE simulator;
// the 5-hit calibration loop over many targets.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "hitflux/calibration.hpp"
#include "hitflux/hit_plan.hpp"
#include "hitflux/sim/data_files.hpp"
#include "hitflux/sim/experiment.hpp"
#include "hitflux/sim/placement.hpp"
#include "hitflux/sim/replay.hpp"
#include "hitflux/sim/report.hpp"
#include "plan_commands.hpp"

namespace hitflux::sim {
namespace {

int parse_count(const std::string& flag, const std::string& text, int lo, int hi) {
  const double v = parse_number(flag, text);
  if (v != std::floor(v) || v < lo || v > hi) {
    throw std::invalid_argument(flag + " '" + text + "' must be an integer in [" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return static_cast<int>(v);
}

std::string joints(const Eigen::VectorXd& q) {
  std::string out;
  for (int i = 0; i < q.size(); ++i) out += (i ? " " : "") + fixed(q(i), 3);
  return out;
}

std::string vec3(const Eigen::Vector3d& v, int decimals = 3) {
  return "(" + fixed(v.x(), decimals) + ", " + fixed(v.y(), decimals) + ", " +
         fixed(v.z(), decimals) + ")";
}

/// The box turned so that its +x face normal points at the target (yaw of h).
void face_target(Scenario& s, const Eigen::Vector3d& target) {
  BoxSpec& box = s.boxes.at(static_cast<std::size_t>(s.controller.target_box));
  box.yaw = std::atan2(target.y() - box.position.y(), target.x() - box.position.x());
}

// --- place ------------------------------------------------------------------------------------

constexpr const char* kPlaceUsage =
    "usage: hitflux-plan place [--scenario FILE] [--target X,Y] [--restitution E]\n"
    "                    [--friction MU] [--box-yaw RAD] [--seeds N] [--output DIR]\n"
    "defaults: sim/scenarios/place_default.toml, target 1.55,0.5 m, e and mu: the scenario's\n"
    "          (known contact), box turned to face the target, 100 seeds, hitflux-out/place\n";

template <class Robot>
int place(const Scenario& base_in, const Eigen::Vector3d& target, double restitution,
          double friction, std::optional<double> box_yaw, int seeds,
          const std::filesystem::path& output) {
  Scenario base = base_in;
  if (box_yaw) {
    base.boxes.at(static_cast<std::size_t>(base.controller.target_box)).yaw = *box_yaw;
  } else {
    face_target(base, target);
  }
  const BoxSpec& box = base.target_box();
  const double g = to_vector(Robot::chain().gravity).norm();
  const SlidingContact belief{1.0 + restitution, friction, g};
  const Model<Robot> model;
  PlacementPlanOptions options;
  options.feasibility.seeds = seeds;
  PlacementPlan<Robot> plan;
  const auto planning_start = std::chrono::steady_clock::now();
  const Status s = plan_placement(
      model, placement_request<Robot>(base, target, placement_gain(belief)), options, plan);
  const double planning_ms = std::chrono::duration<double, std::milli>(
                                 std::chrono::steady_clock::now() - planning_start)
                                 .count();
  std::printf("placement plan, %s: box %.3g kg at %s m, target %s m, planner's e = %g, mu = %g "
              "(planned in %.0f ms wall)\n",
              Robot::kName.data(), box.mass, vec3(box.position).c_str(), vec3(target).c_str(),
              restitution, friction, planning_ms);
  std::printf("%s\n", describe(plan).c_str());
  if (failed(s)) return 1;

  // The arm's own limit for comparison: any joint velocities within the limits (the LP).
  FeasibilityOptions lp = options.feasibility;
  if (base.striker.face_axis) lp.face_axis = base.striker.face_axis;
  lp.speed_capacity = SpeedCapacity::kJointVelocityLp;
  lp.velocity_fraction = 1.0;
  FeasibilityResult<Robot::kDof> arm;
  const bool arm_ok = succeeded(
      plan_feasibility(model, plan.contact_tool_point, plan.geometry.direction, box.mass, lp, arm));

  const PlacementOutcome outcome = run_placement(base, plan, target);
  const HitSummary& r = outcome.run.summary;
  Table t{{"quantity", "value"}, {}};
  t.rows.push_back({"hit direction h", vec3(plan.geometry.direction)});
  t.rows.push_back({"contact point on the box face (m)", vec3(plan.geometry.hit_point)});
  t.rows.push_back({"tool point at contact (m)", vec3(plan.contact_tool_point)});
  t.rows.push_back({"box travel to the target (m)", fixed(plan.flux.target_distance, 4)});
  t.rows.push_back({"needed flux, planner's model (m/s)", fixed(plan.flux.needed_flux, 4)});
  t.rows.push_back({"achievable flux, speed LP at 90 % of the limits (m/s)",
                    fixed(plan.flux.achievable_flux, 4)});
  t.rows.push_back({"achievable flux, arm's LP at full limits (m/s)",
                    arm_ok ? fixed(arm.best_flux.flux, 4) : "unreachable"});
  t.rows.push_back({"desired flux handed to the controller (m/s)", fixed(plan.desired_flux, 4)});
  t.rows.push_back({"impact configuration (rad)", joints(plan.impact_q)});
  t.rows.push_back({"  its impact inertia m_h (kg) / speed eq. 22 (m/s)",
                    fixed(plan.impact_inertia, 3) + " / " + fixed(plan.impact_speed, 4)});
  t.rows.push_back({"start configuration (rad)", joints(plan.start_q)});
  t.rows.push_back(
      {"sigma / eq. 34 bound (sqrt m)", fixed(plan.sigma, 4) + " / " + fixed(plan.sigma_bound, 4)});
  t.rows.push_back({"contact", r.contact ? "yes, t = " + fixed(r.contact_time, 3) + " s" : "no"});
  t.rows.push_back({"achieved flux (m/s)", fixed(r.achieved_flux, 4)});
  t.rows.push_back({"m_h at impact: planned / simulated (kg)",
                    fixed(plan.impact_inertia, 3) + " / " + fixed(r.normal_effective_mass, 3)});
  t.rows.push_back({"tool speed along h at impact (m/s)", fixed(r.tool_speed_along_h, 4)});
  t.rows.push_back({"box speed: eq. 6 / simulated (m/s)",
                    fixed(r.predicted_box_speed, 4) + " / " + fixed(r.simulated_box_speed, 4)});
  if (base.striker.face_axis) {
    t.rows.push_back({"face angle to h at contact (deg)",
                      fixed(r.face_misalignment_at_contact * 180.0 / std::numbers::pi, 3)});
    t.rows.push_back({"contact off the box's centre line (mm) / contact events",
                      fixed(1e3 * r.contact_offset, 2) + " / " + std::to_string(r.contact_events)});
    t.rows.push_back({"box spin after the contact (rad/s)", fixed(r.box_spin, 3)});
  }
  t.rows.push_back({"box rest position (m)", vec3(outcome.rest)});
  t.rows.push_back({"travel: planned / simulated (m)",
                    fixed(plan.flux.target_distance, 4) + " / " + fixed(outcome.travel, 4)});
  t.rows.push_back({"placement error (m)", fixed(outcome.error, 4)});
  t.rows.push_back({"  along h (beyond +) / across (m)",
                    fixed(outcome.error_along, 4) + " / " + fixed(outcome.error_across, 4)});
  std::printf("%s", markdown(t).c_str());

  std::filesystem::create_directories(output);
  write_csv(t, output / "place_summary.csv");
  const std::filesystem::path csv = output / "place_trajectory.csv";
  write_trajectory_csv(outcome.run, plan.geometry.direction, csv);
  const std::filesystem::path png = output / "place.png";
  const std::string script =
      "set datafile separator ','\nset key autotitle columnhead\nset grid\nset "
      "key outside bottom\n"
      "set xlabel 'x (m)'\nset ylabel 'y (m)'\nset title 'placement: box path (top view)'\n"
      "set object 1 circle at " +
      cell(target.x()) + "," + cell(target.y()) +
      " size 0.03 fc rgb 'red' fs solid\n"
      "plot '" +
      csv.string() +
      "' using (column('box_x_m')):(column('box_y_m')) with lines lw 2 title 'box centre', '' "
      "using "
      "(column('tool_x_m')):(column('tool_y_m')) with lines title 'tool point', '+' using (" +
      cell(target.x()) + "):(" + cell(target.y()) + ") with points pt 7 ps 1.5 title 'target'\n";
  const std::filesystem::path replay = output / "place.replay.json";
  const ReplayData replay_data = make_replay<Robot>(placement_scenario(base, plan), outcome.run);
  write_replay(replay_data, replay);
  std::printf("replay: %s\n", replay.c_str());
  if (viewer_built()) {
    const std::filesystem::path html = output / "place_viewer.html";
    write_viewer_page(html, {replay_json(replay_data)});
    std::printf("viewer: %s\n", html.c_str());
  } else {
    std::printf("viewer: not written: this build has no replay viewer "
                "(configure with -DHITFLUX_BUILD_VIEWER=ON)\n");
  }
  const std::string problem = plot(png, script, 900, 800);
  std::printf("\nwrote %s, %s/place_summary.csv%s%s\n", csv.string().c_str(),
              output.string().c_str(), problem.empty() ? ", " : "; no plot: ",
              problem.empty() ? png.string().c_str() : problem.c_str());
  return r.contact ? 0 : 1;
}

// --- calibrate --------------------------------------------------------------------------------

constexpr const char* kCalibrateUsage =
    "usage: hitflux-plan calibrate [--scenario FILE] [--targets N] [--hits K]\n"
    "                    [--beyond MIN,MAX] [--angles MIN,MAX] [--prior-restitution E]\n"
    "                    [--prior-friction-factor F] [--travel-noise S]\n"
    "                    [--measurement-noise S] [--seeds N]\n"
    "                    [--random-seed S] [--output DIR]\n"
    "defaults: sim/scenarios/place_default.toml, 20 targets, 5 hits each, targets 0.5..1.0 m\n"
    "          beyond the reach at polar angles 0..25 deg, prior e = 0 and mu = 2 x the true\n"
    "          one, travel log-noise 0.05 assumed, measurement noise 0.02 (relative), 60 seeds,\n"
    "          random seed 1, hitflux-out/calibrate\n";

/// Largest horizontal distance (m) from the base axis, along polar angle `angle` (rad), at which
/// the tool point reaches height z (bisection on IK from `seeds` random seeds).
template <class Robot>
double measure_reach(const Model<Robot>& model, double z, double angle, int seeds) {
  FeasibilityOptions o;
  o.seeds = seeds;
  o.refine_iterations = 0;
  o.refine_flux_iterations = 0;
  const Eigen::Vector3d u(std::cos(angle), std::sin(angle), 0.0);
  const auto reachable = [&](double r) {
    FeasibilityResult<Robot::kDof> result;
    return succeeded(
        plan_feasibility(model, Eigen::Vector3d(r * u.x(), r * u.y(), z), u, 0.4, o, result));
  };
  double lo = 0.3, hi = 2.0;
  if (!reachable(lo)) return 0.0;
  for (int i = 0; i < 14; ++i) {
    const double mid = 0.5 * (lo + hi);
    (reachable(mid) ? lo : hi) = mid;
  }
  return lo;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? NAN : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct CalibrateArgs {
  int targets = 20;
  int hits = 5;
  double beyond_min = 0.5, beyond_max = 1.0;  ///< m beyond the reach
  double angle_min = 0.0, angle_max = 25.0;   ///< deg, polar angle of the target
  double prior_restitution = 0.0;
  double prior_friction_factor = 2.0;
  double travel_noise = 0.05;
  /// One-sigma relative error of the travel measurement fed to the calibration (the
  /// simulator's travel times exp(N(0, s^2))): a camera's, not the simulator's exact one.
  double measurement_noise = 0.02;
  int seeds = 60;
  std::uint64_t random_seed = 1;
  std::filesystem::path output = "hitflux-out/calibrate";
};

template <class Robot>
int calibrate(const Scenario& base, const CalibrateArgs& a) {
  const Model<Robot> model;
  const BoxSpec& box0 = base.target_box();
  const double g = to_vector(Robot::chain().gravity).norm();
  const SlidingContact truth{1.0 + box0.restitution, box0.friction, g};
  const double reach = measure_reach(model, box0.position.z(), 0.0, 40);
  std::printf(
      "calibration loop, %s: %d targets x %d hits; box %.3g kg at %s m; true e = %g, mu = %g "
      "(theta %.4g s^2/m); prior e = %g, mu = %g (theta %.4g s^2/m); travel measured with %g "
      "relative noise\n"
      "reach at the box-centre height z = %.3f m: %.3f m from the base axis (IK bisection); "
      "targets %.2f to %.2f m beyond it\n",
      Robot::kName.data(), a.targets, a.hits, box0.mass, vec3(box0.position).c_str(),
      box0.restitution, box0.friction, placement_gain(truth), a.prior_restitution,
      a.prior_friction_factor * box0.friction,
      placement_gain({1.0 + a.prior_restitution, a.prior_friction_factor * box0.friction, g}),
      a.measurement_noise, box0.position.z(), reach, a.beyond_min, a.beyond_max);
  std::fflush(stdout);

  std::mt19937_64 generator(a.random_seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::mt19937_64 measurement_generator(a.random_seed + 1);  // targets do not depend on the noise
  CalibrationPrior prior;
  prior.nominal = {1.0 + a.prior_restitution, a.prior_friction_factor * box0.friction, g};
  prior.travel_log_noise = a.travel_noise;

  Table per_hit{
      {"target", "target_x_m", "target_y_m", "beyond_reach_m", "hit", "theta_prior_s2pm",
       "planned_flux_mps", "exploratory", "achieved_flux_mps", "travel_m", "rest_x_m", "rest_y_m",
       "measured_travel_m", "error_m", "error_along_m", "error_across_m", "theta_post_s2pm"},
      {}};
  std::vector<std::vector<double>> errors(static_cast<std::size_t>(a.hits));
  int infeasible = 0, failed_runs = 0;
  PlacementPlanOptions options;
  options.feasibility.seeds = a.seeds;
  for (int k = 0; k < a.targets; ++k) {
    // Stratified distance beyond the reach, uniform polar angle.
    const double beyond =
        a.beyond_min + (a.beyond_max - a.beyond_min) * (k + uniform(generator)) / a.targets;
    const double angle =
        (a.angle_min + (a.angle_max - a.angle_min) * uniform(generator)) * std::numbers::pi / 180.0;
    const double radius = reach + beyond;
    const Eigen::Vector3d target(radius * std::cos(angle), radius * std::sin(angle), 0.0);
    Scenario scenario = base;
    face_target(scenario, target);
    PlacementCalibration calibration(prior);
    // Is the target within one hit's reach with the true parameters? (Reported, not used.)
    PlacementPlan<Robot> truth_plan;
    const bool truth_feasible = succeeded(
        plan_placement(model, placement_request<Robot>(scenario, target, placement_gain(truth)),
                       options, truth_plan));
    infeasible += !truth_feasible;
    std::printf(
        "target %2d at (%.3f, %.3f) m, %.3f m beyond reach: %s\n", k + 1, target.x(), target.y(),
        beyond,
        truth_feasible
            ? "feasible with the true parameters"
            : ("beyond one hit even with the true parameters: " + describe(truth_plan)).c_str());
    FluxExecution execution;
    for (int hit = 1; hit <= a.hits; ++hit) {
      const CalibratedHit<Robot> result = calibrated_hit(
          model, scenario, target, options, calibration, execution, [&](double travel) {
            return travel * std::exp(a.measurement_noise * noise(measurement_generator));
          });
      const PlacementPlan<Robot>& plan = result.plan;
      if (failed(result.status)) {
        std::printf("  hit %d: %s\n", hit, describe(plan).c_str());
        ++failed_runs;
        continue;
      }
      const PlacementOutcome& outcome = result.outcome;
      write_replay(
          placement_scenario(scenario, plan), outcome.run,
          a.output / "replays" /
              ("target_" + std::to_string(k + 1) + "_hit_" + std::to_string(hit) + ".replay.json"));
      const HitSummary& r = outcome.run.summary;
      const double theta_prior = result.planned_gain;
      const double measured = result.measured_travel;
      const bool observed = result.observed;
      if (!observed) ++failed_runs;
      errors[static_cast<std::size_t>(hit - 1)].push_back(outcome.error);
      per_hit.rows.push_back({std::to_string(k + 1), cell(target.x()), cell(target.y()),
                              cell(beyond), std::to_string(hit), cell(theta_prior),
                              cell(plan.desired_flux), result.exploratory ? "1" : "0",
                              cell(r.achieved_flux), cell(outcome.travel), cell(outcome.rest.x()),
                              cell(outcome.rest.y()), cell(measured), cell(outcome.error),
                              cell(outcome.error_along), cell(outcome.error_across),
                              cell(calibration.gain().median())});
      std::printf(
          "  hit %d: theta %.4f s^2/m -> flux %.4f m/s%s, achieved %.4f; travel %.3f m; error %.4f "
          "m (along %+.4f)%s\n",
          hit, theta_prior, plan.desired_flux, result.exploratory ? " (exploratory)" : "",
          r.achieved_flux, outcome.travel, outcome.error, outcome.error_along,
          observed ? "" : "  [no update]");
      std::fflush(stdout);
    }
  }

  Table summary{
      {"hit", "runs", "median error (m)", "mean error (m)", "max error (m)", "within 3 cm"}, {}};
  for (int hit = 1; hit <= a.hits; ++hit) {
    const std::vector<double>& e = errors[static_cast<std::size_t>(hit - 1)];
    double sum = 0.0, worst = 0.0;
    int within = 0;
    for (double x : e) {
      sum += x;
      worst = std::fmax(worst, x);
      within += x < 0.03;
    }
    summary.rows.push_back({std::to_string(hit), std::to_string(e.size()), fixed(median(e), 4),
                            fixed(e.empty() ? NAN : sum / e.size(), 4), fixed(worst, 4),
                            std::to_string(within) + " of " + std::to_string(e.size())});
  }
  std::printf("\n%s", markdown(summary).c_str());
  std::printf(
      "targets beyond one hit with the true parameters: %d of %d; hits without a plan or "
      "an update: %d\n",
      infeasible, a.targets, failed_runs);
  std::filesystem::create_directories(a.output);
  const std::filesystem::path csv = a.output / "calibrate_hits.csv";
  write_csv(per_hit, csv);
  write_csv(summary, a.output / "calibrate_summary.csv");
  const std::filesystem::path png = a.output / "calibrate.png";
  const std::string script =
      "set datafile separator ','\nset grid\nset logscale y\nset key top right\n"
      "set xlabel 'hit'\nset ylabel 'placement error (m)'\nset xtics 1\n"
      "plot '" +
      csv.string() + "' every ::1 using 5:14 with points pt 7 ps 0.8 title 'each target', '" +
      (a.output / "calibrate_summary.csv").string() +
      "' every ::1 using 1:3 with linespoints lw 2 pt 5 title 'median', 0.03 with lines dt 2 "
      "title '3 cm'\n";
  const std::string problem = plot(png, script);
  std::printf("wrote %s, %s/calibrate_summary.csv%s%s\n", csv.string().c_str(),
              a.output.string().c_str(), problem.empty() ? ", " : "; no plot: ",
              problem.empty() ? png.string().c_str() : problem.c_str());
  return 0;
}

std::filesystem::path default_scenario() { return scenario_directory() / "place_default.toml"; }

}  // namespace

int place_command(int argc, char** argv) {
  if (argc > 2 && std::string(argv[2]) == "--help") {
    std::fputs(kPlaceUsage, stdout);
    return 0;
  }
  try {
    std::filesystem::path scenario_path = default_scenario();
    Eigen::Vector3d target(1.55, 0.5, 0.0);
    std::optional<double> restitution, friction, yaw;
    int seeds = 100;
    std::filesystem::path output = "hitflux-out/place";
    for (int i = 2; i < argc; ++i) {
      const std::string flag = argv[i];
      if (i + 1 >= argc) throw std::invalid_argument(flag + " needs a value");
      const std::string value = argv[++i];
      if (flag == "--scenario") {
        scenario_path = value;
      } else if (flag == "--target") {
        const std::vector<double> v = parse_list(flag, value);
        if (v.size() != 2) throw std::invalid_argument("--target '" + value + "' must be X,Y");
        target = {v[0], v[1], 0.0};
      } else if (flag == "--restitution") {
        restitution = parse_number(flag, value);
        if (!(*restitution >= 0.0 && *restitution <= 1.0)) {
          throw std::invalid_argument("--restitution " + value + " must be in [0, 1]");
        }
      } else if (flag == "--friction") {
        friction = parse_number(flag, value);
        if (!(*friction > 0.0)) throw std::invalid_argument("--friction " + value + " must be > 0");
      } else if (flag == "--box-yaw") {
        yaw = parse_number(flag, value);
      } else if (flag == "--seeds") {
        seeds = parse_count(flag, value, 1, 100000);
      } else if (flag == "--output") {
        output = value;
      } else {
        throw std::invalid_argument("unknown option '" + flag + "'");
      }
    }
    const Scenario base = load_scenario(scenario_path);
    const BoxSpec& box = base.target_box();
    return with_robot(base.robot, [&]<class Robot>(std::type_identity<Robot>) {
      return place<Robot>(base, target, restitution.value_or(box.restitution),
                          friction.value_or(box.friction), yaw, seeds, output);
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hitflux-plan place: %s\n%s", e.what(), kPlaceUsage);
    return 2;
  }
}

int calibrate_command(int argc, char** argv) {
  if (argc > 2 && std::string(argv[2]) == "--help") {
    std::fputs(kCalibrateUsage, stdout);
    return 0;
  }
  try {
    std::filesystem::path scenario_path = default_scenario();
    CalibrateArgs a;
    for (int i = 2; i < argc; ++i) {
      const std::string flag = argv[i];
      if (i + 1 >= argc) throw std::invalid_argument(flag + " needs a value");
      const std::string value = argv[++i];
      const auto pair = [&](double& lo, double& hi) {
        const std::vector<double> v = parse_list(flag, value);
        if (v.size() != 2 || !(v[1] >= v[0])) {
          throw std::invalid_argument(flag + " '" + value + "' must be MIN,MAX with MAX >= MIN");
        }
        lo = v[0];
        hi = v[1];
      };
      if (flag == "--scenario") {
        scenario_path = value;
      } else if (flag == "--targets") {
        a.targets = parse_count(flag, value, 1, 10000);
      } else if (flag == "--hits") {
        a.hits = parse_count(flag, value, 1, 100);
      } else if (flag == "--beyond") {
        pair(a.beyond_min, a.beyond_max);
      } else if (flag == "--angles") {
        pair(a.angle_min, a.angle_max);
      } else if (flag == "--prior-restitution") {
        a.prior_restitution = parse_number(flag, value);
        if (!(a.prior_restitution >= 0.0 && a.prior_restitution <= 1.0)) {
          throw std::invalid_argument(flag + " " + value + " must be in [0, 1]");
        }
      } else if (flag == "--prior-friction-factor") {
        a.prior_friction_factor = parse_number(flag, value);
        if (!(a.prior_friction_factor > 0.0)) {
          throw std::invalid_argument(flag + " " + value + " must be > 0");
        }
      } else if (flag == "--travel-noise") {
        a.travel_noise = parse_number(flag, value);
      } else if (flag == "--measurement-noise") {
        a.measurement_noise = parse_number(flag, value);
        if (!(a.measurement_noise >= 0.0 && a.measurement_noise < 1.0)) {
          throw std::invalid_argument(flag + " " + value + " must be in [0, 1)");
        }
      } else if (flag == "--seeds") {
        a.seeds = parse_count(flag, value, 1, 100000);
      } else if (flag == "--random-seed") {
        a.random_seed = static_cast<std::uint64_t>(parse_count(flag, value, 0, 1 << 30));
      } else if (flag == "--output") {
        a.output = value;
      } else {
        throw std::invalid_argument("unknown option '" + flag + "'");
      }
    }
    const Scenario base = load_scenario(scenario_path);
    return with_robot(base.robot, [&]<class Robot>(std::type_identity<Robot>) {
      return calibrate<Robot>(base, a);
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hitflux-plan calibrate: %s\n%s", e.what(), kCalibrateUsage);
    return 2;
  }
}

}  // namespace hitflux::sim

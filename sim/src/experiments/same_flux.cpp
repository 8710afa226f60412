// Experiment 3 (Section VIII-B2, Fig. 8c): the same desired flux, 0.6 m/s
// along +x, from 12 start points to 16 box positions (192 trajectories).
// A trajectory is infeasible when no start configuration exists, when it
// stalls with joints at their position limits before the box (the DS path
// leaves the workspace), or when its flux misses by more than 1 % while the
// joint limits bind at impact; the paper's footnote 5 leaves this
// feasibility question to sampling the self-motion manifold.
#include <cmath>
#include <numeric>

#include "hitflux/sim/experiment.hpp"

namespace hitflux::sim {

namespace {

struct Trajectory {
  Eigen::Vector3d box = Eigen::Vector3d::Zero();
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  std::string infeasible;  ///< why, or empty
};

/// "1, 2, 4": the joints (1-based) within 1e-3 rad of a position limit.
std::string joints_at_limits(const std::string& robot, const std::vector<double>& q) {
  return with_robot(robot, [&]<class Robot>(std::type_identity<Robot>) {
    std::string out;
    if (q.size() != static_cast<std::size_t>(Robot::kDof)) return out;
    const Model<Robot> model;
    for (int i = 0; i < Robot::kDof; ++i) {
      const double v = q[static_cast<std::size_t>(i)];
      if (v < model.lower_limits()(i) + 1e-3 || v > model.upper_limits()(i) - 1e-3) {
        out += (out.empty() ? "" : ", ") + std::to_string(i + 1);
      }
    }
    return out;
  });
}

}  // namespace

ExperimentReport run_same_flux_many_places(const ExperimentOptions& options) {
  ExperimentReport report = begin_report(options, "same-flux");
  const double desired_flux = 0.6;

  // Box centres: y in {-0.4, -0.2, 0.2, 0.4} x z in {0.2, ..., 0.6} at x = 0.5.
  // Starts: y in {-0.4, -0.3, 0.3, 0.4} x z in {0.2, 0.4, 0.6} at x = -0.2;
  // behind the base, points with |y| < 0.3 at z <= 0.4 are out of reach of
  // both arms (position IK from four seeds finds none 0.1 rad inside the limits).
  std::vector<double> box_y{-0.4, -0.2, 0.2, 0.4}, box_z{0.2, 0.2 + 0.4 / 3, 0.2 + 0.8 / 3, 0.6};
  std::vector<double> start_y{-0.4, -0.3, 0.3, 0.4}, start_z{0.2, 0.4, 0.6};
  if (options.quick) {
    box_y = {-0.3, 0.3};
    box_z = {0.3, 0.5};
    start_y = {-0.4, 0.4};
    start_z = {0.4};
  }
  std::vector<Trajectory> plan;
  for (const double by : box_y) {
    for (const double bz : box_z) {
      for (const double sy : start_y) {
        for (const double sz : start_z) {
          plan.push_back({{0.5, by, bz}, {-0.2, sy, sz}, {}});
        }
      }
    }
  }

  std::vector<Scenario> scenarios;
  std::vector<std::size_t> scenario_of;  // per (robot, trajectory): index or npos
  std::vector<std::vector<Trajectory>> plans;
  for (const std::string& robot : options.robots) {
    plans.push_back(plan);
    for (Trajectory& t : plans.back()) {
      Scenario s = scenario_with_box(robot, t.box, 0.4);
      s.controller.desired_flux = desired_flux;
      s.controller.direction = Eigen::Vector3d::UnitX();
      // A wide DS weighting (eq. 8: sigma = 0.2 sqrt(m); the base scenario
      // has 0.05) lets the tool advance along h while it converges onto the
      // line, so that it joins the line in front of the base instead of behind
      // it, where the line passes through the region the arm cannot reach
      // (measured: 162 / 125 feasible trajectories, against 143 / 98 at 0.05).
      s.controller.sigma = 0.2;
      s.source = robot + " box (" + cell(t.box.y(), 3) + ", " + cell(t.box.z(), 3) + ") start (" +
                 cell(t.start.y(), 3) + ", " + cell(t.start.z(), 3) + ")";
      try {
        place_tool(s, t.start);
        check_scenario(s);
      } catch (const std::invalid_argument&) {
        t.infeasible = "no start configuration";
        scenario_of.push_back(std::string::npos);
        continue;
      }
      scenario_of.push_back(scenarios.size());
      scenarios.push_back(s);
    }
  }
  if (options.progress) {
    std::fprintf(options.progress, "  %s: %zu hits\n", report.name.c_str(), scenarios.size());
  }
  const std::vector<HitRun> runs = run_scenarios(scenarios, options);

  Table csv{
      {"robot", "box_y_m", "box_z_m", "start_y_m", "start_z_m", "achieved_flux_mps",
       "flux_error_pct", "effective_mass_kg", "lambda_h_kg", "tool_speed_mps", "required_speed_mps",
       "saturated_at_impact", "contact_offset_mm", "feasible", "infeasible_reason"},
      {}};
  Table md{{"robot", "feasible", "mean flux (m/s)", "sd (m/s)", "worst (m/s)", "within 1 % / 5 %",
            "all 192: mean, sd, < 0.5 m/s", "paper (PyBullet)"},
           {}};
  std::size_t k = 0;
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    const std::string& robot = options.robots[r];
    std::vector<double> feasible_flux, all_flux;
    int within_1 = 0, within_5 = 0, below_half = 0;
    for (Trajectory& t : plans[r]) {
      const std::size_t index = scenario_of[k++];
      HitSummary h;
      if (index != std::string::npos) {
        h = runs[index].summary;
        const double error = (h.achieved_flux - desired_flux) / desired_flux;
        if (!h.simulator_error.empty()) {
          t.infeasible = "simulator: " + h.simulator_error;
        } else if (!h.contact) {
          const std::string at_limits = joints_at_limits(robot, h.final_q);
          if (!at_limits.empty()) {
            t.infeasible = "stalled with joints " + at_limits +
                           " at their position limits: the DS path leaves the workspace";
          }
        } else if (std::fabs(error) > 0.01 && h.saturated_at_impact) {
          t.infeasible = "joint limits bind at impact (the flux needs " +
                         fixed(h.required_speed, 3) + " m/s along h)";
        }
        all_flux.push_back(h.achieved_flux);
        if (h.achieved_flux < 0.5) ++below_half;
      }
      const double error = (h.achieved_flux - desired_flux) / desired_flux;
      if (t.infeasible.empty()) {
        feasible_flux.push_back(h.achieved_flux);
        if (std::fabs(error) <= 0.01) ++within_1;
        if (std::fabs(error) <= 0.05) ++within_5;
      }
      csv.rows.push_back({robot, cell(t.box.y(), 4), cell(t.box.z(), 4), cell(t.start.y(), 4),
                          cell(t.start.z(), 4), cell(h.achieved_flux), cell(100 * error),
                          cell(h.normal_effective_mass), cell(h.directional_inertia),
                          cell(h.tool_speed_along_h), cell(h.required_speed),
                          h.saturated_at_impact ? "1" : "0", cell(1e3 * h.contact_offset),
                          t.infeasible.empty() ? "1" : "0", "\"" + t.infeasible + "\""});
    }
    const auto stats = [](const std::vector<double>& v, double& mean, double& sd, double& worst) {
      mean = v.empty() ? std::nan("") : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
      double ss = 0.0;
      worst = mean;
      for (const double x : v) {
        ss += (x - mean) * (x - mean);
        if (std::fabs(x - 0.6) > std::fabs(worst - 0.6)) worst = x;
      }
      sd = v.size() > 1 ? std::sqrt(ss / (v.size() - 1)) : 0.0;
    };
    double mean, sd, worst, all_mean, all_sd, all_worst;
    stats(feasible_flux, mean, sd, worst);
    stats(all_flux, all_mean, all_sd, all_worst);
    const std::size_t total = plan.size();
    md.rows.push_back(
        {robot, std::to_string(feasible_flux.size()) + " / " + std::to_string(total),
         fixed(mean, 4), fixed(sd, 4), fixed(worst, 4),
         std::to_string(within_1) + " / " + std::to_string(within_5),
         fixed(all_mean, 4) + ", " + fixed(all_sd, 4) + ", " + std::to_string(below_half),
         "0.579 +/- 0.038, 10 of 192 below 0.5"});
    const std::size_t needed = options.quick ? total : 180;
    report.targets.push_back(
        {robot,
         "feasible trajectories >= " + std::to_string(needed) + " of " + std::to_string(total),
         std::to_string(feasible_flux.size()), feasible_flux.size() >= needed});
    report.targets.push_back(
        {robot, "mean achieved flux of the feasible ones within 1 % of 0.6 m/s",
         fixed(mean, 4) + " m/s (" + fixed(100 * (mean - 0.6) / 0.6, 2) + " %)",
         std::fabs(mean - 0.6) <= 0.006});
    report.targets.push_back(
        {robot, "standard deviation <= 0.01 m/s", fixed(sd, 4) + " m/s", sd <= 0.01});
  }
  const std::filesystem::path csv_path = report.directory / "same_flux.csv";
  write_csv(csv, csv_path);
  report.files.push_back(csv_path);

  // Fig. 8c: achieved flux at each box position (mean over the starts), and
  // every trajectory coloured by its error.
  for (const std::string& robot : options.robots) {
    const std::string data = "'" + csv_path.string() + "' skip 1";
    const std::string script =
        "set title 'Achieved flux for desired 0.6 m/s, " + robot +
        ": each point a trajectory (box position, offset by start)'\n"
        "set xlabel 'box y (m), start y shown as a small offset'\nset ylabel 'box z (m)'\n"
        "set cblabel 'flux error (%)'\nset cbrange [-5:5]\nset palette defined (-5 'blue', 0 "
        "'light-grey', 5 'red')\n"
        "plot " +
        data + " using (strcol(1) eq '" + robot +
        "' ? $2 + 0.04 * $4 : 1/0):($3 + 0.05 * ($5 - 0.4)):7 with points pointtype 7 pointsize "
        "1.2 palette notitle, " +
        data + " using (strcol(1) eq '" + robot +
        "' && $14 == 0 ? $2 + 0.04 * $4 : 1/0):($3 + 0.05 * ($5 - 0.4)) with points pointtype 6 "
        "pointsize 2 linecolor 'black' title 'infeasible'\n";
    add_plot(report, report.directory / ("same_flux_" + robot + ".png"), script);
  }

  report.markdown =
      "Desired flux 0.6 m/s along +x on a 0.4 kg box (0.1 m cube, e = 0.5, mu = 0.3) at 16 "
      "positions (x = 0.5 m; y in {-0.4, -0.2, 0.2, 0.4} m; z in {0.2, 0.33, 0.47, 0.6} m), from "
      "12 "
      "starts (x = -0.2 m; y in {-0.4, -0.3, 0.3, 0.4} m; z in {0.2, 0.4, 0.6} m): a grid, where "
      "the "
      "paper sampled at random; starts behind the base with |y| < 0.3 m and z <= 0.4 m are out of "
      "either arm's reach. Increasing-inertia controller, torque mode, DS weighting sigma = 0.2 "
      "sqrt(m). A "
      "trajectory is infeasible "
      "when it stalls with joints at their position limits before reaching the box (the "
      "Cartesian DS path from a start on one side to a box on the other runs through the "
      "region around the base the arm cannot reach), or when its flux is off by more than 1 % "
      "while the joint limits were binding at impact (saturated command); every other "
      "trajectory counts, misses included. The CSV lists each with its reason.\n\n" +
      markdown(md);
  finish_report(report);
  return report;
}

}  // namespace hitflux::sim

// Experiment 3 (Section VIII-B2, Fig. 8c): the same desired flux, 0.6 m/s
// along +x, from 12 start points to 16 box positions (192 trajectories).
// A trajectory is infeasible when no start configuration exists, when it
// stalls with joints at their position limits before the box (the DS path
// leaves the workspace), or when its flux misses by more than 1 % while the
// joint limits bind at impact; the paper's footnote 5 leaves this
// feasibility question to sampling the self-motion manifold.
//
// Two variants: "as_printed", the paper's (its random sampling of boxes and starts, every
// trajectory counted, the hitting DS from the start with the paper's formulas as printed), and
// "planned", hitflux's, on a grid of the same ranges: the hit planned at the contact point
// (hit_plan.hpp: the impact configuration with the largest flux the controller can command, the
// ready configuration 0.2 m behind the contact, sigma from eq. 34), reached from the start by a
// joint-space approach, then the hitting DS with the impact configuration as its eq. 18 posture. A
// planned trajectory is infeasible when its hit point cannot deliver 0.6 m/s (the plan says by how
// much).
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>

#include "hitflux/sim/experiment.hpp"
#include "hitflux/sim/placement.hpp"

namespace hitflux::sim {

namespace {

struct Trajectory {
  Eigen::Vector3d box = Eigen::Vector3d::Zero();
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  bool planned = false;    ///< variant: false "as_printed" (the paper's), true "planned"
  std::string infeasible;  ///< why, or empty
};

/// The planned variant of scenario `s` (box, start set): the plan's controller and posture,
/// the joint-space approach to its ready configuration from the start, and time for both.
/// Throws std::invalid_argument with the plan's verdict when there is no plan.
Scenario planned_scenario(const Scenario& s, double desired_flux) {
  return with_robot(s.robot, [&]<class Robot>(std::type_identity<Robot>) {
    PlacementPlan<Robot> plan;
    Scenario out = planned_flux_hit<Robot>(s, desired_flux, 60, plan);
    out.controller.initial_q = s.controller.initial_q;
    out.controller.ready_q.assign(plan.start_q.data(), plan.start_q.data() + Robot::kDof);
    out.duration = s.duration + 6.0;
    check_scenario(out);
    return out;
  });
}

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

/// Routes the approach of planned scenario `s` from its initial_q to its ready configuration
/// around the boxes and above the table (clear_approach): ready_q becomes the waypoints.
void route_approach(Scenario& s) {
  with_robot(s.robot, [&]<class Robot>(std::type_identity<Robot>) {
    constexpr int N = Robot::kDof;
    const typename Robot::JointVector start = joint_vector<Robot>(s.controller.initial_q);
    const typename Robot::JointVector ready = Eigen::Map<const typename Robot::JointVector>(
        s.controller.ready_q.data() + s.controller.ready_q.size() - N);
    s.controller.ready_q.clear();
    for (const typename Robot::JointVector& q : clear_approach<Robot>(s, start, ready)) {
      s.controller.ready_q.insert(s.controller.ready_q.end(), q.data(), q.data() + N);
    }
  });
}

/// The as-printed variant's sampling seed (fixed: the runs and their CSV repeat).
constexpr unsigned long long kSameFluxSeed = 0x8cULL;

/// m: how far beside the hitting line a flat-striker start is, away from the base (square faces
/// need room for the elbow). The DS converges onto the line at k = 6/s, so 0.05 m leaves about
/// 1 mm at contact after the 0.6 s or so of approach; from 0.1 m the iiwa7's contact at (-0.4,
/// 0.33) was 2.64 mm off the box's centre line.
constexpr double kFlatStartBeside = 0.05;

/// m: the run-up before the contact on which a flat striker's face must be square.
constexpr double kFlatRunUp = 0.05;

/// m/s: the flat-striker section's desired flux. iiwa14_pybullet's square face reaches 0.56 to
/// 0.64 m/s at these boxes at 90 % of its velocity limits (docs/planning.md), so 0.6 m/s there
/// leaves the face task no joint speed: it runs 0.45 m/s.
double flat_striker_flux(const std::string& robot) {
  return robot == "iiwa14_pybullet" ? 0.45 : 0.6;
}

/// The flat-striker table's cell for a box without a square hit: where the face cannot be square.
std::string square_gap(const std::string& reason) {
  if (reason.find(" contact: ") != std::string::npos) return "no square contact";
  if (reason.find(" run-up: ") != std::string::npos) return "no square run-up";
  return "no square start";
}

}  // namespace

ExperimentReport run_same_flux_many_places(const ExperimentOptions& options) {
  ExperimentReport report = begin_report(options, "same-flux");
  const double desired_flux = 0.6;

  // Planned, a grid: box centres y in {-0.4, -0.2, 0.2, 0.4} x z in {0.2, ..., 0.6} at x = 0.5;
  // starts y in {-0.4, -0.3, 0.3, 0.4} x z in {0.2, 0.4, 0.6} at x = -0.2. Behind the base,
  // points with |y| < 0.3 at z <= 0.4 are out of reach of both arms (position IK from four
  // seeds finds none 0.1 rad inside the limits).
  std::vector<double> box_y(kSameFluxBoxY.begin(), kSameFluxBoxY.end());
  std::vector<double> box_z(kSameFluxBoxZ.begin(), kSameFluxBoxZ.end());
  std::vector<double> start_y{-0.4, -0.3, 0.3, 0.4}, start_z{0.2, 0.4, 0.6};
  if (options.quick) {
    box_y = {-0.3, 0.3};
    box_z = {0.3, 0.5};
    start_y = {-0.4, 0.4};
    start_z = {0.4};
  }
  std::vector<Trajectory> plan;
  // As printed, the paper's sampling: 16 box centres uniform in y in [-0.4, -0.2] u [0.2, 0.4],
  // z in [0.2, 0.6] at x = 0.5, and 12 starts uniform in y in [-0.4, 0.4], z in [0.2, 0.6] at
  // x = -0.2, from a fixed seed; every pair is a trajectory.
  {
    std::mt19937_64 draws(kSameFluxSeed);
    const auto uniform = [&](double lo, double hi) {
      return lo + (hi - lo) * static_cast<double>(draws() >> 11) * 0x1.0p-53;
    };
    const std::size_t boxes = options.quick ? 2 : 16, starts = options.quick ? 2 : 12;
    std::vector<Eigen::Vector3d> box_at, start_at;
    for (std::size_t i = 0; i < boxes; ++i) {
      const double u = uniform(0.0, 0.4);  // [0, 0.2) to [-0.4, -0.2), [0.2, 0.4) to itself
      box_at.emplace_back(kSameFluxBoxX, u < 0.2 ? u - 0.4 : u, uniform(0.2, 0.6));
    }
    for (std::size_t i = 0; i < starts; ++i) {
      start_at.emplace_back(-0.2, uniform(-0.4, 0.4), uniform(0.2, 0.6));
    }
    for (const Eigen::Vector3d& box : box_at) {
      for (const Eigen::Vector3d& start : start_at) plan.push_back({box, start, false, {}});
    }
  }
  for (const double by : box_y) {
    for (const double bz : box_z) {
      for (const double sy : start_y) {
        for (const double sz : start_z) {
          plan.push_back({{kSameFluxBoxX, by, bz}, {-0.2, sy, sz}, true, {}});
        }
      }
    }
  }
  const auto trajectories_of = [&](bool planned) {
    return static_cast<std::size_t>(std::count_if(
        plan.begin(), plan.end(), [&](const Trajectory& t) { return t.planned == planned; }));
  };

  std::vector<Scenario> scenarios;
  std::vector<std::size_t> scenario_of;  // per (robot, trajectory): index or npos
  std::vector<std::vector<Trajectory>> plans;
  std::map<std::string, std::pair<std::optional<Scenario>, std::string>> plans_by_box;
  for (const std::string& robot : options.robots) {
    plans.push_back(plan);
    for (Trajectory& t : plans.back()) {
      Scenario s = scenario_with_box(robot, t.box, 0.4);
      s.controller.desired_flux = desired_flux;
      s.controller.direction = Eigen::Vector3d::UnitX();
      s.source = robot + " box (" + cell(t.box.y(), 3) + ", " + cell(t.box.z(), 3) + ") start (" +
                 cell(t.start.y(), 3) + ", " + cell(t.start.z(), 3) + ")" +
                 (t.planned ? " planned" : "");
      if (!t.planned) use_paper_as_printed(s);
      try {
        place_tool(s, t.start);
        check_scenario(s);
      } catch (const std::invalid_argument&) {
        t.infeasible = "no start configuration";
        scenario_of.push_back(std::string::npos);
        continue;
      }
      if (t.planned) {
        // One plan per box (it does not depend on the start): cached.
        const std::string key = robot + cell(t.box.y()) + "," + cell(t.box.z());
        auto cached = plans_by_box.find(key);
        if (cached == plans_by_box.end()) {
          std::string verdict;
          std::optional<Scenario> planned;
          try {
            planned = planned_scenario(s, desired_flux);
          } catch (const std::invalid_argument& e) {
            verdict = e.what();
          }
          cached = plans_by_box.emplace(key, std::make_pair(planned, verdict)).first;
        }
        if (!cached->second.first) {
          t.infeasible = "plan: " + cached->second.second;
          scenario_of.push_back(std::string::npos);
          continue;
        }
        Scenario planned = *cached->second.first;
        planned.controller.initial_q = s.controller.initial_q;
        planned.source = s.source;
        route_approach(planned);
        s = planned;
      }
      scenario_of.push_back(scenarios.size());
      scenarios.push_back(s);
    }
  }
  if (options.progress) {
    std::fprintf(options.progress, "  %s: %zu hits\n", report.name.c_str(), scenarios.size());
  }
  const std::vector<HitRun> runs =
      run_scenarios(scenarios, options, false, report.directory / "replays");
  tally_joint_motion(report, scenarios, runs);

  Table csv{
      {"robot", "variant", "box_y_m", "box_z_m", "start_y_m", "start_z_m", "achieved_flux_mps",
       "flux_error_pct", "effective_mass_kg", "lambda_h_kg", "tool_speed_mps", "required_speed_mps",
       "saturated_at_impact", "contact_offset_mm", "feasible", "infeasible_reason"},
      {}};
  Table md{{"robot", "variant", "feasible", "mean flux (m/s)", "sd (m/s)", "worst (m/s)",
            "within 1 % / 5 %", "all run: mean, sd, < 0.5 m/s", "paper (PyBullet)"},
           {}};
  std::vector<std::string> compare_as_printed(options.robots.size()),
      compare_hitflux(options.robots.size()), compare_why(options.robots.size());
  for (const bool planned_variant : {false, true}) {
    std::size_t k = 0;
    for (std::size_t r = 0; r < options.robots.size(); ++r) {
      const std::string& robot = options.robots[r];
      std::vector<double> feasible_flux, all_flux, speed_fraction;
      int within_1 = 0, within_5 = 0, below_half = 0, no_start = 0, no_contact = 0, held = 0;
      for (Trajectory& t : plans[r]) {
        const std::size_t index = scenario_of[k++];
        if (t.planned != planned_variant) continue;
        HitSummary h;
        if (index != std::string::npos) {
          h = runs[index].summary;
          const double error = (h.achieved_flux - desired_flux) / desired_flux;
          if (!h.simulator_error.empty()) {
            t.infeasible = "simulator: " + h.simulator_error;
          } else if (t.planned && !h.approach_completed) {
            t.infeasible =
                "the joint-space approach did not come to rest at the ready configuration";
          } else if (!h.contact) {
            const std::string at_limits = joints_at_limits(robot, h.final_q);
            if (!at_limits.empty()) {
              t.infeasible = "stalled with joints " + at_limits +
                             " at their position limits: the DS path leaves the workspace";
            }
          } else if (std::fabs(error) > 0.01 && h.saturated_at_impact) {
            t.infeasible = "joint limits bind at impact (the flux needs " +
                           fixed(h.required_speed, 3) + " m/s along h)";
            ++held;
          }
          // Every trajectory that ran counts; one that never reaches the box delivers no flux.
          const double delivered = h.contact ? h.achieved_flux : 0.0;
          all_flux.push_back(delivered);
          if (delivered < 0.5) ++below_half;
          if (!h.contact) ++no_contact;
          if (h.contact && h.required_speed > 0.0) {
            speed_fraction.push_back(h.tool_speed_along_h / h.required_speed);
          }
        } else {
          ++no_start;
        }
        const double error = (h.achieved_flux - desired_flux) / desired_flux;
        if (t.infeasible.empty()) {
          feasible_flux.push_back(h.achieved_flux);
          if (std::fabs(error) <= 0.01) ++within_1;
          if (std::fabs(error) <= 0.05) ++within_5;
        }
        csv.rows.push_back({robot, t.planned ? "planned" : "as_printed", cell(t.box.y(), 4),
                            cell(t.box.z(), 4), cell(t.start.y(), 4), cell(t.start.z(), 4),
                            cell(h.achieved_flux), cell(100 * error), cell(h.normal_effective_mass),
                            cell(h.directional_inertia), cell(h.tool_speed_along_h),
                            cell(h.required_speed), h.saturated_at_impact ? "1" : "0",
                            cell(1e3 * h.contact_offset), t.infeasible.empty() ? "1" : "0",
                            "\"" + t.infeasible + "\""});
      }
      const MeanSd feasible_stats = mean_sd(feasible_flux), all_stats = mean_sd(all_flux);
      const double mean = feasible_stats.mean, sd = feasible_stats.sd;
      const double all_mean = all_stats.mean, all_sd = all_stats.sd;
      double worst = mean;  // the feasible flux farthest from phi*
      for (const double x : feasible_flux) {
        if (std::fabs(x - 0.6) > std::fabs(worst - 0.6)) worst = x;
      }
      const std::size_t total = trajectories_of(planned_variant);
      const std::string variant = planned_variant ? "planned" : "as_printed";
      md.rows.push_back(
          {robot, variant, std::to_string(feasible_flux.size()) + " / " + std::to_string(total),
           fixed(mean, 4), fixed(sd, 4), fixed(worst, 4),
           std::to_string(within_1) + " / " + std::to_string(within_5),
           fixed(all_mean, 4) + ", " + fixed(all_sd, 4) + ", " + std::to_string(below_half),
           "0.579 +/- 0.038, 10 of 192 below 0.5"});
      const MeanSd fraction = mean_sd(speed_fraction);
      std::string& why = compare_why[r];
      const auto cause = [&](int count, const std::string& what) {
        if (count > 0) why += (why.empty() ? "" : "; ") + std::to_string(count) + " " + what;
      };
      if (!planned_variant) {
        compare_as_printed[r] = std::to_string(all_flux.size()) + " of " + std::to_string(total) +
                                "; " + fixed(all_mean, 3) + " +/- " + fixed(all_sd, 3) + "; " +
                                std::to_string(below_half);
        cause(no_start, "starts out of reach behind the base");
        cause(no_contact,
              "stall before the box, the DS path through the region around the base "
              "the arm cannot reach");
        cause(held, "held by the joint limits at impact");
        if (!speed_fraction.empty()) {
          why += (why.empty() ? "" : "; ") + std::string("eq. 8 as printed, off the line, ") +
                 "brings the tool to " + fixed(fraction.mean, 2) +
                 " of v* on average (alpha = exp(-d / sigma^2) < 1)";
        }
        continue;
      }
      compare_hitflux[r] = std::to_string(feasible_flux.size()) + " of " + std::to_string(total) +
                           "; " + fixed(mean, 4) + " +/- " + fixed(sd, 4);
      // the targets are the planned variant's
      const std::size_t needed = options.quick ? total : 180;
      report.targets.push_back({robot,
                                "planned: feasible trajectories >= " + std::to_string(needed) +
                                    " of " + std::to_string(total),
                                std::to_string(feasible_flux.size()),
                                feasible_flux.size() >= needed});
      report.targets.push_back(
          {robot, "planned: mean achieved flux of the feasible ones within 1 % of 0.6 m/s",
           fixed(mean, 4) + " m/s (" + fixed(100 * (mean - 0.6) / 0.6, 2) + " %)",
           std::fabs(mean - 0.6) <= 0.006});
      report.targets.push_back(
          {robot, "planned: standard deviation <= 0.01 m/s", fixed(sd, 4) + " m/s", sd <= 0.01});
    }
  }
  Table compare_md{
      {"robot", "as printed: run; mean +/- sd of all (m/s); below 0.5 m/s",
       "hitflux (planned): feasible; mean +/- sd (m/s)",
       "paper (Fig. 8c): mean +/- sd of all (m/s); below 0.5 m/s", "what differs and why"},
      {}};
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    compare_md.rows.push_back({options.robots[r], compare_as_printed[r], compare_hitflux[r],
                               "192 of 192; 0.579 +/- 0.038; 10", compare_why[r]});
  }
  const std::filesystem::path csv_path = report.directory / "same_flux.csv";
  write_csv(csv, csv_path);
  report.files.push_back(csv_path);

  // Fig. 8c: achieved flux at each box position (mean over the starts), and
  // every trajectory coloured by its error.
  for (const std::string& robot : options.robots) {
    for (const std::string variant : {"as_printed", "planned"}) {
      const std::string data = "'" + csv_path.string() + "' skip 1";
      const std::string mine = "strcol(1) eq '" + robot + "' && strcol(2) eq '" + variant + "'";
      const std::string script =
          "set title 'Achieved flux for desired 0.6 m/s, " + robot + ", " + variant +
          ": each point a trajectory (box position, offset by start)'\n"
          "set xlabel 'box y (m), start y shown as a small offset'\nset ylabel 'box z (m)'\n"
          "set cblabel 'flux error (%)'\nset cbrange [-5:5]\nset palette defined (-5 'blue', 0 "
          "'light-grey', 5 'red')\n"
          "plot " +
          data + " using (" + mine +
          " ? $3 + 0.04 * $5 : 1/0):($4 + 0.05 * ($6 - 0.4)):8 with points pointtype 7 "
          "pointsize 1.2 palette notitle, " +
          data + " using (" + mine +
          " && $15 == 0 ? $3 + 0.04 * $5 : 1/0):($4 + 0.05 * ($6 - 0.4)) with points pointtype 6 "
          "pointsize 2 linecolor 'black' title 'infeasible'\n";
      add_plot(report, report.directory / ("same_flux_" + robot + "_" + variant + ".png"), script);
    }
  }

  // The flat striker: the iiwa's 0.06 x 0.06 x 0.05 m block, its +z face kept square to h,
  // one start per box with the face already square, 0.1 m behind the contact and
  // kFlatStartBeside beside the hitting line, away from the base. A box
  // counts as reachable square only with square configurations at the contact and on the
  // line's run-up kFlatRunUp before it: the tool joins the line and reaches its hitting speed
  // there (0.1 to 0.25 s on the line at 0.3 to 0.6 m/s), and with the face square along h the
  // wrist centre, hence the elbow angle (joint 4), is fixed by the tool's position alone, so a
  // run-up that would need joint 4 past its limit cannot be straightened by the redundancy.
  PreparedScenarios prepared;
  for (const std::string& robot : options.robots) {
    for (const double by : box_y) {
      for (const double bz : box_z) {
        Scenario s = scenario_with_box(robot, {0.5, by, bz}, 0.4);
        s.controller.desired_flux = flat_striker_flux(robot);
        s.controller.direction = Eigen::Vector3d::UnitX();
        use_flat_striker(s);
        s.source = robot + " box (" + cell(by, 3) + ", " + cell(bz, 3) + ") flat striker";
        const Eigen::Vector3d start(kSameFluxFlatContactX - 0.1,
                                    by + std::copysign(kFlatStartBeside, by), bz);
        prepared.add(s, [&](Scenario& t) {
          for (const double back : {0.0, kFlatRunUp}) {
            Scenario probe = t;
            probe.source = t.source + (back > 0.0 ? " run-up" : " contact");
            place_tool_square(probe, Eigen::Vector3d(kSameFluxFlatContactX - back, by, bz));
          }
          place_tool_square(t, start);
          check_scenario(t);
        });
      }
    }
  }
  const std::vector<Scenario>& flat = prepared.all;
  const std::vector<std::string>& flat_infeasible = prepared.infeasible;
  const std::vector<Scenario> flat_runnable = prepared.runnable();
  if (options.progress) {
    std::fprintf(options.progress, "  %s: %zu flat-striker hits\n", report.name.c_str(),
                 flat_runnable.size());
  }
  const std::vector<HitRun> flat_runs =
      run_scenarios(flat_runnable, options, false, report.directory / "replays");
  tally_joint_motion(report, flat_runnable, flat_runs);
  Table flat_csv{{"robot", "box_y_m", "box_z_m", "contact", "contact_offset_mm", "contact_events",
                  "box_spin_radps", "box_speed_ratio", "flux_error_pct",
                  "face_angle_at_contact_deg", "face_angle_on_line_deg", "infeasible_reason"},
                 {}};
  Table flat_md{{"robot", "box (y, z) m", "offset (mm)", "contacts", "spin (rad/s)",
                 "box / eq. 6", "flux error (%)", "face angle at contact (deg)"},
                {}};
  {
    std::size_t run = 0;
    const std::size_t per_robot = box_y.size() * box_z.size();
    for (std::size_t r = 0; r < options.robots.size(); ++r) {
      int met = 0, started = 0;
      for (std::size_t b = 0; b < per_robot; ++b) {
        const std::size_t i = r * per_robot + b;
        const Scenario& s = flat[i];
        const Eigen::Vector3d box = s.target_box().position;
        if (!flat_infeasible[i].empty()) {
          flat_csv.rows.push_back({options.robots[r], cell(box.y(), 4), cell(box.z(), 4), "0",
                                   "nan", "0", "nan", "nan", "nan", "nan", "nan",
                                   "\"" + flat_infeasible[i] + "\""});
          flat_md.rows.push_back({options.robots[r],
                                  "(" + fixed(box.y(), 2) + ", " + fixed(box.z(), 2) + ")",
                                  square_gap(flat_infeasible[i]), "", "", "", "", ""});
          continue;
        }
        ++started;
        const HitSummary& h = flat_runs[run++].summary;
        const double ratio = h.simulated_box_speed / h.predicted_box_speed;
        const double error = (h.achieved_flux - h.desired_flux) / h.desired_flux;
        const bool ok = h.contact && h.contact_offset <= 0.002 && h.contact_events == 1 &&
                        h.box_spin <= 0.5 && std::fabs(ratio - 1.0) <= 0.01 &&
                        std::fabs(error) <= 0.01;
        met += ok ? 1 : 0;
        const double deg = 180.0 / std::numbers::pi;
        flat_csv.rows.push_back(
            {options.robots[r], cell(box.y(), 4), cell(box.z(), 4), h.contact ? "1" : "0",
             cell(1e3 * h.contact_offset), std::to_string(h.contact_events), cell(h.box_spin),
             cell(ratio), cell(100 * error), cell(deg * h.face_misalignment_at_contact),
             cell(deg * h.face_misalignment_on_line), "\"\""});
        flat_md.rows.push_back(
            {options.robots[r], "(" + fixed(box.y(), 2) + ", " + fixed(box.z(), 2) + ")",
             h.contact ? fixed(1e3 * h.contact_offset, 2) : "no contact",
             std::to_string(h.contact_events), fixed(h.box_spin, 3), fixed(ratio, 4),
             fixed(100 * error, 2), fixed(deg * h.face_misalignment_at_contact, 3)});
      }
      report.targets.push_back(
          {options.robots[r],
           "flat striker at " + fixed(flat_striker_flux(options.robots[r]), 2) +
               " m/s: every box with a square contact, run-up and start hit within 2 mm of its "
               "centre line, one contact, spin <= 0.5 rad/s, box speed and flux within 1 %",
           std::to_string(met) + " of " + std::to_string(started) + " (" +
               std::to_string(per_robot - started) + " of " + std::to_string(per_robot) +
               " boxes without)",
           met == started});
    }
  }
  const std::filesystem::path flat_path = report.directory / "same_flux_flat_striker.csv";
  write_csv(flat_csv, flat_path);
  report.files.push_back(flat_path);

  report.markdown =
      "Desired flux 0.6 m/s along +x on a 0.4 kg box (0.1 m cube, e = 0.5, mu = 0.3), "
      "increasing-inertia controller, torque mode. Variant 'as_printed' is the paper's: 16 box "
      "centres drawn uniformly in its ranges (x = 0.5 m; y in [-0.4, -0.2] u [0.2, 0.4] m; z in "
      "[0.2, 0.6] m) and 12 starts (x = -0.2 m; y in [-0.4, 0.4] m; z in [0.2, 0.6] m) from a "
      "fixed seed, every pair a trajectory, the hitting DS from the start with the paper's "
      "formulas as printed (lambda_h in eqs. 7, 18 and 22, eq. 8 as printed with sigma = 0.1). "
      "Variant 'planned' is hitflux's, on a grid of the same ranges: 16 boxes (y in {-0.4, "
      "-0.2, 0.2, 0.4} m; z in {0.2, 0.33, 0.47, 0.6} m) and 12 starts (y in {-0.4, -0.3, 0.3, "
      "0.4} m; z in {0.2, 0.4, 0.6} m), since starts behind the base with |y| < 0.3 m and z <= "
      "0.4 m are out of either arm's reach; it plans each box's hit (the impact configuration "
      "with the largest flux the controller can command at 90 % of the velocity limits, a "
      "ready configuration 0.2 m behind the contact, sigma from eq. 34), moves from the start "
      "to the ready configuration in joint space, then hits with the impact configuration as "
      "the eq. 18 posture; the targets are checked on it. A trajectory is infeasible when it "
      "stalls with joints at their position limits before reaching the box (the Cartesian DS "
      "path from a start on one side to a box on the other runs through the region around the "
      "base the arm cannot reach), or when its flux is off by more than 1 % while the joint "
      "limits were binding at impact (saturated command). 'all' counts every trajectory that "
      "ran, one that never reaches the box as 0 m/s. The CSV lists each trajectory with its "
      "reason.\n\n" +
      markdown(md) + "\nThe paper as printed beside hitflux and the paper (Fig. 8c):\n\n" +
      markdown(compare_md) +
      "\nFlat striker (same_flux_flat_striker.csv): the 0.06 x 0.06 x 0.05 m block, its +z face "
      "kept square to h by the controller's orientation task (face_axis), one start per box "
      "with the face already square, 0.1 m behind the contact point and 0.05 m beside the "
      "hitting line away from the base; desired flux 0.6 m/s on iiwa7 and 0.45 m/s on "
      "iiwa14_pybullet, whose square face reaches only 0.56 to 0.64 m/s here at 90 % of its "
      "velocity limits. 'no square contact', 'no square run-up' (0.05 m before the contact on "
      "the hitting line, where the tool reaches its hitting speed) and 'no square start' where no "
      "configuration puts the tool there with the face square 0.05 rad inside the joint limits: "
      "with the face square along h the wrist centre, and so the elbow angle, follows from the "
      "tool's position alone, and the elbow (joint 4) is at its limit.\n\n" +
      markdown(flat_md);
  finish_report(report);
  return report;
}

}  // namespace hitflux::sim

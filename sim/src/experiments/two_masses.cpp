// Experiment 4 (Section IX-A2/A3, Tables V and IX, Fig. 13): a 0.4 kg and a
// 2.0 kg box hit (a) with the same desired flux by the increasing-inertia
// controller, which should send both off at the same speed (1 + e) phi
// (eq. 6), and (b) at the same end-effector speed by the high-speed baseline
// (eq. 25), which sends them off at speeds in the ratio
// (1 + m2 / lambda) / (1 + m1 / lambda).
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "hitflux/sim/experiment.hpp"
#include "hitflux/sim/placement.hpp"

namespace hitflux::sim {

namespace {

constexpr double kMasses[2] = {0.4, 2.0};  // kg, the text's objects 2 and 1
// m: Table III's sizes of the two boxes, for the paper-as-printed variant.
const Eigen::Vector3d kPaperBoxSize[2] = {kPaperBoxSize04, kPaperBoxSize20};

// Table IX: desired flux, achieved flux and the distances (m) of the 0.4 kg and
// 2.0 kg boxes on the real iiwa 7 (NaN: not reached).
constexpr double kPaperFlux[] = {0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};
constexpr double kPaperAchieved[] = {0.29, 0.39, 0.52, 0.61, 0.7, 0.8, 0.92};
constexpr double kPaperDistance04[] = {0.125, 0.19, 0.20, 0.31, 0.35, 0.51, 0.65};
const double kPaperDistance20[] = {0.13,         0.18,         0.24,        0.31,
                                   std::nan(""), std::nan(""), std::nan("")};
// Table V: highest end-effector speed 1.2 m/s; 0.65 m (0.4 kg), 0.32 m (2.0 kg).
constexpr double kPaperTableVSpeed = 1.2;
constexpr double kPaperTableV[2] = {0.65, 0.32};

int paper_index(double flux) {
  for (std::size_t p = 0; p < std::size(kPaperFlux); ++p) {
    if (std::fabs(kPaperFlux[p] - flux) < 1e-9) return static_cast<int>(p);
  }
  return -1;
}

std::string mass_label(double m) { return fixed(m, 1) + " kg"; }

}  // namespace

ExperimentReport run_two_masses(const ExperimentOptions& options) {
  ExperimentReport report = begin_report(options, "two-masses");

  std::vector<double> fluxes;
  std::vector<double> speeds;
  if (options.quick) {
    fluxes = {0.3, 0.5};
    speeds = {0.6};
  } else {
    fluxes.assign(std::begin(kPaperFlux), std::end(kPaperFlux));
    speeds = {0.6, 0.9};
  }
  // The box 0.7 m ahead of the tool start on the hitting line. iiwa7 meets a
  // box at x = 0.55 m with m_h of 4-10 kg (at x = 0.5 m the null-space motion
  // ends at about 1 kg), which lets it reach twice the 2.0 kg box's flux; the
  // iiwa14_pybullet model finds no such configuration (m_h ~ 1 kg at every
  // point tried) and keeps experiment 2's geometry.
  auto box_centre_of = [](const std::string& robot) {
    return robot == robots::iiwa7::Robot::kName ? Eigen::Vector3d(0.55, 0.3, 0.3)
                                                : Eigen::Vector3d(0.5, 0.3, 0.3);
  };
  auto start_of = [&](const std::string& robot) {
    return Eigen::Vector3d(box_centre_of(robot) - Eigen::Vector3d(0.7, 0.0, 0.0));
  };
  const std::size_t per_robot_flux = 2 * fluxes.size();
  const std::size_t per_robot_speed = 2 * speeds.size();
  const std::size_t per_robot = per_robot_flux + per_robot_speed;
  // The run of robot r's box m at fluxes[k], and of its box m at baseline speeds[k].
  auto flux_run = [&](std::size_t r, std::size_t m, std::size_t k) {
    return r * per_robot + m * fluxes.size() + k;
  };
  auto baseline_run = [&](std::size_t r, std::size_t k, std::size_t m) {
    return r * per_robot + per_robot_flux + 2 * k + m;
  };
  // A hit of the robot's box of `mass` along +x at `flux`.
  auto flux_hit = [&](const std::string& robot, double mass, double flux,
                      const Eigen::Vector3d& size = Eigen::Vector3d::Constant(0.1)) {
    Scenario s = scenario_with_box(robot, box_centre_of(robot), mass, size);
    s.controller.desired_flux = flux;
    s.controller.direction = Eigen::Vector3d::UnitX();
    s.source = robot + " " + mass_label(mass) + " flux " + cell(flux);
    return s;
  };
  // A high-speed baseline hit (eq. 25) of the robot's box of `mass` along +x at tool speed
  // `speed`, the arm at rest at the start.
  auto baseline_hit = [&](const std::string& robot, double mass, double speed,
                          const Eigen::Vector3d& size = Eigen::Vector3d::Constant(0.1)) {
    Scenario s = scenario_with_box(robot, box_centre_of(robot), mass, size);
    s.controller.mode = ControlMode::kHighSpeedBaseline;
    s.controller.baseline_speed = speed;
    s.controller.direction = Eigen::Vector3d::UnitX();
    s.source = robot + " " + mass_label(mass) + " baseline " + cell(speed) + " m/s";
    return s;
  };
  // Per robot: [mass][flux] flux runs, then [speed][mass] baseline runs.
  std::vector<Scenario> scenarios;
  for (const std::string& robot : options.robots) {
    for (const double mass : kMasses) {
      for (const double flux : fluxes) {
        Scenario s = flux_hit(robot, mass, flux);
        place_tool(s, start_of(robot));
        check_scenario(s);
        scenarios.push_back(s);
      }
    }
    for (const double speed : speeds) {
      for (const double mass : kMasses) {
        Scenario s = baseline_hit(robot, mass, speed);
        place_tool(s, start_of(robot));
        check_scenario(s);
        scenarios.push_back(s);
      }
    }
  }
  if (options.progress) {
    std::fprintf(options.progress, "  %s: %zu hits\n", report.name.c_str(), scenarios.size());
  }
  // Samples kept to explain the fluxes not reached: the last commanded speed
  // and the torque-saturated steps before contact.
  std::vector<HitRun> runs = run_scenarios(scenarios, options, true, report.directory / "replays");
  tally_joint_motion(report, scenarios, runs);
  std::vector<double> last_command(runs.size(), 0.0);
  std::vector<int> torque_limited(runs.size(), 0);
  std::vector<double> joint_speed_ratio(runs.size(), 0.0);  // max_i |qd_i| / limit_i
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::vector<double> limits =
        with_robot(scenarios[i].robot, []<class Robot>(std::type_identity<Robot>) {
          const Model<Robot> model;
          return std::vector<double>(model.velocity_limits().data(),
                                     model.velocity_limits().data() + Robot::kDof);
        });
    for (const HitSample& sample : runs[i].samples) {
      if (sample.after_contact) break;
      last_command[i] = sample.commanded_speed;
      if (sample.max_effort_ratio > 1.0) ++torque_limited[i];
      for (std::size_t j = 0; j < limits.size(); ++j) {
        joint_speed_ratio[i] = std::fmax(joint_speed_ratio[i], std::fabs(sample.qd[j]) / limits[j]);
      }
    }
    runs[i].samples.clear();
    runs[i].samples.shrink_to_fit();
  }
  const double g = 9.81;
  auto travel_of = [&](const Scenario& s, double v) {
    return v * v / (2.0 * s.target_box().friction * g);
  };

  // (a) Same flux.
  Table flux_csv{{"robot", "box_mass_kg", "desired_flux_mps", "achieved_flux_mps", "flux_error_pct",
                  "reached", "effective_mass_kg", "lambda_h_kg", "required_tool_speed_mps",
                  "tool_speed_mps", "predicted_box_speed_mps", "simulated_box_speed_mps",
                  "displacement_m", "closed_form_displacement_m", "paper_achieved_flux_mps",
                  "paper_displacement_m", "contact_events", "command_limited_steps"},
                 {}};
  Table flux_md{
      {"robot", "phi* (m/s)", "0.4 kg: phi", "0.4 kg: v_box (m/s)", "0.4 kg: d (m)", "2.0 kg: phi",
       "2.0 kg: v_box (m/s)", "2.0 kg: d (m)", "v_box ratio", "paper d 0.4 / 2.0 (m)"},
      {}};
  std::string unreachable;
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    const std::string& robot = options.robots[r];
    auto at = [&](std::size_t m, std::size_t k) { return flux_run(r, m, k); };
    auto reached = [&](std::size_t i) {
      const HitSummary& h = runs[i].summary;
      return h.contact && std::fabs(h.achieved_flux / h.desired_flux - 1.0) <= 0.05;
    };
    double worst_ratio_error = 0.0, worst_speed_error = 0.0;
    int both = 0;
    for (std::size_t k = 0; k < fluxes.size(); ++k) {
      const int p = paper_index(fluxes[k]);
      for (std::size_t m = 0; m < 2; ++m) {
        const std::size_t i = at(m, k);
        const HitSummary& h = runs[i].summary;
        // v_ee the flux needs with the impact inertia met: phi (1 + m_o / m_h).
        const double required = h.desired_flux * (1.0 + kMasses[m] / h.normal_effective_mass);
        const double paper_d =
            p < 0 ? std::nan("") : (m == 0 ? kPaperDistance04 : kPaperDistance20)[p];
        flux_csv.rows.push_back(
            {robot, cell(kMasses[m]), cell(h.desired_flux), cell(h.achieved_flux),
             cell(100.0 * (h.achieved_flux / h.desired_flux - 1.0)), reached(i) ? "1" : "0",
             cell(h.normal_effective_mass), cell(h.directional_inertia), cell(required),
             cell(h.tool_speed_along_h), cell(h.predicted_box_speed), cell(h.simulated_box_speed),
             cell(h.box_travel), cell(travel_of(scenarios[i], h.predicted_box_speed)),
             cell(p < 0 ? std::nan("") : kPaperAchieved[p]), cell(paper_d), cell(h.contact_events),
             cell(h.command_limited_steps)});
        if (!reached(i)) {
          unreachable +=
              "- " + robot + ", " + mass_label(kMasses[m]) +
              ", phi* = " + fixed(h.desired_flux, 2) + " m/s: achieved " +
              fixed(h.achieved_flux, 3) +
              " m/s; it needs v_ee = phi (1 + m_o / m_h) = " + fixed(required, 3) +
              " m/s (m_h = " + fixed(h.normal_effective_mass, 2) + " kg); the arm reached " +
              fixed(h.tool_speed_along_h, 3) + " m/s (commanded " + fixed(last_command[i], 3) +
              " m/s at the last step), " + std::to_string(h.command_limited_steps) +
              " commands scaled to the joint velocity / position limits, " +
              std::to_string(torque_limited[i]) +
              " steps with a torque at its effort limit; fastest joint at " +
              fixed(100 * joint_speed_ratio[i], 0) + " % of its velocity limit before contact.\n";
        }
        if (reached(i)) {
          worst_speed_error = std::fmax(
              worst_speed_error, std::fabs(h.simulated_box_speed / h.predicted_box_speed - 1.0));
        }
      }
      const HitSummary& a = runs[at(0, k)].summary;
      const HitSummary& b = runs[at(1, k)].summary;
      const bool compare = reached(at(0, k)) && reached(at(1, k));
      const double ratio = a.simulated_box_speed / b.simulated_box_speed;
      if (compare) {
        ++both;
        worst_ratio_error = std::fmax(worst_ratio_error, std::fabs(ratio - 1.0));
      }
      auto phi_cell = [&](const HitSummary& h, std::size_t i) {
        return fixed(h.achieved_flux, 3) + (reached(i) ? "" : " (not reached)");
      };
      flux_md.rows.push_back(
          {robot, fixed(fluxes[k], 2), phi_cell(a, at(0, k)), fixed(a.simulated_box_speed, 3),
           fixed(a.box_travel, 3), phi_cell(b, at(1, k)), fixed(b.simulated_box_speed, 3),
           fixed(b.box_travel, 3), compare ? fixed(ratio, 4) : "-",
           p < 0 ? "-"
                 : fixed(kPaperDistance04[p], 3) + " / " +
                       (std::isnan(kPaperDistance20[p]) ? std::string("-")
                                                        : fixed(kPaperDistance20[p], 2))});
    }
    report.targets.push_back(
        {robot, "fluxes both masses reach within 5 % (of " + std::to_string(fluxes.size()) + ")",
         std::to_string(both), both > 0});
    report.targets.push_back({robot,
                              "same flux: box speeds of 0.4 kg and 2.0 kg within 5 % of each other",
                              "worst " + fixed(100 * worst_ratio_error, 2) + " %",
                              both > 0 && worst_ratio_error <= 0.05});
    report.targets.push_back({robot,
                              "same flux: box speed within 2 % of (1 + e) phi (reached ones)",
                              "worst " + fixed(100 * worst_speed_error, 2) + " %",
                              both > 0 && worst_speed_error <= 0.02});
  }

  // (b) Same end-effector speed (high-speed baseline).
  Table speed_csv{
      {"robot", "baseline_speed_mps", "box_mass_kg", "label", "tool_speed_mps", "effective_mass_kg",
       "lambda_h_kg", "simulated_box_speed_mps", "closed_form_box_speed_mps", "displacement_m",
       "closed_form_displacement_m", "paper_table_v_displacement_m", "contact_events"},
      {}};
  Table speed_md{{"robot", "v_ee* (m/s)", "v_ee 0.4 / 2.0 (m/s)", "m_h (kg)", "lambda_h (kg)",
                  "v_box 0.4 / 2.0 (m/s)", "d 0.4 / 2.0 (m)", "ratio", "predicted (m_h)",
                  "predicted (lambda_h)", "error"},
                 {}};
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    const std::string& robot = options.robots[r];
    double worst = 0.0;
    bool all_contact = !speeds.empty();
    for (std::size_t k = 0; k < speeds.size(); ++k) {
      for (std::size_t m = 0; m < 2; ++m) {
        const std::size_t i = baseline_run(r, k, m);
        const HitSummary& h = runs[i].summary;
        // (1 + e) v_ee / (1 + m_o / m_h) (eq. 6 with eq. 7).
        const double closed = h.predicted_box_speed_normal;
        speed_csv.rows.push_back(
            {robot, cell(speeds[k]), cell(kMasses[m]),
             robot + " " + fixed(speeds[k], 1) + " m/s " + mass_label(kMasses[m]),
             cell(h.tool_speed_along_h), cell(h.normal_effective_mass), cell(h.directional_inertia),
             cell(h.simulated_box_speed), cell(closed), cell(h.box_travel),
             cell(travel_of(scenarios[i], closed)), cell(kPaperTableV[m]), cell(h.contact_events)});
      }
      const HitSummary& a = runs[baseline_run(r, k, 0)].summary;
      const HitSummary& b = runs[baseline_run(r, k, 1)].summary;
      all_contact = all_contact && a.contact && b.contact;
      const double ratio = a.simulated_box_speed / b.simulated_box_speed;
      // The motion before contact does not depend on the mass, so both runs
      // meet the box at the same m_h and speed; the general form keeps each
      // run's own (equal to printing precision).
      const double predicted =
          (a.tool_speed_along_h / (1.0 + kMasses[0] / a.normal_effective_mass)) /
          (b.tool_speed_along_h / (1.0 + kMasses[1] / b.normal_effective_mass));
      const double predicted_lambda_h =
          (a.tool_speed_along_h / (1.0 + kMasses[0] / a.directional_inertia)) /
          (b.tool_speed_along_h / (1.0 + kMasses[1] / b.directional_inertia));
      const double error = ratio / predicted - 1.0;
      worst = std::fmax(worst, std::fabs(error));
      speed_md.rows.push_back(
          {robot, fixed(speeds[k], 2),
           fixed(a.tool_speed_along_h, 3) + " / " + fixed(b.tool_speed_along_h, 3),
           fixed(a.normal_effective_mass, 3) + " / " + fixed(b.normal_effective_mass, 3),
           fixed(a.directional_inertia, 3) + " / " + fixed(b.directional_inertia, 3),
           fixed(a.simulated_box_speed, 3) + " / " + fixed(b.simulated_box_speed, 3),
           fixed(a.box_travel, 3) + " / " + fixed(b.box_travel, 3), fixed(ratio, 4),
           fixed(predicted, 4), fixed(predicted_lambda_h, 4), fixed(100 * error, 2) + " %"});
    }
    report.targets.push_back(
        {robot, "same speed: v_box(0.4) / v_box(2.0) within 5 % of (1 + m2/m_h) / (1 + m1/m_h)",
         "worst " + fixed(100 * worst, 2) + " %", all_contact && worst <= 0.05});
  }

  // (b') Same speed as printed: Table V's 1.2 m/s with the baseline's DS as printed (eq. 8,
  // sigma = 0.1) on Table III's boxes, beside hitflux's fastest baseline runs above.
  std::vector<Scenario> printed_speed;
  for (const std::string& robot : options.robots) {
    for (std::size_t m = 0; m < 2; ++m) {
      printed_speed.push_back(as_printed_from(
          baseline_hit(robot, kMasses[m], kPaperTableVSpeed, kPaperBoxSize[m]), start_of(robot)));
    }
  }
  const std::vector<HitRun> printed_speed_runs = run_scenarios(printed_speed, options);
  tally_joint_motion(report, printed_speed, printed_speed_runs);
  Table printed_speed_csv{{"robot", "box_mass_kg", "baseline_speed_mps", "tool_speed_mps",
                           "effective_mass_kg", "simulated_box_speed_mps", "displacement_m",
                           "hitflux_baseline_speed_mps", "hitflux_tool_speed_mps",
                           "hitflux_displacement_m", "paper_displacement_m", "contact_events"},
                          {}};
  Table printed_speed_md{{"robot", "as printed: v_ee* ; v_ee 0.4 / 2.0 (m/s); d 0.4 / 2.0 (m)",
                          "hitflux: v_ee*; v_ee 0.4 / 2.0 (m/s); d 0.4 / 2.0 (m)",
                          "paper (Table V): v_ee; d 0.4 / 2.0 (m)", "what differs and why"},
                         {}};
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    const std::size_t fastest = speeds.size() - 1;
    const HitSummary* printed_hits[2] = {&printed_speed_runs[2 * r].summary,
                                         &printed_speed_runs[2 * r + 1].summary};
    const HitSummary* ours[2] = {&runs[baseline_run(r, fastest, 0)].summary,
                                 &runs[baseline_run(r, fastest, 1)].summary};
    for (std::size_t m = 0; m < 2; ++m) {
      const HitSummary& h = *printed_hits[m];
      printed_speed_csv.rows.push_back(
          {options.robots[r], cell(kMasses[m]), cell(kPaperTableVSpeed), cell(h.tool_speed_along_h),
           cell(h.normal_effective_mass), cell(h.simulated_box_speed), cell(h.box_travel),
           cell(speeds.back()), cell(ours[m]->tool_speed_along_h), cell(ours[m]->box_travel),
           cell(kPaperTableV[m]), cell(h.contact_events)});
    }
    const auto triple = [](double target, const HitSummary& light, const HitSummary& heavy) {
      return fixed(target, 2) + "; " + fixed(light.tool_speed_along_h, 3) + " / " +
             fixed(heavy.tool_speed_along_h, 3) + "; " + fixed(light.box_travel, 3) + " / " +
             fixed(heavy.box_travel, 3);
    };
    const double slower =
        std::fmin(printed_hits[0]->tool_speed_along_h, printed_hits[1]->tool_speed_along_h);
    const bool bound = printed_hits[0]->saturated_at_impact || printed_hits[1]->saturated_at_impact;
    std::string why = "both reach the speed";
    if (slower < 0.95 * kPaperTableVSpeed) {
      why = "the tool meets the box at " + fixed(slower, 3) + " m/s, not " +
            fixed(kPaperTableVSpeed, 1) +
            (bound ? ": the joint velocity limits bind at impact"
                   : ": eq. 8 as printed slows it off the line (no joint limit binds)");
    }
    why += "; the distances' ratio is " +
           fixed(printed_hits[0]->box_travel / printed_hits[1]->box_travel, 2) +
           " against the paper's " + fixed(kPaperTableV[0] / kPaperTableV[1], 2) +
           " (its friction and restitution unknown)";
    printed_speed_md.rows.push_back(
        {options.robots[r], triple(kPaperTableVSpeed, *printed_hits[0], *printed_hits[1]),
         triple(speeds.back(), *ours[0], *ours[1]),
         fixed(kPaperTableVSpeed, 1) + "; " + fixed(kPaperTableV[0], 2) + " / " +
             fixed(kPaperTableV[1], 2),
         why});
  }
  const std::filesystem::path printed_speed_path = report.directory / "two_masses_speed_paper.csv";
  write_csv(printed_speed_csv, printed_speed_path);
  report.files.push_back(printed_speed_path);

  // (c) Same flux with the flat striker (use_flat_striker), its face kept square to h, from
  // the hit planner's ready configuration with the face square.
  // The second flux is 0.5 m/s, or on iiwa14_pybullet 0.4 m/s: its square face reaches at most
  // 0.4526 m/s on the 2.0 kg box at 90 % of the velocity limits (the hit planner's bound), and
  // at that edge the position task takes the joint speed the face needs.
  const auto flat_fluxes = [&](const std::string& robot) {
    if (options.quick) return std::vector<double>{0.3};
    return std::vector<double>{0.3, robot == "iiwa14_pybullet" ? 0.4 : 0.5};
  };
  PreparedScenarios prepared;
  for (const std::string& robot : options.robots) {
    for (const double flux : flat_fluxes(robot)) {
      for (const double mass : kMasses) {
        Scenario s = flux_hit(robot, mass, flux);
        use_flat_striker(s);
        s.source += " flat striker";
        // Started at rest at the hit planner's ready configuration with the face square.
        prepared.add(s, [](Scenario& t) {
          t = with_robot(t.robot, [&]<class Robot>(std::type_identity<Robot>) {
            PlacementPlan<Robot> plan;
            return planned_flux_hit<Robot>(t, t.controller.desired_flux, 30, plan);
          });
        });
      }
    }
  }
  const std::vector<std::string>& flat_infeasible = prepared.infeasible;
  const std::vector<Scenario> flat_runnable = prepared.runnable();
  const std::vector<HitRun> flat_runs =
      run_scenarios(flat_runnable, options, false, report.directory / "replays");
  tally_joint_motion(report, flat_runnable, flat_runs);
  Table flat_csv{{"robot", "desired_flux_mps", "box_mass_kg", "achieved_flux_mps",
                  "simulated_box_speed_mps", "box_speed_ratio", "contact_offset_mm",
                  "contact_events", "box_spin_radps", "face_angle_at_contact_deg",
                  "line_reached_s", "contact_time_s", "infeasible_reason"},
                 {}};
  Table flat_md{{"robot", "phi* (m/s)", "mass", "phi (m/s)", "v_box (m/s)", "box / eq. 6",
                 "offset (mm)", "contacts", "spin (rad/s)", "face angle (deg)"},
                {}};
  {
    std::size_t run = 0, i = 0;
    for (const std::string& robot : options.robots) {
      double worst_ratio = 0.0;
      bool all = true, compared_all = true;
      const std::vector<double> fluxes = flat_fluxes(robot);
      for (std::size_t k = 0; k < fluxes.size(); ++k) {
        double speeds_of[2] = {std::nan(""), std::nan("")};
        for (std::size_t m = 0; m < 2; ++m, ++i) {
          if (!flat_infeasible[i].empty()) {
            all = false;
            flat_csv.rows.push_back({robot, cell(fluxes[k]), cell(kMasses[m]), "nan", "nan", "nan",
                                     "nan", "0", "nan", "nan", "nan", "nan",
                                     "\"" + flat_infeasible[i] + "\""});
            flat_md.rows.push_back({robot, fixed(fluxes[k], 2), mass_label(kMasses[m]),
                                    "no square start", "", "", "", "", "", ""});
            continue;
          }
          const HitSummary& h = flat_runs[run++].summary;
          const double ratio = h.simulated_box_speed / h.predicted_box_speed;
          speeds_of[m] = h.simulated_box_speed;
          all = all && h.contact && h.contact_events == 1 && h.contact_offset <= 0.002 &&
                std::fabs(h.achieved_flux / h.desired_flux - 1.0) <= 0.05;
          const double deg = 180.0 / std::numbers::pi;
          flat_csv.rows.push_back({robot, cell(fluxes[k]), cell(kMasses[m]), cell(h.achieved_flux),
                                   cell(h.simulated_box_speed), cell(ratio),
                                   cell(1e3 * h.contact_offset), std::to_string(h.contact_events),
                                   cell(h.box_spin), cell(deg * h.face_misalignment_at_contact),
                                   cell(h.line_reached_time), cell(h.contact_time), "\"\""});
          flat_md.rows.push_back({robot, fixed(fluxes[k], 2), mass_label(kMasses[m]),
                                  fixed(h.achieved_flux, 3), fixed(h.simulated_box_speed, 3),
                                  fixed(ratio, 4),
                                  h.contact ? fixed(1e3 * h.contact_offset, 2) : "no contact",
                                  std::to_string(h.contact_events), fixed(h.box_spin, 3),
                                  fixed(deg * h.face_misalignment_at_contact, 3)});
        }
        if (std::isnan(speeds_of[0]) || std::isnan(speeds_of[1])) {
          compared_all = false;
        } else {
          worst_ratio = std::fmax(worst_ratio, std::fabs(speeds_of[0] / speeds_of[1] - 1.0));
        }
      }
      report.targets.push_back(
          {robot,
           "flat striker, same flux: every hit within 5 % of phi*, one contact within 2 mm of the "
           "box's centre line; box speeds of 0.4 kg and 2.0 kg within 5 % of each other",
           compared_all ? "worst speed ratio " + fixed(100 * worst_ratio, 2) + " %"
                        : std::string("a hit without a square start"),
           all && compared_all && worst_ratio <= 0.05});
    }
  }
  const std::filesystem::path flat_path = report.directory / "two_masses_flat_striker.csv";
  write_csv(flat_csv, flat_path);
  report.files.push_back(flat_path);

  // (d) Repetitions (Fig. 12, Table IX's RMSE): the same-flux hits at Fig. 12's fluxes, each
  // repeated with measurement noise, a cycle of actuation delay and the box's mass and friction
  // spread (repeated_hit).
  const std::vector<double> repeat_fluxes =
      options.quick ? std::vector<double>{0.3} : std::vector<double>{0.3, 0.6};
  const int repetitions = options.quick ? 3 : 10;
  std::vector<Scenario> nominal;
  for (const std::string& robot : options.robots) {
    for (const double mass : kMasses) {
      for (const double flux : repeat_fluxes) {
        Scenario s = flux_hit(robot, mass, flux);
        place_tool(s, start_of(robot));
        nominal.push_back(s);
      }
    }
  }
  const std::vector<Scenario> repeated = repeated_hits(nominal, repetitions);
  const std::vector<HitRun> repeated_runs = run_scenarios(repeated, options);
  tally_joint_motion(report, repeated, repeated_runs);
  Table repeat_csv{{"robot", "box_mass_kg", "desired_flux_mps", "repetition", "true_box_mass_kg",
                    "friction", "achieved_flux_mps", "reached", "simulated_box_speed_mps",
                    "displacement_m", "contact_events"},
                   {}};
  Table repeat_md{{"robot", "phi* (m/s)", "mass", "reached", "phi mean +- sd (m/s)",
                   "d mean +- sd (m)", "d sd / mean"},
                  {}};
  {
    std::size_t i = 0;
    for (const std::string& robot : options.robots) {
      double squared_error = 0.0;
      int counted = 0;
      for (const double mass : kMasses) {
        for (const double flux : repeat_fluxes) {
          std::vector<double> phi, d;
          for (int k = 0; k < repetitions; ++k, ++i) {
            const HitSummary& h = repeated_runs[i].summary;
            const BoxSpec& box = repeated[i].target_box();
            const bool hit = h.contact && std::fabs(h.achieved_flux / h.desired_flux - 1.0) <= 0.05;
            repeat_csv.rows.push_back({robot, cell(mass), cell(flux), std::to_string(k),
                                       cell(box.mass), cell(box.friction), cell(h.achieved_flux),
                                       hit ? "1" : "0", cell(h.simulated_box_speed),
                                       cell(h.box_travel), cell(h.contact_events)});
            if (!hit) continue;
            phi.push_back(h.achieved_flux);
            d.push_back(h.box_travel);
            squared_error += (h.achieved_flux - flux) * (h.achieved_flux - flux);
            ++counted;
          }
          const MeanSd phi_stats = mean_sd(phi), d_stats = mean_sd(d);
          repeat_md.rows.push_back(
              {robot, fixed(flux, 1), mass_label(mass),
               std::to_string(phi.size()) + " of " + std::to_string(repetitions),
               fixed(phi_stats.mean, 4) + " +- " + fixed(phi_stats.sd, 4),
               fixed(d_stats.mean, 4) + " +- " + fixed(d_stats.sd, 4),
               fixed(d_stats.sd / d_stats.mean, 3)});
        }
      }
      const double rmse = counted > 0 ? std::sqrt(squared_error / counted) : std::nan("");
      report.targets.push_back(
          {robot,
           "repetitions: RMSE of the achieved flux over the reached repeated hits within the "
           "paper's 0.008 m/s (Table IX, 110 hits on the real iiwa 7)",
           fixed(rmse, 4) + " m/s over " + std::to_string(counted) + " hits",
           counted > 0 && rmse <= 0.008});
    }
  }
  const std::filesystem::path repeat_path = report.directory / "two_masses_repetitions.csv";
  write_csv(repeat_csv, repeat_path);
  report.files.push_back(repeat_path);

  // (e) The paper as printed: the same-flux hits with lambda_h, eq. 8 as printed (the tool
  // starts on the hitting line, where it gives v* exactly) and Table III's box sizes.
  std::vector<Scenario> printed;
  for (const std::string& robot : options.robots) {
    for (std::size_t m = 0; m < 2; ++m) {
      for (const double flux : fluxes) {
        printed.push_back(
            as_printed_from(flux_hit(robot, kMasses[m], flux, kPaperBoxSize[m]), start_of(robot)));
      }
    }
  }
  const std::vector<HitRun> printed_runs = run_scenarios(printed, options);
  tally_joint_motion(report, printed, printed_runs);
  Table printed_csv{
      {"robot", "box_mass_kg", "desired_flux_mps", "achieved_flux_lambda_h_mps", "lambda_h_kg",
       "effective_mass_kg", "tool_speed_mps", "simulated_box_speed_mps", "displacement_m",
       "hitflux_achieved_flux_mps", "hitflux_displacement_m", "paper_achieved_flux_mps",
       "paper_displacement_m", "contact_events"},
      {}};
  Table compare_md{{"robot", "phi* (m/s)", "as printed: phi 0.4 / 2.0 kg (m/s)",
                    "as printed: d 0.4 / 2.0 kg (m)", "hitflux: phi 0.4 / 2.0 kg (m/s)",
                    "hitflux: d 0.4 / 2.0 kg (m)", "paper (Table IX): phi; d 0.4 / 2.0 (m)",
                    "what differs and why"},
                   {}};
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    const std::string& robot = options.robots[r];
    for (std::size_t k = 0; k < fluxes.size(); ++k) {
      const int p = paper_index(fluxes[k]);
      const HitSummary* as_printed[2];
      const HitSummary* ours[2];
      for (std::size_t m = 0; m < 2; ++m) {
        as_printed[m] = &printed_runs[(r * 2 + m) * fluxes.size() + k].summary;
        ours[m] = &runs[flux_run(r, m, k)].summary;
        const HitSummary& h = *as_printed[m];
        printed_csv.rows.push_back(
            {robot, cell(kMasses[m]), cell(fluxes[k]), cell(h.achieved_flux),
             cell(h.directional_inertia), cell(h.normal_effective_mass), cell(h.tool_speed_along_h),
             cell(h.simulated_box_speed), cell(h.box_travel), cell(ours[m]->achieved_flux),
             cell(ours[m]->box_travel), cell(p < 0 ? std::nan("") : kPaperAchieved[p]),
             cell(p < 0 ? std::nan("") : (m == 0 ? kPaperDistance04 : kPaperDistance20)[p]),
             std::to_string(h.contact_events)});
      }
      // The box speed a hit's lambda_h flux predicts (eq. 6 with lambda_h) against the one it got.
      const auto overstated = [](const HitSummary& h) {
        return h.contact && h.simulated_box_speed > 0.0
                   ? (1.0 + h.restitution) * h.achieved_flux / h.simulated_box_speed - 1.0
                   : std::nan("");
      };
      const auto pair = [](double a, double b, int decimals) {
        return fixed(a, decimals) + " / " + fixed(b, decimals);
      };
      // Eq. 8 as printed slows the hit once the tool's tracking lag takes it off the line.
      std::size_t slower = 0;
      for (std::size_t m = 1; m < 2; ++m) {
        if (as_printed[m]->tool_speed_along_h / as_printed[m]->required_speed <
            as_printed[slower]->tool_speed_along_h / as_printed[slower]->required_speed) {
          slower = m;
        }
      }
      const HitSummary& slow = *as_printed[slower];
      const bool ours_reached = std::fabs(ours[0]->achieved_flux / fluxes[k] - 1.0) <= 0.05 &&
                                std::fabs(ours[1]->achieved_flux / fluxes[k] - 1.0) <= 0.05;
      std::string why =
          slow.tool_speed_along_h < 0.95 * slow.required_speed
              ? eq8_shortfall(slow.tool_speed_along_h, slow.required_speed,
                              mass_label(kMasses[slower]))
              : "lambda_h (" + fixed(as_printed[0]->directional_inertia, 1) + " kg) above m_h (" +
                    fixed(as_printed[0]->normal_effective_mass, 1) +
                    " kg): eq. 6 with the printed flux overstates the box speed by " +
                    fixed(100 * std::fmax(overstated(*as_printed[0]), overstated(*as_printed[1])),
                          0) +
                    " %";
      if (!ours_reached) why += "; hitflux's hits here are held by the joint velocity limits";
      compare_md.rows.push_back(
          {robot, fixed(fluxes[k], 1),
           pair(as_printed[0]->achieved_flux, as_printed[1]->achieved_flux, 3),
           pair(as_printed[0]->box_travel, as_printed[1]->box_travel, 3),
           pair(ours[0]->achieved_flux, ours[1]->achieved_flux, 3),
           pair(ours[0]->box_travel, ours[1]->box_travel, 3),
           p < 0 ? std::string("-")
                 : fixed(kPaperAchieved[p], 2) + "; " +
                       pair(kPaperDistance04[p], kPaperDistance20[p], 3),
           why});
    }
  }
  const std::filesystem::path printed_path = report.directory / "two_masses_paper.csv";
  write_csv(printed_csv, printed_path);
  report.files.push_back(printed_path);

  const std::filesystem::path flux_path = report.directory / "two_masses_flux.csv";
  const std::filesystem::path speed_path = report.directory / "two_masses_speed.csv";
  write_csv(flux_csv, flux_path);
  write_csv(speed_csv, speed_path);
  report.files.push_back(flux_path);
  report.files.push_back(speed_path);

  // Fig. 13: distance against achieved flux, both masses, ours and the paper's.
  {
    std::string script =
        "set title 'Two masses hit with the same flux (increasing-inertia controller, e = 0.5, "
        "mu = 0.3)'\nset xlabel 'hitting flux achieved (m/s)'\nset ylabel 'box displacement (m)'\n"
        "set key top left\nplot ";
    const std::string data = "'" + flux_path.string() + "' skip 1";
    const char* styles[2] = {"pointtype 7", "pointtype 5"};
    for (const std::string& robot : options.robots) {
      for (std::size_t m = 0; m < 2; ++m) {
        // Reached fluxes only (column 6).
        script += data + " using ((strcol(1) eq '" + robot + "' && abs($2 - " + cell(kMasses[m]) +
                  ") < 1e-6 && $6 == 1) ? $4 : 1/0):13 with linespoints " + styles[m] + " title '" +
                  robot + " " + mass_label(kMasses[m]) + " (ODE)', ";
      }
    }
    script += data +
              " using (abs($2 - 0.4) < 1e-6 ? $15 : 1/0):16 with points pointtype 6 "
              "pointsize 1.5 title 'paper 0.4 kg (Table IX)', " +
              data +
              " using (abs($2 - 2.0) < 1e-6 ? $15 : 1/0):16 with points pointtype 4 "
              "pointsize 1.5 title 'paper 2.0 kg (Table IX)', " +
              data +
              " using 4:14 with points pointtype 1 lc rgb 'gray' title "
              "'((1+e) phi)^2 / (2 mu g)'\n";
    add_plot(report, report.directory / "two_masses_flux.png", script);
  }
  // Table V: the baseline at the same speed, bars per robot, speed and mass.
  {
    std::string script =
        "set title 'Same end-effector speed (high-speed baseline): displacement of each box'\n"
        "set ylabel 'box displacement (m)'\nset style fill solid 0.6 border -1\n"
        "set boxwidth 0.4\nset xtics rotate by -30\nset key top right\nset yrange [0:*]\n"
        "plot '" +
        speed_path.string() +
        "' skip 1 using ($0 - 0.2):10:xtic(4) with boxes "
        "title 'ODE', '' skip 1 using ($0 + 0.2):11 with boxes title 'closed form (m_h)'\n";
    add_plot(report, report.directory / "two_masses_speed.png", script);
  }

  report.markdown =
      "Boxes 0.1 m cubes of 0.4 kg and 2.0 kg (the text's objects 2 and 1), e = 0.5, mu = 0.3, "
      "on a table, hit along +x from a tool start 0.7 m behind them: box centre (0.55, 0.3, 0.3) "
      "m for iiwa7 (where its null-space motion finds m_h of 4-10 kg), (0.5, 0.3, 0.3) m for "
      "iiwa14_pybullet (m_h ~ 1 kg wherever we tried); torque mode. The flux is regulated with the "
      "effective mass m_h = (h^T "
      "Lambda^-1 h)^-1 (the paper's lambda_h is shown beside it).\n\n"
      "## Same flux (increasing-inertia controller; Table IX, Fig. 13)\n\n"
      "At the same flux both boxes should leave at (1 + e) phi and slide the same distance. "
      "'v_box ratio' is v(0.4 kg) / v(2.0 kg). The paper's distances are the real iiwa 7's "
      "(different friction and restitution), shown for shape.\n\n" +
      markdown(flux_md) +
      (unreachable.empty()
           ? std::string()
           : "\nFluxes not reached (achieved flux more than 5 % off):\n\n" + unreachable) +
      "\nThe 2.0 kg box needs a tool speed of phi (1 + 2.0 / m_h) against phi (1 + 0.4 / m_h) "
      "for the 0.4 kg one, so its reachable fluxes end first: the table of Table IX also stops "
      "the 2.0 kg box above 0.6 m/s (the paper's text names the other box). In each case a joint "
      "ran at (or, by the torque "
      "loop's overshoot, just above) its velocity limit before contact: joint velocity limits, "
      "as in the paper. The controller's saturated task solve holds such a joint at its bound "
      "without flagging the command, so the count of scaled commands can be 0.\n\n"
      "## Same end-effector speed (high-speed baseline; Table V)\n\n"
      "The box speeds should be in the ratio (1 + m2 / lambda) / (1 + m1 / lambda) (eq. 6 at "
      "equal v_ee), with lambda = m_h at impact; the same ratio with the paper's lambda_h is "
      "shown beside it. Paper, Table V (the arm's top speed, " +
      fixed(kPaperTableVSpeed, 1) +
      " m/s): 0.65 m (0.4 kg) and 0.32 m (2.0 kg), a distance "
      "ratio of 2.03.\n\n" +
      markdown(speed_md) + "\nAs printed, at Table V's " + fixed(kPaperTableVSpeed, 1) +
      " m/s (the baseline's DS as printed, Table III's boxes; two_masses_speed_paper.csv), "
      "beside hitflux's fastest baseline above:\n\n" +
      markdown(printed_speed_md) +
      "\n## Same flux with the flat striker\n\n"
      "The iiwa's 0.06 x 0.06 x 0.05 m hitting block, its +z face kept square to h by the "
      "controller's orientation task (face_axis), from the hit planner's ready configuration "
      "with the face square (plan_placement with the striker's face: 0.2 m behind the contact, "
      "0.05 m beside the line), at 0.3 and 0.5 m/s (0.4 m/s on iiwa14_pybullet, whose square "
      "face reaches at most 0.4526 m/s on the 2.0 kg box at 90 % of its velocity limits); "
      "'box / eq. 6' is the simulated over the predicted box speed, "
      "'offset' the contact's distance from the box's centre line.\n\n" +
      markdown(flat_md) +
      "\n## The paper as printed beside hitflux (Table IX)\n\n"
      "The same-flux hits run twice: 'as printed' with the paper's formulas (lambda_h in eqs. "
      "7, 18 and 22, eq. 8 as printed with sigma = 0.1; the tool starts on the hitting line, "
      "where eq. 8 gives v* exactly) and Table III's box sizes for these masses (0.26 x 0.25 x "
      "0.23 m and 0.26 x 0.26 x 0.27 m; Table III numbers them 3 and 4, the text 2 and 1), "
      "'hitflux' as above (m_h, 0.1 m cubes); phi is each variant's own eq. 7 (lambda_h or "
      "m_h). The paper's figures are the real iiwa 7's (its friction and restitution unknown); "
      "two_masses_paper.csv has every hit.\n\n" +
      markdown(compare_md) +
      "\n## Repetitions (Fig. 12; Table IX's RMSE)\n\n"
      "Each same-flux hit at 0.3 and 0.6 m/s (Fig. 12's fluxes) " +
      std::to_string(repetitions) + " times: " + repeated_hit_perturbations() +
      " (the controller assumes the nominal mass); "
      "two_masses_repetitions.csv lists every hit. 'reached': within 5 % of phi*. The paper's "
      "Fig. 12 shows the spread of the real boxes' final positions at 0.3 and 0.6 m/s without "
      "printing it; its Table IX gives an RMSE of the achieved flux of 0.008 m/s over 110 "
      "hits.\n\n" +
      markdown(repeat_md);
  finish_report(report);
  return report;
}

}  // namespace hitflux::sim

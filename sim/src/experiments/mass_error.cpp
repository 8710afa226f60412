// Experiment 6 (Section IX-A4, Tables VI and VII, eqs. 26 and 37-39): the
// controller is told a wrong object mass m_k = m_o + Delta m. It then hits at
// v_ee = phi (1 + m_k / lambda), and the box leaves at
// (1 + e) phi (lambda + m_k) / (lambda + m_o): a relative error of the
// post-impact speed of Delta m / (lambda + m_o) (eq. 39), lambda the impact
// inertia (m_h here).
#include <cmath>

#include "hitflux/sim/experiment.hpp"

namespace hitflux::sim {

namespace {

struct Case {
  double mass;                 // kg, true
  double paper_flux;           // m/s
  double paper_distance;       // m, with the right mass
  double paper_known[4];       // kg
  double paper_distance_k[4];  // m
  double paper_theory[4];      // relative error (signed)
  double paper_experiment[4];
};

// Tables VI and VII.
constexpr Case kCases[2] = {
    {0.4,
     0.85,
     0.59,
     {0.32, 0.36, 0.44, 0.48},
     {0.58, 0.586, 0.594, 0.598},
     {-0.016, -0.008, 0.008, 0.016},
     {-0.01, -0.006, 0.008, 0.015}},
    {2.0,
     0.48,
     0.26,
     {1.6, 1.8, 2.2, 2.4},
     {0.195, 0.202, 0.263, 0.283},
     {-0.06, -0.03, 0.03, 0.06},
     {-0.057, -0.023, 0.01, 0.08}},
};
constexpr double kFactors[5] = {0.8, 0.9, 1.0, 1.1, 1.2};  // m_k / m_o
// m: Table III's sizes of the two boxes, for the paper-as-printed variant.
const Eigen::Vector3d kPaperBoxSize[2] = {kPaperBoxSize04, kPaperBoxSize20};

}  // namespace

ExperimentReport run_mass_error(const ExperimentOptions& options) {
  ExperimentReport report = begin_report(options, "mass-error");

  // Flux candidates per case, the paper's first: the largest that the arm
  // reaches within 1 % with the largest assumed mass (the fastest hit) is used.
  std::vector<std::vector<double>> candidates;
  if (options.quick) {
    candidates = {{0.85, 0.5}, {0.48, 0.25}};
  } else {
    candidates = {{0.85, 0.8, 0.75, 0.7, 0.65, 0.6, 0.55, 0.5, 0.45, 0.4},
                  {0.48, 0.45, 0.4, 0.35, 0.3, 0.25, 0.2}};
  }
  // As in experiment 4: iiwa7 meets the box at x = 0.55 m with a large m_h.
  auto box_centre_of = [](const std::string& robot) {
    return robot == robots::iiwa7::Robot::kName ? Eigen::Vector3d(0.55, 0.3, 0.3)
                                                : Eigen::Vector3d(0.5, 0.3, 0.3);
  };
  const Eigen::Vector3d h = Eigen::Vector3d::UnitX();
  auto make = [&](const std::string& robot, const Case& c, double flux, double factor,
                  const Eigen::Vector3d& size = Eigen::Vector3d::Constant(0.1)) {
    Scenario s = scenario_with_box(robot, box_centre_of(robot), c.mass, size);
    s.controller.desired_flux = flux;
    s.controller.direction = h;
    s.controller.object_mass = factor * c.mass;
    s.source = robot + " " + cell(c.mass) + " kg told " + cell(factor * c.mass) + " kg, flux " +
               cell(flux);
    place_tool(s, box_centre_of(robot) - 0.7 * h);
    check_scenario(s);
    return s;
  };
  // The flux the controller aims at, eq. 7 with the mass it was told.
  auto controller_flux = [](const HitSummary& hs) {
    return hitting_flux(hs.normal_effective_mass, hs.assumed_mass, hs.tool_speed_along_h);
  };

  // Pass 1: feasibility with m_k = 1.2 m_o.
  std::vector<Scenario> search;
  std::vector<std::size_t> search_begin;
  for (const std::string& robot : options.robots) {
    for (std::size_t c = 0; c < 2; ++c) {
      search_begin.push_back(search.size());
      for (const double flux : candidates[c]) search.push_back(make(robot, kCases[c], flux, 1.2));
    }
  }
  if (options.progress) {
    std::fprintf(options.progress, "  %s: %zu hits (flux search)\n", report.name.c_str(),
                 search.size());
  }
  const std::vector<HitRun> search_runs = run_scenarios(search, options);
  tally_joint_motion(report, search, search_runs);
  std::vector<double> flux_used;  // per robot and case
  std::vector<bool> paper_flux;
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    for (std::size_t c = 0; c < 2; ++c) {
      const std::size_t b = search_begin[r * 2 + c];
      double pick = candidates[c].back();
      for (std::size_t k = 0; k < candidates[c].size(); ++k) {
        const HitSummary& hs = search_runs[b + k].summary;
        if (hs.contact && std::fabs(controller_flux(hs) / hs.desired_flux - 1.0) <= 0.01) {
          pick = candidates[c][k];
          break;
        }
      }
      flux_used.push_back(pick);
      paper_flux.push_back(pick == candidates[c].front());
    }
  }

  // Pass 2: every assumed mass at the chosen flux.
  std::vector<Scenario> scenarios;
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    for (std::size_t c = 0; c < 2; ++c) {
      for (const double f : kFactors) {
        scenarios.push_back(make(options.robots[r], kCases[c], flux_used[r * 2 + c], f));
      }
    }
  }
  const std::vector<HitRun> runs =
      run_scenarios(scenarios, options, false, report.directory / "replays");
  tally_joint_motion(report, scenarios, runs);

  Table csv{{"robot",
             "true_mass_kg",
             "assumed_mass_kg",
             "mass_error_pct",
             "desired_flux_mps",
             "controller_flux_mps",
             "true_flux_mps",
             "effective_mass_kg",
             "lambda_h_kg",
             "tool_speed_mps",
             "box_speed_mps",
             "relative_error",
             "theory_relative_error",
             "theory_lambda_h_relative_error",
             "error_vs_right_mass_run",
             "relative_error_at_achieved_flux",
             "distance_m",
             "paper_theory",
             "paper_experiment",
             "paper_distance_m"},
            {}};
  Table md{{"robot", "m_o (kg)", "phi* (m/s)", "m_k (kg)", "m_h (kg)", "v_box (m/s)", "measured",
            "theory dm/(m_h+m_o)", "difference", "with lambda_h", "distance (m)",
            "paper: theory / experiment", "paper distance (m)"},
           {}};
  const std::size_t nf = std::size(kFactors);
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    const std::string& robot = options.robots[r];
    for (std::size_t c = 0; c < 2; ++c) {
      const Case& cs = kCases[c];
      const std::size_t b = (r * 2 + c) * nf;
      const HitSummary& right = runs[b + 2].summary;  // factor 1.0
      double worst = 0.0, worst_achieved = 0.0;
      bool all_contact = true;
      for (std::size_t k = 0; k < nf; ++k) {
        const HitSummary& hs = runs[b + k].summary;
        all_contact = all_contact && hs.contact;
        const double phi = hs.desired_flux;
        const double dm = hs.assumed_mass - hs.object_mass;
        const double measured = hs.simulated_box_speed / ((1.0 + hs.restitution) * phi) - 1.0;
        const double theory = dm / (hs.normal_effective_mass + hs.object_mass);
        const double theory_lh = dm / (hs.directional_inertia + hs.object_mass);
        const double vs_right = hs.simulated_box_speed / right.simulated_box_speed - 1.0;
        // Against the flux the controller reached (with m_k) instead of phi*.
        const double at_achieved =
            hs.simulated_box_speed / ((1.0 + hs.restitution) * controller_flux(hs)) - 1.0;
        if (k != 2) {
          worst = std::fmax(worst, std::fabs(measured - theory));
          worst_achieved = std::fmax(worst_achieved, std::fabs(at_achieved - theory));
        }
        const int p = k < 2 ? static_cast<int>(k) : static_cast<int>(k) - 1;
        const bool has_paper = k != 2;
        csv.rows.push_back({robot,
                            cell(hs.object_mass),
                            cell(hs.assumed_mass),
                            cell(100.0 * dm / hs.object_mass),
                            cell(phi),
                            cell(controller_flux(hs)),
                            cell(hs.achieved_flux),
                            cell(hs.normal_effective_mass),
                            cell(hs.directional_inertia),
                            cell(hs.tool_speed_along_h),
                            cell(hs.simulated_box_speed),
                            cell(measured),
                            cell(theory),
                            cell(theory_lh),
                            cell(vs_right),
                            cell(at_achieved),
                            cell(hs.box_travel),
                            cell(has_paper ? cs.paper_theory[p] : 0.0),
                            cell(has_paper ? cs.paper_experiment[p] : std::nan("")),
                            cell(has_paper ? cs.paper_distance_k[p] : cs.paper_distance)});
        md.rows.push_back(
            {robot, fixed(hs.object_mass, 1), fixed(phi, 2), fixed(hs.assumed_mass, 2),
             fixed(hs.normal_effective_mass, 2), fixed(hs.simulated_box_speed, 4),
             fixed(measured, 4), fixed(theory, 4), fixed(measured - theory, 4), fixed(theory_lh, 4),
             fixed(hs.box_travel, 3),
             has_paper ? fixed(cs.paper_theory[p], 3) + " / " + fixed(cs.paper_experiment[p], 3)
                       : "(right mass)",
             fixed(has_paper ? cs.paper_distance_k[p] : cs.paper_distance, 3)});
      }
      const std::string label = fixed(cs.mass, 1) + " kg";
      report.targets.push_back(
          {robot,
           label + ": paper's flux " + fixed(cs.paper_flux, 2) + " m/s feasible with m_k = 1.2 m_o",
           paper_flux[r * 2 + c]
               ? "yes"
               : "no: largest feasible " + fixed(flux_used[r * 2 + c], 2) + " m/s used",
           paper_flux[r * 2 + c]});
      report.targets.push_back(
          {robot, label + ": measured relative speed error within 0.01 of dm / (m_h + m_o)",
           "worst |difference| " + fixed(worst, 4), all_contact && worst <= 0.01});
      report.targets.push_back(
          {robot, label + ": the same with the flux the controller reached in place of phi*",
           "worst |difference| " + fixed(worst_achieved, 4),
           all_contact && worst_achieved <= 0.01});
    }
  }
  // Repetitions: every hit above repeated with measurement noise, a cycle of actuation delay and
  // the box's mass and friction spread (repeated_hit); the true mass moves dm with it, and each
  // hit is held against eq. 39 with its own dm and m_h.
  const int repetitions = options.quick ? 2 : 10;
  const std::vector<Scenario> repeated = repeated_hits(scenarios, repetitions);
  const std::vector<HitRun> repeated_runs = run_scenarios(repeated, options);
  tally_joint_motion(report, repeated, repeated_runs);
  Table repeat_csv{{"robot", "nominal_mass_kg", "true_mass_kg", "assumed_mass_kg", "repetition",
                    "desired_flux_mps", "box_speed_mps", "relative_error", "theory_relative_error",
                    "difference", "distance_m"},
                   {}};
  Table repeat_md{
      {"robot", "m_o (kg)", "m_k / m_o", "measured mean +- sd", "difference from eq. 39 mean +- sd",
       "worst |difference|", "distance mean +- sd (m)"},
      {}};
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    std::vector<double> measured, difference, distance;
    const Scenario& nominal = scenarios[i];
    for (int k = 0; k < repetitions; ++k) {
      const std::size_t j = i * static_cast<std::size_t>(repetitions) + static_cast<std::size_t>(k);
      const HitSummary& hs = repeated_runs[j].summary;
      const double m = hs.simulated_box_speed / ((1.0 + hs.restitution) * hs.desired_flux) - 1.0;
      const double theory =
          (hs.assumed_mass - hs.object_mass) / (hs.normal_effective_mass + hs.object_mass);
      repeat_csv.rows.push_back({nominal.robot, cell(nominal.target_box().mass),
                                 cell(hs.object_mass), cell(hs.assumed_mass), std::to_string(k),
                                 cell(hs.desired_flux), cell(hs.simulated_box_speed), cell(m),
                                 cell(theory), cell(m - theory), cell(hs.box_travel)});
      if (!hs.contact) continue;
      measured.push_back(m);
      difference.push_back(m - theory);
      distance.push_back(hs.box_travel);
    }
    const auto mean_pm_sd = [](const std::vector<double>& v) {
      if (v.empty()) return std::string("no contact");
      const MeanSd m = mean_sd(v);
      return fixed(m.mean, 4) + " +- " + fixed(m.sd, 4);
    };
    double worst = 0.0;
    for (const double d : difference) worst = std::fmax(worst, std::fabs(d));
    repeat_md.rows.push_back({nominal.robot, fixed(nominal.target_box().mass, 1),
                              fixed(nominal.controller.object_mass / nominal.target_box().mass, 1),
                              mean_pm_sd(measured), mean_pm_sd(difference), fixed(worst, 4),
                              mean_pm_sd(distance)});
  }
  const std::filesystem::path repeat_path = report.directory / "mass_error_repetitions.csv";
  write_csv(repeat_csv, repeat_path);
  report.files.push_back(repeat_path);

  // The paper as printed: every hit above with lambda_h, eq. 8 as printed (sigma = 0.1) and
  // Table III's box sizes, at the same fluxes, so that the two variants meet the same boxes.
  std::vector<Scenario> printed;
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    for (std::size_t c = 0; c < 2; ++c) {
      for (const double f : kFactors) {
        Scenario s = make(options.robots[r], kCases[c], flux_used[r * 2 + c], f, kPaperBoxSize[c]);
        use_paper_as_printed(s);
        check_scenario(s);
        printed.push_back(s);
      }
    }
  }
  const std::vector<HitRun> printed_runs = run_scenarios(printed, options);
  tally_joint_motion(report, printed, printed_runs);
  Table printed_csv{
      {"robot", "true_mass_kg", "assumed_mass_kg", "desired_flux_mps", "lambda_h_kg",
       "effective_mass_kg", "box_speed_mps", "relative_error", "error_vs_right_mass_run",
       "theory_lambda_h_relative_error", "theory_effective_mass_relative_error",
       "hitflux_error_vs_right_mass_run", "paper_theory", "paper_experiment"},
      {}};
  Table compare_md{
      {"robot", "m_o (kg)", "m_k / m_o", "as printed: vs m_k = m_o run; eq. 39 (lambda_h)",
       "hitflux: vs m_k = m_o run; eq. 39 (m_h)", "paper: theory / experiment",
       "what differs and why"},
      {}};
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    for (std::size_t c = 0; c < 2; ++c) {
      const Case& cs = kCases[c];
      const std::size_t b = (r * 2 + c) * nf;
      const HitSummary& printed_right = printed_runs[b + 2].summary;
      const HitSummary& ours_right = runs[b + 2].summary;
      for (std::size_t k = 0; k < nf; ++k) {
        if (k == 2) continue;  // the right mass: the reference of both
        const HitSummary& a = printed_runs[b + k].summary;
        const HitSummary& o = runs[b + k].summary;
        const double dm = a.assumed_mass - a.object_mass;
        const double a_vs_right = a.simulated_box_speed / printed_right.simulated_box_speed - 1.0;
        const double o_vs_right = o.simulated_box_speed / ours_right.simulated_box_speed - 1.0;
        const double theory_lh = dm / (a.directional_inertia + a.object_mass);
        const double theory_mh = dm / (a.normal_effective_mass + a.object_mass);  // for the CSV
        const double o_theory =
            (o.assumed_mass - o.object_mass) / (o.normal_effective_mass + o.object_mass);
        const int p = k < 2 ? static_cast<int>(k) : static_cast<int>(k) - 1;
        printed_csv.rows.push_back(
            {options.robots[r], cell(a.object_mass), cell(a.assumed_mass), cell(a.desired_flux),
             cell(a.directional_inertia), cell(a.normal_effective_mass),
             cell(a.simulated_box_speed),
             cell(a.simulated_box_speed / ((1.0 + a.restitution) * a.desired_flux) - 1.0),
             cell(a_vs_right), cell(theory_lh), cell(theory_mh), cell(o_vs_right),
             cell(cs.paper_theory[p]), cell(cs.paper_experiment[p])});
        // Against the right-mass run the arm's own m_h cancels: eq. 39 holds with the inertia
        // the controller commands with (lambda_h as printed), as long as the tool reaches the
        // speed it commands in both runs.
        const double miss = a_vs_right - theory_lh;
        const std::string why =
            std::fabs(miss) <= 0.01
                ? "the arm's mass cancels against the right-mass run, so eq. 39 holds with the "
                  "controller's lambda_h (" +
                      fixed(a.directional_inertia, 2) + " kg; m_h " +
                      fixed(a.normal_effective_mass, 2) + " kg) within " + fixed(std::fabs(miss), 4)
                : "eq. 39 with lambda_h misses by " + fixed(miss, 4) +
                      ": this run and the right-mass one meet the box differently (m_h " +
                      fixed(a.normal_effective_mass, 2) + " against " +
                      fixed(printed_right.normal_effective_mass, 2) + " kg, the tool at " +
                      fixed(a.tool_speed_along_h / a.required_speed, 3) + " against " +
                      fixed(printed_right.tool_speed_along_h / printed_right.required_speed, 3) +
                      " of its commanded speed)";
        compare_md.rows.push_back(
            {options.robots[r], fixed(cs.mass, 1), fixed(kFactors[k], 1),
             fixed(a_vs_right, 4) + "; " + fixed(theory_lh, 4),
             fixed(o_vs_right, 4) + "; " + fixed(o_theory, 4),
             fixed(cs.paper_theory[p], 3) + " / " + fixed(cs.paper_experiment[p], 3), why});
      }
    }
  }
  const std::filesystem::path printed_path = report.directory / "mass_error_paper.csv";
  write_csv(printed_csv, printed_path);
  report.files.push_back(printed_path);

  const std::filesystem::path csv_path = report.directory / "mass_error.csv";
  write_csv(csv, csv_path);
  report.files.push_back(csv_path);

  {
    std::string script =
        "set title 'Relative error of the post-impact box speed against the mass error'\n"
        "set xlabel 'error in the assumed mass (%)'\nset ylabel 'relative speed error'\n"
        "set key top left\nplot ";
    const std::string data = "'" + csv_path.string() + "' skip 1";
    for (const std::string& robot : options.robots) {
      for (const double m : {0.4, 2.0}) {
        const std::string sel =
            "(strcol(1) eq '" + robot + "' && abs($2 - " + cell(m) + ") < 1e-6)";
        const std::string name = robot + " " + fixed(m, 1) + " kg";
        script += data + " using (" + sel +
                  " ? $4 : 1/0):12 with points pointtype 7 pointsize 1.3 "
                  "title '" +
                  name + " ODE', ";
        script += data + " using (" + sel +
                  " ? $4 : 1/0):13 with points pointtype 2 pointsize 2 "
                  "title '" +
                  name + " dm/(m_h+m_o)', ";
      }
    }
    script += data +
              " using (abs($2 - 0.4) < 1e-6 ? $4 : 1/0):19 with points pointtype 6 "
              "pointsize 1.5 lc rgb 'black' title 'paper 0.4 kg (Table VI)', " +
              data +
              " using (abs($2 - 2.0) < 1e-6 ? $4 : 1/0):19 with points pointtype 4 "
              "pointsize 1.5 lc rgb 'black' title 'paper 2.0 kg (Table VII)'\n";
    add_plot(report, report.directory / "mass_error.png", script);
  }

  std::string used;
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    for (std::size_t c = 0; c < 2; ++c) {
      used += "- " + options.robots[r] + ", " + fixed(kCases[c].mass, 1) +
              " kg: phi* = " + fixed(flux_used[r * 2 + c], 2) + " m/s" +
              (paper_flux[r * 2 + c]
                   ? " (the paper's)\n"
                   : " (the paper's " + fixed(kCases[c].paper_flux, 2) +
                         " m/s needs a tool speed phi (1 + 1.2 m_o / m_h) beyond the joint "
                         "velocity limits; the largest candidate within 1 % is used)\n");
    }
  }
  report.markdown =
      "Boxes 0.1 m cubes, e = 0.5, mu = 0.3, hit along +x from 0.7 m behind (box at (0.55, "
      "0.3, 0.3) m for iiwa7, (0.5, 0.3, 0.3) m for iiwa14_pybullet, as in experiment 4); "
      "increasing-inertia controller told m_k = m_o (1 + {-20, -10, 0, +10, +20} %). "
      "'measured' is v_box / ((1 + e) phi*) - 1, 'theory' eq. 39 with lambda = m_h at impact "
      "(each run's own), 'with lambda_h' the same with the paper's lambda_h. The paper's "
      "relative errors imply lambda ~ 4.6 kg (Table VI) and ~ 4.7 kg (Table VII); its "
      "distances are from the real robot.\n\nFluxes used:\n\n" +
      used + "\n" + markdown(md) +
      "\nThe residual difference is the controller's own flux regulation error (up to ~1 % "
      "where iiwa7 meets the box with m_h of 6-9 kg): the CSV's relative_error_at_achieved_flux "
      "(v_box against (1 + e) times the flux the controller reached with m_k) and "
      "error_vs_right_mass_run remove it.\n\n## The paper as printed beside hitflux (Tables VI "
      "and VII)\n\nEvery hit above again with the paper's formulas (lambda_h in eqs. 7, 18 and "
      "22, eq. 8 as printed with sigma = 0.1) and Table III's box sizes for these masses, at the "
      "same fluxes. The relative errors are against the run told the right mass (the paper's "
      "tables compare the same way), so that eq. 8's own shortfall of the flux (experiment 4) "
      "cancels; eq. 39 with each variant's impact inertia beside them (mass_error_paper.csv).\n\n" +
      markdown(compare_md) + "\n## Repetitions\n\nEach hit above " + std::to_string(repetitions) +
      " times: " + repeated_hit_perturbations() +
      ", while the controller is told m_k as above, so dm moves with the "
      "drawn mass; 'difference' is each hit's measured relative speed error minus eq. 39 with "
      "its own dm and m_h (mass_error_repetitions.csv lists every hit). The paper reports one "
      "run per mass error (Tables VI and VII).\n\n" +
      markdown(repeat_md);
  finish_report(report);
  return report;
}

}  // namespace hitflux::sim

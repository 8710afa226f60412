// Experiment 2 (Section VIII-B1, Table VIII, Fig. 8b): the box at
// (0.5, 0.3, 0.3) m hit along +x with desired fluxes 0.1 to 1.0 m/s; box
// displacement against the flux. Closed form: the box leaves at (1 + e) phi
// (eq. 6) and slides v^2 / (2 mu g).
#include <cmath>

#include "hitflux/sim/experiment.hpp"

namespace hitflux::sim {

namespace {

// Table VIII: desired flux (m/s) and the box's displacement (m) in PyBullet.
constexpr double kPaperFlux[] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
constexpr double kPaperDisplacement[] = {0.140, 0.195, 0.275, 0.377, 0.465,
                                         0.657, 0.727, 0.782, 0.852, 0.971};

}  // namespace

ExperimentReport run_flux_sweep(const ExperimentOptions& options) {
  ExperimentReport report = begin_report(options, "flux-sweep");

  std::vector<double> fluxes;
  if (options.quick) {
    fluxes = {0.3, 0.6};
  } else {
    fluxes.assign(std::begin(kPaperFlux), std::end(kPaperFlux));
  }
  const Eigen::Vector3d box_centre(0.5, 0.3, 0.3);
  // The tool starts 0.7 m behind the box on its line (x = -0.2 as in
  // experiment 3; the paper does not give this start): room to reach speed.
  const Eigen::Vector3d kStart(-0.2, 0.3, 0.3);
  std::vector<Scenario> scenarios;
  for (const std::string& robot : options.robots) {
    for (const double flux : fluxes) {
      Scenario s = scenario_with_box(robot, box_centre, 0.4);
      s.controller.desired_flux = flux;
      s.controller.direction = Eigen::Vector3d::UnitX();
      s.source = robot + " flux " + cell(flux);
      place_tool(s, kStart);
      check_scenario(s);
      scenarios.push_back(s);
    }
  }
  if (options.progress) {
    std::fprintf(options.progress, "  %s: %zu hits\n", report.name.c_str(), scenarios.size());
  }
  const std::vector<HitRun> runs =
      run_scenarios(scenarios, options, false, report.directory / "replays");

  Table csv{{"robot", "desired_flux_mps", "achieved_flux_mps", "flux_error_pct",
             "effective_mass_kg", "lambda_h_kg", "tool_speed_mps", "predicted_box_speed_mps",
             "simulated_box_speed_mps", "displacement_m", "closed_form_displacement_m",
             "paper_displacement_m", "contact_events", "command_limited_steps"},
            {}};
  Table md{{"robot", "phi* (m/s)", "phi (m/s)", "error", "box speed sim / (1+e) phi",
            "displacement (m)", "v^2/(2 mu g) (m)", "paper (m)"},
           {}};
  const double g = 9.81;
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    double worst_flux_error = 0.0, worst_speed_error = 0.0, worst_travel_error = 0.0;
    int feasible = 0, single_contact = 0;
    for (std::size_t k = 0; k < fluxes.size(); ++k) {
      const Scenario& s = scenarios[r * fluxes.size() + k];
      const HitSummary& h = runs[r * fluxes.size() + k].summary;
      const double flux_error = (h.achieved_flux - h.desired_flux) / h.desired_flux;
      const double closed_form_travel =
          std::pow(h.predicted_box_speed, 2) / (2.0 * s.target_box().friction * g);
      double paper = std::nan("");
      for (std::size_t p = 0; p < std::size(kPaperFlux); ++p) {
        if (std::fabs(kPaperFlux[p] - fluxes[k]) < 1e-9) paper = kPaperDisplacement[p];
      }
      csv.rows.push_back({options.robots[r], cell(h.desired_flux), cell(h.achieved_flux),
                          cell(100.0 * flux_error), cell(h.normal_effective_mass),
                          cell(h.directional_inertia), cell(h.tool_speed_along_h),
                          cell(h.predicted_box_speed), cell(h.simulated_box_speed),
                          cell(h.box_travel), cell(closed_form_travel), cell(paper),
                          cell(h.contact_events), cell(h.command_limited_steps)});
      md.rows.push_back({options.robots[r], fixed(h.desired_flux, 2), fixed(h.achieved_flux, 4),
                         fixed(100.0 * flux_error, 2) + " %",
                         fixed(h.simulated_box_speed / h.predicted_box_speed, 4),
                         fixed(h.box_travel, 3), fixed(closed_form_travel, 3),
                         std::isnan(paper) ? "-" : fixed(paper, 3)});
      if (!h.contact) continue;
      // A flux the arm cannot reach (speed or torque limits) is reported, not
      // counted: feasibility is the planner's question (footnote 5).
      if (std::fabs(flux_error) > 0.05) continue;
      ++feasible;
      worst_flux_error = std::fmax(worst_flux_error, std::fabs(flux_error));
      worst_speed_error = std::fmax(worst_speed_error,
                                    std::fabs(h.simulated_box_speed / h.predicted_box_speed - 1));
      // The closed form holds for a box left alone after the hit; a slow box
      // can be caught up by the stopping arm (reported as a second contact).
      if (h.contact_events == 1) {
        ++single_contact;
        worst_travel_error =
            std::fmax(worst_travel_error, std::fabs(h.box_travel / closed_form_travel - 1));
      }
    }
    const std::string& robot = options.robots[r];
    report.targets.push_back(
        {robot, "fluxes reached within 5 % (of " + std::to_string(fluxes.size()) + ")",
         std::to_string(feasible), feasible > 0});
    report.targets.push_back({robot, "achieved flux within 2 % of the desired one (reached ones)",
                              "worst " + fixed(100 * worst_flux_error, 2) + " %",
                              feasible > 0 && worst_flux_error <= 0.02});
    report.targets.push_back({robot, "box speed within 2 % of (1 + e) phi (eq. 6)",
                              "worst " + fixed(100 * worst_speed_error, 2) + " %",
                              feasible > 0 && worst_speed_error <= 0.02});
    report.targets.push_back({robot, "reached hits the stopping arm did not touch again",
                              std::to_string(single_contact) + " of " + std::to_string(feasible),
                              single_contact == feasible});
    report.targets.push_back(
        {robot, "displacement within 5 % of ((1 + e) phi)^2 / (2 mu g) (single-contact hits)",
         "worst " + fixed(100 * worst_travel_error, 2) + " %",
         single_contact > 0 && worst_travel_error <= 0.05});
  }
  const std::filesystem::path csv_path = report.directory / "flux_sweep.csv";
  write_csv(csv, csv_path);
  report.files.push_back(csv_path);

  // Fig. 8b: displacement against flux, ours per robot, the closed form and the paper's.
  std::string script =
      "set title 'Box displacement against hitting flux (box 0.4 kg at (0.5, 0.3, 0.3) m, e = 0.5, "
      "mu = 0.3)'\nset xlabel 'desired hitting flux (m/s)'\nset ylabel 'displacement (m)'\n"
      "set key top left\nplot ";
  const std::string data = "'" + csv_path.string() + "' skip 1";
  for (const std::string& robot : options.robots) {
    script += data + " using (strcol(1) eq '" + robot +
              "' ? $2 : 1/0):10 with linespoints pointtype 7 title '" + robot + " (ODE)', ";
  }
  script += data + " using 2:11 with lines dashtype 2 title '((1+e) phi)^2 / (2 mu g)', " + data +
            " using 2:12 with points pointtype 6 pointsize 1.5 title 'paper, Table VIII "
            "(PyBullet)'\n";
  add_plot(report, report.directory / "flux_sweep.png", script);

  report.markdown =
      "Box 0.1 m cube, 0.4 kg, e = 0.5, mu = 0.3, centred at (0.5, 0.3, 0.3) m; h = +x; "
      "increasing-inertia controller, torque mode, flux regulated with the effective mass. "
      "The closed form is the box's sliding distance from the eq. 6 speed of the achieved "
      "flux. The paper's PyBullet displacements (Table VIII) come from a different world "
      "(friction and restitution not stated), so they are shown for shape, not compared.\n\n" +
      markdown(md);
  finish_report(report);
  return report;
}

}  // namespace hitflux::sim

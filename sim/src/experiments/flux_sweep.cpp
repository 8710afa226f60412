// Experiment 2 (Section VIII-B1, Table VIII, Fig. 8b): the box at
// (0.5, 0.3, 0.3) m hit along +x with desired fluxes 0.1 to 1.0 m/s; box
// displacement against the flux. Closed form: the box leaves at (1 + e) phi
// (eq. 6) and slides v^2 / (2 mu g).
//
// Friction laws fitted to displacement d against flux phi (ours and Table
// VIII's), for a box leaving at v = (1 + e) phi and slowed by
// - Coulomb friction, v' = -mu g: d = v^2 / (2 mu g) = phi^2 / (2 mu' g);
// - rolling resistance of a viscoelastic contact, force proportional to speed,
//   v' = -b v: d = v / b = phi / b' (a constant rolling resistance is the
//   Coulomb law's shape);
// - Coulomb plus viscous friction, v' = -mu g - b v:
//   d = v / b - (mu g / b^2) ln(1 + b v / (mu g)), the same in phi with mu', b';
// with mu' = mu / (1 + e)^2 and b' = b / (1 + e), since the paper does not give
// its restitution. The first two are linear least squares in 1 / mu' and
// 1 / b'; the third, with s = mu' g / b' (m/s) and tau = 1 / b' (s),
// d = tau (phi - s ln(1 + phi / s)), is linear in tau for fixed s: least
// squares in tau, minimised over log s (a grid, then golden section).
#include <algorithm>
#include <cmath>

#include "hitflux/sim/experiment.hpp"

namespace hitflux::sim {

namespace {

// Table VIII: desired flux (m/s) and the box's displacement (m) in PyBullet.
constexpr double kPaperFlux[] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
constexpr double kPaperDisplacement[] = {0.140, 0.195, 0.275, 0.377, 0.465,
                                         0.657, 0.727, 0.782, 0.852, 0.971};

constexpr double kGravity = 9.81;

/// One law fitted to points (phi_i, d_i): its coefficients in the flux (mu', b'; 0 where the law
/// has none) and its residuals.
struct FrictionFit {
  double mu = 0.0;     // mu' = mu / (1 + e)^2
  double rate = 0.0;   // b' = b / (1 + e), 1/s
  double rms = 0.0;    // m
  double worst = 0.0;  // m, largest |residual|
};

template <class Law>
FrictionFit with_residuals(FrictionFit fit, const std::vector<double>& phi,
                           const std::vector<double>& d, Law law) {
  double sum = 0.0;
  for (std::size_t i = 0; i < phi.size(); ++i) {
    const double r = law(phi[i]) - d[i];
    sum += r * r;
    fit.worst = std::fmax(fit.worst, std::fabs(r));
  }
  fit.rms = std::sqrt(sum / static_cast<double>(phi.size()));
  return fit;
}

/// d = c u(phi) through the origin: c = sum d u / sum u^2.
template <class Shape>
double least_squares_scale(const std::vector<double>& phi, const std::vector<double>& d, Shape u) {
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < phi.size(); ++i) {
    num += d[i] * u(phi[i]);
    den += u(phi[i]) * u(phi[i]);
  }
  return den > 0.0 ? num / den : 0.0;
}

FrictionFit fit_coulomb(const std::vector<double>& phi, const std::vector<double>& d) {
  const double a = least_squares_scale(phi, d, [](double p) { return p * p; });
  FrictionFit fit;
  fit.mu = 1.0 / (2.0 * kGravity * a);
  return with_residuals(fit, phi, d, [a](double p) { return a * p * p; });
}

FrictionFit fit_viscous(const std::vector<double>& phi, const std::vector<double>& d) {
  const double k = least_squares_scale(phi, d, [](double p) { return p; });
  FrictionFit fit;
  fit.rate = 1.0 / k;
  return with_residuals(fit, phi, d, [k](double p) { return k * p; });
}

/// phi - s ln(1 + phi / s) (m/s), accurate for large s too.
double coulomb_viscous_shape(double phi, double s) { return phi - s * std::log1p(phi / s); }

FrictionFit fit_coulomb_viscous(const std::vector<double>& phi, const std::vector<double>& d) {
  // Squared residual of the best tau >= 0 at log10(s).
  const auto cost = [&](double log_s) {
    const double s = std::pow(10.0, log_s);
    const auto u = [s](double p) { return coulomb_viscous_shape(p, s); };
    const double tau = std::fmax(least_squares_scale(phi, d, u), 0.0);
    double sum = 0.0;
    for (std::size_t i = 0; i < phi.size(); ++i) sum += std::pow(tau * u(phi[i]) - d[i], 2);
    return sum;
  };
  constexpr double kLow = -8.0, kHigh = 4.0;  // s from 1e-8 to 1e4 m/s
  constexpr int kGrid = 241;
  int best = 0;
  for (int i = 1; i < kGrid; ++i) {
    if (cost(kLow + (kHigh - kLow) * i / (kGrid - 1)) <
        cost(kLow + (kHigh - kLow) * best / (kGrid - 1))) {
      best = i;
    }
  }
  const double spacing = (kHigh - kLow) / (kGrid - 1);
  double lo = std::fmax(kLow, kLow + spacing * (best - 1));
  double hi = std::fmin(kHigh, kLow + spacing * (best + 1));
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int k = 0; k < 80; ++k) {
    const double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo);
    if (cost(a) < cost(b)) {
      hi = b;
    } else {
      lo = a;
    }
  }
  const double s = std::pow(10.0, 0.5 * (lo + hi));
  const auto u = [s](double p) { return coulomb_viscous_shape(p, s); };
  const double tau = std::fmax(least_squares_scale(phi, d, u), 0.0);
  FrictionFit fit;
  fit.rate = 1.0 / tau;
  fit.mu = s * fit.rate / kGravity;
  return with_residuals(fit, phi, d, [&](double p) { return tau * u(p); });
}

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
  tally_joint_motion(report, scenarios, runs);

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

  // The paper as printed: lambda_h in eqs. 7, 18 and 22, eq. 8 as printed (the tool starts on the
  // hitting line, where it gives v* exactly) and Table III's 0.4 kg box, beside hitflux and
  // Table VIII.
  std::vector<Scenario> printed;
  for (const std::string& robot : options.robots) {
    for (const double flux : fluxes) {
      Scenario s = scenario_with_box(robot, box_centre, 0.4, kPaperBoxSize04);
      s.controller.desired_flux = flux;
      s.controller.direction = Eigen::Vector3d::UnitX();
      s.source = robot + " flux " + cell(flux);
      printed.push_back(as_printed_from(s, kStart));
    }
  }
  const std::vector<HitRun> printed_runs = run_scenarios(printed, options);
  tally_joint_motion(report, printed, printed_runs);
  Table printed_csv{{"robot", "desired_flux_mps", "achieved_flux_lambda_h_mps", "lambda_h_kg",
                     "effective_mass_kg", "tool_speed_mps", "required_speed_mps",
                     "simulated_box_speed_mps", "displacement_m", "hitflux_achieved_flux_mps",
                     "hitflux_displacement_m", "paper_displacement_m", "contact_events"},
                    {}};
  Table compare_md{
      {"robot", "phi* (m/s)", "as printed: phi (m/s); d (m)", "hitflux: phi (m/s); d (m)",
       "paper (Table VIII): d (m)", "what differs and why"},
      {}};
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    for (std::size_t k = 0; k < fluxes.size(); ++k) {
      const HitSummary& p = printed_runs[r * fluxes.size() + k].summary;
      const HitSummary& ours = runs[r * fluxes.size() + k].summary;
      double paper = std::nan("");
      for (std::size_t i = 0; i < std::size(kPaperFlux); ++i) {
        if (std::fabs(kPaperFlux[i] - fluxes[k]) < 1e-9) paper = kPaperDisplacement[i];
      }
      printed_csv.rows.push_back(
          {options.robots[r], cell(fluxes[k]), cell(p.achieved_flux), cell(p.directional_inertia),
           cell(p.normal_effective_mass), cell(p.tool_speed_along_h), cell(p.required_speed),
           cell(p.simulated_box_speed), cell(p.box_travel), cell(ours.achieved_flux),
           cell(ours.box_travel), cell(paper), cell(p.contact_events)});
      std::string why;
      if (!p.contact) {
        why = "no contact";
      } else if (p.tool_speed_along_h < 0.95 * p.required_speed) {
        why = eq8_shortfall(p.tool_speed_along_h, p.required_speed, "");
      } else {
        why = "lambda_h (" + fixed(p.directional_inertia, 1) + " kg) above m_h (" +
              fixed(p.normal_effective_mass, 1) + " kg): the box leaves at " +
              fixed(p.simulated_box_speed, 3) +
              " m/s, not (1 + e) phi = " + fixed(1.5 * p.achieved_flux, 3);
      }
      compare_md.rows.push_back({options.robots[r], fixed(fluxes[k], 1),
                                 fixed(p.achieved_flux, 3) + "; " + fixed(p.box_travel, 3),
                                 fixed(ours.achieved_flux, 3) + "; " + fixed(ours.box_travel, 3),
                                 std::isnan(paper) ? std::string("-") : fixed(paper, 3), why});
    }
  }
  const std::filesystem::path printed_path = report.directory / "flux_sweep_paper.csv";
  write_csv(printed_csv, printed_path);
  report.files.push_back(printed_path);

  // The friction laws fitted to the paper's Table VIII and to each robot's hits that moved the
  // box (against the flux the arm achieved).
  std::vector<std::pair<std::string, std::pair<std::vector<double>, std::vector<double>>>> sets;
  sets.push_back(
      {"paper (Table VIII)",
       {std::vector<double>(std::begin(kPaperFlux), std::end(kPaperFlux)),
        std::vector<double>(std::begin(kPaperDisplacement), std::end(kPaperDisplacement))}});
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    std::vector<double> phi, d;
    for (std::size_t k = 0; k < fluxes.size(); ++k) {
      const HitSummary& h = runs[r * fluxes.size() + k].summary;
      if (!h.contact || !(h.box_travel > 0.0)) continue;
      phi.push_back(h.achieved_flux);
      d.push_back(h.box_travel);
    }
    sets.push_back({options.robots[r], {phi, d}});
  }
  Table fits_csv{{"data", "law", "points", "mu_over_1_plus_e_squared", "rate_over_1_plus_e_per_s",
                  "rms_residual_m", "max_residual_m"},
                 {}};
  Table fits_md{{"data", "law", "points", "mu / (1 + e)^2", "b / (1 + e) (1/s)",
                 "mu, b with e = 0.5", "rms residual (m)", "max residual (m)"},
                {}};
  for (const auto& [name, points] : sets) {
    const auto& [phi, d] = points;
    if (phi.size() < 2) continue;
    const std::pair<const char*, FrictionFit> laws[] = {
        {"coulomb", fit_coulomb(phi, d)},
        {"rolling_viscous", fit_viscous(phi, d)},
        {"coulomb_viscous", fit_coulomb_viscous(phi, d)}};
    const bool ours = name.rfind("paper", 0) != 0;
    for (const auto& [law, fit] : laws) {
      fits_csv.rows.push_back({name, law, std::to_string(phi.size()), cell(fit.mu, 9),
                               cell(fit.rate, 9), cell(fit.rms, 9), cell(fit.worst, 9)});
      // With e = 0.5: mu = mu' (1 + e)^2, b = b' (1 + e).
      std::string mu_b;
      if (fit.mu > 0.0) mu_b = "mu " + fixed(fit.mu * 2.25, 3);
      if (fit.rate > 0.0)
        mu_b += (mu_b.empty() ? "b " : ", b ") + fixed(fit.rate * 1.5, 3) + " 1/s";
      fits_md.rows.push_back({name, law, std::to_string(phi.size()),
                              fit.mu > 0.0 ? fixed(fit.mu, 4) : "-",
                              fit.rate > 0.0 ? fixed(fit.rate, 4) : "-", ours ? mu_b : "-",
                              fixed(fit.rms, 4), fixed(fit.worst, 4)});
    }
  }
  const std::filesystem::path fits_path = report.directory / "flux_sweep_fits.csv";
  write_csv(fits_csv, fits_path);
  report.files.push_back(fits_path);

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
      markdown(md) +
      "\nOur Coulomb table gives d proportional to phi^2; Table VIII is close to linear (0.14 m "
      "at 0.1 m/s to 0.971 m at 1.0 m/s, and 0.14 m at 0.1 m/s is far more than Coulomb "
      "sliding gives at that speed). Friction laws fitted to each (displacement against the "
      "flux; the box leaves at (1 + e) phi, so each coefficient is given over the powers of "
      "(1 + e) it carries, and for our boxes also with e = 0.5): Coulomb, d = phi^2 / (2 mu' "
      "g); rolling resistance growing with speed (viscoelastic), d = phi / b'; Coulomb plus "
      "viscous, d = phi / b' - (mu' g / b'^2) ln(1 + b' phi / (mu' g)), which holds the other "
      "two as limits (b' -> 0, mu' -> 0). A constant rolling resistance has the Coulomb "
      "shape.\n\n" +
      markdown(fits_md) +
      "\n## The paper as printed beside hitflux (Table VIII)\n\n"
      "The sweep runs again as printed: lambda_h in eqs. 7, 18 and 22, eq. 8 as printed (sigma "
      "= 0.1; the tool starts on the hitting line), Table III's 0.4 kg box (0.26 x 0.25 x 0.23 "
      "m) at the same centre (flux_sweep_paper.csv); phi is each variant's own eq. 7. Table "
      "VIII's displacements are PyBullet's (its friction and restitution not stated), so no "
      "row matches them; the fits above compare their shape.\n\n" +
      markdown(compare_md);
  finish_report(report);
  return report;
}

}  // namespace hitflux::sim

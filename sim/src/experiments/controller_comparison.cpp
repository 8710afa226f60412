// Experiment 1 (Section VIII-A, Table I, Fig. 8a): the tool driven to
// x* = (0.5, 0.5, 0.5) m by the linear DS f = A (x - x*), with h = +x, under
// IK (eq. 13), increasing directional inertia (eq. 18) and specific
// directional inertia (eq. 21, 6 kg); the directional inertia over the path.
// The paper's figures are lambda_h = h^T Lambda h, so these runs regulate
// lambda_h; the same two inertia controllers on the effective mass
// m_h = (h^T Lambda^-1 h)^-1 (hitflux's default) are run beside them.
#include <cmath>

#include "hitflux/sim/experiment.hpp"

namespace hitflux::sim {

namespace {

struct Variant {
  const char* name;
  ControlMode mode;
  ImpactInertia inertia;
  double paper;  ///< Table I final lambda_h, kg (NaN: not in the paper)
};

constexpr Variant kVariants[] = {
    {"ik", ControlMode::kInverseKinematics, ImpactInertia::kDirectionalInertia, 6.47},
    {"increasing_lambda_h", ControlMode::kIncreasingInertia, ImpactInertia::kDirectionalInertia,
     8.49},
    {"specific_lambda_h_6kg", ControlMode::kSpecificInertia, ImpactInertia::kDirectionalInertia,
     6.17},
    {"increasing_m_h", ControlMode::kIncreasingInertia, ImpactInertia::kEffectiveMass, NAN},
    {"specific_m_h_6kg", ControlMode::kSpecificInertia, ImpactInertia::kEffectiveMass, NAN},
};

// Null-space gains: the pull to q_m (eq. 14) weak against the inertia
// gradient, so that the equilibrium of eq. 21 sits at the specific value.
constexpr double kBeta1 = 0.05;
constexpr double kBeta2 = 10.0;

}  // namespace

ExperimentReport run_controller_comparison(const ExperimentOptions& options) {
  ExperimentReport report = begin_report(options, "controller-comparison");
  const Eigen::Vector3d goal(0.5, 0.5, 0.5);

  std::vector<Scenario> scenarios;
  for (const std::string& robot : options.robots) {
    for (const Variant& v : kVariants) {
      // The box is out of the way: this is a reaching motion.
      Scenario s = scenario_with_box(robot, Eigen::Vector3d(1.2, -0.5, 0.25), 0.4);
      s.source = robot + " " + v.name;
      s.controller.motion = TaskMotion::kReach;
      s.controller.target = goal;
      s.controller.direction = Eigen::Vector3d::UnitX();
      s.controller.mode = v.mode;
      s.controller.impact_inertia = v.inertia;
      s.controller.desired_inertia = 6.0;
      s.controller.ds_rate = 1.5;
      s.controller.beta1 = kBeta1;
      s.controller.beta2 = kBeta2;
      s.duration = options.quick ? 2.5 : 5.0;
      check_scenario(s);
      scenarios.push_back(s);
    }
  }
  if (options.progress) {
    std::fprintf(options.progress, "  %s: %zu reaching runs\n", report.name.c_str(),
                 scenarios.size());
  }
  const std::vector<HitRun> runs =
      run_scenarios(scenarios, options, true, report.directory / "replays");
  tally_joint_motion(report, scenarios, runs);

  Table series{
      {"robot", "controller", "time_s", "lambda_h_kg", "effective_mass_kg", "distance_to_goal_m"},
      {}};
  Table summary{{"robot", "controller", "final_lambda_h_kg", "final_effective_mass_kg",
                 "final_position_error_m", "paper_lambda_h_kg"},
                {}};
  Table md{{"robot", "controller", "final lambda_h (kg)", "final m_h (kg)", "position error (mm)",
            "paper lambda_h (kg)"},
           {}};
  const std::size_t n = std::size(kVariants);
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    const std::string& robot = options.robots[r];
    double ik_lambda = 0.0;
    for (std::size_t v = 0; v < n; ++v) {
      const HitRun& run = runs[r * n + v];
      const HitSummary& h = run.summary;
      for (std::size_t k = 0; k < run.samples.size(); k += 10) {
        const HitSample& p = run.samples[k];
        series.rows.push_back({robot, kVariants[v].name, cell(p.time), cell(p.directional_inertia),
                               cell(p.effective_mass), cell((p.tool - goal).norm())});
      }
      summary.rows.push_back({robot, kVariants[v].name, cell(h.final_directional_inertia),
                              cell(h.final_effective_mass), cell(h.final_position_error),
                              cell(kVariants[v].paper)});
      md.rows.push_back({robot, kVariants[v].name, fixed(h.final_directional_inertia, 3),
                         fixed(h.final_effective_mass, 3), fixed(1e3 * h.final_position_error, 2),
                         std::isnan(kVariants[v].paper) ? "-" : fixed(kVariants[v].paper, 2)});
      if (v == 0) ik_lambda = h.final_directional_inertia;
    }
    const HitSummary& increasing = runs[r * n + 1].summary;
    const HitSummary& specific = runs[r * n + 2].summary;
    const HitSummary& specific_m = runs[r * n + 4].summary;
    const double specific_error = (specific.final_directional_inertia - 6.0) / 6.0;
    report.targets.push_back({robot, "specific lambda_h within 2 % of 6 kg",
                              fixed(specific.final_directional_inertia, 3) + " kg (" +
                                  fixed(100 * specific_error, 2) + " %)",
                              std::fabs(specific_error) <= 0.02});
    report.targets.push_back({robot, "increasing lambda_h >= the paper's 8.49 kg",
                              fixed(increasing.final_directional_inertia, 3) + " kg",
                              increasing.final_directional_inertia >= 8.49});
    report.targets.push_back(
        {robot, "increasing lambda_h above IK's",
         fixed(increasing.final_directional_inertia, 3) + " vs " + fixed(ik_lambda, 3) + " kg",
         increasing.final_directional_inertia > ik_lambda});
    report.targets.push_back({robot, "specific m_h within 2 % of 6 kg",
                              fixed(specific_m.final_effective_mass, 3) + " kg",
                              std::fabs(specific_m.final_effective_mass - 6.0) <= 0.12});
    for (std::size_t v = 0; v < n; ++v) {
      const HitSummary& h = runs[r * n + v].summary;
      report.targets.push_back({robot, std::string(kVariants[v].name) + " reaches x* within 5 mm",
                                fixed(1e3 * h.final_position_error, 2) + " mm",
                                h.final_position_error <= 0.005});
    }
  }
  // The paper as printed (the lambda_h rows) beside hitflux (IK, the m_h rows) and Table I.
  Table compare_md{{"robot", "controller", "as printed: final lambda_h; m_h (kg)",
                    "hitflux: final lambda_h; m_h (kg)", "paper (Table I): lambda_h (kg)",
                    "what differs and why"},
                   {}};
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    const auto pair = [](const HitSummary& h) {
      return fixed(h.final_directional_inertia, 2) + "; " + fixed(h.final_effective_mass, 2);
    };
    const HitSummary& ik = runs[r * n].summary;
    const HitSummary& increasing = runs[r * n + 1].summary;
    const HitSummary& specific = runs[r * n + 2].summary;
    const HitSummary& increasing_m = runs[r * n + 3].summary;
    const HitSummary& specific_m = runs[r * n + 4].summary;
    compare_md.rows.push_back(
        {options.robots[r], "IK", pair(ik), pair(ik), fixed(kVariants[0].paper, 2),
         std::string("the same controller in both; the paper's start configuration is not ") +
             "given, and IK ends near its start"});
    compare_md.rows.push_back(
        {options.robots[r], "increasing inertia", pair(increasing), pair(increasing_m),
         fixed(kVariants[1].paper, 2),
         "as printed the null space ascends lambda_h, to " +
             fixed(increasing.final_directional_inertia, 2) + " kg with m_h " +
             fixed(increasing.final_effective_mass, 2) +
             " kg; hitflux ascends m_h, the mass a frictionless impact along h meets, to " +
             fixed(increasing_m.final_effective_mass, 2) + " kg"});
    compare_md.rows.push_back(
        {options.robots[r], "specific inertia", pair(specific), pair(specific_m),
         fixed(kVariants[2].paper, 2),
         "both hold their quantity at 6 kg; as printed m_h, the mass the impact meets, is then " +
             fixed(specific.final_effective_mass, 2) + " kg, and with m_h at 6 kg lambda_h is " +
             fixed(specific_m.final_directional_inertia, 2) + " kg"});
  }

  const std::filesystem::path series_path = report.directory / "controller_comparison_series.csv";
  const std::filesystem::path summary_path = report.directory / "controller_comparison.csv";
  write_csv(series, series_path);
  write_csv(summary, summary_path);
  report.files.push_back(series_path);
  report.files.push_back(summary_path);

  for (const std::string& robot : options.robots) {
    const std::string data = "'" + series_path.string() + "' skip 1";
    std::string script = "set title 'Directional inertia along the path to (0.5, 0.5, 0.5) m, " +
                         robot +
                         " (Fig. 8a)'\nset xlabel 'time (s)'\nset ylabel 'inertia along h = x "
                         "(kg)'\nset key outside right\nplot ";
    for (std::size_t v = 0; v < n; ++v) {
      const bool effective = kVariants[v].inertia == ImpactInertia::kEffectiveMass;
      script += std::string(v ? ", " : "") + data + " using (strcol(1) eq '" + robot +
                "' && strcol(2) eq '" + kVariants[v].name +
                "' ? $3 : 1/0):" + (effective ? "5" : "4") + " with lines linewidth 2 title '" +
                kVariants[v].name + (effective ? " (m_h)" : " (lambda_h)") + "'";
    }
    script += ", 6 with lines dashtype 2 linecolor 'gray' title '6 kg'\n";
    add_plot(report, report.directory / ("controller_comparison_" + robot + ".png"), script, 1100,
             600);
  }

  report.markdown =
      "The tool starts where the base scenario's initial configuration puts it and reaches x* = "
      "(0.5, 0.5, 0.5) m under the linear DS f = -1.5 (x - x*) (1/s), h = +x, torque mode (no "
      "box in the way). IK is eq. 13 with no null-space task; the inertia controllers add "
      "beta1 (q_m - q) and the inertia gradient (eqs. 18, 21) in the null space. The first three "
      "rows regulate the paper's lambda_h (Table I's quantity); the last two regulate hitflux's "
      "effective mass m_h (6 kg as the specific value, as for lambda_h). The "
      "paper's start configuration is not given, so IK's final lambda_h differs from Table "
      "I's.\n\n" +
      markdown(md) +
      "\n## The paper as printed beside hitflux (Table I)\n\n"
      "As printed: the inertia controllers on lambda_h (Table I's quantity); hitflux: the same "
      "controllers on m_h. IK has no null-space task and is the same in both.\n\n" +
      markdown(compare_md);
  finish_report(report);
  return report;
}

}  // namespace hitflux::sim

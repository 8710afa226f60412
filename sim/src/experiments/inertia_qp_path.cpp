// Experiment 8 (Sections VIII-C and IX-C, Table II, Fig. 16): the tool moves
// from (0.3, -0.2, 0.5) m to (0.3, 0.3, 0.5) m under the linear DS, by IK
// (eq. 13) and by the inertia QP (eq. 24) toward a desired Lambda*, and the
// Stein divergence (eq. 23) to Lambda* is recorded along the path.
// The paper's two Lambda* are not SPD as printed (IX-C's is not even
// symmetric); hitflux rejects such targets, so each is replaced by its
// nearest SPD matrix (symmetric part, eigenvalues raised to 0.05 kg; an
// opt-in the experiment makes and says). A third target is feasible by
// construction: the inertia the arm has at the goal in another configuration.
#include <cmath>

#include "hitflux/inertia_metrics.hpp"
#include "hitflux/sim/experiment.hpp"

namespace hitflux::sim {

namespace {

struct Target {
  std::string name;
  Eigen::Matrix3d inertia;
};

template <class Robot>
Eigen::Matrix3d inertia_at(const Eigen::Vector3d& x, const typename Robot::JointVector& seed) {
  const auto q = position_ik<Robot>(seed, x);
  if (!q) throw std::runtime_error("inertia-qp: no configuration reaches the goal from the seed");
  const Model<Robot> model;
  Data<Robot> data(model);
  if (failed(compute_translational_task_inertia(model, data, *q))) {
    throw std::runtime_error("inertia-qp: the goal configuration is singular");
  }
  return data.translational_inertia;
}

// Table II: the final configurations the paper prints for IK and the inertia QP
// (iiwa14 in PyBullet, the Section VIII-C target) and its g.
struct PrintedConfiguration {
  const char* controller;
  double q[7];
  double paper_g;
};
constexpr PrintedConfiguration kTableII[2] = {
    {"ik", {-0.96, 2.06, -0.17, -2.06, -1.63, 1.06, 2.97}, 4.04},
    {"inertia_qp", {-1.94, 0.89, -1.34, -1.90, 0.54, 0.89, 1.56}, 3.75}};

/// Eq. 23 as printed for any Lambda* with det(Lambda* + Lambda) and det(Lambda*) of any sign:
/// |log|det((Lambda* + Lambda) / 2)| - 1/2 log|det(Lambda* Lambda)||.
double stein_divergence_of_absolute_determinants(const Eigen::Matrix3d& desired,
                                                 const Eigen::Matrix3d& inertia) {
  return std::fabs(std::log(std::fabs((0.5 * (desired + inertia)).determinant())) -
                   0.5 * std::log(std::fabs(desired.determinant() * inertia.determinant())));
}

}  // namespace

ExperimentReport run_inertia_qp_path(const ExperimentOptions& options) {
  ExperimentReport report = begin_report(options, "inertia-qp");
  const Eigen::Vector3d start(0.3, -0.2, 0.5), goal(0.3, 0.3, 0.5);

  Eigen::Matrix3d section_viii_c, section_ix_c;
  section_viii_c << 3.2, 3.07, -0.32, 3.07, 3.0, -0.31, -0.32, -0.31, 0.03;
  section_ix_c << 4.0, 1.0, 3.0, 3.0, 3.0, 2.0, 3.0, 2.0, 3.0;

  std::vector<Scenario> scenarios;
  std::vector<std::vector<Target>> targets;
  for (const std::string& robot : options.robots) {
    std::vector<Target> t{{"paper_VIII-C_nearest_spd", nearest_spd(section_viii_c, 0.05)},
                          {"paper_IX-C_nearest_spd", nearest_spd(section_ix_c, 0.05)}};
    t.push_back({"feasible_other_configuration",
                 with_robot(robot, [&]<class Robot>(std::type_identity<Robot>) {
                   if constexpr (Robot::kDof != 7) {
                     throw std::invalid_argument(
                         "inertia-qp: the other configuration's seed is "
                         "for 7-joint arms, not " +
                         robot);
                     return Eigen::Matrix3d();
                   } else {
                     typename Robot::JointVector seed;
                     seed << 1.2, 0.5, -1.0, -1.6, 0.8, 1.1, 0.3;
                     return inertia_at<Robot>(goal, seed);
                   }
                 })});
    if (options.quick) t.resize(1);
    for (const Target& target : t) {
      for (const ControlMode mode : {ControlMode::kInverseKinematics, ControlMode::kInertiaQp}) {
        Scenario s = scenario_with_box(robot, Eigen::Vector3d(1.2, -0.5, 0.25), 0.4);
        s.source = robot + " " + target.name +
                   (mode == ControlMode::kInertiaQp ? " qp" : " ik");
        s.controller.motion = TaskMotion::kReach;
        s.controller.target = goal;
        s.controller.mode = mode;
        s.controller.desired_inertia_matrix = target.inertia;
        s.controller.ds_rate = 1.5;
        s.duration = options.quick ? 4.0 : 5.0;
        place_tool(s, start);
        check_scenario(s);
        scenarios.push_back(s);
      }
    }
    targets.push_back(t);
  }
  if (options.progress) {
    std::fprintf(options.progress, "  %s: %zu reaching runs\n", report.name.c_str(),
                 scenarios.size());
  }
  const std::vector<HitRun> runs =
      run_scenarios(scenarios, options, true, report.directory / "replays");
  tally_joint_motion(report, scenarios, runs);

  Table series{{"robot", "target", "controller", "time_s", "stein_divergence", "tool_y_m"}, {}};
  Table summary{{"robot", "target", "controller", "initial_stein_divergence",
                 "final_stein_divergence", "final_position_error_m", "final_q_rad"},
                {}};
  Table md{{"robot", "Lambda*", "IK: g start -> end", "QP: g start -> end",
            "QP position error (mm)", "final q, QP (rad)"},
           {}};
  std::size_t k = 0;
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    const std::string& robot = options.robots[r];
    for (const Target& target : targets[r]) {
      const HitRun& ik = runs[k++];
      const HitRun& qp = runs[k++];
      for (const HitRun* run : {&ik, &qp}) {
        const char* name = run == &ik ? "ik" : "inertia_qp";
        for (std::size_t i = 0; i < run->samples.size(); i += 10) {
          const HitSample& p = run->samples[i];
          series.rows.push_back(
              {robot, target.name, name, cell(p.time), cell(p.stein_divergence), cell(p.tool.y())});
        }
        std::string q;
        for (const double v : run->summary.final_q) q += (q.empty() ? "" : " ") + fixed(v, 3);
        summary.rows.push_back({robot, target.name, name,
                                cell(run->summary.initial_stein_divergence),
                                cell(run->summary.final_stein_divergence),
                                cell(run->summary.final_position_error), q});
      }
      std::string q;
      for (const double v : qp.summary.final_q) q += (q.empty() ? "(" : ", ") + fixed(v, 2);
      md.rows.push_back({robot, target.name,
                         fixed(ik.summary.initial_stein_divergence, 3) + " -> " +
                             fixed(ik.summary.final_stein_divergence, 3),
                         fixed(qp.summary.initial_stein_divergence, 3) + " -> " +
                             fixed(qp.summary.final_stein_divergence, 3),
                         fixed(1e3 * qp.summary.final_position_error, 2), q + ")"});
      report.targets.push_back(
          {robot, "QP ends with a lower Stein divergence than IK (" + target.name + ")",
           fixed(qp.summary.final_stein_divergence, 4) + " vs " +
               fixed(ik.summary.final_stein_divergence, 4),
           qp.summary.final_stein_divergence < ik.summary.final_stein_divergence});
      report.targets.push_back({robot, "QP reaches the goal within 5 mm (" + target.name + ")",
                                fixed(1e3 * qp.summary.final_position_error, 2) + " mm",
                                qp.summary.final_position_error <= 0.005});
    }
  }
  // The paper as printed: eq. 24 without the task priority (the Stein term and the tracking term
  // weighed against each other in one objective), beside hitflux's QP and the paper's figures.
  const std::vector<Scenario> printed = as_printed_copies(scenarios, 1, 2);
  const std::vector<HitRun> printed_runs = run_scenarios(printed, options);
  tally_joint_motion(report, printed, printed_runs);
  Table printed_csv{{"robot", "target", "initial_stein_divergence", "final_stein_divergence",
                     "final_position_error_m", "hitflux_final_stein_divergence",
                     "hitflux_final_position_error_m", "ik_final_stein_divergence",
                     "paper_ik_final_stein_divergence", "paper_qp_final_stein_divergence"},
                    {}};
  Table compare_md{
      {"robot", "Lambda*", "as printed: g end; error (mm)", "hitflux: g end; error (mm)",
       "IK: g end", "paper: IK / QP g end", "what differs and why"},
      {}};
  {
    std::size_t i = 0;
    for (std::size_t r = 0; r < options.robots.size(); ++r) {
      for (const Target& target : targets[r]) {
        const HitSummary& ik = runs[2 * i].summary;
        const HitSummary& ours = runs[2 * i + 1].summary;
        const HitSummary& as_printed = printed_runs[i].summary;
        ++i;
        // Fig. 16 (IX-C target) and Table II (VIII-C target, the QP only); none for the third.
        double paper_ik = std::nan(""), paper_qp = std::nan("");
        if (target.name == "paper_IX-C_nearest_spd") {
          paper_ik = 1.40;
          paper_qp = 1.13;
        } else if (target.name == "paper_VIII-C_nearest_spd") {
          paper_ik = kTableII[0].paper_g;
          paper_qp = kTableII[1].paper_g;
        }
        printed_csv.rows.push_back(
            {options.robots[r], target.name, cell(as_printed.initial_stein_divergence),
             cell(as_printed.final_stein_divergence), cell(as_printed.final_position_error),
             cell(ours.final_stein_divergence), cell(ours.final_position_error),
             cell(ik.final_stein_divergence), cell(paper_ik), cell(paper_qp)});
        const double printed_mm = 1e3 * as_printed.final_position_error;
        const double ours_mm = 1e3 * ours.final_position_error;
        std::string why;
        if (printed_mm > ours_mm + 0.5) {
          why =
              "without the priority the Stein term pulls against the tracking term: the tool "
              "ends " +
              fixed(printed_mm, 1) + " mm from x* against " + fixed(ours_mm, 1) + " mm";
        } else if (as_printed.final_stein_divergence < ours.final_stein_divergence) {
          why =
              "the task costs the Stein term nothing here, and the one objective spends the "
              "task's freedom on it too: g " +
              fixed(as_printed.final_stein_divergence, 3) + " against " +
              fixed(ours.final_stein_divergence, 3) + " at " + fixed(printed_mm, 1) + " mm";
        } else {
          why =
              "both reach x* and end at the same inertia within " +
              fixed(std::fabs(as_printed.final_stein_divergence - ours.final_stein_divergence), 3);
        }
        if (target.name == "paper_IX-C_nearest_spd") {
          why += "; the paper's g is the real iiwa 7's from its own start, for shape";
        } else if (!std::isnan(paper_qp)) {
          why += "; the paper's g is iiwa14's in PyBullet at its own final configurations";
        }
        compare_md.rows.push_back(
            {options.robots[r], target.name,
             fixed(as_printed.final_stein_divergence, 3) + "; " + fixed(printed_mm, 2),
             fixed(ours.final_stein_divergence, 3) + "; " + fixed(ours_mm, 2),
             fixed(ik.final_stein_divergence, 3),
             std::isnan(paper_qp) ? std::string("-")
                                  : fixed(paper_ik, 2) + " / " + fixed(paper_qp, 2),
             why});
      }
    }
  }
  const std::filesystem::path printed_path = report.directory / "inertia_qp_paper.csv";
  write_csv(printed_csv, printed_path);
  report.files.push_back(printed_path);

  // Table II at the paper's printed configurations on iiwa14_pybullet (the model of its PyBullet
  // arm), for the printed (not SPD) Lambda* with absolute determinants and for its nearest SPD
  // matrix.
  Table table_ii{{"controller", "q_rad", "det_desired_kg3", "stein_abs_determinants",
                  "stein_nearest_spd", "paper_g"},
                 {}};
  Table table_ii_md{{"configuration (Table II)", "q (rad)", "g, absolute determinants",
                     "g, nearest SPD Lambda*", "paper g"},
                    {}};
  with_robot("iiwa14_pybullet", [&]<class Robot>(std::type_identity<Robot>) {
    if constexpr (Robot::kDof == 7) {
      const Model<Robot> model;
      Data<Robot> data(model);
      const SpdInertia projected(nearest_spd(section_viii_c, 0.05));
      for (const PrintedConfiguration& c : kTableII) {
        typename Robot::JointVector q;
        std::string text;
        for (int i = 0; i < 7; ++i) {
          q(i) = c.q[i];
          text += (i == 0 ? "" : " ") + fixed(c.q[i], 2);
        }
        if (failed(compute_translational_task_inertia(model, data, q))) {
          throw std::runtime_error("inertia-qp: a Table II configuration is singular");
        }
        const Eigen::Matrix3d& inertia = data.translational_inertia;
        const double g_abs = stein_divergence_of_absolute_determinants(section_viii_c, inertia);
        const double g_spd = stein_divergence(projected, inertia);
        table_ii.rows.push_back({c.controller, text, cell(section_viii_c.determinant(), 9),
                                 cell(g_abs, 9), cell(g_spd, 9), cell(c.paper_g)});
        table_ii_md.rows.push_back({c.controller, "(" + text + ")", fixed(g_abs, 3),
                                    fixed(g_spd, 3), fixed(c.paper_g, 2)});
      }
    }
  });
  const std::filesystem::path table_ii_path = report.directory / "inertia_qp_table_ii.csv";
  write_csv(table_ii, table_ii_path);
  report.files.push_back(table_ii_path);

  const std::filesystem::path series_path = report.directory / "inertia_qp_series.csv";
  const std::filesystem::path summary_path = report.directory / "inertia_qp.csv";
  write_csv(series, series_path);
  write_csv(summary, summary_path);
  report.files.push_back(series_path);
  report.files.push_back(summary_path);

  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    const std::string& robot = options.robots[r];
    const std::string data = "'" + series_path.string() + "' skip 1";
    std::string script = "set title 'Stein divergence to Lambda* along the path, " + robot +
                         " (Fig. 16)'\nset xlabel 'time (s)'\nset ylabel 'g(q) (eq. 23)'\nset key "
                         "outside right\nplot ";
    bool first = true;
    for (const Target& target : targets[r]) {
      for (const char* name : {"ik", "inertia_qp"}) {
        script += std::string(first ? "" : ", ") + data + " using (strcol(1) eq '" + robot +
                  "' && strcol(2) eq '" + target.name + "' && strcol(3) eq '" + name +
                  "' ? $4 : 1/0):5 with lines linewidth 2 " +
                  (std::string(name) == "ik" ? "dashtype 2 " : "") + "title '" + target.name +
                  ", " + name + "'";
        first = false;
      }
    }
    script += "\n";
    add_plot(report, report.directory / ("inertia_qp_" + robot + ".png"), script, 1200, 600);
  }

  std::string targets_text;
  for (const Target& t : targets.front()) {
    const Eigen::Matrix3d& m = t.inertia;
    targets_text += "- `" + t.name + "` (" + options.robots.front() + "): [[" + fixed(m(0, 0), 3) +
                    ", " + fixed(m(0, 1), 3) + ", " + fixed(m(0, 2), 3) + "], [" +
                    fixed(m(1, 0), 3) + ", " + fixed(m(1, 1), 3) + ", " + fixed(m(1, 2), 3) +
                    "], [" + fixed(m(2, 0), 3) + ", " + fixed(m(2, 1), 3) + ", " +
                    fixed(m(2, 2), 3) + "]] kg\n";
  }
  report.markdown =
      "From (0.3, -0.2, 0.5) m to (0.3, 0.3, 0.5) m under f = -1.5 (x - x*) (1/s), torque mode, "
      "IK (eq. 13) against the inertia QP (eq. 24 with the task in priority: the Stein term acts "
      "in the null space of the task). The paper's Lambda* are not SPD as printed; each is "
      "replaced by its nearest SPD matrix (eigenvalues >= 0.05 kg), and a third target is the "
      "inertia the arm has at the goal in another configuration (reachable by construction). "
      "Paper: Fig. 16 (the real iiwa 7, IX-C target), IK 1.28 -> 1.40, QP 1.28 -> 1.13; Table "
      "II (iiwa14 in PyBullet, VIII-C target), IK 4.04, QP 3.75.\n\n" +
      targets_text + "\n" + markdown(md) +
      "\nTable II at the configurations the paper prints, on iiwa14_pybullet, against the "
      "Section VIII-C Lambda* (det = " +
      fixed(section_viii_c.determinant(), 4) +
      " kg^3 < 0, so eq. 23 needs a convention): with the absolute values of the determinants "
      "(|log|det((Lambda* + Lambda) / 2)| - 1/2 log|det(Lambda* Lambda)||), and with Lambda* "
      "replaced by its nearest SPD matrix as in the runs above.\n\n" +
      markdown(table_ii_md) +
      "\n## The paper as printed beside hitflux\n\n"
      "The QP runs again as printed: eq. 24 with the tracking term and the Stein term in one "
      "objective, no task priority (inertia_qp_paper.csv). 'error' is the tool's distance from "
      "x* at the end. The paper's figures: Fig. 16 for the IX-C target, Table II for the "
      "VIII-C one (at its own final configurations).\n\n" +
      markdown(compare_md);
  finish_report(report);
  return report;
}

}  // namespace hitflux::sim

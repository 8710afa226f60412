// Experiment 5 (Section IX-A1, Table IV, Fig. 11): the same robot motion
// twice on a 0.4 kg box: (a) a hit, the box at rest ahead on the hitting
// line, and (b) push and release, the box resting against the striker from
// the start and the controller told of the contact only when the tool passes
// the point where the hit made contact. Closed forms: the hit box leaves at
// (1 + e) phi (eq. 6), the pushed box at the tool's speed at release; each
// then slides v^2 / (2 mu g).
#include <cmath>

#include "hitflux/sim/experiment.hpp"

namespace hitflux::sim {

namespace {

constexpr double kMass = 0.4;  // kg
constexpr double kPaperFlux = 0.85;
constexpr double kPaperSpeed = 0.95;
constexpr double kPaperPush = 0.37;  // m, Table IV
constexpr double kPaperHit = 0.54;   // m

// Horizontal distance the target box moved after time t (m).
double travel_after(const HitRun& run, double t) {
  for (const HitSample& s : run.samples) {
    if (s.time >= t - 1e-9) {
      return (run.summary.box_end - s.box).head<2>().norm();
    }
  }
  return std::nan("");
}

/// One variant of the experiment: the flux search over `candidates` (the hits), then push and
/// release with each robot's chosen hit.
struct PushHitVariant {
  std::vector<Scenario> hits;
  std::vector<HitRun> hit_runs;
  std::vector<std::size_t> chosen;  // per robot, index into hits
  std::vector<bool> paper_flux_reached;
  std::vector<Scenario> pushes;
  std::vector<HitRun> push_runs;
};

PushHitVariant run_variant(ExperimentReport& report, const ExperimentOptions& options,
                           const std::vector<double>& candidates, bool as_printed) {
  const Eigen::Vector3d hit_box(0.5, 0.3, 0.3);
  const Eigen::Vector3d start(-0.2, 0.3, 0.3);  // 0.7 m behind it, as in experiment 2
  const Eigen::Vector3d h = Eigen::Vector3d::UnitX();
  const std::filesystem::path replays =
      as_printed ? std::filesystem::path() : report.directory / "replays";
  PushHitVariant v;

  // Pass 1: the hits, to find the largest flux each arm reaches (within 2 %).
  for (const std::string& robot : options.robots) {
    for (const double flux : candidates) {
      Scenario s = as_printed ? scenario_with_box(robot, hit_box, kMass, kPaperBoxSize04)
                              : scenario_with_box(robot, hit_box, kMass);
      s.controller.desired_flux = flux;
      s.controller.direction = h;
      s.source = robot + " hit flux " + cell(flux);
      if (as_printed) use_paper_as_printed(s);
      place_tool(s, start);
      check_scenario(s);
      v.hits.push_back(s);
    }
  }
  if (options.progress) {
    std::fprintf(options.progress, "  %s: %zu hits (flux search%s)\n", report.name.c_str(),
                 v.hits.size(), as_printed ? ", the paper as printed" : "");
  }
  v.hit_runs = run_scenarios(v.hits, options, true, replays);
  tally_joint_motion(report, v.hits, v.hit_runs);
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    std::size_t pick = r * candidates.size() + candidates.size() - 1;
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      const HitSummary& hs = v.hit_runs[r * candidates.size() + k].summary;
      if (hs.contact && std::fabs(hs.achieved_flux / hs.desired_flux - 1.0) <= 0.02) {
        pick = r * candidates.size() + k;
        break;
      }
    }
    v.chosen.push_back(pick);
    v.paper_flux_reached.push_back(pick == r * candidates.size());
  }

  // Pass 2: push and release with the chosen hit's controller, x* and start.
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    const Scenario& hit = v.hits[v.chosen[r]];
    const HitSummary& hs = v.hit_runs[v.chosen[r]].summary;
    Scenario s = hit;
    s.source = options.robots[r] + " push flux " + cell(hit.controller.desired_flux) +
               (as_printed ? " paper as printed" : "");
    // The box's rear face 0.5 mm ahead of the striker at the start.
    BoxSpec box = s.target_box();
    box.position = start + (s.striker.radius + 0.5 * box.size.x() + 0.0005) * h;
    s.boxes = {box};
    s.table = table_under(box, 0.0, 2.0);
    s.controller.target = hit.hit_point();
    // The tool centre when the hit run touched the box.
    s.controller.release_point = Eigen::Vector3d(hs.contact_point - s.striker.radius * h);
    check_scenario(s);
    v.pushes.push_back(s);
  }
  v.push_runs = run_scenarios(v.pushes, options, true, replays);
  tally_joint_motion(report, v.pushes, v.push_runs);
  return v;
}

}  // namespace

ExperimentReport run_push_vs_hit(const ExperimentOptions& options) {
  ExperimentReport report = begin_report(options, "push-vs-hit");

  // The paper's flux first, then smaller ones in case the arm cannot reach it.
  std::vector<double> candidates;
  if (options.quick) {
    candidates = {kPaperFlux, 0.5};
  } else {
    candidates = {kPaperFlux, 0.8, 0.75, 0.7, 0.65, 0.6, 0.55, 0.5};
  }
  const Eigen::Vector3d h = Eigen::Vector3d::UnitX();
  const double g = 9.81;
  const PushHitVariant ours = run_variant(report, options, candidates, false);
  const std::vector<Scenario>& hits = ours.hits;
  const std::vector<HitRun>& hit_runs = ours.hit_runs;
  const std::vector<std::size_t>& chosen = ours.chosen;
  const std::vector<bool>& paper_flux_reached = ours.paper_flux_reached;
  const std::vector<Scenario>& pushes = ours.pushes;
  const std::vector<HitRun>& push_runs = ours.push_runs;

  Table csv{{"robot", "case", "desired_flux_mps", "achieved_flux_mps", "effective_mass_kg",
             "lambda_h_kg", "tool_speed_mps", "box_speed_mps", "closed_form_box_speed_mps",
             "distance_m", "closed_form_distance_m", "paper_distance_m", "contact_events"},
            {}};
  Table md{{"robot", "case", "phi* (m/s)", "tool speed (m/s)", "box speed (m/s)",
            "closed form (m/s)", "distance (m)", "v^2/(2 mu g) (m)", "paper (m)"},
           {}};
  Table search{{"robot", "phi* (m/s)", "phi (m/s)", "tool speed (m/s)", "reached"}, {}};
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    const std::string& robot = options.robots[r];
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      const std::size_t i = r * candidates.size() + k;
      const HitSummary& hs = hit_runs[i].summary;
      search.rows.push_back(
          {robot, fixed(candidates[k], 2), fixed(hs.achieved_flux, 4),
           fixed(hs.tool_speed_along_h, 3),
           hs.contact && std::fabs(hs.achieved_flux / hs.desired_flux - 1.0) <= 0.02 ? "yes"
                                                                                     : "no"});
      if (i == chosen[r]) break;
    }
    const Scenario& hit_s = hits[chosen[r]];
    const HitSummary& hit = hit_runs[chosen[r]].summary;
    const Scenario& push_s = pushes[r];
    const HitSummary& push = push_runs[r].summary;
    const double mu = hit_s.target_box().friction;
    // Hit: the box leaves at (1 + e) phi; its speed is sampled at the end of
    // the contact step.
    const double hit_closed = hit.predicted_box_speed;
    const double hit_distance = hit.box_travel;
    const double hit_closed_distance = hit_closed * hit_closed / (2 * mu * g);
    // Push: the box moves with the tool and leaves at its speed at release.
    const double push_closed = push.release_tool_speed;
    const double push_distance = travel_after(push_runs[r], push.release_time);
    const double push_closed_distance = push_closed * push_closed / (2 * mu * g);
    csv.rows.push_back({robot, "hit", cell(hit.desired_flux), cell(hit.achieved_flux),
                        cell(hit.normal_effective_mass), cell(hit.directional_inertia),
                        cell(hit.tool_speed_along_h), cell(hit.simulated_box_speed),
                        cell(hit_closed), cell(hit_distance), cell(hit_closed_distance),
                        cell(kPaperHit), cell(hit.contact_events)});
    csv.rows.push_back({robot, "push", cell(push_s.controller.desired_flux), "nan", "nan", "nan",
                        cell(push.release_tool_speed), cell(push.release_box_speed),
                        cell(push_closed), cell(push_distance), cell(push_closed_distance),
                        cell(kPaperPush), cell(push.contact_events)});
    md.rows.push_back(
        {robot, "hit", fixed(hit.desired_flux, 2),
         fixed(hit.tool_speed_along_h, 3) + " (phi " + fixed(hit.achieved_flux, 3) + ")",
         fixed(hit.simulated_box_speed, 3), fixed(hit_closed, 3), fixed(hit_distance, 3),
         fixed(hit_closed_distance, 3), fixed(kPaperHit, 2)});
    md.rows.push_back({robot, "push and release", fixed(push_s.controller.desired_flux, 2),
                       fixed(push.release_tool_speed, 3) + " (at release)",
                       fixed(push.release_box_speed, 3), fixed(push_closed, 3),
                       fixed(push_distance, 3), fixed(push_closed_distance, 3),
                       fixed(kPaperPush, 2)});

    const double hit_speed_error = hit.simulated_box_speed / hit_closed - 1.0;
    const double push_speed_error = push.release_box_speed / push_closed - 1.0;
    const double hit_travel_error = hit_distance / hit_closed_distance - 1.0;
    const double push_travel_error = push_distance / push_closed_distance - 1.0;
    const double tool_speed_difference = push.release_tool_speed / hit.tool_speed_along_h - 1.0;
    report.targets.push_back(
        {robot, "paper's flux 0.85 m/s reached (else the largest reached is used)",
         paper_flux_reached[r] ? "yes" : "no: phi* = " + fixed(hit.desired_flux, 2) + " m/s",
         paper_flux_reached[r]});
    report.targets.push_back({robot, "push released (controller told at the hit's contact point)",
                              push.released ? "at t = " + fixed(push.release_time, 3) + " s" : "no",
                              push.released});
    report.targets.push_back({robot, "same motion: tool speed at release within 3 % of the hit's",
                              fixed(100 * tool_speed_difference, 2) + " %",
                              push.released && std::fabs(tool_speed_difference) <= 0.03});
    report.targets.push_back({robot, "hit travels further than push and release",
                              fixed(hit_distance, 3) + " m vs " + fixed(push_distance, 3) + " m",
                              push.released && hit.contact && hit_distance > push_distance});
    report.targets.push_back({robot, "hit: box speed within 3 % of (1 + e) phi",
                              fixed(100 * hit_speed_error, 2) + " %",
                              hit.contact && std::fabs(hit_speed_error) <= 0.03});
    report.targets.push_back({robot, "push: box speed at release within 3 % of the tool's",
                              fixed(100 * push_speed_error, 2) + " %",
                              push.released && std::fabs(push_speed_error) <= 0.03});
    report.targets.push_back({robot, "hit: distance within 5 % of ((1 + e) phi)^2 / (2 mu g)",
                              fixed(100 * hit_travel_error, 2) + " %",
                              hit.contact && std::fabs(hit_travel_error) <= 0.05});
    report.targets.push_back({robot, "push: distance after release within 5 % of v^2 / (2 mu g)",
                              fixed(100 * push_travel_error, 2) + " %",
                              push.released && std::fabs(push_travel_error) <= 0.05});
  }
  // The paper as printed (lambda_h in eqs. 7, 18 and 22, eq. 8 as printed, Table III's 0.4 kg
  // box), its own flux search from Table IV's 0.85 m/s, beside hitflux and Table IV.
  const PushHitVariant printed = run_variant(report, options, candidates, true);
  Table printed_csv{{"robot", "variant", "case", "desired_flux_mps", "achieved_flux_mps",
                     "effective_mass_kg", "lambda_h_kg", "tool_speed_mps", "box_speed_mps",
                     "distance_m", "paper_flux_mps", "paper_speed_mps", "paper_distance_m"},
                    {}};
  Table compare_md{{"robot", "case", "as printed: phi* / phi; tool (m/s); d (m)",
                    "hitflux: phi* / phi; tool (m/s); d (m)",
                    "paper (Table IV): phi; tool (m/s); d (m)", "what differs and why"},
                   {}};
  for (std::size_t r = 0; r < options.robots.size(); ++r) {
    const std::string& robot = options.robots[r];
    const PushHitVariant* variants[2] = {&printed, &ours};
    struct Case {
      double flux, achieved, tool, distance, effective_mass, lambda_h, box, required;
    } cases[2][2];  // [as printed, hitflux][hit, push]
    for (int v = 0; v < 2; ++v) {
      const HitSummary& hit = variants[v]->hit_runs[variants[v]->chosen[r]].summary;
      const HitSummary& push = variants[v]->push_runs[r].summary;
      cases[v][0] = {hit.desired_flux,        hit.achieved_flux,         hit.tool_speed_along_h,
                     hit.box_travel,          hit.normal_effective_mass, hit.directional_inertia,
                     hit.simulated_box_speed, hit.required_speed};
      cases[v][1] = {hit.desired_flux,
                     std::nan(""),
                     push.release_tool_speed,
                     travel_after(variants[v]->push_runs[r], push.release_time),
                     std::nan(""),
                     std::nan(""),
                     push.release_box_speed,
                     std::nan("")};
      for (int c = 0; c < 2; ++c) {
        const Case& k = cases[v][c];
        printed_csv.rows.push_back({robot, v == 0 ? "paper_as_printed" : "hitflux",
                                    c == 0 ? "hit" : "push", cell(k.flux), cell(k.achieved),
                                    cell(k.effective_mass), cell(k.lambda_h), cell(k.tool),
                                    cell(k.box), cell(k.distance), cell(kPaperFlux),
                                    cell(kPaperSpeed), cell(c == 0 ? kPaperHit : kPaperPush)});
      }
    }
    const auto triple = [](const Case& k) {
      return fixed(k.flux, 2) + " / " + (std::isnan(k.achieved) ? "-" : fixed(k.achieved, 3)) +
             "; " + fixed(k.tool, 3) + "; " + fixed(k.distance, 3);
    };
    const Case& p_hit = cases[0][0];
    const Case& o_hit = cases[1][0];
    std::string hit_why;
    if (std::fabs(p_hit.achieved / p_hit.flux - 1.0) > 0.02) {
      hit_why = eq8_shortfall(p_hit.tool, p_hit.required,
                              "at phi* = " + fixed(p_hit.flux, 2) + "; no flux from " +
                                  fixed(kPaperFlux, 2) + " down was reached within 2 %");
    } else if (p_hit.flux > o_hit.flux + 1e-9) {
      hit_why = "lambda_h (" + fixed(p_hit.lambda_h, 1) + " kg) above m_h (" +
                fixed(p_hit.effective_mass, 1) +
                " kg) makes eq. 7 ask a slower tool for a flux: " + fixed(p_hit.flux, 2) +
                " m/s is reached at " + fixed(p_hit.tool, 3) + " m/s, and the box leaves at " +
                fixed(p_hit.box, 3) + " m/s, not (1 + e) phi = " + fixed(1.5 * p_hit.flux, 3);
    } else {
      hit_why = "the same flux is reached; with lambda_h (" + fixed(p_hit.lambda_h, 1) +
                " kg) in eq. 7 the tool is slower and the box leaves at " + fixed(p_hit.box, 3) +
                " m/s against " + fixed(cases[1][0].box, 3);
    }
    compare_md.rows.push_back(
        {robot, "hit", triple(cases[0][0]), triple(cases[1][0]),
         fixed(kPaperFlux, 2) + "; " + fixed(kPaperSpeed, 2) + "; " + fixed(kPaperHit, 2),
         hit_why + "; the paper's distances are the real table's"});
    compare_md.rows.push_back(
        {robot, "push and release", triple(cases[0][1]), triple(cases[1][1]),
         fixed(kPaperFlux, 2) + "; " + fixed(kPaperSpeed, 2) + "; " + fixed(kPaperPush, 2),
         "the pushed box leaves at the tool's speed at release (" + fixed(cases[0][1].box, 3) +
             " and " + fixed(cases[1][1].box, 3) +
             " m/s), so each variant's push follows its own hit's motion"});
  }
  const std::filesystem::path printed_path = report.directory / "push_vs_hit_paper.csv";
  write_csv(printed_csv, printed_path);
  report.files.push_back(printed_path);

  const std::filesystem::path csv_path = report.directory / "push_vs_hit.csv";
  write_csv(csv, csv_path);
  report.files.push_back(csv_path);

  // Fig. 11: tool speed along h and box speed against time, hit and push.
  const std::filesystem::path trace_path = report.directory / "push_vs_hit_trace.csv";
  {
    Table trace{
        {"robot", "case", "time_s", "tool_speed_along_h_mps", "box_speed_along_h_mps", "flux_mps"},
        {}};
    for (std::size_t r = 0; r < options.robots.size(); ++r) {
      for (int c = 0; c < 2; ++c) {
        const HitRun& run = c == 0 ? hit_runs[chosen[r]] : push_runs[r];
        // Every 5th step up to 1 s after the contact / release.
        const double end = (c == 0 ? run.summary.contact_time : run.summary.release_time) + 1.0;
        for (std::size_t k = 0; k < run.samples.size(); k += 5) {
          const HitSample& s = run.samples[k];
          if (s.time > end) break;
          trace.rows.push_back({options.robots[r], c == 0 ? "hit" : "push", cell(s.time),
                                cell(s.tool_velocity.dot(h)), cell(s.box_velocity.dot(h)),
                                cell(s.flux)});
        }
      }
    }
    write_csv(trace, trace_path);
    report.files.push_back(trace_path);
  }
  {
    std::string script =
        "set title 'Push and release vs hit: the same arm motion (0.4 kg box)'\n"
        "set xlabel 'time (s)'\nset ylabel 'speed along h (m/s)'\nset key top left\n"
        "plot ";
    const std::string data = "'" + trace_path.string() + "' skip 1";
    for (const std::string& robot : options.robots) {
      for (const char* c : {"hit", "push"}) {
        const std::string sel = "(strcol(1) eq '" + robot + "' && strcol(2) eq '" + c + "')";
        script += data + " using (" + sel + " ? $3 : 1/0):4 with lines lw 2 title '" + robot + " " +
                  c + ": tool', ";
        script += data + " using (" + sel + " ? $3 : 1/0):5 with lines dashtype 2 title '" + robot +
                  " " + c + ": box', ";
      }
    }
    script.resize(script.size() - 2);
    script += "\n";
    add_plot(report, report.directory / "push_vs_hit_speeds.png", script);
  }
  {
    std::string script =
        "set title 'Distance after hit / release: ODE, closed form, paper (Table IV)'\n"
        "set ylabel 'box distance (m)'\nset style fill solid 0.6 border -1\nset boxwidth 0.25\n"
        "set yrange [0:*]\nset key top right\n"
        "plot '" +
        csv_path.string() +
        "' skip 1 using ($0 - 0.27):10:xtic(stringcolumn(1).' '."
        "stringcolumn(2)) with boxes title 'ODE', '' skip 1 using ($0):11 with boxes title "
        "'v^2 / (2 mu g)', '' skip 1 using ($0 + 0.27):12 with boxes title 'paper (real iiwa 7)'\n";
    add_plot(report, report.directory / "push_vs_hit_distance.png", script);
  }

  report.markdown =
      "Box 0.1 m cube, 0.4 kg, e = 0.5, mu = 0.3; increasing-inertia controller, h = +x, tool "
      "start (-0.2, 0.3, 0.3) m, x* = (0.5, 0.3, 0.3) m. Hit: the box at rest at x*. Push and "
      "release: the same controller, start and x*, the box resting against the striker at the "
      "start (0.5 mm gap) on a table under its whole path; the controller hears of the contact "
      "only when the tool passes the point where the hit run touched the box, and then stops "
      "(post-impact distance 0), so the box slides on alone. Push distance is measured from "
      "the release. Paper (Table IV, real iiwa 7, 10 repetitions): push " +
      fixed(kPaperPush, 2) + " m, hit " + fixed(kPaperHit, 2) + " m at " + fixed(kPaperSpeed, 2) +
      " m/s and flux " + fixed(kPaperFlux, 2) +
      " m/s; our runs are deterministic (one each).\n\n"
      "Flux search (the paper's 0.85 m/s first; the largest flux reached within 2 % is used):\n\n" +
      markdown(search) + "\n" + markdown(md) +
      "\nThe hit box leaves faster than the tool, (1 + e) m_h / (m_h + m_o) v_ee; the pushed "
      "one at the tool speed, so the hit sends it further for the same arm motion. Where the "
      "tool speed at release differs from the hit's, the trace shows where: the hit run's "
      "commanded speed phi (1 + m_o / m_h) rises in the last part of the approach as m_h "
      "falls, and the arm pushing the box follows it differently (see push_vs_hit_speeds.png; "
      "the closed forms use each run's own speeds).\n"
      "\n## The paper as printed beside hitflux (Table IV)\n\n"
      "The experiment runs again as printed: lambda_h in eqs. 7, 18 and 22, eq. 8 as printed "
      "(sigma = 0.1; the tool starts on the hitting line), Table III's 0.4 kg box (0.26 x 0.25 x "
      "0.23 m), its own flux search from Table IV's 0.85 m/s (push_vs_hit_paper.csv). 'tool' is "
      "the tool's speed along h at contact (hit) or at release (push).\n\n" +
      markdown(compare_md);
  finish_report(report);
  return report;
}

}  // namespace hitflux::sim

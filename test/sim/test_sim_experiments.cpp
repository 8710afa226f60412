// Short versions of the paper's experiments (hitflux-sim <name> --quick):
// the physics relations are recomputed here from the CSV each experiment
// writes (eq. 6, the sliding distance, the flux statistics, the Stein
// divergence of IK against the QP), the plots are checked to be PNGs, and the
// thread pool is checked to give the bytes of a serial run.
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "hitflux/inertia_metrics.hpp"
#include "hitflux/robots/iiwa14_pybullet.hpp"
#include "hitflux/sim/experiment.hpp"

namespace {

using Row = std::map<std::string, std::string>;

/// The rows of a CSV written by write_csv (no quoted commas in numeric columns).
std::vector<Row> read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  REQUIRE(in);
  std::string line;
  REQUIRE(std::getline(in, line));
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) header.push_back(c);
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    Row row;
    std::stringstream ls(line);
    std::size_t i = 0;
    for (std::string c; std::getline(ls, c, ',') && i < header.size(); ++i) row[header[i]] = c;
    rows.push_back(row);
  }
  return rows;
}

double number(const Row& row, const std::string& column) {
  const auto it = row.find(column);
  REQUIRE_MESSAGE(it != row.end(), "no column " << column);
  return std::stod(it->second);
}

std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

hitflux::sim::ExperimentOptions quick_options(const std::string& folder) {
  hitflux::sim::ExperimentOptions o;
  o.output = std::filesystem::temp_directory_path() / "hitflux-test-experiments" / folder;
  std::filesystem::remove_all(o.output);
  o.quick = true;
  return o;
}

void check_plots(const hitflux::sim::ExperimentReport& report) {
  CHECK(report.problems.empty());
  int pngs = 0;
  for (const auto& f : report.files) {
    if (f.extension() == ".png") {
      ++pngs;
      CHECK_MESSAGE(hitflux::sim::is_png(f), f.string());
    }
  }
  CHECK(pngs >= 1);
  CHECK(std::filesystem::file_size(report.directory / "summary.md") > 100);
}

constexpr double kGravity = 9.81;

}  // namespace

TEST_CASE("experiment 2 (flux sweep, short): eq. 6 and the sliding distance hold, both robots") {
  const auto options = quick_options("flux-sweep");
  const auto report = hitflux::sim::run_flux_sweep(options);
  check_plots(report);
  const auto rows = read_csv(report.directory / "flux_sweep.csv");
  REQUIRE(rows.size() == 4);  // 2 fluxes x 2 robots
  // Every hit's joint motion before contact is tallied and written to the summary.
  REQUIRE(report.joint_motion.size() == 2);
  for (const auto& m : report.joint_motion) CHECK(m.hits == 4);  // hitflux's and as printed
  CHECK(report.markdown.find("## Joint motion before contact") != std::string::npos);
  for (const Row& r : rows) {
    CAPTURE(r.at("robot"));
    CAPTURE(r.at("desired_flux_mps"));
    const double flux = number(r, "achieved_flux_mps");
    CHECK(std::fabs(flux / number(r, "desired_flux_mps") - 1.0) < 0.02);
    // The box is a 0.4 kg cube with e = 0.5 and mu = 0.3 (the experiment's setup).
    const double v = number(r, "simulated_box_speed_mps");
    CHECK(std::fabs(v / (1.5 * flux) - 1.0) < 0.02);
    CHECK(std::fabs(number(r, "displacement_m") / (v * v / (2 * 0.3 * kGravity)) - 1.0) < 0.05);
    CHECK(number(r, "contact_events") == 1);
  }
  // The paper as printed, from its CSV: eq. 7 with lambda_h recomputed from the tool speed
  // (0.4 kg), lambda_h >= m_h, and so eq. 6 with the printed flux an upper bound of the box
  // speed (e = 0.5); the hitflux columns are the rows above.
  const auto printed = read_csv(report.directory / "flux_sweep_paper.csv");
  REQUIRE(printed.size() == rows.size());
  for (std::size_t i = 0; i < printed.size(); ++i) {
    const Row& r = printed[i];
    CAPTURE(r.at("robot"));
    CAPTURE(r.at("desired_flux_mps"));
    const double lambda_h = number(r, "lambda_h_kg");
    CHECK(number(r, "achieved_flux_lambda_h_mps") ==
          doctest::Approx(number(r, "tool_speed_mps") / (1.0 + 0.4 / lambda_h)).epsilon(1e-4));
    CHECK(lambda_h >= number(r, "effective_mass_kg"));
    CHECK(number(r, "simulated_box_speed_mps") <=
          1.02 * 1.5 * number(r, "achieved_flux_lambda_h_mps"));
    CHECK(r.at("hitflux_achieved_flux_mps") == rows[i].at("achieved_flux_mps"));
    CHECK(r.at("paper_displacement_m") != "nan");
  }
}

TEST_CASE("experiment 2's friction-law fits, recomputed from the CSV and Table VIII") {
  const auto options = quick_options("flux-sweep-fits");
  const auto report = hitflux::sim::run_flux_sweep(options);
  const auto rows = read_csv(report.directory / "flux_sweep.csv");
  const auto fits = read_csv(report.directory / "flux_sweep_fits.csv");
  // Table VIII: pre-impact flux (m/s) and the box's displacement (m).
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> data;
  data["paper (Table VIII)"] = {
      {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0},
      {0.140, 0.195, 0.275, 0.377, 0.465, 0.657, 0.727, 0.782, 0.852, 0.971}};
  for (const Row& r : rows) {
    if (number(r, "contact_events") < 1 || !(number(r, "displacement_m") > 0.0)) continue;
    data[r.at("robot")].first.push_back(number(r, "achieved_flux_mps"));
    data[r.at("robot")].second.push_back(number(r, "displacement_m"));
  }
  REQUIRE(data.size() == 3);
  REQUIRE(fits.size() == 9);
  const auto rms = [](const std::vector<double>& phi, const std::vector<double>& d, auto law) {
    double sum = 0.0;
    for (std::size_t i = 0; i < phi.size(); ++i) sum += std::pow(law(phi[i]) - d[i], 2);
    return std::sqrt(sum / static_cast<double>(phi.size()));
  };
  std::map<std::string, std::map<std::string, Row>> by;
  for (const Row& f : fits) by[f.at("data")][f.at("law")] = f;
  for (const auto& entry : data) {
    const std::string& name = entry.first;  // a plain reference: CAPTURE's lambda takes it
    CAPTURE(name);
    const auto& [phi, d] = entry.second;
    REQUIRE(by[name].size() == 3);
    const Row& coulomb = by[name]["coulomb"];
    const Row& viscous = by[name]["rolling_viscous"];
    const Row& mixed = by[name]["coulomb_viscous"];
    CHECK(number(coulomb, "points") == static_cast<double>(phi.size()));
    // Coulomb, d = a phi^2 with a = 1 / (2 mu' g): a = sum d phi^2 / sum phi^4.
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i < phi.size(); ++i) {
      num += d[i] * phi[i] * phi[i];
      den += std::pow(phi[i], 4);
    }
    const double a = num / den;
    CHECK(number(coulomb, "mu_over_1_plus_e_squared") ==
          doctest::Approx(1.0 / (2.0 * kGravity * a)).epsilon(1e-5));
    const double coulomb_rms = rms(phi, d, [a](double p) { return a * p * p; });
    CHECK(number(coulomb, "rms_residual_m") == doctest::Approx(coulomb_rms).epsilon(1e-5));
    // Speed-proportional resistance, d = k phi: k = sum d phi / sum phi^2, b' = 1 / k.
    num = den = 0.0;
    for (std::size_t i = 0; i < phi.size(); ++i) {
      num += d[i] * phi[i];
      den += phi[i] * phi[i];
    }
    const double k = num / den;
    CHECK(number(viscous, "rate_over_1_plus_e_per_s") == doctest::Approx(1.0 / k).epsilon(1e-5));
    const double viscous_rms = rms(phi, d, [k](double p) { return k * p; });
    CHECK(number(viscous, "rms_residual_m") == doctest::Approx(viscous_rms).epsilon(1e-5));
    // Coulomb plus viscous holds both as limits: it fits at least as well; its residual from
    // its own coefficients and the closed-form stopping distance of v' = -mu' g - b' v.
    const double mu = number(mixed, "mu_over_1_plus_e_squared");
    const double b = number(mixed, "rate_over_1_plus_e_per_s");
    REQUIRE(mu > 0.0);
    REQUIRE(b > 0.0);
    const double mixed_rms = rms(phi, d, [&](double p) {
      return p / b - mu * kGravity / (b * b) * std::log(1.0 + b * p / (mu * kGravity));
    });
    CHECK(number(mixed, "rms_residual_m") == doctest::Approx(mixed_rms).epsilon(1e-4));
    CHECK(mixed_rms <= std::fmin(coulomb_rms, viscous_rms) * (1.0 + 1e-4) + 1e-9);
    if (name == "paper (Table VIII)") {
      // Table VIII is close to linear: the speed-proportional law fits it better than Coulomb.
      CHECK(viscous_rms < 0.5 * coulomb_rms);
    } else {
      // Our boxes slide with mu = 0.3 and leave at (1 + e) phi, e = 0.5: the Coulomb fit
      // recovers mu within the 2 % of eq. 6 and the 5 % of the sliding distance checked above.
      CHECK(number(coulomb, "mu_over_1_plus_e_squared") * 1.5 * 1.5 ==
            doctest::Approx(0.3).epsilon(0.1));
    }
  }
  const std::string summary = file_bytes(report.directory / "summary.md");
  CHECK(summary.find("rolling_viscous") != std::string::npos);
  CHECK(summary.find("0.971") != std::string::npos);
}

TEST_CASE("experiment 2 on the thread pool gives the bytes of a serial run") {
  auto serial = quick_options("flux-sweep-serial");
  serial.threads = 1;
  serial.robots = {"iiwa7"};
  auto pooled = quick_options("flux-sweep-pool");
  pooled.threads = 3;
  pooled.robots = {"iiwa7"};
  const auto a = hitflux::sim::run_flux_sweep(serial);
  const auto b = hitflux::sim::run_flux_sweep(pooled);
  const std::string bytes = file_bytes(a.directory / "flux_sweep.csv");
  CHECK(bytes.size() > 100);
  CHECK(bytes == file_bytes(b.directory / "flux_sweep.csv"));
  CHECK(file_bytes(a.directory / "flux_sweep_fits.csv") ==
        file_bytes(b.directory / "flux_sweep_fits.csv"));
}

TEST_CASE("two runs that would write one replay file are refused before any runs") {
  hitflux::sim::Scenario a = hitflux::sim::scenario_with_box("iiwa7", Eigen::Vector3d(0.55, 0.3, 0.3), 0.4);
  a.source = "iiwa7 target ik";
  hitflux::sim::Scenario b = a;
  b.source = "iiwa7 target+ik";  // the same file name once sanitised
  const auto options = quick_options("replay-names");
  const std::filesystem::path replays = options.output / "replays";
  std::filesystem::remove_all(replays);
  CHECK_THROWS_WITH_AS(hitflux::sim::run_scenarios({a, b}, options, false, replays),
                       doctest::Contains("would both write the replay"), std::invalid_argument);
  CHECK(!std::filesystem::exists(replays));
  // Distinct names run.
  b.source = "iiwa7 target qp";
  b.duration = a.duration = 0.05;
  CHECK(hitflux::sim::run_scenarios({a, b}, options, false, replays).size() == 2);
}

TEST_CASE("experiment 3 (same flux, subset): mean within 1 % of 0.6 m/s, sd <= 0.01 m/s") {
  const auto options = quick_options("same-flux");
  const auto report = hitflux::sim::run_same_flux_many_places(options);
  check_plots(report);
  const auto rows = read_csv(report.directory / "same_flux.csv");
  // Planned: 4 boxes x 2 starts; as printed: 2 drawn boxes x 2 drawn starts; 2 robots.
  REQUIRE(rows.size() == 24);
  // As printed: the paper's sampling in its ranges, and eq. 7 with lambda_h recomputed from the
  // tool speed of every trajectory that reached its box (0.4 kg).
  int printed_hits = 0;
  for (const Row& r : rows) {
    if (r.at("variant") != "as_printed") continue;
    CAPTURE(r.at("robot"));
    CAPTURE(r.at("box_y_m"));
    CAPTURE(r.at("start_y_m"));
    const double box_y = std::fabs(number(r, "box_y_m")), box_z = number(r, "box_z_m");
    CHECK((box_y >= 0.2 && box_y <= 0.4 && box_z >= 0.2 && box_z <= 0.6));
    CHECK(std::fabs(number(r, "start_y_m")) <= 0.4);
    CHECK((number(r, "start_z_m") >= 0.2 && number(r, "start_z_m") <= 0.6));
    const double lambda_h = number(r, "lambda_h_kg");
    if (!(lambda_h > 0.0) || r.at("infeasible_reason").find("stalled") != std::string::npos) {
      continue;
    }
    CHECK(number(r, "achieved_flux_mps") ==
          doctest::Approx(number(r, "tool_speed_mps") / (1.0 + 0.4 / lambda_h)).epsilon(1e-4));
    CHECK(lambda_h >= number(r, "effective_mass_kg"));
    ++printed_hits;
  }
  MESSAGE("as printed: " << printed_hits << " trajectories reached their box");
  for (const std::string robot : {"iiwa7", "iiwa14_pybullet"}) {
    for (const std::string variant : {"planned"}) {
      std::vector<double> flux;
      for (const Row& r : rows) {
        if (r.at("robot") == robot && r.at("variant") == variant && r.at("feasible") == "1") {
          flux.push_back(number(r, "achieved_flux_mps"));
        }
      }
      CAPTURE(robot);
      CAPTURE(variant);
      // Planned: every trajectory of the subset is feasible.
      REQUIRE(flux.size() >= 8u);
      const double mean = std::accumulate(flux.begin(), flux.end(), 0.0) / flux.size();
      double ss = 0.0;
      for (const double f : flux) ss += (f - mean) * (f - mean);
      const double sd = std::sqrt(ss / (flux.size() - 1));
      MESSAGE(robot << ": " << flux.size() << " feasible, mean " << mean << ", sd " << sd);
      CHECK(std::fabs(mean - 0.6) < 0.006);
      CHECK(sd <= 0.01);
    }
  }
  // The flat striker, from its CSV: a box is hit square, or the row says where the face cannot
  // be square (at the contact, on the run-up before it, or at the start).
  const auto flat = read_csv(report.directory / "same_flux_flat_striker.csv");
  REQUIRE(flat.size() == 8);  // 4 boxes x 2 robots
  int hit = 0, blocked = 0;
  for (const Row& r : flat) {
    CAPTURE(r.at("robot"));
    CAPTURE(r.at("box_y_m"));
    CAPTURE(r.at("box_z_m"));
    if (r.at("infeasible_reason") != "\"\"") {  // cut at its first comma by read_csv
      CHECK(r.at("contact") == "0");
      ++blocked;
      continue;
    }
    ++hit;
    CHECK(number(r, "contact_offset_mm") <= 2.0);
    CHECK(r.at("contact_events") == "1");
    CHECK(number(r, "box_spin_radps") <= 0.5);
    CHECK(std::fabs(number(r, "box_speed_ratio") - 1.0) <= 0.01);
    CHECK(std::fabs(number(r, "flux_error_pct")) <= 1.0);
  }
  CHECK(hit >= 2);
  std::ifstream in(report.directory / "same_flux_flat_striker.csv");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  int named = 0;
  for (const std::string where : {" contact: ", " run-up: "}) {
    for (std::size_t at = text.find(where); at != std::string::npos;
         at = text.find(where, at + 1)) {
      ++named;
    }
  }
  CHECK(named == blocked);
}

TEST_CASE("experiment 3 (subset) with limit_motion: no command beyond a limit before contact, flux kept") {
  // Unshaped, the same subset faults in most hits (the hitting DS's and the joint-space
  // approach's first commands, joints braking at their position limits).
  auto options = quick_options("same-flux-limit-motion");
  options.limit_motion = true;
  const auto report = hitflux::sim::run_same_flux_many_places(options);
  REQUIRE(report.joint_motion.size() == 2);
  for (const auto& m : report.joint_motion) {
    CAPTURE(m.robot);
    MESSAGE(m.robot << ": " << m.hits << " hits, " << m.hits_with_faults << " with a fault, effort "
                    << m.effort_ratio);
    CHECK(m.hits >= 10);
    CHECK(m.hits_with_faults == 0);
    CHECK(m.faults == 0);
    CHECK(m.effort_ratio <= 1.0);
  }
  const auto rows = read_csv(report.directory / "same_flux.csv");
  int feasible = 0;
  for (const Row& r : rows) {
    if (r.at("feasible") != "1" || r.at("variant") != "planned") continue;
    ++feasible;
    CAPTURE(r.at("robot"));
    CAPTURE(r.at("variant"));
    CHECK(std::fabs(number(r, "achieved_flux_mps") / 0.6 - 1.0) < 0.02);
  }
  CHECK(feasible >= 16);  // every planned trajectory of the subset
}

TEST_CASE("experiment 4 (two masses, short): same flux, same box speed; same speed, eq. 6 ratio") {
  const auto options = quick_options("two-masses");
  const auto report = hitflux::sim::run_two_masses(options);
  check_plots(report);
  const auto flux_rows = read_csv(report.directory / "two_masses_flux.csv");
  int compared = 0;
  for (const Row& light : flux_rows) {
    if (number(light, "box_mass_kg") != 0.4 || light.at("reached") != "1") continue;
    for (const Row& heavy : flux_rows) {
      if (heavy.at("robot") != light.at("robot") || number(heavy, "box_mass_kg") != 2.0 ||
          heavy.at("desired_flux_mps") != light.at("desired_flux_mps") ||
          heavy.at("reached") != "1") {
        continue;
      }
      CAPTURE(light.at("robot"));
      CAPTURE(light.at("desired_flux_mps"));
      CHECK(std::fabs(number(heavy, "simulated_box_speed_mps") /
                          number(light, "simulated_box_speed_mps") -
                      1.0) < 0.05);
      ++compared;
    }
  }
  CHECK(compared >= 2);  // at least one flux per robot
  const auto speed_rows = read_csv(report.directory / "two_masses_speed.csv");
  int ratios = 0;
  for (const Row& light : speed_rows) {
    if (number(light, "box_mass_kg") != 0.4) continue;
    for (const Row& heavy : speed_rows) {
      if (heavy.at("robot") != light.at("robot") || number(heavy, "box_mass_kg") != 2.0 ||
          heavy.at("baseline_speed_mps") != light.at("baseline_speed_mps")) {
        continue;
      }
      // Same tool motion: the ratio of eq. 6 speeds is (1 + m2/m_h)/(1 + m1/m_h).
      const double m_h = number(light, "effective_mass_kg");
      const double predicted = (1.0 + 2.0 / m_h) / (1.0 + 0.4 / m_h);
      const double measured =
          number(light, "simulated_box_speed_mps") / number(heavy, "simulated_box_speed_mps");
      CAPTURE(light.at("robot"));
      CHECK(std::fabs(measured / predicted - 1.0) < 0.05);
      ++ratios;
    }
  }
  CHECK(ratios >= 2);
  // Repetitions, from their CSV: each repeated hit's box drawn within the spreads, the
  // repetitions of a hit different from each other, and the RMSE of the flux recomputed.
  const auto repeated = read_csv(report.directory / "two_masses_repetitions.csv");
  REQUIRE(repeated.size() == 2 * 2 * 3);  // robots x masses x 3 repetitions at 0.3 m/s
  double squared = 0.0;
  int reached = 0;
  std::map<std::string, std::vector<double>> flux_of;
  for (const Row& r : repeated) {
    const double nominal = number(r, "box_mass_kg"), mass = number(r, "true_box_mass_kg");
    CHECK(std::fabs(mass / nominal - 1.0) <= hitflux::sim::kRepetitionMassSpread);
    CHECK(std::fabs(number(r, "friction") / 0.3 - 1.0) <= hitflux::sim::kRepetitionFrictionSpread);
    flux_of[r.at("robot") + r.at("box_mass_kg")].push_back(number(r, "achieved_flux_mps"));
    if (r.at("reached") != "1") continue;
    const double e = number(r, "achieved_flux_mps") - number(r, "desired_flux_mps");
    squared += e * e;
    ++reached;
  }
  for (const auto& entry : flux_of) {
    CAPTURE(entry.first);
    CHECK(entry.second[0] != entry.second[1]);
  }
  REQUIRE(reached >= 10);
  MESSAGE("repeated hits: RMSE " << std::sqrt(squared / reached) << " m/s over " << reached);
  CHECK(std::sqrt(squared / reached) <= 0.008);
  // The paper as printed beside hitflux, from its CSV: eq. 7 with lambda_h recomputed from the
  // tool speed, and eq. 6 with lambda_h >= m_h an upper bound of the box speed (e = 0.5).
  const auto printed = read_csv(report.directory / "two_masses_paper.csv");
  REQUIRE(printed.size() == 2 * 2 * 2);  // robots x masses x fluxes 0.3, 0.5
  for (const Row& r : printed) {
    CAPTURE(r.at("robot"));
    CAPTURE(r.at("box_mass_kg"));
    CAPTURE(r.at("desired_flux_mps"));
    const double m = number(r, "box_mass_kg"), lambda_h = number(r, "lambda_h_kg");
    CHECK(number(r, "achieved_flux_lambda_h_mps") ==
          doctest::Approx(number(r, "tool_speed_mps") / (1.0 + m / lambda_h)).epsilon(1e-4));
    CHECK(lambda_h >= number(r, "effective_mass_kg"));
    CHECK(number(r, "simulated_box_speed_mps") <=
          1.02 * 1.5 * number(r, "achieved_flux_lambda_h_mps"));
  }
  // Table V's speed as printed: both boxes (Table III's sizes, the same depth) are met by the
  // same motion, so their speeds are in eq. 6's ratio with the arm's m_h.
  const auto speed = read_csv(report.directory / "two_masses_speed_paper.csv");
  REQUIRE(speed.size() == 2 * 2);  // robots x masses
  for (std::size_t i = 0; i < speed.size(); i += 2) {
    const Row& light = speed[i];
    const Row& heavy = speed[i + 1];
    CAPTURE(light.at("robot"));
    REQUIRE(number(light, "box_mass_kg") == 0.4);
    REQUIRE(number(heavy, "box_mass_kg") == 2.0);
    CHECK(number(light, "baseline_speed_mps") == 1.2);
    CHECK(number(light, "tool_speed_mps") ==
          doctest::Approx(number(heavy, "tool_speed_mps")).epsilon(1e-6));
    const double m_h = number(light, "effective_mass_kg");
    CHECK(number(light, "simulated_box_speed_mps") / number(heavy, "simulated_box_speed_mps") ==
          doctest::Approx((1.0 + 2.0 / m_h) / (1.0 + 0.4 / m_h)).epsilon(0.05));
  }
}

TEST_CASE(
    "experiment 6 (short), the paper as printed: against the right-mass run eq. 39 holds "
    "with the controller's lambda_h") {
  const auto options = quick_options("mass-error");
  const auto report = hitflux::sim::run_mass_error(options);
  const auto rows = read_csv(report.directory / "mass_error_paper.csv");
  REQUIRE(rows.size() == 2 * 2 * 4);  // robots x masses x the four wrong masses
  int checked = 0;
  for (const Row& r : rows) {
    CAPTURE(r.at("robot"));
    CAPTURE(r.at("true_mass_kg"));
    CAPTURE(r.at("assumed_mass_kg"));
    const double m_o = number(r, "true_mass_kg"), m_k = number(r, "assumed_mass_kg");
    const double lambda_h = number(r, "lambda_h_kg");
    CHECK(number(r, "theory_lambda_h_relative_error") ==
          doctest::Approx((m_k - m_o) / (lambda_h + m_o)).epsilon(1e-4));
    if (r.at("robot") != "iiwa7") continue;
    // The arm's m_h cancels in the ratio of two hits, the commanded (1 + m_k / lambda_h) does not.
    CHECK(std::fabs(number(r, "error_vs_right_mass_run") - (m_k - m_o) / (lambda_h + m_o)) <= 0.01);
    ++checked;
  }
  CHECK(checked == 8);
  const auto repeated = read_csv(report.directory / "mass_error_repetitions.csv");
  CHECK(repeated.size() == 2 * 2 * 5 * 2);  // robots x masses x factors x 2 repetitions
}

TEST_CASE("experiment 8 (inertia QP, short): the QP ends nearer Lambda* than IK") {
  const auto options = quick_options("inertia-qp");
  const auto report = hitflux::sim::run_inertia_qp_path(options);
  check_plots(report);
  const auto rows = read_csv(report.directory / "inertia_qp.csv");
  REQUIRE(rows.size() == 4);  // 1 target x {IK, QP} x 2 robots
  for (std::size_t i = 0; i < rows.size(); i += 2) {
    CAPTURE(rows[i].at("robot"));
    REQUIRE(rows[i].at("controller") == "ik");
    REQUIRE(rows[i + 1].at("controller") == "inertia_qp");
    CHECK(number(rows[i + 1], "initial_stein_divergence") ==
          doctest::Approx(number(rows[i], "initial_stein_divergence")));
    CHECK(number(rows[i + 1], "final_stein_divergence") <
          number(rows[i], "final_stein_divergence"));
    CHECK(number(rows[i], "final_position_error_m") < 0.005);
  }
}

TEST_CASE("experiment 8 (short), the paper as printed: eq. 24 without the task priority") {
  const auto options = quick_options("inertia-qp-paper");
  const auto report = hitflux::sim::run_inertia_qp_path(options);
  const auto ours = read_csv(report.directory / "inertia_qp.csv");
  const auto printed = read_csv(report.directory / "inertia_qp_paper.csv");
  REQUIRE(printed.size() == 2);  // 1 target x 2 robots
  for (std::size_t i = 0; i < printed.size(); ++i) {
    const Row& r = printed[i];
    const Row& qp = ours[2 * i + 1];
    CAPTURE(r.at("robot"));
    REQUIRE(qp.at("controller") == "inertia_qp");
    REQUIRE(qp.at("target") == r.at("target"));
    // The same start, the same target; the columns beside are hitflux's QP and IK.
    CHECK(number(r, "initial_stein_divergence") ==
          doctest::Approx(number(qp, "initial_stein_divergence")));
    CHECK(r.at("hitflux_final_stein_divergence") == qp.at("final_stein_divergence"));
    CHECK(r.at("ik_final_stein_divergence") == ours[2 * i].at("final_stein_divergence"));
    // Eq. 24 as printed still lowers the divergence along the path and reaches x*.
    CHECK(number(r, "final_stein_divergence") < number(r, "initial_stein_divergence"));
    CHECK(number(r, "final_position_error_m") < 0.03);
  }
}

TEST_CASE(
    "experiment 5 (short), the paper as printed beside hitflux: eq. 7 with lambda_h, the push at "
    "the tool's speed") {
  const auto options = quick_options("push-vs-hit");
  const auto report = hitflux::sim::run_push_vs_hit(options);
  check_plots(report);
  const auto rows = read_csv(report.directory / "push_vs_hit_paper.csv");
  REQUIRE(rows.size() == 2 * 2 * 2);  // robots x variants x {hit, push}
  for (const Row& r : rows) {
    CAPTURE(r.at("robot"));
    CAPTURE(r.at("variant"));
    CAPTURE(r.at("case"));
    CHECK(number(r, "paper_flux_mps") == 0.85);
    if (r.at("case") == "push") {
      // The pushed box leaves with the tool.
      CHECK(std::fabs(number(r, "box_speed_mps") / number(r, "tool_speed_mps") - 1.0) <= 0.03);
      continue;
    }
    const double impact =
        r.at("variant") == "hitflux" ? number(r, "effective_mass_kg") : number(r, "lambda_h_kg");
    CHECK(number(r, "achieved_flux_mps") ==
          doctest::Approx(number(r, "tool_speed_mps") / (1.0 + 0.4 / impact)).epsilon(1e-4));
    CHECK(number(r, "lambda_h_kg") >= number(r, "effective_mass_kg"));
    // The hit box leaves faster than the tool (eq. 6 with m_h: (1 + e) m_h / (m_h + m_o) > 1).
    CHECK(number(r, "box_speed_mps") > number(r, "tool_speed_mps"));
  }
}

TEST_CASE(
    "experiment 7 (short), the paper as printed: the tool leaves along h as eq. 6 with m_h says") {
  const auto options = quick_options("interception");
  const auto report = hitflux::sim::run_interception(options);
  const auto rows = read_csv(report.directory / "interception_paper.csv");
  REQUIRE(rows.size() == 2);  // 1 x* x 1 speed x 2 robots
  for (const Row& r : rows) {
    CAPTURE(r.at("robot"));
    // A 2.0 kg box at u meets the arm at rest with effective mass m_h (e = 0.5).
    const double u = number(r, "arrival_speed_mps"), m_h = number(r, "effective_mass_kg");
    const double closed = 1.5 * 2.0 * u / (2.0 + m_h);
    CHECK(number(r, "post_impact_tool_speed_along_h_mps") == doctest::Approx(closed).epsilon(0.02));
    CHECK(number(r, "post_impact_tool_speed_mps") >=
          number(r, "post_impact_tool_speed_along_h_mps"));
    CHECK(number(r, "lambda_h_kg") >= m_h);
  }
}

TEST_CASE(
    "experiment 1 (short): both inertia controllers on lambda_h and on m_h, lambda_h >= m_h") {
  const auto options = quick_options("controller-comparison");
  const auto report = hitflux::sim::run_controller_comparison(options);
  const auto rows = read_csv(report.directory / "controller_comparison.csv");
  REQUIRE(rows.size() == 2 * 5);
  for (const Row& r : rows) {
    CAPTURE(r.at("robot"));
    CAPTURE(r.at("controller"));
    // h^T Lambda h >= (h^T Lambda^-1 h)^-1 for any SPD Lambda (Cauchy-Schwarz).
    CHECK(number(r, "final_lambda_h_kg") >= number(r, "final_effective_mass_kg"));
    if (r.at("controller") == "specific_lambda_h_6kg") {
      CHECK(number(r, "final_lambda_h_kg") == doctest::Approx(6.0).epsilon(0.02));
    }
    if (r.at("controller") == "specific_m_h_6kg") {
      CHECK(number(r, "final_effective_mass_kg") == doctest::Approx(6.0).epsilon(0.02));
    }
  }
  CHECK(report.markdown.find("## The paper as printed beside hitflux (Table I)") !=
        std::string::npos);
}

TEST_CASE("experiment 8's Table II rows, recomputed from the CSV's configurations") {
  using Iiwa14 = hitflux::robots::iiwa14_pybullet::Robot;
  const auto options = quick_options("inertia-qp-table-ii");
  const auto report = hitflux::sim::run_inertia_qp_path(options);
  const auto rows = read_csv(report.directory / "inertia_qp_table_ii.csv");
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].at("controller") == "ik");
  CHECK(rows[1].at("controller") == "inertia_qp");
  // Section VIII-C's Lambda* as printed: symmetric, det < 0.
  Eigen::Matrix3d desired;
  desired << 3.2, 3.07, -0.32, 3.07, 3.0, -0.31, -0.32, -0.31, 0.03;
  CHECK(number(rows[0], "det_desired_kg3") == doctest::Approx(desired.determinant()));
  CHECK(desired.determinant() < 0.0);
  const hitflux::Model<Iiwa14> model;
  hitflux::Data<Iiwa14> data(model);
  for (const Row& r : rows) {
    CAPTURE(r.at("controller"));
    Iiwa14::JointVector q;
    std::stringstream text(r.at("q_rad"));
    for (int i = 0; i < 7; ++i) REQUIRE(static_cast<bool>(text >> q(i)));
    REQUIRE(hitflux::compute_translational_task_inertia(model, data, q) == hitflux::Status::kOk);
    const Eigen::Matrix3d& inertia = data.translational_inertia;
    // Eq. 23 with absolute determinants, from the eigenvalues of each matrix.
    const auto log_abs_det = [](const Eigen::Matrix3d& m) {
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> e(0.5 * (m + m.transpose()));
      return e.eigenvalues().array().abs().log().sum();
    };
    const double g_abs = std::fabs(log_abs_det(0.5 * (desired + inertia)) -
                                   0.5 * (log_abs_det(desired) + log_abs_det(inertia)));
    CHECK(number(r, "stein_abs_determinants") == doctest::Approx(g_abs).epsilon(1e-6));
    // The nearest SPD Lambda*: eq. 23 from the generalised eigenvalues mu_i of (Lambda*, Lambda),
    // g = sum log((1 + mu_i) / 2) - 1/2 log mu_i.
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix3d> gen(
        hitflux::nearest_spd(desired, 0.05), inertia);
    double g_spd = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double mu = gen.eigenvalues()(i);
      g_spd += std::log(0.5 * (1.0 + mu)) - 0.5 * std::log(mu);
    }
    CHECK(number(r, "stein_nearest_spd") == doctest::Approx(g_spd).epsilon(1e-6));
  }
  // Table II's IK value 4.04 with the absolute-determinant convention.
  CHECK(number(rows[0], "stein_abs_determinants") == doctest::Approx(4.04).epsilon(0.01));
  CHECK(number(rows[0], "paper_g") == 4.04);
  CHECK(number(rows[1], "paper_g") == 3.75);
}

TEST_CASE("the joint-motion tally counts faults per robot and keeps the largest ratios") {
  hitflux::sim::ExperimentReport report;
  std::vector<hitflux::sim::Scenario> scenarios(3);
  std::vector<hitflux::sim::HitRun> runs(3);
  scenarios[0].robot = "iiwa7";
  scenarios[1].robot = "iiwa14_pybullet";
  scenarios[2].robot = "iiwa7";
  for (std::size_t k = 0; k < 3; ++k) scenarios[k].source = "hit " + std::to_string(k);
  for (hitflux::sim::HitRun& r : runs) {
    r.summary.acceleration_limits = {10.0, 20.0};
    r.summary.jerk_limits = {500.0, 1000.0};
    r.summary.peak_command_acceleration = {5.0, 5.0};
    r.summary.peak_command_jerk = {100.0, 100.0};
  }
  runs[0].summary.peak_command_acceleration = {12.0, 30.0};  // joint 2: 1.5 a_max
  runs[0].summary.motion_faults = 7;
  runs[0].summary.first_motion_fault = "t = 0.001 s: joint 2 acceleration 30 > limit 20";
  runs[0].summary.max_effort_ratio_before_contact = 0.4;
  runs[2].summary.peak_command_jerk = {900.0, 100.0};  // joint 1: 1.8 j_max
  runs[2].summary.motion_faults = 2;
  runs[2].summary.first_motion_fault = "t = 0.5 s: joint 1 jerk 900 > limit 500";
  runs[2].summary.max_effort_ratio_before_contact = 1.3;
  runs[1].summary.max_effort_ratio_before_contact = 2.0;
  hitflux::sim::tally_joint_motion(report, scenarios, runs);
  REQUIRE(report.joint_motion.size() == 2);
  const hitflux::sim::JointMotionTally& a = report.joint_motion[0];
  CHECK(a.robot == "iiwa7");
  CHECK(a.hits == 2);
  CHECK(a.hits_with_faults == 2);
  CHECK(a.faults == 9);
  CHECK(a.acceleration_ratio == doctest::Approx(1.5));
  CHECK(a.acceleration_joint == 1);
  CHECK(a.peak_acceleration == 30.0);
  CHECK(a.jerk_ratio == doctest::Approx(1.8));
  CHECK(a.jerk_joint == 0);
  CHECK(a.effort_ratio == 1.3);
  // The first hit with a fault, in order, is named with its first fault.
  CHECK(a.first_fault == "hit 0: t = 0.001 s: joint 2 acceleration 30 > limit 20");
  const hitflux::sim::JointMotionTally& b = report.joint_motion[1];
  CHECK(b.robot == "iiwa14_pybullet");
  CHECK(b.hits == 1);
  CHECK(b.hits_with_faults == 0);
  CHECK(b.acceleration_ratio == doctest::Approx(0.5));
  CHECK(b.effort_ratio == 2.0);
  CHECK(b.first_fault.empty());
  // A second batch adds to the same robots' rows.
  hitflux::sim::tally_joint_motion(report, {scenarios[1]}, {runs[0]});
  REQUIRE(report.joint_motion.size() == 2);
  CHECK(report.joint_motion[1].hits == 2);
  CHECK(report.joint_motion[1].faults == 7);
  CHECK(report.joint_motion[1].first_fault ==
        "hit 1: t = 0.001 s: joint 2 acceleration 30 > limit 20");
  CHECK_THROWS_AS(hitflux::sim::tally_joint_motion(report, scenarios, {runs[0]}),
                  std::logic_error);
}

TEST_CASE("the experiment list names all eight and rejects an unknown name") {
  CHECK(hitflux::sim::experiments().size() == 8);
  const bool same =
      hitflux::sim::find_experiment("same-flux").run == &hitflux::sim::run_same_flux_many_places;
  CHECK(same);
  CHECK_THROWS_WITH_AS(hitflux::sim::find_experiment("juggling"), doctest::Contains("juggling"),
                       std::invalid_argument);
}

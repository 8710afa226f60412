// End-to-end hits with the hitting controller in the loop: the box moves along
// +x at the speed eq. 6 predicts from the measured pre-impact flux, and runs
// are byte-identical.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "hitflux/model.hpp"
#include "hitflux/robots/iiwa7.hpp"
#include "hitflux/sim/experiment.hpp"
#include "hitflux/sim/hit_run.hpp"
#include "hitflux/sim/placement.hpp"
#include "hitflux/sim/report.hpp"
#include "hitflux/sim/scenario.hpp"

using Iiwa7 = hitflux::robots::iiwa7::Robot;

namespace {

hitflux::sim::Scenario default_scenario() {
  hitflux::sim::Scenario s =
      hitflux::sim::load_scenario(std::string(HITFLUX_SIM_SCENARIO_DIR) + "/hit_default.toml");
  s.duration = 2.0;
  return s;
}

std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

void log_summary(const std::string& what, const hitflux::sim::HitSummary& s) {
  MESSAGE(what << ": flux " << s.achieved_flux << " m/s (desired " << s.desired_flux
               << "), lambda_h " << s.directional_inertia << " kg, v_h " << s.tool_speed_along_h
               << " m/s; box " << s.simulated_box_speed << " m/s vs eq. 6 " << s.predicted_box_speed
               << " (" << 100.0 * (s.simulated_box_speed / s.predicted_box_speed - 1.0)
               << " %), travel " << s.box_travel << " m; normal-impulse mass "
               << s.normal_effective_mass << " kg, eq. 6 with it " << s.predicted_box_speed_normal
               << " m/s; contact " << 1e3 * s.contact_offset << " mm off the centre line, spin "
               << s.box_spin << " rad/s, normal " << s.contact_normal_angle << " deg");
}

}  // namespace

TEST_CASE("end-to-end hit: the desired flux is reached and the box leaves at the eq. 6 speed") {
  const hitflux::sim::Scenario s = default_scenario();
  REQUIRE(s.striker.shape == hitflux::sim::StrikerSpec::Shape::kSphere);
  const hitflux::sim::HitRun run = hitflux::sim::run_hit<Iiwa7>(s);
  const hitflux::sim::HitSummary& r = run.summary;
  log_summary("default scenario (effective mass)", r);
  REQUIRE(r.contact);
  CHECK(r.controller_failures == 0);
  CHECK(r.contact_offset < 0.002);
  CHECK(r.achieved_flux == doctest::Approx(r.desired_flux).epsilon(0.02));
  // Eq. 6 with the effective mass the controller regulates (frictionless
  // contact: the impulse along h meets 1 / (h^T Lambda_t^-1 h)).
  CHECK(r.simulated_box_speed == doctest::Approx(r.predicted_box_speed).epsilon(0.02));
  const Eigen::Vector3d travel = r.box_end - r.box_start;
  CHECK(travel.x() > 0.02);
  CHECK(std::fabs(travel.y()) < 0.1 * travel.x());
}

TEST_CASE("with limit_motion the default hit keeps the joint limits and the effort before contact") {
  hitflux::sim::Scenario s = default_scenario();
  // Unshaped, the default hit starts with a step in the commanded velocity.
  const hitflux::sim::HitSummary unshaped = hitflux::sim::run_hit<Iiwa7>(s).summary;
  CHECK(unshaped.motion_faults > 0);
  CHECK(unshaped.max_effort_ratio_before_contact > 1.0);
  s.controller.limit_motion = true;
  const hitflux::sim::HitSummary r = hitflux::sim::run_hit<Iiwa7>(s).summary;
  log_summary("default scenario with limit_motion", r);
  MESSAGE("motion faults " << unshaped.motion_faults << " -> " << r.motion_faults
                           << ", max effort ratio before contact "
                           << unshaped.max_effort_ratio_before_contact << " -> "
                           << r.max_effort_ratio_before_contact);
  REQUIRE(r.contact);
  CHECK(r.controller_failures == 0);
  CHECK(r.motion_faults == 0);
  CHECK(r.max_effort_ratio_before_contact <= 1.0);
  for (std::size_t i = 0; i < r.acceleration_limits.size(); ++i) {
    CAPTURE(i + 1);
    CHECK(r.peak_command_acceleration[i] <= r.acceleration_limits[i] * (1.0 + 1e-9));
    CHECK(r.peak_command_jerk[i] <= r.jerk_limits[i] * (1.0 + 1e-9));
  }
  CHECK(r.achieved_flux == doctest::Approx(r.desired_flux).epsilon(0.01));
  CHECK(r.simulated_box_speed == doctest::Approx(r.predicted_box_speed).epsilon(0.02));
}

TEST_CASE("with limit_motion a joint running into its position limit stops before it") {
  // One of experiment 3's paper-as-printed trajectories (its random draws): the elbow is held at
  // its limit and joint 6 swings into its upper limit at 0.5 rad/s while still speeding up. A
  // braking bound that ignores the jerk-limited turn of the acceleration lets the torque loop
  // carry it past the limit, and the command then steps.
  const Eigen::Vector3d box(0.5, 0.2341142066580913, 0.38312907142222791);
  const Eigen::Vector3d start(-0.2, -0.1374623983088834, 0.57472906118425637);
  hitflux::sim::Scenario s = hitflux::sim::scenario_with_box("iiwa7", box, 0.4);
  s.controller.desired_flux = 0.6;
  s.controller.direction = Eigen::Vector3d::UnitX();
  hitflux::sim::use_paper_as_printed(s);
  hitflux::sim::place_tool(s, start);
  s.controller.limit_motion = true;
  const hitflux::sim::HitRun run = hitflux::sim::run_hit<Iiwa7>(s);
  const hitflux::sim::HitSummary& r = run.summary;
  REQUIRE(r.contact);
  const hitflux::Model<Iiwa7> model;
  double closest = INFINITY;  // rad from joint 6's upper limit, before contact
  for (const hitflux::sim::HitSample& p : run.samples) {
    if (p.after_contact) break;
    closest = std::fmin(closest, model.upper_limits()(5) - p.q[5]);
  }
  MESSAGE("joint 6 comes within " << closest * 1e3 << " mrad of its upper limit; motion faults "
                                  << r.motion_faults);
  CHECK(closest > 0.0);
  CHECK(closest < 0.02);  // it does run into the limit
  CHECK(r.motion_faults == 0);
  for (std::size_t i = 0; i < r.jerk_limits.size(); ++i) {
    CAPTURE(i + 1);
    CHECK(r.peak_command_acceleration[i] <= r.acceleration_limits[i] * (1.0 + 1e-9));
    CHECK(r.peak_command_jerk[i] <= r.jerk_limits[i] * (1.0 + 1e-9));
  }
}

TEST_CASE("with the paper's lambda_h as impact inertia, eq. 6 over-predicts the box speed") {
  hitflux::sim::Scenario s = default_scenario();
  s.controller.impact_inertia = hitflux::ImpactInertia::kDirectionalInertia;
  const hitflux::sim::HitRun run = hitflux::sim::run_hit<Iiwa7>(s);
  const hitflux::sim::HitSummary& r = run.summary;
  log_summary("default scenario (lambda_h)", r);
  REQUIRE(r.contact);
  CHECK(r.directional_inertia > 1.05 * r.normal_effective_mass);
  CHECK(r.simulated_box_speed < 0.97 * r.predicted_box_speed);
  CHECK(r.simulated_box_speed == doctest::Approx(r.predicted_box_speed_normal).epsilon(0.02));
}

TEST_CASE("a hit with each DS form: exact speed reaches the flux, eq. 8 as printed hits slow") {
  // The default scenario (box 0.4 m from the tool's start, on its line) under the three forms
  // of hitting_ds.hpp.
  struct Outcome {
    hitflux::HittingDsForm form;
    const char* name;
    hitflux::sim::HitSummary summary;
  };
  std::vector<Outcome> outcomes{{hitflux::HittingDsForm::kExactSpeed, "exact speed", {}},
                                {hitflux::HittingDsForm::kPaper, "paper", {}},
                                {hitflux::HittingDsForm::kConstantSpeed, "constant speed", {}}};
  for (Outcome& o : outcomes) {
    hitflux::sim::Scenario s = default_scenario();
    s.controller.ds_form = o.form;
    o.summary = hitflux::sim::run_hit<Iiwa7>(s).summary;
    log_summary(std::string("DS form ") + o.name, o.summary);
    REQUIRE(o.summary.contact);
    CHECK(o.summary.controller_failures == 0);
    // Whatever the form, the box leaves at the eq. 6 speed of the flux the arm had.
    CHECK(o.summary.simulated_box_speed ==
          doctest::Approx(o.summary.predicted_box_speed).epsilon(0.02));
  }
  const hitflux::sim::HitSummary& exact = outcomes[0].summary;
  const hitflux::sim::HitSummary& paper = outcomes[1].summary;
  const hitflux::sim::HitSummary& constant = outcomes[2].summary;
  CHECK(exact.achieved_flux == doctest::Approx(exact.desired_flux).epsilon(0.02));
  // Eq. 8 reaches the target with alpha < 1: slower than the flux asks for.
  CHECK(paper.achieved_flux < 0.95 * paper.desired_flux);
  // Eq. 8 rescaled to the hitting speed: on the line at the hit, so at the flux speed along h.
  CHECK(constant.achieved_flux == doctest::Approx(constant.desired_flux).epsilon(0.02));
  CHECK(constant.achieved_flux > paper.achieved_flux);
}

TEST_CASE(
    "a perturbed link: Gaussian joint readings of the set deviation, commands a set delay late") {
  hitflux::sim::Scenario s = default_scenario();
  s.perturbation.joint_position_noise = 2e-4;
  s.perturbation.joint_velocity_noise = 3e-2;
  s.perturbation.actuation_delay = 3;
  hitflux::sim::PerturbedLink<Iiwa7> link(s);
  hitflux::RobotState<Iiwa7> truth;
  truth.q = Iiwa7::JointVector::LinSpaced(-0.5, 0.7);
  truth.qd = Iiwa7::JointVector::Constant(0.25);
  constexpr int kDraws = 20000;
  double sum_q = 0.0, sum_q2 = 0.0, sum_qd = 0.0, sum_qd2 = 0.0, beyond_3sd = 0.0;
  for (int k = 0; k < kDraws; ++k) {
    const hitflux::RobotState<Iiwa7> read = link.measured(truth);
    for (int i = 0; i < 7; ++i) {
      const double eq = read.q(i) - truth.q(i), eqd = read.qd(i) - truth.qd(i);
      sum_q += eq;
      sum_q2 += eq * eq;
      sum_qd += eqd;
      sum_qd2 += eqd * eqd;
      beyond_3sd += std::fabs(eq) > 3.0 * 2e-4 ? 1.0 : 0.0;
    }
  }
  const double n = 7.0 * kDraws;
  // Mean within 4 standard errors of zero, sd within 2 %, and the normal tail beyond 3 sd (0.27 %).
  CHECK(std::fabs(sum_q / n) < 4.0 * 2e-4 / std::sqrt(n));
  CHECK(std::fabs(sum_qd / n) < 4.0 * 3e-2 / std::sqrt(n));
  CHECK(std::sqrt(sum_q2 / n) == doctest::Approx(2e-4).epsilon(0.02));
  CHECK(std::sqrt(sum_qd2 / n) == doctest::Approx(3e-2).epsilon(0.02));
  CHECK(beyond_3sd / n == doctest::Approx(0.0027).epsilon(0.25));
  for (int k = 0; k < 10; ++k) {
    const Iiwa7::JointVector sent = Iiwa7::JointVector::Constant(k + 1.0);
    const Iiwa7::JointVector out = link.actuated(sent);
    CAPTURE(k);
    CHECK(out == (k < 3 ? Iiwa7::JointVector::Zero() : Iiwa7::JointVector::Constant(k - 2.0)));
  }
  // No perturbation: the readings and commands pass unchanged.
  hitflux::sim::PerturbedLink<Iiwa7> plain(default_scenario());
  CHECK(plain.measured(truth).q == truth.q);
  CHECK(plain.actuated(truth.qd) == truth.qd);
}

TEST_CASE("a hit with noise and a cycle of delay is repeatable and still reaches its flux") {
  hitflux::sim::Scenario s = default_scenario();
  s.perturbation.joint_position_noise = 1e-4;
  s.perturbation.joint_velocity_noise = 5e-3;
  s.perturbation.actuation_delay = 1;
  const hitflux::sim::HitRun a = hitflux::sim::run_hit<Iiwa7>(s);
  const hitflux::sim::HitRun b = hitflux::sim::run_hit<Iiwa7>(s);
  s.seed += 1;
  const hitflux::sim::HitRun c = hitflux::sim::run_hit<Iiwa7>(s);
  const hitflux::sim::HitRun plain = hitflux::sim::run_hit<Iiwa7>(default_scenario());
  REQUIRE(a.summary.contact);
  REQUIRE(c.summary.contact);
  CHECK(std::memcmp(&a.summary.achieved_flux, &b.summary.achieved_flux, sizeof(double)) == 0);
  CHECK(a.summary.achieved_flux != c.summary.achieved_flux);
  CHECK(a.summary.achieved_flux != plain.summary.achieved_flux);
  CHECK(std::fabs(a.summary.achieved_flux / a.summary.desired_flux - 1.0) < 0.01);
  CHECK(std::fabs(c.summary.achieved_flux / c.summary.desired_flux - 1.0) < 0.01);
  log_summary("noise and one cycle of delay", a.summary);
}

TEST_CASE("two runs of a scenario give byte-identical trajectories") {
  const hitflux::sim::Scenario s = default_scenario();
  const std::filesystem::path dir =
      std::filesystem::path(HITFLUX_TEST_SCRATCH_DIR) / "sim_determinism";
  std::filesystem::create_directories(dir);
  const hitflux::sim::HitRun first = hitflux::sim::run_hit<Iiwa7>(s);
  const hitflux::sim::HitRun second = hitflux::sim::run_hit<Iiwa7>(s);
  hitflux::sim::write_trajectory_csv(first, s.controller.direction, dir / "first.csv");
  hitflux::sim::write_trajectory_csv(second, s.controller.direction, dir / "second.csv");
  const std::string a = file_bytes(dir / "first.csv"), b = file_bytes(dir / "second.csv");
  REQUIRE(first.samples.size() > 100);
  CHECK(a.size() > 10000);
  CHECK(a == b);
  REQUIRE(first.samples.size() == second.samples.size());
  CHECK(std::memcmp(&first.summary.simulated_box_speed, &second.summary.simulated_box_speed,
                    sizeof(double)) == 0);
  log_summary("default scenario, determinism", first.summary);
}

TEST_CASE("a flat block kept square to h meets the box on its centre line; without, an edge") {
  hitflux::sim::Scenario s =
      hitflux::sim::load_scenario(std::string(HITFLUX_SIM_SCENARIO_DIR) + "/hit_block.toml");
  REQUIRE(s.striker.face_axis.has_value());
  s.duration = 2.0;
  const hitflux::sim::HitRun square = hitflux::sim::run_hit<Iiwa7>(s);
  log_summary("block striker, face kept square", square.summary);
  const hitflux::sim::HitSummary& h = square.summary;
  REQUIRE(h.contact);
  // One contact of the whole face, on the box's centre line, no spin, eq. 6 and the flux.
  CHECK(h.contact_offset <= 0.002);
  CHECK(h.contact_events == 1);
  CHECK(h.box_spin <= 0.5);
  CHECK(std::fabs(h.simulated_box_speed / h.predicted_box_speed - 1.0) <= 0.01);
  CHECK(std::fabs(h.achieved_flux / h.desired_flux - 1.0) <= 0.01);
  // Aligned from the moment the tool joins the hitting line through contact (1 degree).
  REQUIRE(!std::isnan(h.face_misalignment_on_line));
  CHECK(h.face_misalignment_on_line <= 0.0175);
  CHECK(h.face_misalignment_at_contact <= 0.0175);

  s.striker.face_axis.reset();  // the same hit, the tool position controlled only
  const hitflux::sim::HitRun tilted = hitflux::sim::run_hit<Iiwa7>(s);
  log_summary("block striker, orientation free", tilted.summary);
  REQUIRE(tilted.summary.contact);
  CHECK(tilted.summary.contact_offset > 0.005);
  CHECK(tilted.summary.box_spin > 1.0);
  CHECK(tilted.summary.simulated_box_speed / tilted.summary.predicted_box_speed < 0.9);
}

TEST_CASE("a flat block from the planner's square start meets the box square; turned slowly, "
          "with its leading edge") {
  // Experiment 4's heavier box at its higher flux on the iiwa7.
  hitflux::sim::Scenario s =
      hitflux::sim::scenario_with_box("iiwa7", Eigen::Vector3d(0.55, 0.3, 0.3), 2.0);
  s.controller.desired_flux = 0.5;
  s.controller.direction = Eigen::Vector3d::UnitX();
  hitflux::sim::use_flat_striker(s);
  hitflux::PlacementPlan<Iiwa7> plan;
  s = hitflux::sim::planned_flux_hit<Iiwa7>(s, s.controller.desired_flux, 30, plan);
  const hitflux::sim::HitSummary square = hitflux::sim::run_hit<Iiwa7>(s).summary;
  log_summary("planned flat hit, default face rate", square);
  MESSAGE("face angle at contact " << square.face_misalignment_at_contact * 180.0 / std::numbers::pi
                                   << " deg, contact " << 1e3 * square.contact_offset
                                   << " mm off the centre line, spin " << square.box_spin
                                   << " rad/s");
  REQUIRE(square.contact);
  CHECK(square.face_misalignment_at_contact <= 0.1 * std::numbers::pi / 180.0);
  // The whole face in one contact, the box at eq. 6 (the bounds leave room for another
  // compiler's rounding).
  CHECK(square.contact_offset <= 0.003);
  CHECK(square.contact_events == 1);
  CHECK(square.box_spin <= 1.0);
  CHECK(std::fabs(square.simulated_box_speed / square.predicted_box_speed - 1.0) <= 0.01);

  // Turned four times slower, the face is still tilted by tenths of a degree at contact: the
  // block's leading edge meets the box, off its centre line, and spins it.
  s.controller.face_alignment_rate = hitflux::kDefaultFaceAlignmentRate / 4.0;
  const hitflux::sim::HitSummary slow = hitflux::sim::run_hit<Iiwa7>(s).summary;
  MESSAGE("turned at " << s.controller.face_alignment_rate << " 1/s: face angle at contact "
                       << slow.face_misalignment_at_contact * 180.0 / std::numbers::pi
                       << " deg, contact " << 1e3 * slow.contact_offset
                       << " mm off the centre line, spin " << slow.box_spin << " rad/s");
  REQUIRE(slow.contact);
  CHECK(slow.face_misalignment_at_contact > 0.3 * std::numbers::pi / 180.0);
  CHECK(slow.contact_offset > 0.02);
  CHECK(slow.box_spin > 1.0);
}

TEST_CASE("a face a hundredth of a degree off square meets the box with the whole face") {
  // Experiment 3's box at (y, z) = (0.4, 0.2) m: the first step that detects the contact
  // penetrates 0.01 mm, less than the face's tilt across it, and ODE's box-box test alone returns
  // one corner (the box then left 42 mm off its centre line, spinning at 6 rad/s).
  hitflux::sim::Scenario s =
      hitflux::sim::scenario_with_box("iiwa7", {hitflux::sim::kSameFluxBoxX, 0.4, 0.2}, 0.4);
  s.controller.desired_flux = 0.6;
  s.controller.direction = Eigen::Vector3d::UnitX();
  hitflux::sim::use_flat_striker(s);
  hitflux::sim::place_tool_square(
      s, Eigen::Vector3d(hitflux::sim::kSameFluxFlatContactX - 0.1, 0.5, 0.2));
  const hitflux::sim::HitSummary h = hitflux::sim::run_hit<Iiwa7>(s).summary;
  log_summary("flat hit, face nearly square", h);
  REQUIRE(h.contact);
  const double face_degrees = h.face_misalignment_at_contact * 180.0 / std::numbers::pi;
  MESSAGE("face angle at contact " << face_degrees << " deg, contact "
                                   << 1e3 * h.contact_offset << " mm off the centre line, spin "
                                   << h.box_spin << " rad/s");
  CHECK(face_degrees > 0.005);
  CHECK(face_degrees < 0.05);
  CHECK(h.contact_offset <= 0.003);
  CHECK(h.contact_events == 1);
  CHECK(h.box_spin <= 1.0);
  CHECK(std::fabs(h.simulated_box_speed / h.predicted_box_speed - 1.0) <= 0.01);
}

TEST_CASE("velocity-motor actuation hits too") {
  hitflux::sim::Scenario s = default_scenario();
  s.actuation = hitflux::sim::Actuation::kVelocityMotors;
  const hitflux::sim::HitRun run = hitflux::sim::run_hit<Iiwa7>(s);
  log_summary("velocity motors, sphere striker", run.summary);
  REQUIRE(run.summary.contact);
  CHECK(run.summary.box_end.x() - run.summary.box_start.x() > 0.02);
}

TEST_CASE("the trajectory plot is written as a non-empty PNG") {
  const hitflux::sim::Scenario s = default_scenario();
  const hitflux::sim::HitRun run = hitflux::sim::run_hit<Iiwa7>(s);
  const std::filesystem::path dir = std::filesystem::path(HITFLUX_TEST_SCRATCH_DIR) / "sim_plot";
  std::filesystem::create_directories(dir);
  std::filesystem::remove(dir / "hit.png");
  hitflux::sim::write_trajectory_csv(run, s.controller.direction, dir / "hit.csv");
  const std::string error =
      hitflux::sim::plot_trajectory(dir / "hit.csv", run.summary, dir / "hit.png");
  CHECK(error.empty());
  const std::string png = file_bytes(dir / "hit.png");
  REQUIRE(png.size() > 1000);
  CHECK(png.substr(0, 8) == std::string("\x89PNG\r\n\x1a\n", 8));
}

// hitflux-sim: the simulated hitting demo, the paper's experiments, replays and the robot link.
// - `hit` runs a simulated hit (ODE, sim/scenarios/hit_default.toml unless
//   --scenario says otherwise): the arm reaches the box on the hitting line
//   with the flux the controller regulates (eq. 7), the box leaves at the
//   speed eq. 6 predicts; it prints progress, writes the trajectory CSV and a
//   PNG plot to --output (hitflux-out/), and ends with the summary table.
// - `model` prints what the generated models say at a sample configuration:
//   tool point, translational task-space inertia Lambda_t (eq. 12),
//   directional inertia lambda_h along +x (eq. 3), its gradient, and the
//   end-effector speed that gives a desired hitting flux (eq. 22).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hitflux/flux.hpp"
#include "hitflux/model.hpp"
#include "hitflux/sim/data_files.hpp"
#include "hitflux/sim/experiment.hpp"
#include "hitflux/sim/hit_run.hpp"
#include "hitflux/sim/replay.hpp"
#include "hitflux/sim/report.hpp"
#include "hitflux/sim/robot_link.hpp"
#include "hitflux/sim/scenario.hpp"
#include "hitflux/sim/shipped_robots.hpp"
#include "hitflux/version.hpp"

namespace {

/// The sample configuration of `model`: (0, 0.7, 0, -1.4, 0, 0.9, 0) rad, as many entries as the
/// robot has joints (zeros past the seventh), each clamped into its joint's limits.
template <class Robot>
typename Robot::JointVector sample_configuration() {
  const double sample[7] = {0.0, 0.7, 0.0, -1.4, 0.0, 0.9, 0.0};
  typename Robot::JointVector q;
  for (int i = 0; i < Robot::kDof; ++i) {
    const auto& joint = Robot::chain().joints[static_cast<std::size_t>(i)];
    q(i) = std::clamp(i < 7 ? sample[i] : 0.0, joint.lower, joint.upper);
  }
  return q;
}

std::string experiment_robot_names() {
  std::string out;
  for (const std::string& robot : hitflux::sim::experiment_robots()) {
    out += (out.empty() ? "" : ", ") + robot;
  }
  return out;
}

template <class Robot>
int report(const typename Robot::JointVector& q, double object_mass, double desired_flux) {
  hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  const Eigen::Vector3d h = Eigen::Vector3d::UnitX();
  const hitflux::Status s = hitflux::compute_directional_inertia_gradient(model, data, q, h);
  std::printf("\n== %s (%d DoF, URDF SHA-256 %.12s...)\n", Robot::kName.data(), Robot::kDof,
              Robot::kUrdfSha256.data());
  if (hitflux::failed(s)) {
    std::printf("model evaluation failed: %s\n", hitflux::message(s).data());
    return 1;
  }
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  Robot::tool_pose(q, R, p);
  std::printf("q (rad)            :");
  for (int i = 0; i < Robot::kDof; ++i) std::printf(" %7.3f", q(i));
  std::printf("\ntool point (m)     : %7.4f %7.4f %7.4f\n", p.x(), p.y(), p.z());
  std::printf("Lambda_t (kg)      :");
  for (int r = 0; r < 3; ++r) {
    std::printf("%s[%8.4f %8.4f %8.4f]\n", r ? "                     " : " ",
                data.translational_inertia(r, 0), data.translational_inertia(r, 1),
                data.translational_inertia(r, 2));
  }
  const double lambda_h = data.directional_inertia;
  std::printf("lambda_h along +x  : %.4f kg\n", lambda_h);
  std::printf("d lambda_h / dq    :");
  for (int i = 0; i < Robot::kDof; ++i) std::printf(" %7.3f", data.directional_inertia_gradient(i));
  const double speed = hitflux::hitting_speed_for_flux(lambda_h, object_mass, desired_flux);
  std::printf(" kg/rad\nflux %.2f m/s on a %.2f kg box needs |v_ee| = %.4f m/s (eq. 22)\n",
              desired_flux, object_mass, speed);
  std::printf("post-impact box speed: %.4f m/s (e = 0) to %.4f m/s (e = 1) (eq. 6)\n",
              hitflux::post_impact_object_speed(desired_flux, 0.0),
              hitflux::post_impact_object_speed(desired_flux, 1.0));
  return 0;
}

template <class Robot>
int hit(const hitflux::sim::Scenario& scenario, const std::filesystem::path& output) {
  std::printf(
      "hitflux %s: simulated hit, %s, box %.2f kg (e = %.2f, mu = %.2f), desired flux %.2f m/s "
      "along "
      "(%.2f, %.2f, %.2f), %s mode, control %.0f Hz, physics step %.3g ms\n",
      hitflux::version().data(), scenario.robot.c_str(), scenario.target_box().mass,
      scenario.target_box().restitution, scenario.target_box().friction,
      scenario.controller.desired_flux, scenario.controller.direction.x(),
      scenario.controller.direction.y(), scenario.controller.direction.z(),
      scenario.actuation == hitflux::sim::Actuation::kTorque ? "torque" : "velocity-motor",
      scenario.control_rate, 1e3 * scenario.physics_step());
  std::printf("scenario: %s\n", scenario.source.c_str());
  const hitflux::sim::HitRun run = hitflux::sim::run_hit<Robot>(scenario, stdout);
  std::filesystem::create_directories(output);
  const std::filesystem::path csv = output / "hit_trajectory.csv";
  const std::filesystem::path png = output / "hit_trajectory.png";
  hitflux::sim::write_trajectory_csv(run, scenario.controller.direction, csv);
  const std::string plot_error = hitflux::sim::plot_trajectory(csv, run.summary, png);
  hitflux::sim::print_summary(stdout, scenario, run.summary);
  const std::filesystem::path replay = output / "hit.replay.json";
  const hitflux::sim::ReplayData replay_data = hitflux::sim::make_replay<Robot>(scenario, run);
  hitflux::sim::write_replay(replay_data, replay);
  std::printf("\ntrajectory CSV: %s\n", csv.c_str());
  std::printf("replay        : %s\n", replay.c_str());
  if (hitflux::sim::viewer_built()) {
    const std::filesystem::path html = output / "hit_viewer.html";
    hitflux::sim::write_viewer_page(html, {hitflux::sim::replay_json(replay_data)});
    std::printf("viewer (HTML) : %s (open it in a browser; works offline)\n", html.c_str());
  } else {
    std::printf("viewer (HTML) : not written: this build has no replay viewer "
                "(configure with -DHITFLUX_BUILD_VIEWER=ON)\n");
  }
  if (plot_error.empty()) {
    std::printf("plot (PNG)    : %s\n", png.c_str());
  } else {
    std::printf("plot          : not written: %s\n", plot_error.c_str());
  }
  return run.summary.contact ? 0 : 1;
}

int hit_command(int argc, char** argv) {
  std::filesystem::path scenario_path = hitflux::sim::scenario_directory() / "hit_default.toml";
  std::filesystem::path output = "hitflux-out";
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if ((arg == "--scenario" || arg == "--output") && i + 1 < argc) {
      (arg == "--scenario" ? scenario_path : output) = argv[++i];
    } else {
      std::fprintf(stderr, "hitflux-sim hit: unknown or incomplete option '%s' (try --help)\n",
                   arg.c_str());
      return 2;
    }
  }
  try {
    const hitflux::sim::Scenario scenario = hitflux::sim::load_scenario(scenario_path);
    return hitflux::sim::with_robot(scenario.robot, [&]<class Robot>(std::type_identity<Robot>) {
      return hit<Robot>(scenario, output);
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hitflux-sim hit: %s\n", e.what());
    return 1;
  }
}

/// `view`: the offline HTML viewer for one or two replay files (side by side).
int view_command(int argc, char** argv) {
  std::vector<std::filesystem::path> replays;
  std::filesystem::path output;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--output" && i + 1 < argc) {
      output = argv[++i];
    } else if (!arg.empty() && arg[0] != '-') {
      replays.emplace_back(arg);
    } else {
      std::fprintf(stderr, "hitflux-sim view: unknown or incomplete option '%s' (try --help)\n",
                   arg.c_str());
      return 2;
    }
  }
  if (replays.empty() || replays.size() > 2) {
    std::fprintf(stderr,
                 "hitflux-sim view: give one replay file, or two for side by side (got %zu)\n",
                 replays.size());
    return 2;
  }
  try {
    std::vector<std::string> texts;
    for (const std::filesystem::path& path : replays) {
      std::ifstream in(path, std::ios::binary);
      if (!in) throw std::runtime_error("cannot read replay " + path.string());
      std::ostringstream text;
      text << in.rdbuf();
      if (text.str().find("\"format\": \"hitflux-replay\"") == std::string::npos) {
        throw std::runtime_error(path.string() +
                                 " is not a hitflux replay file (no \"format\": "
                                 "\"hitflux-replay\")");
      }
      texts.push_back(text.str());
    }
    if (output.empty()) {
      output = replays.front();
      output.replace_extension(".html");
      if (replays.size() == 2) {
        output.replace_filename(replays[0].stem().string() + "_vs_" + replays[1].stem().string() +
                                ".html");
      }
    }
    hitflux::sim::write_viewer_page(output, texts);
    std::printf("%s\n", std::filesystem::absolute(output).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hitflux-sim view: %s\n", e.what());
    return 1;
  }
}

/// `link`: the hit through the robot-link emulator and the RT client (two
/// processes, loopback UDP), against the same scenario in-process.
int link_command(int argc, char** argv) {
  std::filesystem::path scenario_path = hitflux::sim::scenario_directory() / "hit_default.toml";
  hitflux::sim::LinkOptions options;
  options.client_rt.lock_memory = true;
  options.client_rt.stack_prefault_bytes = std::size_t{256} * 1024;
  double tolerance = -1.0;
  bool virtual_clock = false;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    auto number = [&](long lo, long hi) {
      const std::string v = argv[++i];
      char* end = nullptr;
      const long x = std::strtol(v.c_str(), &end, 10);
      if (end == v.c_str() || *end != '\0' || x < lo || x > hi) {
        throw std::invalid_argument(arg + ": expected an integer in [" + std::to_string(lo) + ", " +
                                    std::to_string(hi) + "], got '" + v + "'");
      }
      return x;
    };
    try {
      if (arg == "--scenario" && has_value) {
        scenario_path = argv[++i];
      } else if (arg == "--cycles" && has_value) {
        options.cycles = number(1, 100'000'000);
      } else if (arg == "--port" && has_value) {
        options.robot_port = static_cast<std::uint16_t>(number(1, 65534));
        options.client_port = static_cast<std::uint16_t>(options.robot_port + 1);
      } else if (arg == "--priority" && has_value) {
        options.client_rt.fifo_priority = static_cast<int>(number(0, 99));
      } else if (arg == "--cpu" && has_value) {
        options.client_rt.cpu = static_cast<int>(number(-1, 1023));
      } else if (arg == "--robot-priority" && has_value) {
        options.robot_priority = static_cast<int>(number(0, 99));
      } else if (arg == "--robot-cpu" && has_value) {
        options.robot_cpu = static_cast<int>(number(-1, 1023));
      } else if (arg == "--torque") {
        options.mode = hitflux::port::ClientCommandMode::kTorque;
      } else if (arg == "--virtual") {
        virtual_clock = true;
      } else if (arg == "--no-direct") {
        options.direct = false;
      } else if (arg == "--no-quality-abort") {
        options.quality_abort = false;
      } else if (arg == "--require-flux-within" && has_value) {
        tolerance = std::strtod(argv[++i], nullptr);
      } else {
        std::fprintf(stderr, "hitflux-sim link: unknown or incomplete option '%s' (try --help)\n",
                     arg.c_str());
        return 2;
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "hitflux-sim link: %s\n", e.what());
      return 2;
    }
  }
  try {
    const hitflux::sim::Scenario scenario = hitflux::sim::load_scenario(scenario_path);
    std::printf("hitflux-sim link: %s through the robot-link emulator (%s, %g Hz) and the %s\n",
                scenario_path.string().c_str(), virtual_clock ? "virtual clock" : "UDP",
                1.0 / scenario.control_period(),
                virtual_clock ? "controller cycle in this process" : "RT client");
    std::fflush(stdout);
    const hitflux::sim::LinkResult r = virtual_clock
                                           ? hitflux::sim::run_virtual_link(scenario, options)
                                           : hitflux::sim::run_link(scenario, options);
    hitflux::sim::print_link_result(stdout, scenario, options, r);
    if (r.client_exit != 0) {
      std::fprintf(stderr, "hitflux-sim link: the client exited with %d\n", r.client_exit);
      return 1;
    }
    if (tolerance >= 0.0 && r.direct) {
      const double e = std::fabs(r.link.achieved_flux - r.direct->achieved_flux) /
                       std::fabs(r.direct->achieved_flux);
      if (!(e <= tolerance)) {
        std::fprintf(stderr, "hitflux-sim link: achieved flux differs by %.3f %% (> %.3f %%)\n",
                     100.0 * e, 100.0 * tolerance);
        return 1;
      }
    }
    return r.link.contact ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hitflux-sim link: %s\n", e.what());
    return 1;
  }
}

/// `experiments` (all eight) or one experiment by name.
int experiment_command(int argc, char** argv) {
  const std::string command = argv[1];
  hitflux::sim::ExperimentOptions options;
  options.output = "hitflux-out/experiments";
  options.progress = stdout;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--output" && has_value) {
      options.output = argv[++i];
    } else if (arg == "--robot" && has_value) {
      options.robots = {argv[++i]};
    } else if (arg == "--threads" && has_value) {
      const long n = std::strtol(argv[++i], nullptr, 10);
      if (n < 0 || n > 256) {
        std::fprintf(stderr, "hitflux-sim %s: --threads must be in [0, 256]\n", command.c_str());
        return 2;
      }
      options.threads = static_cast<unsigned>(n);
    } else if (arg == "--quick") {
      options.quick = true;
    } else if (arg == "--limit-motion") {
      options.limit_motion = true;
    } else {
      std::fprintf(stderr, "hitflux-sim %s: unknown or incomplete option '%s' (try --help)\n",
                   command.c_str(), arg.c_str());
      return 2;
    }
  }
  try {
    std::vector<const hitflux::sim::ExperimentEntry*> selected;
    if (command == "experiments") {
      for (const auto& e : hitflux::sim::experiments()) selected.push_back(&e);
    } else {
      selected.push_back(&hitflux::sim::find_experiment(command));
    }
    std::string robot_names;
    for (const std::string& robot : options.robots) {
      hitflux::sim::with_robot(robot, [](auto) { return 0; });
      robot_names += (robot_names.empty() ? "" : ", ") + robot;
    }
    std::printf("hitflux %s: %zu experiment(s) on %s, %u worker thread(s), output %s%s%s\n",
                hitflux::version().data(), selected.size(), robot_names.c_str(),
                hitflux::sim::worker_count(options.threads), options.output.c_str(),
                options.quick ? " (quick)" : "",
                options.limit_motion ? " (limit_motion on in every hit)" : "");
    std::string index = "# hitflux experiments\n\n";
    int unmet = 0;
    const auto start_all = std::chrono::steady_clock::now();
    for (const auto* e : selected) {
      std::printf("\n== %s\n", e->title.data());
      std::fflush(stdout);
      const auto start = std::chrono::steady_clock::now();
      const hitflux::sim::ExperimentReport report = e->run(options);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      for (const auto& t : report.targets) {
        std::printf("  [%s] %-16s %s: %s\n", t.met ? " met " : "UNMET", t.robot.c_str(),
                    t.what.c_str(), t.measured.c_str());
        if (!t.met) ++unmet;
      }
      for (const auto& m : report.joint_motion) {
        std::printf("  joint motion before contact, %s: %d of %d hits with a motion fault (%ld "
                    "command steps); peak |qdd| %.4g rad/s^2 (joint %d, limit %.4g), peak |jerk| "
                    "%.4g rad/s^3 (joint %d, limit %.4g); max effort ratio %.3f\n",
                    m.robot.c_str(), m.hits_with_faults, m.hits, m.faults, m.peak_acceleration,
                    m.acceleration_joint + 1, m.acceleration_limit, m.peak_jerk, m.jerk_joint + 1,
                    m.jerk_limit, m.effort_ratio);
        if (!m.first_fault.empty()) std::printf("    first fault: %s\n", m.first_fault.c_str());
      }
      for (const auto& p : report.problems) std::printf("  problem: %s\n", p.c_str());
      std::printf("  %zu files in %s (%.1f s wall)\n", report.files.size(),
                  report.directory.c_str(), seconds);
      index += report.markdown + "\n";
    }
    if (selected.size() > 1) {
      const std::filesystem::path path = options.output / "experiments.md";
      std::FILE* f = std::fopen(path.c_str(), "w");
      if (f == nullptr || std::fputs(index.c_str(), f) < 0 || std::fclose(f) != 0) {
        throw std::runtime_error("cannot write " + path.string());
      }
      std::printf("\nall summaries: %s\n", path.c_str());
    }
    std::printf(
        "%d target(s) unmet; %.1f s wall in all\n", unmet,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_all).count());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hitflux-sim %s: %s\n", command.c_str(), e.what());
    return 1;
  }
}

}  // namespace

static int run(int argc, char** argv) {
  const std::string command = argc > 1 ? argv[1] : "model";
  if (command == "--help" || command == "-h") {
    std::printf(
        "usage: hitflux-sim [model | hit [--scenario FILE] [--output DIR] | EXPERIMENT [options]]\n"
        "  model  print the generated models' task-space inertia and flux figures at a sample "
        "configuration\n"
        "  hit    simulate a hit in ODE (default scenario %s/hit_default.toml, output "
        "hitflux-out/):\n"
        "         progress, a summary table, the trajectory CSV and a PNG plot\n"
        "  experiments | controller-comparison | flux-sweep | same-flux | two-masses | "
        "push-vs-hit\n"
        "         | mass-error | interception | inertia-qp   [--output DIR] [--robot NAME]\n"
        "         [--threads N] [--quick] [--limit-motion]\n"
        "         the paper's experiments (all, or one) on each robot with a shipped base "
        "scenario\n"
        "         (%s): CSV, PNG\n"
        "         and a Markdown summary per experiment under hitflux-out/experiments/;\n"
        "         --limit-motion: every hit with the controller's limit_motion on\n"
        "  link   [--scenario FILE] [--cycles K] [--port P] [--priority P] [--cpu C]\n"
        "         [--robot-priority P] [--robot-cpu C] [--torque] [--no-direct]\n"
        "         [--no-quality-abort]\n"
        "         [--require-flux-within FRACTION] [--virtual]\n"
        "         the hit through the robot-link emulator (this process, ODE at the control\n"
        "         rate) and the RT client (a forked process: controller + safety guard under\n"
        "         the real-time runner) over loopback UDP, against the same scenario\n"
        "         in-process; prints both and the client's latency statistics. --virtual:\n"
        "         emulator, link and controller cycle in this process on a virtual clock\n"
        "         (deterministic, no latency figures)\n",
        hitflux::sim::scenario_directory().c_str(), experiment_robot_names().c_str());
    return 0;
  }
  if (command == "hit") return hit_command(argc, argv);
  if (command == "link") return link_command(argc, argv);
  if (command == "view") return view_command(argc, argv);
  if (command == "experiments") return experiment_command(argc, argv);
  for (const auto& e : hitflux::sim::experiments()) {
    if (command == e.name) return experiment_command(argc, argv);
  }
  if (command != "model") {
    std::fprintf(stderr, "hitflux-sim: unknown command '%s' (try --help)\n", command.c_str());
    return 2;
  }
  const double object_mass = 0.4;
  const double desired_flux = 0.6;
  std::printf("hitflux %s: model figures, box %.1f kg, desired flux %.1f m/s along +x\n",
              hitflux::version().data(), object_mass, desired_flux);
  int status = 0;
  for (const std::string& name : hitflux::sim::ShippedRobots::name_list()) {
    status |= hitflux::sim::with_robot(name, [&]<class Robot>(std::type_identity<Robot>) {
      return report<Robot>(sample_configuration<Robot>(), object_mass, desired_flux);
    });
  }
  return status;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hitflux-sim: error: %s\n", e.what());
    return 1;
  }
}

#include "hitflux/sim/experiment.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <numbers>
#include <random>
#include <utility>

#include "hitflux/sim/data_files.hpp"
#include "hitflux/sim/replay.hpp"

namespace hitflux::sim {

const std::vector<ExperimentEntry>& experiments() {
  static const std::vector<ExperimentEntry> list{
      {"controller-comparison", "1. Controller comparison (Table I, Fig. 8a)",
       run_controller_comparison},
      {"flux-sweep", "2. Flux sweep (Table VIII, Fig. 8b)", run_flux_sweep},
      {"same-flux", "3. Same flux from many places (Fig. 8c)", run_same_flux_many_places},
      {"two-masses", "4. Two masses: same flux vs same speed (Tables V, IX, Fig. 13)",
       run_two_masses},
      {"push-vs-hit", "5. Push and release vs hit (Table IV)", run_push_vs_hit},
      {"mass-error", "6. Mass-error sensitivity (Tables VI, VII)", run_mass_error},
      {"interception", "7. Interception (Figs. 14, 15)", run_interception},
      {"inertia-qp", "8. Inertia QP toward a desired inertia (Table II, Fig. 16)",
       run_inertia_qp_path},
  };
  return list;
}

const ExperimentEntry& find_experiment(std::string_view name) {
  std::string known;
  for (const ExperimentEntry& e : experiments()) {
    if (e.name == name) return e;
    known += (known.empty() ? "" : ", ") + std::string(e.name);
  }
  throw std::invalid_argument("no experiment '" + std::string(name) + "' (known: " + known + ")");
}

unsigned worker_count(unsigned requested) {
  if (requested > 0) return requested;
  return std::max(1u, std::thread::hardware_concurrency());
}

std::vector<HitRun> run_scenarios(const std::vector<Scenario>& scenarios,
                                  const ExperimentOptions& options, bool keep_samples,
                                  const std::filesystem::path& replays) {
  if (!replays.empty()) {
    // One replay file per run: two runs of one name would race for it.
    std::map<std::string, std::string> writers;
    for (const Scenario& s : scenarios) {
      const std::string name = replay_file_name(s.source);
      const auto [it, inserted] = writers.emplace(name, s.source);
      if (!inserted) {
        throw std::invalid_argument("scenarios '" + it->second + "' and '" + s.source +
                                    "' would both write the replay " + name + ".replay.json");
      }
    }
  }
  std::atomic<std::size_t> done{0};
  return parallel_map(scenarios.size(), options.threads, [&](std::size_t i) {
    HitRun run;
    try {
      run = with_robot(scenarios[i].robot, [&]<class Robot>(std::type_identity<Robot>) {
        if (!options.limit_motion) return run_hit<Robot>(scenarios[i]);
        Scenario shaped = scenarios[i];
        shaped.controller.limit_motion = true;
        return run_hit<Robot>(shaped);
      });
    } catch (const std::runtime_error& e) {
      // An ODE error ends this run only; the experiment reports it.
      run = HitRun{};
      run.summary.simulator_error = e.what();
    }
    if (!replays.empty() && !run.samples.empty()) {
      write_replay(scenarios[i], run,
                   replays / (replay_file_name(scenarios[i].source) + ".replay.json"));
    }
    if (!keep_samples) {
      run.samples.clear();
      run.samples.shrink_to_fit();
    }
    const std::size_t finished = ++done;
    if (options.progress != nullptr &&
        (finished == scenarios.size() ||
         finished % std::max<std::size_t>(1, scenarios.size() / 8) == 0)) {
      std::fprintf(options.progress, "    %zu / %zu runs done\n", finished, scenarios.size());
      std::fflush(options.progress);
    }
    return run;
  });
}

namespace {

std::filesystem::path base_scenario_file(const std::string& robot) {
  const std::filesystem::path own = scenario_directory() / ("hit_" + robot + ".toml");
  return std::filesystem::exists(own) ? own : scenario_directory() / "hit_default.toml";
}

}  // namespace

const std::vector<std::string>& experiment_robots() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    std::string default_robot;
    try {
      default_robot = load_scenario(scenario_directory() / "hit_default.toml").robot;
    } catch (const std::invalid_argument&) {
      // No default scenario: only robots with their own hit_<robot>.toml.
    }
    for (const std::string& name : ShippedRobots::name_list()) {
      if (name == default_robot ||
          std::filesystem::exists(scenario_directory() / ("hit_" + name + ".toml"))) {
        out.push_back(name);
      }
    }
    return out;
  }();
  return names;
}

Scenario base_scenario(const std::string& robot) {
  const std::filesystem::path file = base_scenario_file(robot);
  Scenario s = load_scenario(file);
  if (s.robot != robot) {
    throw std::invalid_argument(file.string() + ": robot '" + s.robot + "', expected '" + robot +
                                "'");
  }
  return s;
}

TableSpec table_under(const BoxSpec& box, double behind, double length, double width) {
  TableSpec t;
  t.size = {length, width, 0.05};
  const double rear = box.position.x() - 0.5 * box.size.x() - behind;
  t.position = {rear + 0.5 * length, box.position.y(),
                box.position.z() - 0.5 * box.size.z() - 0.5 * t.size.z()};
  return t;
}

Scenario scenario_with_box(const std::string& robot, const Eigen::Vector3d& centre, double mass,
                           const Eigen::Vector3d& size) {
  Scenario s = base_scenario(robot);
  BoxSpec box = s.target_box();
  box.position = centre;
  box.size = size;
  box.mass = mass;
  s.boxes = {box};
  s.controller.target_box = 0;
  s.controller.object_mass = mass;
  s.table = table_under(box);
  // Long enough for the slowest hit from 0.7 m away; the arm stops at the
  // contact point so that it never pushes the box it has just hit.
  s.duration = 8.0;
  s.controller.post_impact_distance = 0.0;
  return s;
}

void place_tool(Scenario& s, const Eigen::Vector3d& x) {
  with_robot(s.robot, [&]<class Robot>(std::type_identity<Robot>) {
    auto q = position_ik<Robot>(joint_vector<Robot>(s.controller.initial_q), x);
    if constexpr (Robot::kDof == 7) {
      // Fallback seeds for points near the base (elbow folded either way,
      // arm raised): the scenario's seed alone misses some reachable points.
      static const double kSeeds[3][7] = {{0.0, 0.3, 0.0, -2.0, 0.0, 1.8, 0.0},
                                          {0.5, -0.3, 0.0, 2.0, 0.0, -1.8, 0.0},
                                          {0.0, 0.8, 0.0, -1.0, 0.0, 1.0, 0.0}};
      for (int k = 0; k < 3 && !q; ++k) {
        q = position_ik<Robot>(Eigen::Map<const typename Robot::JointVector>(kSeeds[k]), x);
      }
    }
    if (!q) {
      throw std::invalid_argument(s.source + ": no configuration of " + s.robot +
                                  " puts the tool at (" + cell(x.x()) + ", " + cell(x.y()) + ", " +
                                  cell(x.z()) + ") m within the joint limits");
    }
    s.controller.initial_q.assign(q->data(), q->data() + Robot::kDof);
  });
}

void use_paper_as_printed(Scenario& s) {
  s.controller.impact_inertia = ImpactInertia::kDirectionalInertia;
  s.controller.ds_form = HittingDsForm::kPaper;
  s.controller.sigma = kPaperSigma;
  s.controller.qp_task_priority = false;
  s.source += " paper as printed";
}

Scenario as_printed_from(Scenario s, const Eigen::Vector3d& tool_start) {
  use_paper_as_printed(s);
  place_tool(s, tool_start);
  check_scenario(s);
  return s;
}

std::vector<Scenario> as_printed_copies(const std::vector<Scenario>& scenarios, std::size_t first,
                                        std::size_t stride) {
  if (stride == 0) throw std::invalid_argument("as_printed_copies: stride must be >= 1, got 0");
  std::vector<Scenario> out;
  for (std::size_t i = first; i < scenarios.size(); i += stride) {
    Scenario s = scenarios[i];
    use_paper_as_printed(s);
    check_scenario(s);
    out.push_back(std::move(s));
  }
  return out;
}

Scenario repeated_hit(Scenario s, int repetition) {
  if (repetition < 0) {
    throw std::invalid_argument(s.source + ": repetition must be >= 0, got " +
                                std::to_string(repetition));
  }
  s.seed = static_cast<unsigned long>(repetition) + 1;
  s.perturbation.joint_position_noise = kRepetitionPositionNoise;
  s.perturbation.joint_velocity_noise = kRepetitionVelocityNoise;
  s.perturbation.actuation_delay = kRepetitionDelay;
  std::mt19937_64 draws(0x5eed0000ULL + static_cast<unsigned long long>(repetition));
  const auto spread = [&](double fraction) {  // uniform in [1 - fraction, 1 + fraction)
    return 1.0 + fraction * (2.0 * static_cast<double>(draws() >> 11) * 0x1.0p-53 - 1.0);
  };
  BoxSpec& box = s.boxes.at(static_cast<std::size_t>(s.controller.target_box));
  box.mass *= spread(kRepetitionMassSpread);
  box.friction *= spread(kRepetitionFrictionSpread);
  s.source += " repetition " + std::to_string(repetition);
  return s;
}

std::vector<Scenario> repeated_hits(const std::vector<Scenario>& hits, int repetitions) {
  std::vector<Scenario> out;
  for (const Scenario& s : hits) {
    for (int k = 0; k < repetitions; ++k) {
      Scenario t = repeated_hit(s, k);
      check_scenario(t);
      out.push_back(std::move(t));
    }
  }
  return out;
}

std::string repeated_hit_perturbations() {
  return "the controller reads q and qd with Gaussian noise (sd " +
         cell(kRepetitionPositionNoise) + " rad and " + cell(kRepetitionVelocityNoise) +
         " rad/s), each command is actuated " + std::to_string(kRepetitionDelay) +
         " control period late, and the box's mass and friction are drawn within +-" +
         fixed(100 * kRepetitionMassSpread, 0) + " % and +-" +
         fixed(100 * kRepetitionFrictionSpread, 0) + " % of the nominal ones";
}

std::string eq8_shortfall(double tool_speed, double required_speed, const std::string& context) {
  return "eq. 8 as printed keeps the tool below v* (" + fixed(tool_speed, 3) + " of " +
         fixed(required_speed, 3) + " m/s" + (context.empty() ? "" : ", " + context) +
         "): once its tracking lag takes the tool off the line, alpha = exp(-d / sigma^2) < 1 "
         "shrinks it";
}

MeanSd mean_sd(const std::vector<double>& values) {
  if (values.empty()) return {std::nan(""), std::nan("")};
  MeanSd out;
  for (const double x : values) out.mean += x;
  out.mean /= static_cast<double>(values.size());
  double squares = 0.0;
  for (const double x : values) squares += (x - out.mean) * (x - out.mean);
  out.sd = values.size() > 1 ? std::sqrt(squares / static_cast<double>(values.size() - 1)) : 0.0;
  return out;
}

void place_tool_square(Scenario& s, const Eigen::Vector3d& x) {
  if (!s.striker.face_axis) {
    throw std::invalid_argument(s.source + ": place_tool_square needs the striker's face_axis");
  }
  place_tool(s, x);
  with_robot(s.robot, [&]<class Robot>(std::type_identity<Robot>) {
    const Model<Robot> model;
    HittingController<Robot> controller(model);
    HittingControllerConfig<Robot> config;
    config.mode = ControlMode::kInverseKinematics;
    config.motion = TaskMotion::kReach;
    config.hit_point = x;
    config.direction = s.controller.direction;
    config.face_axis = s.striker.face_axis;
    config.null_space_posture = joint_vector<Robot>(s.controller.initial_q);
    const ConfigureResult r = controller.configure(config);
    if (!r.succeeded()) throw std::invalid_argument(s.source + ": " + r.message());
    static_cast<void>(controller.activate());
    RobotState<Robot> state;
    state.q = joint_vector<Robot>(s.controller.initial_q);
    JointCommand<Robot> command;
    constexpr double kDt = 1e-3;
    for (int k = 0; k < 5000; ++k) {
      if (failed(controller.step(state, kDt, command))) break;
      state.q += kDt * command.velocity;
    }
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    Robot::tool_pose(state.q, R, p);
    const Eigen::Vector3d n = R * s.striker.face_axis->normalized();
    const Eigen::Vector3d h = s.controller.direction.normalized();
    const double angle = std::atan2(n.cross(h).norm(), n.dot(h));
    const bool inside = (state.q.array() > model.lower_limits().array() + 0.05).all() &&
                        (state.q.array() < model.upper_limits().array() - 0.05).all();
    if ((p - x).norm() > 1e-3 || angle > 0.5 * std::numbers::pi / 180.0 || !inside) {
      throw std::invalid_argument(s.source + ": no configuration of " + s.robot +
                                  " found with the tool at (" + cell(x.x()) + ", " + cell(x.y()) +
                                  ", " + cell(x.z()) + ") m and the face square to h 0.05 rad "
                                  "inside the joint limits (closest: " + cell(1e3 * (p - x).norm(), 3) +
                                  " mm, " + cell(angle * 180.0 / std::numbers::pi, 3) + " degrees)");
    }
    s.controller.initial_q.assign(state.q.data(), state.q.data() + Robot::kDof);
  });
}

std::string cell(double v, int digits) {
  if (std::isnan(v)) return "nan";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, v);
  return buffer;
}

std::string fixed(double v, int decimals) {
  if (std::isnan(v)) return "nan";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

void write_csv(const Table& table, const std::filesystem::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write " + path.string());
  auto line = [&](const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) {
      std::fprintf(f, "%s%s", i ? "," : "", cells[i].c_str());
    }
    std::fprintf(f, "\n");
  };
  line(table.header);
  for (const auto& row : table.rows) line(row);
  if (std::fclose(f) != 0) throw std::runtime_error("cannot finish writing " + path.string());
}

std::string markdown(const Table& table) {
  std::string out = "|";
  for (const std::string& h : table.header) out += " " + h + " |";
  out += "\n|";
  for (std::size_t i = 0; i < table.header.size(); ++i) out += "---|";
  out += "\n";
  for (const auto& row : table.rows) {
    out += "|";
    for (const std::string& c : row) out += " " + c + " |";
    out += "\n";
  }
  return out;
}

std::string plot(const std::filesystem::path& png, const std::string& script, int width,
                 int height) {
  const std::filesystem::path gp_path = png.string() + ".gp";
  {
    std::ofstream gp(gp_path);
    if (!gp) return "cannot write " + gp_path.string();
    gp << "set terminal pngcairo size " << width << "," << height << " font 'sans,10'\n"
       << "set output '" << png.string() << "'\n"
       << "set datafile separator ','\n"
       << "set grid\n"
       << "set termoption noenhanced\n"  // robot names have underscores, not subscripts
       << script;
  }
  const std::string command = "gnuplot '" + gp_path.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  if (status != 0)
    return "gnuplot failed (status " + std::to_string(status) + ") on " + gp_path.string();
  if (!is_png(png)) return "gnuplot wrote no PNG at " + png.string();
  return {};
}

bool is_png(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char signature[8] = {};
  if (!in.read(signature, 8)) return false;
  static constexpr unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  for (int i = 0; i < 8; ++i) {
    if (static_cast<unsigned char>(signature[i]) != kPng[i]) return false;
  }
  return std::filesystem::file_size(path) > 8;
}

ExperimentReport begin_report(const ExperimentOptions& options, std::string_view name) {
  const ExperimentEntry& entry = find_experiment(name);
  ExperimentReport report;
  report.name = entry.name;
  report.title = entry.title;
  report.directory = options.output / report.name;
  std::filesystem::create_directories(report.directory);
  return report;
}

void add_plot(ExperimentReport& report, const std::filesystem::path& png, const std::string& script,
              int width, int height) {
  const std::string error = plot(png, script, width, height);
  if (error.empty()) {
    report.files.push_back(png);
  } else {
    report.problems.push_back(error);
  }
}

void tally_joint_motion(ExperimentReport& report, const std::vector<Scenario>& scenarios,
                        const std::vector<HitRun>& runs) {
  if (scenarios.size() != runs.size()) {
    throw std::logic_error("tally_joint_motion: " + std::to_string(runs.size()) + " runs of " +
                           std::to_string(scenarios.size()) + " scenarios");
  }
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const HitSummary& h = runs[k].summary;
    if (!h.simulator_error.empty()) continue;
    auto it = std::find_if(report.joint_motion.begin(), report.joint_motion.end(),
                           [&](const JointMotionTally& t) { return t.robot == scenarios[k].robot; });
    if (it == report.joint_motion.end()) {
      report.joint_motion.push_back(JointMotionTally{});
      it = std::prev(report.joint_motion.end());
      it->robot = scenarios[k].robot;
    }
    JointMotionTally& t = *it;
    ++t.hits;
    t.faults += h.motion_faults;
    if (h.motion_faults > 0 && t.hits_with_faults++ == 0) {
      t.first_fault = scenarios[k].source + ": " + h.first_motion_fault;
    }
    for (std::size_t i = 0; i < h.acceleration_limits.size(); ++i) {
      // The largest value / bound so far, with the value, the bound and the joint.
      const auto keep = [i](double value, double bound, double& ratio, double& peak,
                            double& limit, int& joint) {
        if (value / bound > ratio) {
          ratio = value / bound;
          peak = value;
          limit = bound;
          joint = static_cast<int>(i);
        }
      };
      keep(h.peak_command_acceleration[i], h.acceleration_limits[i], t.acceleration_ratio,
           t.peak_acceleration, t.acceleration_limit, t.acceleration_joint);
      keep(h.peak_command_jerk[i], h.jerk_limits[i], t.jerk_ratio, t.peak_jerk, t.jerk_limit,
           t.jerk_joint);
    }
    t.effort_ratio = std::max(t.effort_ratio, h.max_effort_ratio_before_contact);
  }
}

void finish_report(ExperimentReport& report) {
  std::string md = "# " + report.title + "\n\n" + report.markdown;
  if (!report.joint_motion.empty()) {
    Table t{{"robot", "hits", "hits with a motion fault", "command steps beyond a limit",
             "peak commanded |qdd| / a_max", "peak commanded |jerk| / j_max",
             "max effort ratio"},
            {}};
    const auto peak = [](double ratio, int joint, double value, double limit, const char* unit) {
      if (joint < 0) return std::string("-");
      return fixed(ratio, 2) + " (joint " + std::to_string(joint + 1) + ": " + cell(value, 4) +
             " / " + cell(limit, 4) + " " + unit + ")";
    };
    for (const JointMotionTally& m : report.joint_motion) {
      t.rows.push_back({m.robot, std::to_string(m.hits), std::to_string(m.hits_with_faults),
                        std::to_string(m.faults),
                        peak(m.acceleration_ratio, m.acceleration_joint, m.peak_acceleration,
                             m.acceleration_limit, "rad/s^2"),
                        peak(m.jerk_ratio, m.jerk_joint, m.peak_jerk, m.jerk_limit, "rad/s^3"),
                        fixed(m.effort_ratio, 3)});
    }
    md += "\n## Joint motion before contact\n\nEach command checked against the robot's "
          "acceleration and jerk limits as a position-controlled arm checks it; the effort ratio "
          "is the torque loop's largest demand over the effort limit.\n\n" +
          markdown(t);
    for (const JointMotionTally& m : report.joint_motion) {
      if (!m.first_fault.empty()) md += "\nFirst fault, " + m.robot + ": " + m.first_fault + "\n";
    }
  }
  if (!report.targets.empty()) {
    Table t{{"robot", "target", "measured", "met"}, {}};
    for (const TargetCheck& c : report.targets) {
      t.rows.push_back({c.robot, c.what, c.measured, c.met ? "yes" : "**no**"});
    }
    md += "\n## Targets\n\n" + markdown(t);
  }
  if (!report.problems.empty()) {
    md += "\n## Problems\n\n";
    for (const std::string& p : report.problems) md += "- " + p + "\n";
  }
  md += "\n## Files\n\n";
  for (const std::filesystem::path& f : report.files) {
    md += "- `" + f.filename().string() + "`\n";
  }
  report.markdown = md;
  const std::filesystem::path path = report.directory / "summary.md";
  std::ofstream out(path);
  if (!out || !(out << md)) throw std::runtime_error("cannot write " + path.string());
  report.files.push_back(path);
}

}  // namespace hitflux::sim

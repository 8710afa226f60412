// hitflux-plan: hit planning tools of issue 6.
// - `feasibility`: for a hit point x*, a hit direction h and an object mass m,
//   samples the arm's self-motion manifold at x* (hitflux/feasibility.hpp) and
//   prints the reachable range of lambda_h (eq. 3) and m_h, the largest
//   achievable flux (eq. 7) with the joint velocity limits, and the impact
//   configuration achieving it; writes every evaluated configuration as CSV and
//   a PNG of max flux against impact inertia.
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "hitflux/feasibility.hpp"
#include "hitflux/sim/experiment.hpp"
#include "iiwa14_pybullet.hpp"
#include "iiwa7.hpp"

namespace {

constexpr const char* kUsage =
    "usage: hitflux-plan feasibility [--robot iiwa7|iiwa14_pybullet] [--point X,Y,Z]\n"
    "                    [--direction X,Y,Z] [--mass KG] [--seeds N] [--random-seed S]\n"
    "                    [--impact-inertia effective|directional] [--velocity-fraction F]\n"
    "                    [--output DIR]\n"
    "defaults: iiwa7, point 0.5,0.5,0.5, direction 1,0,0, mass 0.4 kg, 100 seeds, seed 1,\n"
    "          effective mass m_h, full velocity limits, output hitflux-out/plan\n";

struct Arguments {
  std::string robot = "iiwa7";
  Eigen::Vector3d point{0.5, 0.5, 0.5};
  Eigen::Vector3d direction{1.0, 0.0, 0.0};
  double mass = 0.4;
  hitflux::FeasibilityOptions options;
  std::filesystem::path output = "hitflux-out/plan";
};

double parse_number(const std::string& flag, const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty()) {
    throw std::invalid_argument(flag + " '" + text + "' is not a number");
  }
  return value;
}

Eigen::Vector3d parse_vector(const std::string& flag, const std::string& text) {
  std::vector<double> values;
  std::stringstream stream(text);
  std::string part;
  while (std::getline(stream, part, ',')) values.push_back(parse_number(flag, part));
  if (values.size() != 3) {
    throw std::invalid_argument(flag + " '" + text + "' must be three comma-separated numbers");
  }
  return {values[0], values[1], values[2]};
}

Arguments parse(int argc, char** argv) {
  Arguments a;
  for (int i = 2; i < argc; ++i) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) throw std::invalid_argument(flag + " needs a value");
    const std::string value = argv[++i];
    if (flag == "--robot") {
      a.robot = value;
    } else if (flag == "--point") {
      a.point = parse_vector(flag, value);
    } else if (flag == "--direction") {
      a.direction = parse_vector(flag, value);
    } else if (flag == "--mass") {
      a.mass = parse_number(flag, value);
    } else if (flag == "--seeds") {
      a.options.seeds = static_cast<int>(parse_number(flag, value));
    } else if (flag == "--random-seed") {
      a.options.random_seed = static_cast<std::uint64_t>(parse_number(flag, value));
    } else if (flag == "--velocity-fraction") {
      a.options.velocity_fraction = parse_number(flag, value);
    } else if (flag == "--impact-inertia") {
      if (value == "effective") {
        a.options.impact_inertia = hitflux::ImpactInertia::kEffectiveMass;
      } else if (value == "directional") {
        a.options.impact_inertia = hitflux::ImpactInertia::kDirectionalInertia;
      } else {
        throw std::invalid_argument("--impact-inertia '" + value +
                                    "' is not one of effective, directional");
      }
    } else if (flag == "--output") {
      a.output = value;
    } else {
      throw std::invalid_argument("unknown option '" + flag + "'");
    }
  }
  a.options.keep_samples = true;
  return a;
}

std::string joints(const Eigen::VectorXd& q) {
  std::string out;
  for (int i = 0; i < q.size(); ++i) out += (i ? " " : "") + hitflux::sim::fixed(q(i), 3);
  return out;
}

template <class Robot>
int feasibility(const Arguments& a) {
  using hitflux::sim::cell;
  using hitflux::sim::fixed;
  const hitflux::Model<Robot> model;
  hitflux::FeasibilityResult<Robot::kDof> result;
  const hitflux::Status s =
      hitflux::plan_feasibility(model, a.point, a.direction, a.mass, a.options, result);
  const bool effective = a.options.impact_inertia == hitflux::ImpactInertia::kEffectiveMass;
  std::printf("hit feasibility, %s: x* = (%g, %g, %g) m, h = (%g, %g, %g), m = %g kg, %d seeds\n",
              Robot::kName.data(), a.point.x(), a.point.y(), a.point.z(), a.direction.x(),
              a.direction.y(), a.direction.z(), a.mass, a.options.seeds);
  if (!hitflux::ok(s)) {
    std::printf("no seed reached x* (%s): it is most likely outside the workspace\n",
                hitflux::message(s).data());
    return 1;
  }
  hitflux::sim::Table summary{{"quantity", "value"}, {}};
  summary.rows.push_back({"seeds reaching x*",
                          std::to_string(result.reached) + " of " + std::to_string(result.seeds)});
  summary.rows.push_back({"lambda_h range (kg)", fixed(result.min_directional_inertia, 3) + " to " +
                                                     fixed(result.max_directional_inertia, 3)});
  summary.rows.push_back({"m_h range (kg)", fixed(result.min_effective_mass, 3) + " to " +
                                                fixed(result.max_effective_mass, 3)});
  summary.rows.push_back({"impact inertia in eq. 7", effective ? "m_h" : "lambda_h"});
  summary.rows.push_back({"max flux (m/s)", fixed(result.best_flux.flux, 4)});
  summary.rows.push_back({"  its end-effector speed (m/s)", fixed(result.best_flux.speed, 4)});
  summary.rows.push_back(
      {"  its lambda_h / m_h (kg)", fixed(result.best_flux.directional_inertia, 3) + " / " +
                                        fixed(result.best_flux.effective_mass, 3)});
  summary.rows.push_back({"  its q (rad)", joints(result.best_flux_q)});
  summary.rows.push_back({"  its qd (rad/s)", joints(result.best_flux.joint_velocity)});
  summary.rows.push_back(
      {"max lambda_h configuration (rad)", joints(result.max_directional_inertia_q)});
  summary.rows.push_back({"max m_h configuration (rad)", joints(result.max_effective_mass_q)});
  std::printf("%s", hitflux::sim::markdown(summary).c_str());

  std::filesystem::create_directories(a.output);
  hitflux::sim::Table samples{{"origin", "lambda_h_kg", "m_h_kg", "speed_mps", "flux_mps"}, {}};
  for (int i = 0; i < Robot::kDof; ++i) samples.header.push_back("q" + std::to_string(i + 1));
  for (const auto& sample : result.samples) {
    using Origin = typename hitflux::FeasibilitySample<Robot::kDof>::Origin;
    std::vector<std::string> row{sample.origin == Origin::kIk              ? "ik"
                                 : sample.origin == Origin::kInertiaAscent ? "inertia_ascent"
                                                                           : "flux_ascent",
                                 cell(sample.capacity.directional_inertia),
                                 cell(sample.capacity.effective_mass), cell(sample.capacity.speed),
                                 cell(sample.capacity.flux)};
    for (int i = 0; i < Robot::kDof; ++i) row.push_back(cell(sample.q(i)));
    samples.rows.push_back(row);
  }
  const std::filesystem::path csv = a.output / "feasibility.csv";
  hitflux::sim::write_csv(samples, csv);
  hitflux::sim::write_csv(summary, a.output / "feasibility_summary.csv");
  const std::filesystem::path png = a.output / "feasibility.png";
  const std::string column = effective ? "3" : "2";
  const std::string script =
      "set datafile separator ','\nset key top left\nset grid\n"
      "set xlabel '" +
      std::string(effective ? "m_h" : "lambda_h") +
      " (kg)'\n"
      "set ylabel 'max flux for " +
      cell(a.mass, 3) +
      " kg (m/s)'\n"
      "plot '" +
      csv.string() + "' using (strcol(1) eq 'ik' ? $" + column +
      " : 1/0):5 with points pt 7 ps 0.6 title 'IK seeds', '' using (strcol(1) eq "
      "'inertia_ascent' ? $" +
      column +
      " : 1/0):5 with points pt 7 ps 0.6 title 'inertia ascent', '' using (strcol(1) eq "
      "'flux_ascent' ? $" +
      column + " : 1/0):5 with points pt 7 ps 0.6 title 'flux ascent'\n";
  const std::string problem = hitflux::sim::plot(png, script);
  std::printf("\nwrote %s, %s/feasibility_summary.csv%s%s\n", csv.string().c_str(),
              a.output.string().c_str(), problem.empty() ? ", " : "; no plot: ",
              problem.empty() ? png.string().c_str() : problem.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  try {
    if (std::strcmp(argv[1], "feasibility") != 0) {
      throw std::invalid_argument(std::string("unknown command '") + argv[1] +
                                  "' (only 'feasibility' so far)");
    }
    const Arguments a = parse(argc, argv);
    return hitflux::sim::with_robot(
        a.robot, [&]<class Robot>(std::type_identity<Robot>) { return feasibility<Robot>(a); });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hitflux-plan: %s\n%s", e.what(), kUsage);
    return 2;
  }
}

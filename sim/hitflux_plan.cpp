// hitflux-plan: hit planning tools: feasibility, feasibility maps, placement and calibration.
// - `feasibility`: for a hit point x*, a hit direction h and an object mass m,
//   samples the arm's self-motion manifold at x* (hitflux/feasibility.hpp) and
//   prints the reachable range of lambda_h (eq. 3) and m_h, the largest
//   achievable flux (eq. 7) with the joint velocity limits, and the impact
//   configuration achieving it; writes every evaluated configuration as CSV and
//   a PNG of max flux against impact inertia.
// - `map`: the same over a grid of hit points in a horizontal plane, for one
//   direction and mass: CSV and heat-map PNGs of the max achievable flux and
//   of the largest lambda_h (unreachable points left blank).
// - `square`: what a flat striker's square face costs: at the 16 hit points of
//   Fig. 8c (experiment 3's boxes, struck along +x by the iiwa's hitting block),
//   the ranges of lambda_h and m_h and the largest flux with the tool position
//   only and with the face held along h (FeasibilityOptions::face_axis).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "hitflux/feasibility.hpp"
#include "hitflux/sim/experiment.hpp"
#include "plan_commands.hpp"

namespace {

constexpr const char* kUsage =
    "usage: hitflux-plan feasibility [--robot NAME] [--point X,Y,Z]\n"
    "                    [--direction X,Y,Z] [--mass KG] [--seeds N] [--random-seed S]\n"
    "                    [--impact-inertia effective|directional] [--velocity-fraction F]\n"
    "                    [--speed-capacity lp|min-norm] [--face-axis X,Y,Z]\n"
    "                    [--output DIR]\n"
    "       hitflux-plan map [the same options but --point] [--x MIN,MAX,COUNT]\n"
    "                    [--y MIN,MAX,COUNT] [--z Z]\n"
    "       hitflux-plan square [--robot NAME] [--mass KG] [--seeds N] [--random-seed S]\n"
    "                    [--face-axis X,Y,Z] [--output DIR]\n"
    "       hitflux-plan place --help | hitflux-plan calibrate --help\n"
    "defaults: iiwa7, point 0.5,0.5,0.5, direction 1,0,0, mass 0.4 kg, 100 seeds (map: 20,\n"
    "          square: 30), seed 1, effective mass m_h, full velocity limits, no face axis\n"
    "          (square: 0,0,1), output hitflux-out/plan; map grid x 0.2..0.8 m,\n"
    "          y -0.6..0.6 m, 13 x 13, z 0.5 m\n";

struct Arguments {
  std::string robot = "iiwa7";
  Eigen::Vector3d point{0.5, 0.5, 0.5};
  Eigen::Vector3d direction{1.0, 0.0, 0.0};
  double mass = 0.4;
  hitflux::FeasibilityOptions options;
  std::filesystem::path output = "hitflux-out/plan";
  Eigen::Vector3d x_grid{0.2, 0.8, 13.0};  ///< min (m), max (m), count
  Eigen::Vector3d y_grid{-0.6, 0.6, 13.0};
  double z = 0.5;  ///< m
};

using hitflux::sim::parse_number;

Eigen::Vector3d parse_vector(const std::string& flag, const std::string& text) {
  const std::vector<double> values = hitflux::sim::parse_list(flag, text);
  if (values.size() != 3) {
    throw std::invalid_argument(flag + " '" + text + "' must be three comma-separated numbers");
  }
  return {values[0], values[1], values[2]};
}

enum class Command { kFeasibility, kMap, kSquare };

Arguments parse(int argc, char** argv, Command command) {
  const bool map = command == Command::kMap;
  const bool square = command == Command::kSquare;
  Arguments a;
  if (map) a.options.seeds = 20;
  if (square) {
    a.options.seeds = 30;
    a.options.face_axis = Eigen::Vector3d::UnitZ();
  }
  for (int i = 2; i < argc; ++i) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) throw std::invalid_argument(flag + " needs a value");
    const std::string value = argv[++i];
    if (flag == "--robot") {
      a.robot = value;
    } else if (flag == "--face-axis") {
      a.options.face_axis = parse_vector(flag, value);
    } else if (square && flag != "--mass" && flag != "--seeds" && flag != "--random-seed" &&
               flag != "--output") {
      throw std::invalid_argument("unknown option '" + flag + "' for square");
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
    } else if (flag == "--speed-capacity") {
      if (value == "lp") {
        a.options.speed_capacity = hitflux::SpeedCapacity::kJointVelocityLp;
      } else if (value == "min-norm") {
        a.options.speed_capacity = hitflux::SpeedCapacity::kMinimumNormResolution;
      } else {
        throw std::invalid_argument("--speed-capacity '" + value + "' is not one of lp, min-norm");
      }
    } else if (flag == "--impact-inertia") {
      if (value == "effective") {
        a.options.impact_inertia = hitflux::ImpactInertia::kEffectiveMass;
      } else if (value == "directional") {
        a.options.impact_inertia = hitflux::ImpactInertia::kDirectionalInertia;
      } else {
        throw std::invalid_argument("--impact-inertia '" + value +
                                    "' is not one of effective, directional");
      }
    } else if (map && (flag == "--x" || flag == "--y")) {
      const Eigen::Vector3d grid = parse_vector(flag, value);
      if (!(grid(2) >= 1.0) || grid(2) != std::floor(grid(2)) || grid(2) > 1000.0 ||
          (grid(2) > 1.0 && !(grid(1) > grid(0)))) {
        throw std::invalid_argument(flag + " '" + value +
                                    "' must be MIN,MAX,COUNT with MAX > MIN and COUNT in 1..1000");
      }
      (flag == "--x" ? a.x_grid : a.y_grid) = grid;
    } else if (map && flag == "--z") {
      a.z = parse_number(flag, value);
    } else if (flag == "--output") {
      a.output = value;
    } else {
      throw std::invalid_argument("unknown option '" + flag + "'");
    }
  }
  a.options.keep_samples = command == Command::kFeasibility;
  return a;
}

std::string joints(const Eigen::VectorXd& q) {
  std::string out;
  for (int i = 0; i < q.size(); ++i) out += (i ? " " : "") + hitflux::sim::fixed(q(i), 3);
  return out;
}

/// ", the face (a) along h" for a flat striker's options, else "".
std::string face_note(const hitflux::FeasibilityOptions& options) {
  if (!options.face_axis) return "";
  const Eigen::Vector3d& f = *options.face_axis;
  std::ostringstream text;
  text << ", the face (" << f.x() << ", " << f.y() << ", " << f.z() << ") along h";
  return text.str();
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
  std::printf("hit feasibility, %s: x* = (%g, %g, %g) m, h = (%g, %g, %g), m = %g kg, %d seeds%s\n",
              Robot::kName.data(), a.point.x(), a.point.y(), a.point.z(), a.direction.x(),
              a.direction.y(), a.direction.z(), a.mass, a.options.seeds,
              face_note(a.options).c_str());
  if (hitflux::failed(s)) {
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

double grid_value(const Eigen::Vector3d& grid, int i) {
  return grid(2) > 1.0 ? grid(0) + (grid(1) - grid(0)) * i / (grid(2) - 1.0) : grid(0);
}

template <class Robot>
int map(const Arguments& a) {
  using hitflux::sim::cell;
  const hitflux::Model<Robot> model;
  const int nx = static_cast<int>(a.x_grid(2)), ny = static_cast<int>(a.y_grid(2));
  std::printf(
      "feasibility map, %s: %d x %d hit points at z = %g m, h = (%g, %g, %g), m = %g kg, "
      "%d seeds each%s\n",
      Robot::kName.data(), nx, ny, a.z, a.direction.x(), a.direction.y(), a.direction.z(), a.mass,
      a.options.seeds, face_note(a.options).c_str());
  hitflux::sim::Table table{
      {"x_m", "y_m", "z_m", "reached", "max_lambda_h_kg", "max_m_h_kg", "max_flux_mps"}, {}};
  int reachable = 0;
  double best = 0.0;
  Eigen::Vector3d best_point = Eigen::Vector3d::Zero();
  for (int ix = 0; ix < nx; ++ix) {
    for (int iy = 0; iy < ny; ++iy) {
      const Eigen::Vector3d point(grid_value(a.x_grid, ix), grid_value(a.y_grid, iy), a.z);
      hitflux::FeasibilityResult<Robot::kDof> result;
      const bool ok = hitflux::succeeded(
          hitflux::plan_feasibility(model, point, a.direction, a.mass, a.options, result));
      const double nan = std::numeric_limits<double>::quiet_NaN();
      table.rows.push_back(
          {cell(point.x()), cell(point.y()), cell(point.z()), std::to_string(result.reached),
           cell(ok ? result.max_directional_inertia : nan),
           cell(ok ? result.max_effective_mass : nan), cell(ok ? result.best_flux.flux : nan)});
      if (ok) {
        ++reachable;
        if (result.best_flux.flux > best) {
          best = result.best_flux.flux;
          best_point = point;
        }
      }
    }
    std::printf("  row %d of %d done\n", ix + 1, nx);
    std::fflush(stdout);
  }
  std::filesystem::create_directories(a.output);
  const std::filesystem::path csv = a.output / "map.csv";
  hitflux::sim::write_csv(table, csv);
  // Each hit point is drawn as a cell of the grid's spacing (0.05 m when the axis has one point).
  const double half_x = nx > 1 ? 0.5 * (a.x_grid(1) - a.x_grid(0)) / (nx - 1) : 0.025;
  const double half_y = ny > 1 ? 0.5 * (a.y_grid(1) - a.y_grid(0)) / (ny - 1) : 0.025;
  const auto heat_map = [&](const std::string& name, int column, const std::string& label) {
    const std::filesystem::path png = a.output / (name + ".png");
    const std::string script =
        "set datafile separator ','\nset datafile missing 'nan'\nset xlabel 'x (m)'\n"
        "set ylabel 'y (m)'\nset size ratio -1\nset palette rgbformulae 33,13,10\n"
        "set cblabel '" +
        label + "'\nset title '" + std::string(Robot::kName) + ", z = " + cell(a.z, 3) +
        " m, m = " + cell(a.mass, 3) + " kg'\nplot '" + csv.string() + "' every ::1 using 1:2:(" +
        cell(half_x) + "):(" + cell(half_y) + "):" + std::to_string(column) +
        " with boxxyerror fillstyle solid fillcolor palette "
        "notitle\n";
    const std::string problem = hitflux::sim::plot(png, script, 900, 800);
    std::printf("%s %s\n", problem.empty() ? "wrote" : "no plot:",
                problem.empty() ? png.string().c_str() : problem.c_str());
  };
  std::printf("%d of %d hit points reachable; max flux %.4f m/s at (%g, %g, %g) m\nwrote %s\n",
              reachable, nx * ny, best, best_point.x(), best_point.y(), best_point.z(),
              csv.string().c_str());
  heat_map("map_flux", 7, "max flux (m/s)");
  heat_map("map_lambda_h", 5, "max lambda_h (kg)");
  return 0;
}

/// The Fig. 8c hit points with and without the face held along h.
template <class Robot>
int square(const Arguments& a) {
  using hitflux::sim::cell;
  using hitflux::sim::fixed;
  const hitflux::Model<Robot> model;
  const Eigen::Vector3d h = Eigen::Vector3d::UnitX();
  const double contact_x = hitflux::sim::kSameFluxFlatContactX;
  std::printf(
      "what a square face costs, %s: the 16 hit points of Fig. 8c (x = %g m), h = +x, m = %g kg, "
      "%d seeds each; free: the tool position only; square%s\n",
      Robot::kName.data(), contact_x, a.mass, a.options.seeds, face_note(a.options).c_str());
  hitflux::sim::Table table{{"y_m", "z_m", "reached_free", "reached_square", "lambda_h_free_kg",
                             "lambda_h_square_kg", "m_h_free_kg", "m_h_square_kg",
                             "max_flux_free_mps", "max_flux_square_mps"},
                            {}};
  const auto range = [](bool ok, double lo, double hi) {
    return ok ? fixed(lo, 2) + ".." + fixed(hi, 2) : std::string("-");
  };
  int both = 0;
  double ratio_sum = 0.0, ratio_min = INFINITY, ratio_max = 0.0;
  for (const double y : hitflux::sim::kSameFluxBoxY) {
    for (const double z : hitflux::sim::kSameFluxBoxZ) {
      const Eigen::Vector3d point(contact_x, y, z);
      hitflux::FeasibilityOptions free_options = a.options;
      free_options.face_axis.reset();
      hitflux::FeasibilityResult<Robot::kDof> free, square;
      const bool free_ok = hitflux::succeeded(
          hitflux::plan_feasibility(model, point, h, a.mass, free_options, free));
      const bool square_ok = hitflux::succeeded(
          hitflux::plan_feasibility(model, point, h, a.mass, a.options, square));
      table.rows.push_back(
          {fixed(y, 3), fixed(z, 3), std::to_string(free.reached), std::to_string(square.reached),
           range(free_ok, free.min_directional_inertia, free.max_directional_inertia),
           range(square_ok, square.min_directional_inertia, square.max_directional_inertia),
           range(free_ok, free.min_effective_mass, free.max_effective_mass),
           range(square_ok, square.min_effective_mass, square.max_effective_mass),
           free_ok ? fixed(free.best_flux.flux, 3) : "-",
           square_ok ? fixed(square.best_flux.flux, 3) : "-"});
      if (free_ok && square_ok && free.best_flux.flux > 0.0) {
        const double ratio = square.best_flux.flux / free.best_flux.flux;
        ++both;
        ratio_sum += ratio;
        ratio_min = std::fmin(ratio_min, ratio);
        ratio_max = std::fmax(ratio_max, ratio);
      }
    }
  }
  std::printf("%s", hitflux::sim::markdown(table).c_str());
  if (both > 0) {
    std::printf("square / free max flux over the %d points reachable both ways: mean %.3f, "
                "%.3f to %.3f\n",
                both, ratio_sum / both, ratio_min, ratio_max);
  } else {
    std::printf("no point is reachable both ways\n");
  }
  std::filesystem::create_directories(a.output);
  const std::filesystem::path csv = a.output / "square.csv";
  hitflux::sim::write_csv(table, csv);
  std::printf("wrote %s\n", csv.string().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0) {
    std::FILE* out = argc < 2 ? stderr : stdout;
    std::fputs(kUsage, out);
    std::fprintf(out, "robots (NAME): %s\n", hitflux::sim::ShippedRobots::names().c_str());
    return argc < 2 ? 2 : 0;
  }
  try {
    if (std::strcmp(argv[1], "place") == 0) return hitflux::sim::place_command(argc, argv);
    if (std::strcmp(argv[1], "calibrate") == 0) return hitflux::sim::calibrate_command(argc, argv);
    Command command = Command::kFeasibility;
    if (std::strcmp(argv[1], "map") == 0) {
      command = Command::kMap;
    } else if (std::strcmp(argv[1], "square") == 0) {
      command = Command::kSquare;
    } else if (std::strcmp(argv[1], "feasibility") != 0) {
      throw std::invalid_argument(std::string("unknown command '") + argv[1] +
                                  "' (one of feasibility, map, square, place, calibrate)");
    }
    const Arguments a = parse(argc, argv, command);
    return hitflux::sim::with_robot(a.robot, [&]<class Robot>(std::type_identity<Robot>) {
      switch (command) {
        case Command::kMap:
          return map<Robot>(a);
        case Command::kSquare:
          return square<Robot>(a);
        default:
          return feasibility<Robot>(a);
      }
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hitflux-plan: %s\n%srobots (NAME): %s\n", e.what(), kUsage,
                 hitflux::sim::ShippedRobots::names().c_str());
    return 2;
  }
}

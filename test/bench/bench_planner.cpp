// Feasibility queries at the 16 hit points of Fig. 8c (experiment 3's boxes, the tool point at
// contact in front of each, h = +x, a 0.4 kg object) on the iiwa7 and iiwa14_pybullet: the wall
// time of plan_feasibility and its largest flux phi_max, with the flux ascent on the analytic
// gradient (the default) beside the forward-difference one, from the same seeds.
//
//   hitflux-bench-planner [--seeds N]      (default 100)
//
// Prints one row per point and a summary per robot: median and largest query time, queries per
// second, and the largest change of phi_max between the two gradients. Figures only: nothing here
// is asserted (test_feasibility checks the gradient itself).
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "hitflux/feasibility.hpp"
#include "hitflux/robots/iiwa14_pybullet.hpp"
#include "hitflux/robots/iiwa7.hpp"
#include "hitflux/sim/experiment.hpp"

namespace {

struct Query {
  double seconds = 0.0;
  double flux = 0.0;
  bool reached = false;
};

template <class Robot>
Query timed_query(const hitflux::Model<Robot>& model, const Eigen::Vector3d& point,
                  const hitflux::FeasibilityOptions& options) {
  hitflux::FeasibilityResult<Robot::kDof> result;
  const auto start = std::chrono::steady_clock::now();
  const hitflux::Status status =
      hitflux::plan_feasibility(model, point, Eigen::Vector3d::UnitX(), 0.4, options, result);
  const auto stop = std::chrono::steady_clock::now();
  Query q;
  q.seconds = std::chrono::duration<double>(stop - start).count();
  q.reached = hitflux::succeeded(status);
  q.flux = q.reached ? result.best_flux.flux : 0.0;
  return q;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

template <class Robot>
void run(int seeds) {
  const hitflux::Model<Robot> model;
  hitflux::FeasibilityOptions analytic;
  analytic.seeds = seeds;
  hitflux::FeasibilityOptions differences = analytic;
  differences.flux_gradient = hitflux::FluxGradient::kForwardDifference;
  std::printf("\n%s: %d seeds per query, m = 0.4 kg, h = +x, x = %.3f m\n\n", Robot::kName.data(),
              seeds, hitflux::sim::kSameFluxFlatContactX);
  std::printf(
      "| y m | z m | analytic ms | forward-difference ms | phi_max analytic m/s | "
      "phi_max forward-difference m/s | change %% |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|\n");
  std::vector<double> fast, slow;
  double worst_change = 0.0;
  for (const double y : hitflux::sim::kSameFluxBoxY) {
    for (const double z : hitflux::sim::kSameFluxBoxZ) {
      const Eigen::Vector3d point(hitflux::sim::kSameFluxFlatContactX, y, z);
      const Query a = timed_query(model, point, analytic);
      const Query d = timed_query(model, point, differences);
      fast.push_back(a.seconds);
      slow.push_back(d.seconds);
      const double change = d.flux > 0.0 ? 100.0 * (a.flux - d.flux) / d.flux : 0.0;
      worst_change = std::fmax(worst_change, std::fabs(change));
      std::printf("| %.3f | %.3f | %.1f | %.1f | %.4f | %.4f | %+.3f |\n", y, z, 1e3 * a.seconds,
                  1e3 * d.seconds, a.flux, d.flux, change);
    }
  }
  const double fast_median = median(fast), slow_median = median(slow);
  std::printf(
      "\n%s: query median %.1f ms, largest %.1f ms, %.1f queries/s (forward "
      "difference: median %.1f ms, largest %.1f ms, %.2f queries/s; %.1fx); largest phi_max "
      "change %.3f %%\n",
      Robot::kName.data(), 1e3 * fast_median, 1e3 * *std::max_element(fast.begin(), fast.end()),
      1.0 / fast_median, 1e3 * slow_median, 1e3 * *std::max_element(slow.begin(), slow.end()),
      1.0 / slow_median, slow_median / fast_median, worst_change);
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 100;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seeds") == 0 && i + 1 < argc) {
      char* end = nullptr;
      const long n = std::strtol(argv[++i], &end, 10);
      if (end == argv[i] || *end != '\0' || n < 1 || n > 100000) {
        std::fprintf(stderr,
                     "hitflux-bench-planner: --seeds must be an integer in [1, 100000], "
                     "got '%s'\n",
                     argv[i]);
        return 2;
      }
      seeds = static_cast<int>(n);
    } else {
      std::fprintf(stderr, "usage: hitflux-bench-planner [--seeds N]\n");
      return 2;
    }
  }
  std::printf(
      "plan_feasibility at the 16 hit points of Fig. 8c: the flux ascent on the analytic "
      "gradient and on forward differences\n");
  run<hitflux::robots::iiwa7::Robot>(seeds);
  run<hitflux::robots::iiwa14_pybullet::Robot>(seeds);
  return 0;
}

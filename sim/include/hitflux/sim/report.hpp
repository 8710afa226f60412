// Output of a simulated hit: the trajectory as CSV, plots through gnuplot
// (a subprocess writing PNG), and the summary table.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

#include "hitflux/sim/hit_run.hpp"

namespace hitflux::sim {

/// Writes the samples as CSV (fixed columns, %.9g): deterministic bytes for a
/// deterministic run. Throws std::runtime_error when the file cannot be written.
void write_trajectory_csv(const HitRun& run, const Eigen::Vector3d& direction,
                          const std::filesystem::path& path);

/// Runs gnuplot on `csv` to make a three-panel PNG (speeds along h and flux;
/// lambda_h; positions along h) at `png`. Returns an empty string on success,
/// otherwise why it failed (gnuplot missing, non-zero exit).
std::string plot_trajectory(const std::filesystem::path& csv, const HitSummary& summary,
                            const std::filesystem::path& png);

/// The summary table the `hit` command ends with.
void print_summary(std::FILE* out, const Scenario& scenario, const HitSummary& summary);
/// The peak commanded and measured joint acceleration and jerk before contact
/// next to the robot's limits, the torque demand and the motion faults.
void print_motion_limits(std::FILE* out, const HitSummary& summary);

}  // namespace hitflux::sim

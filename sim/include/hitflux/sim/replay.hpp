// Replay files of simulated runs and the offline HTML viewer built from them.
//
// Format "hitflux-replay" version 1 (JSON; documented with units in viewer/README.md): the robot,
// the link capsules sized from the model's link masses, striker, table, boxes, hitting line,
// contact instant, and per frame at a fixed display rate (50 frames per simulated second) the
// link points (base, joint origins, tool point), the tool orientation, the box poses, the DS's
// virtual end effector (eq. 9), lambda_h, m_h, end-effector speed, flux and Stein divergence.
// Deterministic bytes for a deterministic run; a 5 s run is about 0.11 MB.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "hitflux/sim/arm.hpp"
#include "hitflux/sim/hit_run.hpp"
#include "hitflux/sim/scenario.hpp"

namespace hitflux::sim {

/// Replay frames per second of simulated time.
inline constexpr double kReplayFrameRate = 50.0;

/// Everything of one replay but the per-frame arm pose, which needs the robot's chain.
struct ReplayData {
  std::string robot, title;
  std::vector<std::string> link_names;
  std::vector<double> link_radii;  ///< m, one per link segment (link_points i -> i + 1)
  StrikerSpec striker;
  TableSpec table;
  std::vector<Eigen::Vector3d> box_sizes;
  Eigen::Vector3d line_point = Eigen::Vector3d::Zero(), line_direction = Eigen::Vector3d::UnitX();
  int contact_frame = -1;  ///< -1: no contact
  double contact_time = 0.0;
  struct Frame {
    double time = 0.0;
    std::vector<Eigen::Vector3d> link_points;
    Eigen::Quaterniond tool = Eigen::Quaterniond::Identity();
    std::vector<Eigen::Matrix<double, 7, 1>> boxes;  ///< x, y, z, qw, qx, qy, qz
    Eigen::Vector3d virtual_end_effector = Eigen::Vector3d::Zero();
    double lambda_h = 0.0, effective_mass = 0.0, speed = 0.0, flux = 0.0, stein = NAN;
  };
  std::vector<Frame> frames;
};

/// The replay of run `run` of scenario `s` (robot Robot): samples picked at kReplayFrameRate, the
/// contact frame being the first sample after the contact.
template <class Robot>
ReplayData make_replay(const Scenario& s, const HitRun& run) {
  constexpr int N = Robot::kDof;
  const auto& chain = Robot::chain();
  ReplayData r;
  r.robot = s.robot;
  char flux[64];
  std::snprintf(flux, sizeof flux, ", desired flux %.3g m/s", s.controller.desired_flux);
  r.title = s.robot + ": " + std::filesystem::path(s.source).filename().string() + flux;
  r.link_names.push_back("base");
  r.link_radii.push_back(0.07);
  for (int i = 0; i < N; ++i) {
    const JointData& j = chain.joints[static_cast<std::size_t>(i)];
    r.link_names.emplace_back(j.child_link);
    // A capsule of a link's mass at the density of aluminium-clad motor links, ~1000 kg/m^3 over
    // a 0.3 m length: r = sqrt(m / (1000 pi 0.3)), within 2 to 8 cm.
    r.link_radii.push_back(std::clamp(std::sqrt(j.mass / (1000.0 * 3.14159265 * 0.3)), 0.02, 0.08));
  }
  r.striker = s.striker;
  r.table = s.table;
  for (const BoxSpec& b : s.boxes) r.box_sizes.push_back(b.size);
  r.line_point = s.hit_point();
  r.line_direction = s.controller.direction.normalized();
  const double period = 1.0 / kReplayFrameRate;
  double next = 0.0;
  for (const HitSample& sample : run.samples) {
    if (sample.time + 1e-9 < next) continue;
    next += period * std::floor((sample.time + 1e-9 - next) / period + 1.0);
    ReplayData::Frame f;
    f.time = sample.time;
    const ChainPose<N> pose = chain_pose<N>(chain, joint_vector<Robot>(sample.q));
    f.link_points.push_back(Eigen::Vector3d::Zero());
    for (int i = 0; i < N; ++i)
      f.link_points.push_back(pose.joint[static_cast<std::size_t>(i)].translation());
    f.link_points.push_back(pose.tool.translation());
    f.tool = Eigen::Quaterniond(pose.tool.linear());
    f.boxes.assign(sample.boxes.begin(), sample.boxes.end());
    f.virtual_end_effector =
        r.line_point + (sample.tool - r.line_point).dot(r.line_direction) * r.line_direction;
    f.lambda_h = sample.directional_inertia;
    f.effective_mass = sample.effective_mass;
    f.speed = sample.tool_velocity.norm();
    f.flux = sample.flux;
    f.stein = sample.stein_divergence;
    if (r.contact_frame < 0 && sample.after_contact) {
      r.contact_frame = static_cast<int>(r.frames.size());
      r.contact_time = run.summary.contact_time;
    }
    r.frames.push_back(std::move(f));
  }
  return r;
}

/// The replay as JSON text (format hitflux-replay, version 1).
std::string replay_json(const ReplayData& replay);

/// Writes make_replay's JSON to `path` (directories created). Throws std::runtime_error when the
/// file cannot be written.
void write_replay(const ReplayData& replay, const std::filesystem::path& path);

/// make_replay + write_replay for a scenario of any known robot.
void write_replay(const Scenario& s, const HitRun& run, const std::filesystem::path& path);

/// A file-system-safe file name from a run's description ("iiwa7 box (0.2, 0.3)" ->
/// "iiwa7_box_0.2_0.3").
std::string replay_file_name(const std::string& source);

/// A file of the replay viewer (data_directory() / "viewer" / name: viewer.html.in, viewer.js,
/// three.module.min.js); throws std::runtime_error naming the path when it is missing.
std::filesystem::path viewer_file(std::string_view name);

/// The self-contained offline viewer page for one or two replay JSON texts (side by side), from
/// the template and the installed three.js. Throws std::runtime_error naming a missing file.
std::string viewer_html(const std::vector<std::string>& replay_jsons);

/// Whether this build vendored the viewer's three.js (CMake option HITFLUX_BUILD_VIEWER): without
/// it the tools write replays but no viewer pages, and say so.
bool viewer_built() noexcept;

/// viewer_html written to `path`; throws std::runtime_error naming a missing data file or a file
/// that cannot be written.
void write_viewer_page(const std::filesystem::path& path,
                       const std::vector<std::string>& replay_jsons);

}  // namespace hitflux::sim

// A hitting scenario read from TOML (sim/scenarios/*.toml): robot, table,
// boxes, hitting block, actuation, controller and timing. Every error names
// the field and the value (std::invalid_argument).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hitflux/hitting_controller.hpp"
#include "hitflux/sim/arm.hpp"
#include "hitflux/sim/environment.hpp"

namespace hitflux::sim {

enum class Actuation : std::uint8_t {
  kTorque,  ///< model-based torque loop: g(q) + M(q) Kv (qd_cmd - qd) + C qd, effort-limited
  kVelocityMotors,  ///< ODE joint velocity motors, dParamFMax = effort limits
};

struct ControllerSpec {
  ControlMode mode = ControlMode::kIncreasingInertia;
  TaskMotion motion = TaskMotion::kHit;  ///< "hit" (default) or "reach"
  int target_box = 0;                    ///< hit point x* = its centre, unless `target` is set
  /// x* (m) when it is not the target box's centre (reaching motions).
  std::optional<Eigen::Vector3d> target;
  /// Push and release (Table IV): the controller hears of the contact only
  /// when the tool passes this point along h (m), not at the first touch.
  std::optional<Eigen::Vector3d> release_point;
  /// Lambda* (kg), SPD: required by mode "inertia_qp"; in the other modes the
  /// run records the Stein divergence to it (eq. 23) without controlling it.
  std::optional<Eigen::Matrix3d> desired_inertia_matrix;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< h
  double desired_flux = 0.6;                             ///< m/s
  /// Mass the controller assumes (kg); <= 0 in the file is rejected, absent
  /// means the target box's true mass.
  double object_mass = 0.0;
  double baseline_speed = 1.0;
  double desired_inertia = 6.0;
  /// "effective_mass" (default) or "directional" (the paper's lambda_h).
  ImpactInertia impact_inertia = ImpactInertia::kEffectiveMass;
  double ds_rate = 6.0;
  double sigma = 0.05;
  /// "exact_speed" (default), "paper" (eq. 8 as printed) or "constant_speed" (eq. 8 rescaled
  /// to the hitting speed, the authors' code); hitting_ds.hpp.
  HittingDsForm ds_form = HittingDsForm::kExactSpeed;
  double ds_tube = 0.005;  ///< m, radius about the hitting line with the exact hitting speed
  /// Eq. 24 with the Stein and |qd| terms in the task's null space (true, default) or as
  /// printed (false); inertia_qp.hpp.
  bool qp_task_priority = true;
  /// Commands shaped within the robot's acceleration and jerk limits (the
  /// controller's limit_motion; hitting_controller.hpp).
  bool limit_motion = false;
  double beta1 = 1.0;
  double beta2 = 1.0;
  /// 1/s, > 0: the face alignment's rate (the controller's face_alignment_rate), with the
  /// striker's face_axis.
  double face_alignment_rate = kDefaultFaceAlignmentRate;
  double post_impact_distance = 0.05;
  std::vector<double> q_m_seed;   ///< rad, one per joint
  std::vector<double> initial_q;  ///< rad, the arm's start (at rest)
  /// rad, one per joint or empty: q_m given directly (the null-space
  /// attractor; a hit plan's impact configuration), skipping eq. 14.
  std::vector<double> posture;
  /// rad, empty or waypoints of one entry per joint each, concatenated: a joint-space approach
  /// from initial_q through them (JointApproach; within 0.02 rad of each intermediate one, to
  /// rest at the last) precedes the hit, e.g. a hit plan's ready configuration.
  std::vector<double> ready_q;
};

/// Disturbances between the simulated arm and the controller, for repeated hits (run_hit; the
/// robot-link path leaves them out): Gaussian noise, drawn from the scenario's seed, on every
/// joint position and velocity the controller reads, and a delay between a command and the
/// period it is actuated in (zero velocity before the first command arrives).
struct Perturbation {
  double joint_position_noise = 0.0;  ///< rad, standard deviation (>= 0)
  double joint_velocity_noise = 0.0;  ///< rad/s, standard deviation (>= 0)
  int actuation_delay = 0;            ///< control periods, in [0, 100]
  bool any() const {
    return joint_position_noise > 0.0 || joint_velocity_noise > 0.0 || actuation_delay > 0;
  }
};

struct Scenario {
  std::string source;  ///< file name, for messages
  std::string robot = "iiwa7";
  unsigned long seed = 0;
  double duration = 4.0;         ///< s, upper bound on the simulated time
  double control_rate = 1000.0;  ///< Hz
  int physics_substeps = 1;      ///< ODE steps per control period
  double settle_speed = 0.002;   ///< m/s: the box counts as stopped below it
  WorldSettings world;           ///< gravity is the robot chain's
  Actuation actuation = Actuation::kTorque;
  double velocity_gain = 100.0;  ///< Kv of the torque loop, 1/s
  StrikerSpec striker;
  TableSpec table;
  std::vector<BoxSpec> boxes;
  ControllerSpec controller;
  Perturbation perturbation;

  double control_period() const { return 1.0 / control_rate; }
  double physics_step() const { return control_period() / physics_substeps; }
  const BoxSpec& target_box() const {
    return boxes.at(static_cast<std::size_t>(controller.target_box));
  }
  /// x* of the controller (m).
  Eigen::Vector3d hit_point() const { return controller.target.value_or(target_box().position); }
};

/// Parses TOML text; `source` names it in messages. Checks every field, the
/// robot-specific ones too (joint counts, limits, reach of the hit point), for the robot the
/// scenario names among the shipped ones (ShippedRobots).
Scenario parse_scenario(std::string_view text, const std::string& source);
Scenario load_scenario(const std::filesystem::path& path);

/// The fields of a scenario file, each checked on its own; none of the checks that need the
/// robot (check_scenario does those).
Scenario parse_scenario_fields(std::string_view text, const std::string& source);

/// The checks parse_scenario makes once the fields are read (boxes not inside
/// the table, joint vectors and limits, reach of x*), for scenarios built or
/// edited in code; throws std::invalid_argument naming the field. The robot must be a shipped one.
void check_scenario(const Scenario& s);

/// Robots the simulator knows, by Robot::kName.
const std::vector<std::string>& known_robots();

namespace detail {
[[noreturn]] void fail(const std::string& source, const std::string& what);
std::string number_text(double v);
std::string vector_text(const Eigen::Vector3d& v);
/// Boxes against the table and the target box index.
void check_scenario_layout(const Scenario& s);
/// The file's text; std::invalid_argument naming a file that cannot be read.
std::string scenario_text(const std::filesystem::path& path);

template <class Robot>
void check_robot_fields(const Scenario& s) {
  constexpr int N = Robot::kDof;
  const auto& chain = Robot::chain();
  auto check_joints = [&](const std::vector<double>& q, const char* field, bool within_limits) {
    if (q.size() != static_cast<std::size_t>(N)) {
      detail::fail(s.source, std::string("controller.") + field + " must have " +
                                 std::to_string(N) + " entries (one per joint of " +
                                 std::string(Robot::kName) + "), got " + std::to_string(q.size()));
    }
    for (int i = 0; i < N && within_limits; ++i) {
      const JointData& j = chain.joints[static_cast<std::size_t>(i)];
      if (q[static_cast<std::size_t>(i)] < j.lower || q[static_cast<std::size_t>(i)] > j.upper) {
        detail::fail(s.source, std::string("controller.") + field + "[" + std::to_string(i) +
                                   "] = " + detail::number_text(q[static_cast<std::size_t>(i)]) +
                                   " rad is outside joint '" + std::string(j.name) + "' limits [" +
                                   detail::number_text(j.lower) + ", " +
                                   detail::number_text(j.upper) + "]");
      }
    }
  };
  check_joints(s.controller.initial_q, "initial_q", true);
  check_joints(s.controller.q_m_seed, "q_m_seed", false);
  if (!s.controller.posture.empty()) check_joints(s.controller.posture, "posture", true);
  // ready_q: one or more approach waypoints, N entries each, concatenated.
  const std::vector<double>& ready = s.controller.ready_q;
  if (ready.size() % static_cast<std::size_t>(N) != 0) {
    detail::fail(s.source, "controller.ready_q must have a multiple of " + std::to_string(N) +
                               " entries (waypoints of " + std::string(Robot::kName) + "), got " +
                               std::to_string(ready.size()));
  }
  for (std::size_t w = 0; w < ready.size(); w += static_cast<std::size_t>(N)) {
    check_joints(std::vector<double>(ready.begin() + static_cast<std::ptrdiff_t>(w),
                                     ready.begin() + static_cast<std::ptrdiff_t>(w) + N),
                 "ready_q", true);
  }
  // Reach sphere about the first joint's origin: the joint offsets' lengths
  // plus the tool offset (a bound; the controller checks true reachability).
  double reach = 0.0;
  for (const JointData& j : chain.joints) reach += to_vector(j.origin.translation).norm();
  reach += to_vector(chain.tool.translation).norm();
  const Eigen::Vector3d shoulder = to_vector(chain.joints[0].origin.translation);
  const Eigen::Vector3d target = s.hit_point();
  const double distance = (target - shoulder).norm();
  if (distance >= reach) {
    detail::fail(
        s.source,
        (s.controller.target ? std::string("controller.target ")
                             : "box[" + std::to_string(s.controller.target_box) + "].position ") +
            detail::vector_text(target) + " (the controller's x*) is out of reach of " +
            std::string(Robot::kName) + ": " + detail::number_text(distance) +
            " m from the base, reach " + detail::number_text(reach) + " m");
  }
}

}  // namespace detail

/// check_scenario for a scenario of `Robot` (any generated robot): s.robot must be Robot::kName.
template <class Robot>
void check_scenario(const Scenario& s) {
  if (s.robot != Robot::kName) {
    detail::fail(s.source,
                 "robot '" + s.robot + "' where " + std::string(Robot::kName) + " was expected");
  }
  detail::check_scenario_layout(s);
  detail::check_robot_fields<Robot>(s);
}

/// parse_scenario and load_scenario for a scenario of `Robot` (any generated robot: the file's
/// `robot` must be Robot::kName).
template <class Robot>
Scenario parse_scenario(std::string_view text, const std::string& source) {
  Scenario s = parse_scenario_fields(text, source);
  check_scenario<Robot>(s);
  return s;
}
template <class Robot>
Scenario load_scenario(const std::filesystem::path& path) {
  return parse_scenario<Robot>(detail::scenario_text(path), path.string());
}

}  // namespace hitflux::sim

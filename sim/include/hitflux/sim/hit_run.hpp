// One simulated hit: the scenario's arm, table and boxes in ODE, the hitting
// controller at the control rate, the joint actuation at every physics step,
// the pre-impact state (lambda_h, end-effector speed, flux, eq. 7) from the
// last control step before the block touches the target box, and the box's
// post-impact speed against eq. 6.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "hitflux/flux.hpp"
#include "hitflux/hitting_controller.hpp"
#include "hitflux/inertia_metrics.hpp"
#include "hitflux/joint_approach.hpp"
#include "hitflux/model.hpp"
#include "hitflux/motion_limits.hpp"
#include "hitflux/sim/arm.hpp"
#include "hitflux/sim/environment.hpp"
#include "hitflux/sim/scenario.hpp"

namespace hitflux::sim {

/// One row of the trajectory, every control step.
struct HitSample {
  double time = 0.0;                                        ///< s
  std::vector<double> q, qd;                                ///< rad, rad/s
  Eigen::Vector3d tool = Eigen::Vector3d::Zero();           ///< m
  Eigen::Vector3d tool_velocity = Eigen::Vector3d::Zero();  ///< m/s
  double directional_inertia = 0.0;                         ///< lambda_h, kg
  double effective_mass = 0.0;                              ///< m_h, kg
  /// eq. 7 at the measured state with the controller's impact inertia, m/s
  double flux = 0.0;
  double commanded_speed = 0.0;  ///< |x*_dot| of the DS, m/s
  /// Stein divergence (eq. 23) of Lambda_t to the scenario's desired inertia
  /// matrix; NaN when the scenario has none.
  double stein_divergence = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3d box = Eigen::Vector3d::Zero();           ///< target box centre, m
  Eigen::Vector3d box_velocity = Eigen::Vector3d::Zero();  ///< m/s
  /// Every box's pose: x, y, z (m), orientation quaternion w, x, y, z.
  std::vector<Eigen::Matrix<double, 7, 1>> boxes;
  double max_effort_ratio = 0.0;  ///< max_i |tau_i| / effort_i (torque mode)
  bool saturated = false;         ///< joints held at bounds, or the command scaled / clipped
  bool after_contact = false;
  /// Flat striker (striker face_axis): angle between the face normal and h, rad
  /// (from the tool rotation, not the controller); NaN without a face axis.
  double face_misalignment = std::numeric_limits<double>::quiet_NaN();
  /// Distance of the tool point from the hitting line {x* + s h}, m.
  double line_distance = 0.0;
};

struct HitSummary {
  bool contact = false;
  double contact_time = 0.0;  ///< s
  Eigen::Vector3d contact_point = Eigen::Vector3d::Zero();
  double contact_normal_angle = 0.0;  ///< deg between the contact normal and h
  /// m: distance of the contact point from the line along h through the box's
  /// centre; eq. 6 assumes zero (the impulse through the centre of mass).
  double contact_offset = 0.0;
  double box_spin = 0.0;      ///< |omega| of the box after the contact step, rad/s
  double desired_flux = 0.0;  ///< m/s
  double object_mass = 0.0;   ///< true mass, kg
  double assumed_mass = 0.0;  ///< mass the controller used, kg
  double restitution = 0.0;
  // Last control step before contact:
  double directional_inertia = 0.0;  ///< lambda_h, kg
  double tool_speed_along_h = 0.0;   ///< m/s
  double tool_speed = 0.0;           ///< |v_ee|, m/s
  /// The command was saturated (joints held at bounds, or scaled / clipped):
  /// the arm's limits were binding.
  bool saturated_at_impact = false;
  /// Speed along h the desired flux needs there (eq. 22 with the controller's
  /// impact inertia and assumed mass), m/s.
  double required_speed = 0.0;
  /// The controller's impact inertia (config impact_inertia), kg.
  ImpactInertia impact_inertia = ImpactInertia::kEffectiveMass;
  double achieved_flux = 0.0;        ///< eq. 7 with the true mass and that inertia, m/s
  double predicted_box_speed = 0.0;  ///< (1 + e) phi (eq. 6), m/s
  /// Effective mass a frictionless (normal-only) impulse along h meets,
  /// 1 / (h^T Lambda_t^-1 h), kg: equal to lambda_h = h^T Lambda_t h (eq. 3)
  /// only when h is an eigenvector of Lambda_t.
  double normal_effective_mass = 0.0;
  /// Eq. 6 with normal_effective_mass, m/s.
  double predicted_box_speed_normal = 0.0;
  /// Eq. 6 with lambda_h (the paper's prediction), m/s.
  double predicted_box_speed_directional = 0.0;
  double simulated_box_speed = 0.0;  ///< along h, end of the contact step, m/s
  double predicted_travel = 0.0;     ///< v^2 / (2 mu g) from the simulated speed, m
  Eigen::Vector3d box_start = Eigen::Vector3d::Zero();
  Eigen::Vector3d box_end = Eigen::Vector3d::Zero();
  double box_travel = 0.0;  ///< horizontal displacement, m
  bool box_stopped = false;
  bool box_left_table = false;
  int contact_events = 0;       ///< separate striker-box contacts
  double simulated_time = 0.0;  ///< s
  int controller_failures = 0;  ///< steps with a failed status (held)
  /// Set by run_scenarios when ODE reported an error and the run stopped.
  std::string simulator_error;
  int command_limited_steps = 0;  ///< steps whose command was scaled or clipped
  // Push and release (scenario release_point): the control step at which the
  // tool passed the release point.
  bool released = false;
  double release_time = 0.0;        ///< s
  double release_tool_speed = 0.0;  ///< along h, m/s
  double release_box_speed = 0.0;   ///< along h, m/s
  /// Largest |v_ee| in the 0.2 s after the first contact (interception), m/s.
  double post_impact_tool_speed = 0.0;
  // Joint-space approach to the scenario's ready_q before the hit (when set):
  bool approach_completed = false;
  double approach_time = 0.0;  ///< s until the arm was at rest at ready_q
  // At the end of the run:
  Eigen::Vector3d final_tool = Eigen::Vector3d::Zero();  ///< m
  double final_position_error = 0.0;                     ///< |tool - x*|, m
  double final_directional_inertia = 0.0;                ///< lambda_h, kg
  double final_effective_mass = 0.0;                     ///< m_h, kg
  /// Stein divergence (eq. 23) at the first and the last step (NaN without a
  /// desired inertia matrix).
  double initial_stein_divergence = std::numeric_limits<double>::quiet_NaN();
  double final_stein_divergence = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> final_q;  ///< rad
  // The robot's acceleration and jerk limits (motion_limits.hpp) as a position-
  // controlled arm checks them: each control period's joint velocity command
  // against the previous one (the first against the arm's velocity at rest).
  /// Command steps before the first contact beyond a limit (a real arm faults).
  int motion_faults = 0;
  std::string first_motion_fault;  ///< time, joint, bound and value of the first
  /// Per joint, before the first contact: the largest commanded |qdd| (rad/s^2)
  /// and |jerk| (rad/s^3), and the largest measured |qdd| (rad/s^2, from the
  /// arm's joint velocities one period apart).
  std::vector<double> peak_command_acceleration, peak_command_jerk, peak_joint_acceleration;
  /// The limits checked (Model::acceleration_limits, jerk_limits), per joint.
  std::vector<double> acceleration_limits, jerk_limits;
  /// max_i |tau_i| / effort_i of the torque loop over the periods before the first contact.
  double max_effort_ratio_before_contact = 0.0;
  // Flat striker (striker face_axis), from the tool rotation, rad; NaN without a face axis:
  /// at the last control step before contact;
  double face_misalignment_at_contact = std::numeric_limits<double>::quiet_NaN();
  /// the largest from the first step the tool came within kLineReached of the hitting line
  /// up to contact (NaN when it never did before contact).
  double face_misalignment_on_line = std::numeric_limits<double>::quiet_NaN();
  /// s, when the tool first came within kLineReached of the hitting line (NaN: never).
  double line_reached_time = std::numeric_limits<double>::quiet_NaN();
};

/// m: the tool has joined the hitting line when it is this close to it (the
/// default ds_tube, where the DS runs at the exact hitting speed).
inline constexpr double kLineReached = 0.005;

struct HitRun {
  HitSummary summary;
  std::vector<HitSample> samples;
};

template <class Robot>
typename Robot::JointVector joint_vector(const std::vector<double>& values) {
  typename Robot::JointVector q;
  if (values.size() != static_cast<std::size_t>(Robot::kDof)) {
    throw std::invalid_argument("joint vector of " + std::to_string(values.size()) +
                                " entries for " + std::string(Robot::kName) + " (" +
                                std::to_string(Robot::kDof) + " joints)");
  }
  for (int i = 0; i < Robot::kDof; ++i) q(i) = values[static_cast<std::size_t>(i)];
  return q;
}

template <class Robot>
HittingControllerConfig<Robot> controller_config(const Scenario& s) {
  const ControllerSpec& c = s.controller;
  HittingControllerConfig<Robot> config;
  config.mode = c.mode;
  config.motion = c.motion;
  config.hit_point = s.hit_point();
  config.desired_inertia_matrix = c.desired_inertia_matrix;
  config.direction = c.direction;
  config.object_mass = c.object_mass;
  config.desired_flux = c.desired_flux;
  config.baseline_speed = c.baseline_speed;
  config.desired_inertia = c.desired_inertia;
  config.impact_inertia = c.impact_inertia;
  config.ds_rate = c.ds_rate;
  config.sigma = c.sigma;
  config.ds_form = c.ds_form;
  config.ds_tube = c.ds_tube;
  config.qp_weights.task_priority = c.qp_task_priority;
  config.limit_motion = c.limit_motion;
  // The simulated torque loop lags a braking command by about 20 ms (measured: a joint braking
  // from 0.9 rad/s ran 5 mrad past the braking point); a position-controlled arm follows it.
  config.tracking_lag = s.actuation == Actuation::kTorque ? 0.02 : 0.0;
  config.beta1 = c.beta1;
  config.beta2 = c.beta2;
  config.post_impact_distance = c.post_impact_distance;
  config.face_axis = s.striker.face_axis;
  config.face_alignment_rate = c.face_alignment_rate;
  config.q_m_seed = joint_vector<Robot>(c.q_m_seed);
  if (!c.posture.empty()) config.null_space_posture = joint_vector<Robot>(c.posture);
  return config;
}

/// The torque loop's output: tau = M(q) Kv (qd_cmd - qd) + C(q, qd) qd + g(q)
/// (recursive Newton-Euler on the generated model), each joint clipped to its
/// effort limit. `effort_ratio` receives max_i |tau_i| / effort_i before clipping.
template <class Robot>
typename Robot::JointVector tracking_torques(const Model<Robot>& model,
                                             const typename Robot::JointVector& q,
                                             const typename Robot::JointVector& qd,
                                             const typename Robot::JointVector& qd_command,
                                             double gain, double& effort_ratio) {
  const typename Robot::JointVector qdd = gain * (qd_command - qd);
  typename Robot::JointVector tau;
  Robot::inverse_dynamics(q, qd, qdd, tau);
  const typename Robot::JointVector& limit = model.effort_limits();
  effort_ratio = (tau.array().abs() / limit.array()).maxCoeff();
  return tau.cwiseMax(-limit).cwiseMin(limit);
}

/// The simulated world of one scenario (ODE arm, table, boxes) stepped one
/// control period at a time by whoever computes the joint velocity command:
/// run_hit below with the controller in-process, or a robot-link emulator
/// whose client runs the controller in another process (port/). Each period:
/// launch_boxes, observe (the trajectory sample of the state before the
/// physics), actuate (the physics substeps with the command), end_step.
template <class Robot>
class HitWorld {
 public:
  using JointVector = typename Robot::JointVector;

  /// Builds the world of `s` (whose robot must be Robot). Throws
  /// std::invalid_argument for a scenario of another robot, std::runtime_error
  /// on an ODE error.
  explicit HitWorld(const Scenario& s)
      : s_(s), data_(model_), env_(world_settings(s)), h_(s.controller.direction) {
    env_.add_table(s.table);
    for (const BoxSpec& b : s.boxes) env_.add_box(b);
    arm_.emplace(env_, s.striker, joint_vector<Robot>(s.controller.initial_q));
    target_ = s.controller.target_box;
    const BoxSpec& box = s.target_box();
    HitSummary& out = run_.summary;
    out.desired_flux = s.controller.desired_flux;
    out.object_mass = box.mass;
    out.assumed_mass = s.controller.object_mass;
    out.restitution = box.restitution;
    out.impact_inertia = s.controller.impact_inertia;
    out.box_start = env_.box_state(target_).position;
    launched_.assign(s.boxes.size(), false);
    if (s.controller.desired_inertia_matrix) {
      desired_inertia_.emplace(*s.controller.desired_inertia_matrix);
    }
  }

  const Scenario& scenario() const { return s_; }
  const Model<Robot>& model() const { return model_; }
  double control_period() const { return s_.control_period(); }
  int steps() const { return static_cast<int>(std::ceil(s_.duration / s_.control_period())); }
  RobotState<Robot> state() const {
    RobotState<Robot> state;
    state.q = arm_->positions();
    state.qd = arm_->velocities();
    return state;
  }
  const HitSummary& summary() const { return run_.summary; }
  /// The striker's contact force this period (N, base frame; zero without contact).
  const Eigen::Vector3d& striker_force() const { return striker_force_; }
  /// Torques applied in the last physics substep (torque mode), N m.
  const JointVector& applied_torques() const { return applied_; }

  /// Gives each box its launch velocity once its launch time has come.
  void launch_boxes(double t) {
    for (std::size_t b = 0; b < s_.boxes.size(); ++b) {
      if (!launched_[b] && t >= s_.boxes[b].launch_time && !s_.boxes[b].launch_velocity.isZero()) {
        env_.set_box_velocity(static_cast<int>(b), s_.boxes[b].launch_velocity);
        launched_[b] = true;
      }
    }
  }

  /// Counts a controller status in the summary.
  void count_status(Status status) {
    if (failed(status)) ++run_.summary.controller_failures;
    if (status == Status::kCommandLimited) ++run_.summary.command_limited_steps;
  }

  /// Samples the state at time t (s) with the command computed for it. Returns
  /// the tool position when the tool passed the scenario's release point at
  /// this step (push and release), for the controller's contact latch.
  std::optional<Eigen::Vector3d> observe(double t, const RobotState<Robot>& state,
                                         double commanded_speed, bool saturated) {
    HitSummary& out = run_.summary;
    const BoxSpec& box = s_.target_box();
    sample_ = HitSample{};
    HitSample& sample = sample_;
    sample.time = t;
    sample.q.assign(state.q.data(), state.q.data() + Robot::kDof);
    sample.qd.assign(state.qd.data(), state.qd.data() + Robot::kDof);
    typename Robot::Jacobian J;
    Eigen::Matrix3d R;
    Robot::tool_pose_and_jacobian(state.q, R, sample.tool, J);
    sample.tool_velocity = J.template topRows<3>() * state.qd;
    if (s_.striker.face_axis) {
      const Eigen::Vector3d n = R * *s_.striker.face_axis;
      sample.face_misalignment = std::atan2(n.cross(h_).norm(), n.dot(h_));
    }
    {
      const Eigen::Vector3d unit = h_.normalized();
      const Eigen::Vector3d from_target = sample.tool - s_.hit_point();
      sample.line_distance = (from_target - from_target.dot(unit) * unit).norm();
    }
    if (succeeded(compute_translational_task_inertia(model_, data_, state.q))) {
      sample.directional_inertia = directional_inertia(data_.translational_inertia, h_);
      sample.effective_mass = effective_mass(data_, h_);
      const double impact = s_.controller.impact_inertia == ImpactInertia::kEffectiveMass
                                ? sample.effective_mass
                                : sample.directional_inertia;
      sample.flux = hitting_flux(impact, box.mass, sample.tool_velocity.dot(h_));
      if (desired_inertia_) {
        sample.stein_divergence = stein_divergence(*desired_inertia_, data_.translational_inertia);
      }
    }
    std::optional<Eigen::Vector3d> released;
    if (s_.controller.release_point && !out.released &&
        (sample.tool - *s_.controller.release_point).dot(h_) >= 0.0) {
      out.released = true;
      out.release_time = t;
      out.release_tool_speed = sample.tool_velocity.dot(h_);
      out.release_box_speed = env_.box_state(target_).velocity.dot(h_);
      released = sample.tool;
    }
    if (out.contact && t <= out.contact_time + 0.2) {
      out.post_impact_tool_speed =
          std::fmax(out.post_impact_tool_speed, sample.tool_velocity.norm());
    }
    sample.commanded_speed = commanded_speed;
    sample.saturated = saturated;
    const BoxState box_now = env_.box_state(target_);
    sample.box = box_now.position;
    sample.box_velocity = box_now.velocity;
    sample.boxes.resize(s_.boxes.size());
    for (std::size_t b = 0; b < s_.boxes.size(); ++b) {
      const BoxState pose = env_.box_state(static_cast<int>(b));
      sample.boxes[b] << pose.position, pose.orientation.w(), pose.orientation.x(),
          pose.orientation.y(), pose.orientation.z();
    }
    sample.after_contact = out.contact;
    if (!out.contact) pre_impact_ = sample;
    time_ = t;
    return released;
  }

  /// The physics of one control period with joint velocity command
  /// `qd_command` (N, rad/s): velocity motors, or the torque loop at every
  /// substep. `on_contact(point)` is called at the first striker-box contact.
  template <class OnContact>
  void actuate(const JointVector& qd_command, OnContact&& on_contact) {
    check_motion(qd_command);
    if (s_.actuation == Actuation::kVelocityMotors) {
      arm_->set_velocity_motors(qd_command, model_.effort_limits());
    }
    physics(
        [&](const JointVector& q, const JointVector& qd) {
          double ratio = 0.0;
          JointVector tau = tracking_torques(model_, q, qd, qd_command, s_.velocity_gain, ratio);
          sample_.max_effort_ratio = std::fmax(sample_.max_effort_ratio, ratio);
          return tau;
        },
        on_contact);
  }

  /// The physics of one control period with joint torques `torque` (N, N m)
  /// added to the arm's own gravity compensation (a torque-controlled robot),
  /// the sum clipped to the effort limits, whatever the scenario's actuation.
  template <class OnContact>
  void actuate_torques(const JointVector& torque, OnContact&& on_contact) {
    physics(
        [&](const JointVector& q, const JointVector&) {
          JointVector gravity;
          Robot::gravity_torques(q, gravity);
          const JointVector& limit = model_.effort_limits();
          const JointVector tau = torque + gravity;
          sample_.max_effort_ratio =
              std::fmax(sample_.max_effort_ratio, (tau.array().abs() / limit.array()).maxCoeff());
          return JointVector(tau.cwiseMax(-limit).cwiseMin(limit));
        },
        on_contact, true);
  }

  /// Stores the period's sample and prints progress; false when the run is
  /// over (the box left the table, or it stopped after the interaction).
  bool end_step(int k) {
    HitSummary& out = run_.summary;
    run_.samples.push_back(sample_);
    const HitSample& sample = sample_;
    const double t = time_;
    const int progress_every = std::max(1, static_cast<int>(std::lround(0.25 / control_period())));
    if (progress_ != nullptr && k % progress_every == 0) {
      std::fprintf(progress_,
                   "  t = %.3f s  tool (%.3f, %.3f, %.3f) m  v.h %.3f m/s  lambda_h %.3f kg  flux "
                   "%.3f m/s%s\n",
                   t, sample.tool.x(), sample.tool.y(), sample.tool.z(),
                   sample.tool_velocity.dot(h_), sample.directional_inertia, sample.flux,
                   out.contact ? "  (after contact)" : "");
      std::fflush(progress_);
    }
    const BoxState after = env_.box_state(target_);
    if (after.position.z() < env_.table().top() - 0.05) {
      out.box_left_table = true;
      return false;
    }
    const bool interaction_over = out.contact && (!s_.controller.release_point || out.released);
    if (interaction_over && t > std::fmax(out.contact_time, out.release_time) + 0.05 &&
        after.velocity.head<2>().norm() < s_.settle_speed && after.angular_velocity.norm() < 0.05) {
      out.box_stopped = true;
      return false;
    }
    return true;
  }

  void set_progress(std::FILE* progress) { progress_ = progress; }
  /// Records that the joint-space approach ended at time t (s).
  void approach_done(double t) {
    run_.summary.approach_completed = true;
    run_.summary.approach_time = t;
  }
  /// Room for `periods` trajectory samples, so that stepping does not
  /// reallocate (and copy) the trajectory on the way.
  void reserve(std::size_t periods) { run_.samples.reserve(periods); }

  /// The summary of the run so far (pre-impact state, eq. 6 predictions, box
  /// travel) and the trajectory; the world is spent afterwards.
  HitRun finish() {
    HitSummary& out = run_.summary;
    const Scenario& s = s_;
    const Eigen::Vector3d h = h_;
    const BoxSpec& box = s.target_box();
    const double dt = control_period();
    out.simulated_time = run_.samples.empty() ? 0.0 : run_.samples.back().time + dt;
    if (!run_.samples.empty()) {
      const HitSample& last = run_.samples.back();
      out.final_tool = last.tool;
      out.final_position_error = (last.tool - s.hit_point()).norm();
      out.final_directional_inertia = last.directional_inertia;
      out.final_effective_mass = last.effective_mass;
      out.initial_stein_divergence = run_.samples.front().stein_divergence;
      out.final_stein_divergence = last.stein_divergence;
      out.final_q = last.q;
    }
    for (const HitSample& sample : run_.samples) {
      if (sample.after_contact) break;
      out.max_effort_ratio_before_contact =
          std::fmax(out.max_effort_ratio_before_contact, sample.max_effort_ratio);
      if (std::isnan(out.line_reached_time) && sample.line_distance <= kLineReached) {
        out.line_reached_time = sample.time;
      }
      if (!std::isnan(out.line_reached_time) && s.striker.face_axis) {
        out.face_misalignment_on_line =
            std::isnan(out.face_misalignment_on_line)
                ? sample.face_misalignment
                : std::fmax(out.face_misalignment_on_line, sample.face_misalignment);
      }
    }
    out.face_misalignment_at_contact = pre_impact_.face_misalignment;
    const HitSample& pre_impact = pre_impact_;
    out.directional_inertia = pre_impact.directional_inertia;
    out.tool_speed_along_h = pre_impact.tool_velocity.dot(h);
    out.tool_speed = pre_impact.tool_velocity.norm();
    out.saturated_at_impact = pre_impact.saturated;
    out.achieved_flux = pre_impact.flux;
    out.predicted_box_speed = post_impact_object_speed(out.achieved_flux, box.restitution);
    if (!pre_impact.q.empty() && succeeded(compute_translational_task_inertia(
                                     model_, data_, joint_vector<Robot>(pre_impact.q)))) {
      out.normal_effective_mass = 1.0 / h.dot(data_.translational_inertia.inverse() * h);
      const double impact = s.controller.impact_inertia == ImpactInertia::kEffectiveMass
                                ? out.normal_effective_mass
                                : out.directional_inertia;
      out.required_speed =
          hitting_speed_for_flux(impact, s.controller.object_mass, s.controller.desired_flux);
      out.predicted_box_speed_normal = post_impact_object_speed(
          hitting_flux(out.normal_effective_mass, box.mass, out.tool_speed_along_h),
          box.restitution);
      out.predicted_box_speed_directional = post_impact_object_speed(
          hitting_flux(out.directional_inertia, box.mass, out.tool_speed_along_h), box.restitution);
    }
    const double g = to_vector(Robot::chain().gravity).norm();
    out.predicted_travel =
        out.simulated_box_speed * out.simulated_box_speed / (2.0 * box.friction * g);
    out.box_end = env_.box_state(target_).position;
    out.box_travel = (out.box_end - out.box_start).template head<2>().norm();
    return std::move(run_);
  }

 private:
  /// Physics substeps of one control period; `torques(q, qd)` gives the
  /// joint torques of a substep (torque actuation, or `always_torque`).
  template <class Torques, class OnContact>
  void physics(Torques&& torques, OnContact&& on_contact, bool always_torque = false) {
    HitSummary& out = run_.summary;
    const double physics_dt = s_.physics_step();
    striker_force_.setZero();
    for (int sub = 0; sub < s_.physics_substeps; ++sub) {
      if (always_torque || s_.actuation == Actuation::kTorque) {
        applied_ = torques(arm_->positions(), arm_->velocities());
        arm_->apply_torques(applied_);
      }
      env_.step(physics_dt);
      const StepContacts& c = env_.contacts();
      const bool touching = c.striker_box && c.box == target_;
      if (c.striker_box && c.striker_force.squaredNorm() > striker_force_.squaredNorm()) {
        striker_force_ = c.striker_force;
      }
      if (touching && !touching_before_) ++out.contact_events;
      touching_before_ = touching;
      if (touching && !out.contact) {
        out.contact = true;
        out.contact_time = time_ + (sub + 1) * physics_dt;
        out.contact_point = c.point;
        out.contact_normal_angle =
            std::acos(std::fmin(1.0, std::fabs(c.normal.dot(h_)))) * 180.0 / std::numbers::pi;
        const BoxState struck = env_.box_state(target_);
        out.simulated_box_speed = struck.velocity.dot(h_);
        const Eigen::Vector3d arm_of_impulse = c.point - struck.position;
        out.contact_offset = (arm_of_impulse - arm_of_impulse.dot(h_) * h_).norm();
        out.box_spin = struck.angular_velocity.norm();
        on_contact(c.point);
        if (progress_ != nullptr) {
          std::fprintf(progress_, "  t = %.3f s  contact: box leaves at %.4f m/s along h\n",
                       out.contact_time, out.simulated_box_speed);
        }
      }
    }
  }

  /// The acceleration and jerk check of a position-controlled arm on this
  /// period's command, and the peaks before the first contact.
  void check_motion(const JointVector& qd_command) {
    HitSummary& out = run_.summary;
    const double dt = control_period();
    if (out.peak_command_acceleration.empty()) {
      out.peak_command_acceleration.assign(Robot::kDof, 0.0);
      out.peak_command_jerk.assign(Robot::kDof, 0.0);
      out.peak_joint_acceleration.assign(Robot::kDof, 0.0);
      const JointVector& a = model_.acceleration_limits();
      const JointVector& j = model_.jerk_limits();
      out.acceleration_limits.assign(a.data(), a.data() + Robot::kDof);
      out.jerk_limits.assign(j.data(), j.data() + Robot::kDof);
      last_command_ = arm_->velocities();
      last_command_acceleration_.setZero();
    }
    const JointVector acceleration = (qd_command - last_command_) / dt;
    if (!out.contact) {
      const MotionLimitViolation v =
          check_joint_motion<Robot::kDof>(last_command_, last_command_acceleration_, qd_command,
                                          model_.acceleration_limits(), model_.jerk_limits(), dt);
      if (v) {
        if (out.motion_faults++ == 0) {
          char text[160];
          std::snprintf(text, sizeof text, "t = %.3f s: joint %d %s %.6g > limit %.6g", time_,
                        v.joint + 1,
                        v.limit == MotionLimit::kAcceleration ? "acceleration" : "jerk", v.value,
                        v.bound);
          out.first_motion_fault = text;
        }
      }
      const JointVector measured = arm_->velocities();
      for (int i = 0; i < Robot::kDof; ++i) {
        const auto k = static_cast<std::size_t>(i);
        out.peak_command_acceleration[k] =
            std::fmax(out.peak_command_acceleration[k], std::fabs(acceleration(i)));
        out.peak_command_jerk[k] = std::fmax(
            out.peak_command_jerk[k],
            std::fabs((acceleration(i) - last_command_acceleration_(i)) / dt));
        if (have_measured_) {
          out.peak_joint_acceleration[k] = std::fmax(
              out.peak_joint_acceleration[k], std::fabs((measured(i) - last_measured_(i)) / dt));
        }
      }
      last_measured_ = measured;
      have_measured_ = true;
    }
    last_command_ = qd_command;
    last_command_acceleration_ = acceleration;
  }

  static WorldSettings world_settings(const Scenario& s) {
    if (s.robot != Robot::kName) {
      throw std::invalid_argument(s.source + ": robot '" + s.robot + "' run as " +
                                  std::string(Robot::kName));
    }
    WorldSettings world = s.world;
    world.gravity = to_vector(Robot::chain().gravity);
    return world;
  }

  Scenario s_;
  const Model<Robot> model_;
  Data<Robot> data_;
  Environment env_;
  std::optional<Arm<Robot>> arm_;
  Eigen::Vector3d h_;
  int target_ = 0;
  std::vector<bool> launched_;
  std::optional<SpdInertia> desired_inertia_;
  HitRun run_;
  HitSample sample_;
  HitSample pre_impact_;
  double time_ = 0.0;
  bool touching_before_ = false;
  Eigen::Vector3d striker_force_ = Eigen::Vector3d::Zero();
  JointVector applied_ = JointVector::Zero();
  JointVector last_command_ = JointVector::Zero();
  JointVector last_command_acceleration_ = JointVector::Zero();
  JointVector last_measured_ = JointVector::Zero();
  bool have_measured_ = false;
  std::FILE* progress_ = nullptr;
};

/// Configures `controller` from scenario `s`. Throws std::invalid_argument with
/// the controller's message, prefixed by the scenario's source.
template <class Robot>
void configure_controller(HittingController<Robot>& controller, const Scenario& s) {
  const ConfigureResult r = controller.configure(controller_config<Robot>(s));
  if (!r.succeeded()) throw std::invalid_argument(s.source + ": controller: " + r.message());
}

/// The controller's side of a scenario's Perturbation: the joint state it reads, with Gaussian
/// noise (Box-Muller on a 64-bit Mersenne twister seeded from the scenario's seed, so a run
/// does not depend on a standard library's unspecified distributions), and the command the arm
/// receives, actuation_delay periods late.
template <class Robot>
class PerturbedLink {
 public:
  using JointVector = typename Robot::JointVector;

  explicit PerturbedLink(const Scenario& s)
      : perturbation_(s.perturbation),
        random_(s.seed ^ 0x9e3779b97f4a7c15ULL),
        pending_(static_cast<std::size_t>(s.perturbation.actuation_delay), JointVector::Zero()) {}

  RobotState<Robot> measured(const RobotState<Robot>& truth) {
    if (!(perturbation_.joint_position_noise > 0.0 || perturbation_.joint_velocity_noise > 0.0)) {
      return truth;
    }
    RobotState<Robot> out = truth;
    for (int i = 0; i < Robot::kDof; ++i) {
      out.q(i) += perturbation_.joint_position_noise * gaussian();
      out.qd(i) += perturbation_.joint_velocity_noise * gaussian();
    }
    return out;
  }

  /// The command to actuate this period, `command` queued for a later one.
  JointVector actuated(const JointVector& command) {
    if (pending_.empty()) return command;
    JointVector out = pending_[next_];
    pending_[next_] = command;
    next_ = (next_ + 1) % pending_.size();
    return out;
  }

 private:
  double uniform() { return static_cast<double>(random_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double gaussian() {
    if (have_spare_) {
      have_spare_ = false;
      return spare_;
    }
    const double radius = std::sqrt(-2.0 * std::log(1.0 - uniform()));
    const double angle = 2.0 * std::numbers::pi * uniform();
    spare_ = radius * std::sin(angle);
    have_spare_ = true;
    return radius * std::cos(angle);
  }

  Perturbation perturbation_;
  std::mt19937_64 random_;
  std::vector<JointVector> pending_;
  std::size_t next_ = 0;
  double spare_ = 0.0;
  bool have_spare_ = false;
};

/// Runs scenario `s` (whose robot must be Robot), its perturbation included. Progress lines go to
/// `progress` when it is not null. Throws std::invalid_argument when the
/// controller rejects the scenario's parameters, std::runtime_error on an ODE
/// error.
template <class Robot>
HitRun run_hit(const Scenario& s, std::FILE* progress = nullptr) {
  if (s.robot != Robot::kName) {
    throw std::invalid_argument(s.source + ": robot '" + s.robot + "' run as " +
                                std::string(Robot::kName));
  }
  const Model<Robot> model;
  HittingController<Robot> controller(model);
  configure_controller(controller, s);
  HitWorld<Robot> world(s);
  world.set_progress(progress);
  world.reserve(static_cast<std::size_t>(world.steps()));
  const double dt = world.control_period();
  const int steps = world.steps();
  const bool release = s.controller.release_point.has_value();
  JointCommand<Robot> command;
  // Joint-space approach to ready_q first (joint_approach.hpp), then the hit.
  std::optional<JointApproach<Robot>> approach;
  std::size_t waypoint = 0;
  const std::size_t waypoints = s.controller.ready_q.size() / Robot::kDof;
  const auto next_waypoint = [&] {
    approach.emplace();
    approach->goal = Eigen::Map<const typename Robot::JointVector>(s.controller.ready_q.data() +
                                                                   waypoint * Robot::kDof);
    if (waypoint + 1 < waypoints) {
      approach->position_tolerance = 0.02;
      approach->speed_tolerance = INFINITY;
    }
  };
  // With limit_motion the approach's commands pass through the same tracking filter as the
  // controller's.
  JointMotionLimiter<Robot::kDof> approach_limiter;
  PerturbedLink<Robot> link(s);
  if (waypoints > 0) next_waypoint();
  // The arm starts at rest: the shaping filters start from that (no command sent yet), not from
  // the joint velocities the controllers read, which carry the perturbation's noise.
  const typename Robot::JointVector at_rest = Robot::JointVector::Zero();
  if (waypoints == 0) {
    static_cast<void>(controller.activate());
    if (s.controller.limit_motion)
      static_cast<void>(controller.start_motion_from(at_rest, at_rest));
  }
  double t = 0.0;
  try {
    for (int k = 0; k < steps; ++k) {
      t = k * dt;
      world.launch_boxes(t);
      const RobotState<Robot> truth = world.state();
      const RobotState<Robot> state = link.measured(truth);  // what the controllers read
      if (approach) {
        // With limit_motion the last waypoint also waits for the filter's acceleration to be
        // within one jerk step of zero, so that the hit starts from a settled approach.
        const bool settled =
            !s.controller.limit_motion || waypoint + 1 < waypoints ||
            (approach_limiter.acceleration().array().abs() <=
             model.jerk_limits().array() * dt).all();
        if (approach->arrived(state.q, state.qd) && settled && ++waypoint < waypoints) {
          next_waypoint();
        }
        if (waypoint == waypoints) {
          approach.reset();
          world.approach_done(t);
          static_cast<void>(controller.activate());
          if (s.controller.limit_motion) {
            static_cast<void>(controller.start_motion_from(approach_limiter.velocity(),
                                                           approach_limiter.acceleration()));
          }
        } else {
          typename Robot::JointVector qd = Robot::JointVector::Zero();
          world.count_status(approach->command(model, state.q, qd));
          if (s.controller.limit_motion) {
            if (!approach_limiter.started()) approach_limiter.start(at_rest);
            typename Robot::JointVector shaped;
            static_cast<void>(approach_limiter.track(qd, model.acceleration_limits(),
                                                     model.jerk_limits(), dt, shaped));
            approach_limiter.commit(shaped, dt);
            qd = shaped;
          }
          static_cast<void>(world.observe(t, truth, 0.0, false));
          world.actuate(link.actuated(qd), [](const Eigen::Vector3d&) {});
          if (!world.end_step(k)) break;
          continue;
        }
      }
      const Status status = controller.step(state, dt, command);
      world.count_status(status);
      const bool saturated = command.saturated_joints > 0 || status == Status::kCommandLimited;
      if (const auto released = world.observe(t, truth, command.hitting_speed, saturated)) {
        controller.notify_contact(*released);
      }
      world.actuate(link.actuated(command.velocity), [&](const Eigen::Vector3d& point) {
        if (!release) controller.notify_contact(point);
      });
      if (!world.end_step(k)) break;
    }
  } catch (const std::runtime_error& e) {
    char when[96];
    std::snprintf(when, sizeof when, " (at t = %.3f s, %s)", t,
                  approach                  ? "joint-space approach"
                  : world.summary().contact ? "after the contact"
                                            : "hitting DS");
    throw std::runtime_error(e.what() + std::string(when));
  }
  return world.finish();
}

}  // namespace hitflux::sim

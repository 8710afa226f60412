// The hitting controller (paper Sections V, VI, VII and the Section IX
// baseline): one object per robot type, stepped every control period.
//
// Lifecycle (ros2_control's names and states):
//
//   unconfigured --configure--> inactive --activate--> active
//   unconfigured <--cleanup---- inactive <-deactivate- active
//                               inactive --configure--> inactive (re-configure)
//
// - configure (set-up: may run the eq. 14 search for q_m, bounded but not
//   real-time) validates the configuration and leaves the controller inactive;
//   it never activates it. Refused: a ConfigureResult naming the field and the
//   offending value, and nothing changes. Refused while active (kActive).
// - activate resets the per-run state (contact latch, QP warm start, last task
//   speed) and starts stepping; kNotConfigured before configure, kActive when
//   already active.
// - step (alias update) runs one control period; kNotActive unless active.
// - deactivate stops stepping (the next step holds with kNotActive) and clears
//   the contact latch; kNotActive unless active.
// - cleanup drops the configuration; kNotConfigured when there is none,
//   kActive while active.
// - set_target replaces x*, h and phi* between cycles, inactive or active,
//   validated like configure; q_m stays the one configure computed.
// Every call except configure is noexcept and allocation-free; a refused call
// changes nothing. No call throws.
#pragma once

#include <array>
#include <cstdarg>
#include <cstdio>
#include <optional>

#include "hitflux/face_alignment.hpp"
#include "hitflux/flux.hpp"
#include "hitflux/hitting_ds.hpp"
#include "hitflux/inertia_qp.hpp"
#include "hitflux/manipulability.hpp"
#include "hitflux/motion_limits.hpp"
#include "hitflux/redundancy.hpp"

namespace hitflux {

enum class ControlMode : std::uint8_t {
  kInverseKinematics,  ///< eq. 13 on the hitting DS
  kIncreasingInertia,  ///< eq. 18
  kSpecificInertia,    ///< eq. 21
  kInertiaQp,          ///< eq. 24
  kHighSpeedBaseline,  ///< eq. 25: constant hitting speed, q_m in the null space
};

/// What the task-space DS does with the target x* (config hit_point).
enum class TaskMotion : std::uint8_t {
  kHit,    ///< hitting DS through x* along h at the flux speed (eqs. 8-9, 22), then post-impact DS
  kReach,  ///< linear DS f = -ds_rate (x - x*) to rest at x* (Sections VIII-A, VIII-C)
};

/// Which inertia of the arm sets the momentum exchange at impact (eqs. 6, 7, 22).
enum class ImpactInertia : std::uint8_t {
  /// m_h = (h^T Lambda_t^-1 h)^-1: the mass opposed to an impulse along h, i.e.
  /// a frictionless contact with normal h (hitflux's default; measured in the
  /// ODE port to 0.01 % where lambda_h over-predicts the box speed by 10 %).
  kEffectiveMass,
  /// lambda_h = h^T Lambda_t h (eq. 3), the paper's choice: equal to m_h when h
  /// is an eigenvector of Lambda_t, larger otherwise.
  kDirectionalInertia,
};

/// 1/s: the default face_alignment_rate. A rigid flat face still tilted by
/// more than a few tenths of a degree at contact meets the box with its leading
/// edge, off the box's centre line; the angle decays as exp(-k t).
inline constexpr double kDefaultFaceAlignmentRate = 40.0;

template <class Robot>
struct HittingControllerConfig {
  using JointVector = typename Robot::JointVector;
  ControlMode mode = ControlMode::kIncreasingInertia;
  TaskMotion motion = TaskMotion::kHit;
  Eigen::Vector3d hit_point = Eigen::Vector3d::Zero();   ///< x*, m, base frame
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< h (normalised by configure)
  double object_mass = 0.4;                              ///< m_o, kg (> 0)
  double desired_flux = 0.6;                             ///< phi*, m/s (> 0; flux modes)
  double baseline_speed = 1.0;                           ///< gamma, m/s (> 0; baseline mode)
  double desired_inertia = 6.0;                          ///< lambda*, kg (> 0; specific mode)
  /// The inertia in eq. 22 and in the increasing / specific modes.
  ImpactInertia impact_inertia = ImpactInertia::kEffectiveMass;
  std::optional<Eigen::Matrix3d> desired_inertia_matrix;  ///< Lambda* (SPD; QP mode)
  double ds_rate = 6.0;                                   ///< k in A = -k I, 1/s (> 0)
  double sigma = 0.05;                                    ///< DS weighting width, sqrt(m) (> 0)
  /// Form of the hitting DS (hitting_ds.hpp). Default kExactSpeed: the paper's
  /// eq. 8 reaches the target with alpha < 1, i.e. slower than the flux needs.
  HittingDsForm ds_form = HittingDsForm::kExactSpeed;
  /// m (>= 0), radius about the hitting line with the exact hitting speed
  /// (kExactSpeed); it must exceed the lateral tracking error at speed, which
  /// is a few mm in the ODE torque loop (at 1 mm the arm hit 30 % slow).
  double ds_tube = 0.005;
  double beta1 = 1.0;  ///< gain towards q_m, 1/s (>= 0)
  double beta2 = 1.0;  ///< inertia-gradient gain (>= 0)
  InertiaQpWeights qp_weights{};
  /// Iterations of the box QP per step (>= 1; QP mode); when they run out the
  /// step uses the QP's best feasible iterate and returns kQpBudgetExhausted.
  int qp_iteration_budget = box_qp_default_budget<Robot::kDof>();
  double singular_threshold = 0.02;  ///< manipulability below which the pseudo-inverse is damped
  double max_damping = 0.05;
  double post_impact_distance = 0.05;  ///< m travelled along h after contact before stopping
  /// Seed of the q_m search (eq. 14); q_m is computed at configure (all modes:
  /// the search also proves hit_point reachable within the joint limits).
  JointVector q_m_seed = JointVector::Zero();
  /// q_m given directly (N, rad), e.g. the impact configuration of a hit plan
  /// (hit_plan.hpp): the eq. 14 search is skipped. Finite and within the
  /// position limits; a null-space attractor only (the task still moves the
  /// tool to hit_point).
  std::optional<JointVector> null_space_posture;
  /// Shape each command within the robot's acceleration and jerk limits
  /// (Model::acceleration_limits, jerk_limits; motion_limits.hpp): the command
  /// follows the law through a jerk-limited tracking filter, joints brake
  /// towards their position limits within a_max, the null-space motion yields
  /// to the task, and the eq. 21 descent relaxes no faster than
  /// kInertiaResponseTime. Off by default: the unshaped laws are the paper's,
  /// and with the shaping on some of the paper's experiments miss their
  /// targets (docs/controller.md); a position-controlled arm faults on the
  /// steps it prevents, so turn it on for one (the safety guard of the port
  /// layer is the last line either way).
  bool limit_motion = false;
  /// s (>= 0; used with limit_motion): how long the robot's joints lag a
  /// command. The braking point before a position limit moves out by this
  /// much of the joint's measured speed. 0 for an arm that follows each
  /// command within the cycle (position-controlled); a torque loop lags.
  double tracking_lag = 0.0;
  /// A flat striker's face normal in the tool frame (unit after configure):
  /// the face is turned square to h by an orientation task (face_alignment.hpp;
  /// two rotational constraints, the rotation about the normal stays free), by
  /// priority after the position task (in the QP mode after the eq. 24
  /// solution, whose Stein and k2 terms act in the null space of both), and
  /// the inertia terms and q_m act in the null space of both. Empty: the tool
  /// position only (a spherical striker).
  std::optional<Eigen::Vector3d> face_axis;
  /// k of the face alignment, dn/dt = k (h - (h.n) n), 1/s (> 0; with face_axis;
  /// with limit_motion at most kShapedFaceAlignmentRate is used).
  double face_alignment_rate = kDefaultFaceAlignmentRate;
  /// p (>= 0; with face_axis): before contact the DS velocity is scaled by
  /// cos^p of the angle between the face normal and h, so that the tool
  /// approaches no faster than the face turns (at 1 degree 0.12 % slower, at
  /// 30 degrees 68 %, at 60 degrees 99.6 %); 0: not coupled.
  double face_alignment_coupling = 8.0;
};

template <class Robot>
struct RobotState {
  typename Robot::JointVector q = Robot::JointVector::Zero();   ///< rad
  typename Robot::JointVector qd = Robot::JointVector::Zero();  ///< rad/s
};

template <class Robot>
struct JointCommand {
  typename Robot::JointVector velocity = Robot::JointVector::Zero();  ///< rad/s, within limits
  Eigen::Vector3d task_velocity = Eigen::Vector3d::Zero();  ///< f(x) the DS asked for, m/s
  double directional_inertia = 0.0;                         ///< lambda_h at the state, kg
  double effective_mass = 0.0;  ///< m_h = (h^T Lambda_t^-1 h)^-1 at the state, kg
  double impact_inertia = 0.0;  ///< the one of the two config.impact_inertia selects, kg
  double hitting_speed = 0.0;   ///< |x*_dot| of the DS, m/s
  /// Joints held at a velocity or position bound by saturation in the null
  /// space (eq. 13 modes; 0 in the QP mode, whose bounds are constraints).
  int saturated_joints = 0;
  /// limit_motion shaped this command: it differs from the velocity the law
  /// asked for (which the next cycles approach).
  bool motion_limited = false;
  /// With face_axis: the angle between the face normal and h at the state, rad
  /// (0 without).
  double face_misalignment = 0.0;
};

/// The controller's lifecycle state (ros2_control's primary states).
enum class LifecycleState : std::uint8_t {
  kUnconfigured,  ///< no configuration: only configure is accepted
  kInactive,      ///< configured, not stepping: activate, set_target, configure, cleanup
  kActive,        ///< stepping: step, set_target, notify_contact, deactivate
};

/// Result of configure and set_target: the status and, when refused, the field
/// of HittingControllerConfig and its offending value. No heap: the field name
/// is a static string and the message is formatted into a fixed buffer.
struct [[nodiscard]] ConfigureResult {
  /// kOk; kInvalidArgument or kNonFiniteInput for a refused field; kActive,
  /// kNotConfigured for a call in the wrong lifecycle state.
  Status status = Status::kOk;
  /// The refused field as written in the configuration ("" when accepted or
  /// refused for the lifecycle state), e.g. "desired_flux", "null_space_posture".
  const char* field = "";
  /// Joint (1-based) of a joint vector, component (0-based) of a 3-vector or
  /// entry (row-major, 0-based) of a matrix; -1 for a scalar or a whole field.
  int index = -1;
  double value = 0.0;            ///< the offending value (of entry `index` for a vector)
  std::array<char, 200> text{};  ///< NUL-terminated message

  bool succeeded() const noexcept { return hitflux::succeeded(status); }
  const char* message() const noexcept { return text.data(); }
};

template <class Robot>
class HittingController {
 public:
  static constexpr int N = Robot::kDof;
  using JointVector = typename Robot::JointVector;
  // limit_motion's constants.
  /// rad: the acceleration-limited braking towards a position limit stops this
  /// far before it (the hard bound still allows the limit itself).
  static constexpr double kBrakingMargin = 0.005;
  /// Halvings of the null-space motion tried against the acceleration and
  /// jerk limits before it is dropped for the cycle.
  static constexpr int kNullSpaceTrials = 4;
  /// m/s per (m/s + 1): the task-velocity error the null-space motion may add
  /// to what the limits impose on the task alone.
  static constexpr double kNullSpaceTaskTolerance = 1e-3;
  /// 1/s: the fastest face alignment with the commands shaped: faster, the
  /// face's demands outrun what the acceleration limits let the joints follow
  /// and the loop oscillates.
  static constexpr double kShapedFaceAlignmentRate = 20.0;
  /// s: the shortest time constant of the eq. 21 descent towards lambda*.
  static constexpr double kInertiaResponseTime = 0.05;
  /// s: the shortest time constant of the eq. 18 ascent near its maximum, and
  /// the time over which its curvature estimate forgets a peak.
  static constexpr double kAscentResponseTime = 0.1;

  /// Builds the workspace for `model`, which must outlive the controller.
  explicit HittingController(const Model<Robot>& model) : model_(model), data_(model) {}

  /// Validates `config` and precomputes q_m (eq. 14, or null_space_posture);
  /// the controller is then inactive. From unconfigured or inactive (the latter
  /// replaces the configuration); kActive while active. Every numeric field
  /// must be finite; the range rules apply to the fields `config.mode` and
  /// `config.motion` use (docs/controller.md). Refused: nothing changes.
  ConfigureResult configure(const HittingControllerConfig<Robot>& config) noexcept {
    static constexpr const char* kWhere = "HittingController::configure";
    if (state_ == LifecycleState::kActive) return lifecycle_refusal(kWhere, Status::kActive);
    ConfigureResult r = validate_target(kWhere, config.mode, config.hit_point, config.direction,
                                        config.desired_flux);
    if (!r.succeeded()) return r;
    const bool flux_mode = config.mode != ControlMode::kHighSpeedBaseline;
    const bool eq13_mode = config.mode != ControlMode::kInertiaQp;
    const bool hit_motion = config.motion == TaskMotion::kHit;
    const bool q_m_gain = config.mode == ControlMode::kIncreasingInertia ||
                          config.mode == ControlMode::kSpecificInertia ||
                          config.mode == ControlMode::kHighSpeedBaseline;
    const bool gradient_gain = config.mode == ControlMode::kIncreasingInertia ||
                               config.mode == ControlMode::kSpecificInertia;
    struct Rule {
      const char* field;
      double value;
      const char* unit;
      bool used;          // by this mode and motion: the range rule applies
      bool zero_allowed;  // >= 0 instead of > 0
    };
    const Rule rules[] = {
        {"object_mass", config.object_mass, "kg", flux_mode, false},
        {"baseline_speed", config.baseline_speed, "m/s", !flux_mode, false},
        {"desired_inertia", config.desired_inertia, "kg",
         config.mode == ControlMode::kSpecificInertia, false},
        {"ds_rate", config.ds_rate, "1/s", true, false},
        {"sigma", config.sigma, "sqrt(m)", hit_motion, false},
        {"ds_tube", config.ds_tube, "m", hit_motion, true},
        {"beta1", config.beta1, "1/s", q_m_gain, true},
        {"beta2", config.beta2, "", gradient_gain, true},
        {"qp_weights.stein", config.qp_weights.stein, "", !eq13_mode, true},
        {"qp_weights.velocity", config.qp_weights.velocity, "", !eq13_mode, false},
        {"singular_threshold", config.singular_threshold, "", eq13_mode, true},
        {"max_damping", config.max_damping, "", eq13_mode, true},
        {"post_impact_distance", config.post_impact_distance, "m", hit_motion, true},
        {"tracking_lag", config.tracking_lag, "s", config.limit_motion, true},
        {"face_alignment_rate", config.face_alignment_rate, "1/s", config.face_axis.has_value(),
         false},
        {"face_alignment_coupling", config.face_alignment_coupling, "",
         config.face_axis.has_value(), true},
    };
    for (const Rule& rule : rules) {
      if (!std::isfinite(rule.value)) {
        return refusal(kWhere, Status::kNonFiniteInput, rule.field, -1, rule.value, "not finite");
      }
      if (rule.used && !(rule.value > 0.0 || (rule.zero_allowed && rule.value == 0.0))) {
        return refusal(kWhere, Status::kInvalidArgument, rule.field, -1, rule.value,
                       "must be %s%s%s", rule.zero_allowed ? ">= 0" : "> 0",
                       *rule.unit != '\0' ? " " : "", rule.unit);
      }
    }
    if (!eq13_mode && config.qp_iteration_budget < 1) {
      return refusal(kWhere, Status::kInvalidArgument, "qp_iteration_budget", -1,
                     config.qp_iteration_budget, "must be >= 1");
    }
    if (config.face_axis) {
      const Eigen::Vector3d& a = *config.face_axis;
      for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(a(k))) {
          return refusal(kWhere, Status::kNonFiniteInput, "face_axis", k, a(k),
                         "component %d not finite", k);
        }
      }
      if (!(a.norm() > 1e-9)) {
        return refusal(kWhere, Status::kInvalidArgument, "face_axis", -1, a.norm(),
                       "zero vector (the value: its norm)");
      }
    }
    std::optional<SpdInertia> target;
    if (config.mode == ControlMode::kInertiaQp) {
      if (!config.desired_inertia_matrix) {
        return refusal(kWhere, Status::kInvalidArgument, "desired_inertia_matrix", -1, NAN,
                       "required in inertia-QP mode");
      }
      const Eigen::Matrix3d& A = *config.desired_inertia_matrix;
      for (int k = 0; k < 9; ++k) {
        if (!std::isfinite(A(k / 3, k % 3))) {
          return refusal(kWhere, Status::kNonFiniteInput, "desired_inertia_matrix", k,
                         A(k / 3, k % 3), "entry (%d, %d) not finite", k / 3, k % 3);
        }
      }
      const SpdCheck spd = check_spd(A);
      if (spd.kind == SpdCheck::Kind::kNotSymmetric) {
        return refusal(kWhere, Status::kInvalidArgument, "desired_inertia_matrix",
                       3 * spd.row + spd.col, spd.value,
                       "not symmetric: entry (%d, %d) differs from (%d, %d) = %.9g", spd.row,
                       spd.col, spd.col, spd.row, spd.other);
      }
      if (spd.kind == SpdCheck::Kind::kNotPositiveDefinite) {
        return refusal(kWhere, Status::kInvalidArgument, "desired_inertia_matrix", -1, spd.value,
                       "not positive definite: smallest eigenvalue (the value)");
      }
      target = SpdInertia::from_checked(A);
    }
    ManipulabilityResult<N> qm;
    if (config.null_space_posture) {
      const JointVector& posture = *config.null_space_posture;
      for (int i = 0; i < N; ++i) {
        const double lo = model_.lower_limits()(i), hi = model_.upper_limits()(i);
        if (!std::isfinite(posture(i))) {
          return refusal(kWhere, Status::kNonFiniteInput, "null_space_posture", i + 1, posture(i),
                         "joint %d not finite", i + 1);
        }
        if (!(posture(i) >= lo && posture(i) <= hi)) {
          return refusal(kWhere, Status::kInvalidArgument, "null_space_posture", i + 1, posture(i),
                         "joint %d rad outside its limits [%.9g, %.9g] rad", i + 1, lo, hi);
        }
      }
      qm.q = posture;
    } else {
      for (int i = 0; i < N; ++i) {
        if (!std::isfinite(config.q_m_seed(i))) {
          return refusal(kWhere, Status::kNonFiniteInput, "q_m_seed", i + 1, config.q_m_seed(i),
                         "joint %d not finite", i + 1);
        }
      }
      const Status s = maximise_manipulability(model_, config.q_m_seed, config.hit_point,
                                               config.direction.normalized(), {}, qm);
      if (failed(s) && s != Status::kIterationLimit) {
        return refusal(kWhere, s, "hit_point", -1, config.hit_point.norm(),
                       "no manipulability-maximising configuration (|x*| is the value): %s",
                       message(s).data());
      }
      if (!(qm.position_error < 1e-3)) {
        return refusal(kWhere, Status::kInvalidArgument, "hit_point", -1, qm.position_error,
                       "not reachable within the joint limits (the value: closest distance, m)");
      }
    }
    config_ = config;
    config_.direction = config.direction.normalized();
    if (config_.face_axis) config_.face_axis = config_.face_axis->normalized();
    target_ = target;
    q_m_ = qm.q;
    state_ = LifecycleState::kInactive;
    reset_run_state();
    return r;
  }

  /// Replaces the target x* (`hit_point`, m), the direction h (`direction`,
  /// normalised here) and phi* (`desired_flux`, m/s; flux modes only, finite in
  /// every mode), inactive or active, e.g. between two cycles to follow a
  /// moving object. Validated like configure; refused: nothing changes. Bounded
  /// and allocation-free: the eq. 14 search is not re-run, q_m keeps the value
  /// configure computed for the configured target. It is a null-space
  /// attractor only (eqs. 18, 21, 25), near-optimal for a target moved by a
  /// small fraction of the reach, while the task itself goes to the new x*;
  /// reachability within the joint limits is therefore not re-proven (only the
  /// reach sphere is checked), and configure is the call for a distant target.
  /// The post-impact DS of a hit already in contact keeps its stop point.
  ConfigureResult set_target(const Eigen::Vector3d& hit_point, const Eigen::Vector3d& direction,
                             double desired_flux) noexcept {
    static constexpr const char* kWhere = "HittingController::set_target";
    if (state_ == LifecycleState::kUnconfigured) {
      return lifecycle_refusal(kWhere, Status::kNotConfigured);
    }
    ConfigureResult r = validate_target(kWhere, config_.mode, hit_point, direction, desired_flux);
    if (!r.succeeded()) return r;
    config_.hit_point = hit_point;
    config_.direction = direction.normalized();
    config_.desired_flux = desired_flux;
    return r;
  }

  /// Inactive -> active: resets the per-run state (contact latch, QP warm
  /// start, last task speed). kNotConfigured before configure, kActive when active.
  Status activate() noexcept {
    if (state_ == LifecycleState::kUnconfigured) return Status::kNotConfigured;
    if (state_ == LifecycleState::kActive) return Status::kActive;
    reset_run_state();
    state_ = LifecycleState::kActive;
    return Status::kOk;
  }

  /// With limit_motion: the first step after activate filters from `velocity`
  /// (N, rad/s) and `acceleration` (N, rad/s^2), the command the robot was
  /// last sent and its change per second (e.g. by the motion that ran before
  /// this controller), instead of from the measured velocity at rest, so that
  /// the hand-over is within the acceleration and jerk limits. kNotActive
  /// unless active and before the first step; kNonFiniteInput for a non-finite
  /// input; nothing changes on a refusal.
  Status start_motion_from(const JointVector& velocity,
                           const JointVector& acceleration = JointVector::Zero()) noexcept {
    if (state_ != LifecycleState::kActive || limiter_.started()) return Status::kNotActive;
    if (!velocity.allFinite() || !acceleration.allFinite()) return Status::kNonFiniteInput;
    if (config_.limit_motion) limiter_.start(velocity, acceleration);
    return Status::kOk;
  }

  /// Active -> inactive: step holds with kNotActive from now on; the contact
  /// latch is cleared. kNotActive when not active.
  Status deactivate() noexcept {
    if (state_ != LifecycleState::kActive) return Status::kNotActive;
    reset_run_state();
    state_ = LifecycleState::kInactive;
    return Status::kOk;
  }

  /// Inactive -> unconfigured: drops the configuration and q_m. kNotConfigured
  /// when unconfigured, kActive while active.
  Status cleanup() noexcept {
    if (state_ == LifecycleState::kUnconfigured) return Status::kNotConfigured;
    if (state_ == LifecycleState::kActive) return Status::kActive;
    config_ = HittingControllerConfig<Robot>{};
    target_.reset();
    q_m_.setZero();
    reset_run_state();
    state_ = LifecycleState::kUnconfigured;
    return Status::kOk;
  }

  LifecycleState lifecycle_state() const noexcept { return state_; }
  bool configured() const noexcept { return state_ != LifecycleState::kUnconfigured; }
  bool active() const noexcept { return state_ == LifecycleState::kActive; }
  /// The configuration in use (direction normalised, target as last set).
  const HittingControllerConfig<Robot>& config() const noexcept { return config_; }

  /// Switches from the hitting DS to the post-impact DS: run on along h for
  /// post_impact_distance from `contact_point` (3, m), never faster than the
  /// last commanded task speed, and stop. Ignored unless active and after the
  /// first call (the latch is reset by activate and deactivate). In
  /// TaskMotion::kReach only the latch is set: the linear DS keeps holding x*.
  void notify_contact(const Eigen::Vector3d& contact_point) noexcept {
    if (state_ != LifecycleState::kActive || contact_ || !contact_point.allFinite()) return;
    contact_ = true;
    post_impact_ =
        make_post_impact_ds(contact_point, config_.direction, config_.post_impact_distance,
                            config_.ds_rate, last_task_speed_);
  }
  bool in_contact() const noexcept { return contact_; }

  const JointVector& manipulability_configuration() const noexcept { return q_m_; }

  /// One control period of dt (s). The command is always finite and within the
  /// velocity limits, and q + qd dt stays within the position limits;
  /// kCommandLimited (degraded) when it had to be scaled or clipped for that,
  /// kQpBudgetExhausted (degraded, QP mode; it takes precedence) when the box QP
  /// ran out of qp_iteration_budget and its best feasible iterate is used; on
  /// a failed status the command is zero (hold): kNotActive unless active,
  /// kInvalidTimeStep for a dt that is not finite and > 0.
  Status step(const RobotState<Robot>& state, double dt, JointCommand<Robot>& command) noexcept {
    command.velocity.setZero();
    if (state_ != LifecycleState::kActive) return Status::kNotActive;
    if (!(dt > 0.0) || !std::isfinite(dt)) return Status::kInvalidTimeStep;
    if (!state.q.allFinite() || !state.qd.allFinite()) return Status::kNonFiniteInput;
    // Only the eq. 18 ascent and the eq. 21 descent need the gradient of the
    // impact inertia; the inertia QP (its Stein gradient replaces the
    // directional one), IK and the baseline need Lambda_t and m_h only.
    const bool effective = config_.impact_inertia == ImpactInertia::kEffectiveMass;
    const bool shapes_inertia = config_.mode == ControlMode::kIncreasingInertia ||
                                config_.mode == ControlMode::kSpecificInertia;
    const bool stores_m_h = effective && config_.mode != ControlMode::kInertiaQp;
    Status s = Status::kOk;
    if (shapes_inertia) {
      s = effective ? compute_effective_mass_gradient(model_, data_, state.q, config_.direction)
                    : compute_directional_inertia_gradient(model_, data_, state.q,
                                                           config_.direction);
    } else {
      s = stores_m_h ? compute_effective_mass(model_, data_, state.q, config_.direction)
                     : compute_translational_task_inertia(model_, data_, state.q);
    }
    if (failed(s)) return s;
    const double lambda_h = directional_inertia(data_.translational_inertia, config_.direction);
    // compute_effective_mass (with or without its gradient) has already stored m_h.
    const double m_h = stores_m_h ? data_.effective_mass : effective_mass(data_, config_.direction);
    if (!(m_h > 0.0)) return Status::kSingularConfiguration;
    const double lambda = effective ? m_h : lambda_h;
    const JointVector& lambda_gradient =
        effective ? data_.effective_mass_gradient : data_.directional_inertia_gradient;
    const Eigen::Vector3d x = data_.tool_position;

    const double speed =
        config_.mode == ControlMode::kHighSpeedBaseline
            ? config_.baseline_speed
            : hitting_speed_for_flux(lambda, config_.object_mass, config_.desired_flux);
    double misalignment = 0.0;
    Eigen::Vector3d f;
    if (config_.motion == TaskMotion::kReach) {
      f = linear_ds_velocity(
          LinearDs{config_.hit_point, -config_.ds_rate * Eigen::Matrix3d::Identity()}, x);
    } else if (contact_) {
      f = post_impact_ds_velocity(post_impact_, x);
    } else {
      HittingDs ds;
      ds.target = config_.hit_point;
      ds.hitting_velocity = speed * config_.direction;
      ds.gain = -config_.ds_rate * Eigen::Matrix3d::Identity();
      ds.sigma = config_.sigma;
      ds.form = config_.ds_form;
      ds.tube = config_.ds_tube;
      f = hitting_ds_velocity(ds, x);
    }

    FaceAlignmentTask<N> alignment;
    if (config_.face_axis) {
      const Status as =
          face_alignment_task<N>(data_.tool_rotation, data_.jacobian, *config_.face_axis,
                                 config_.direction,
                                 config_.limit_motion ? std::fmin(config_.face_alignment_rate,
                                                                  kShapedFaceAlignmentRate)
                                                      : config_.face_alignment_rate,
                                 alignment);
      if (failed(as)) return as;
      misalignment = alignment.misalignment;
      // The DS waits for the face (coupled DSs, Shukla and Billard 2012): its
      // velocity scales with cos^p of the face angle before contact.
      if (!contact_ && config_.face_alignment_coupling > 0.0) {
        f *= std::pow(std::fmax(std::cos(misalignment), 0.0), config_.face_alignment_coupling);
      }
    }
    JointVector qd, lo, hi;
    detail::joint_velocity_bounds(model_, state.q, dt, lo, hi);
    JointVector hard_lo, hard_hi;  // limit_motion: lo, hi before the braking bound
    const JointVector& a_max = model_.acceleration_limits();
    const JointVector& j_max = model_.jerk_limits();
    if (config_.limit_motion) {
      // A joint the torque loop has carried past a position limit is asked
      // only not to go further: the whole way back within one cycle is a
      // velocity step no acceleration limit allows.
      for (int i = 0; i < N; ++i) {
        if (state.q(i) < model_.lower_limits()(i)) lo(i) = linalg::min_of(lo(i), 0.0);
        if (state.q(i) > model_.upper_limits()(i)) hi(i) = linalg::max_of(hi(i), 0.0);
      }
      hard_lo = lo;
      hard_hi = hi;
      if (!limiter_.started()) limiter_.start(state.qd);
      // A joint approaches a position limit only as fast as half its
      // acceleration limit stops it a margin before it (the other half covers
      // the jerk ramp), counted from the tracking filter's state once an
      // acceleration towards the limit has fallen to zero. The margin is
      // kBrakingMargin plus tracking_lag of the joint's measured speed (a
      // torque-controlled arm keeps moving while its loop catches up with the
      // braking command).
      const JointVector& v = limiter_.velocity();
      const JointVector& a = limiter_.acceleration();
      for (int i = 0; i < N; ++i) {
        const double margin = kBrakingMargin + config_.tracking_lag * std::fabs(state.qd(i));
        const double up = model_.upper_limits()(i) - margin - state.q(i);
        const double down = state.q(i) - model_.lower_limits()(i) - margin;
        hi(i) = linalg::min_of(braking_speed_bound(up, v(i), a(i), a_max(i), j_max(i)), hi(i));
        lo(i) = linalg::max_of(-braking_speed_bound(down, -v(i), -a(i), a_max(i), j_max(i)), lo(i));
      }
    }
    const Eigen::Matrix<double, 3, N> Jv = data_.jacobian.template topRows<3>();
    int saturated = 0;
    Status qp_status = Status::kOk;  // kQpBudgetExhausted: the QP's best feasible iterate
    if (config_.mode == ControlMode::kInertiaQp) {
      InertiaQpStep<N> qp;
      const Status qs =
          detail::inertia_qp_step_within(data_, state.q, f, *target_, config_.qp_weights, lo, hi,
                                         warm_start_, qp, config_.qp_iteration_budget,
                                         config_.face_axis ? &alignment : nullptr);
      if (failed(qs)) return qs;
      qp_status = qs;
      qd = qp.joint_velocity;
      warm_start_ = qd;
      if (config_.face_axis) {
        // The face by priority in the position task's null space, scaled into
        // what the bounds leave, the joints the QP put at a bound held (as in
        // the eq. 13 modes); the QP's own terms have left the face alone.
        JointVector free_joints;
        for (int i = 0; i < N; ++i) free_joints(i) = qd(i) > lo(i) && qd(i) < hi(i) ? 1.0 : 0.0;
        JointVector turn;
        Eigen::Matrix<double, N, N> both_null;
        if (saturated_second_task<N>(Jv, free_joints, alignment.jacobian, alignment.desired_rate,
                                     qd, lo, hi, config_.singular_threshold, config_.max_damping,
                                     turn, both_null) < 0.0) {
          return Status::kSingularConfiguration;
        }
        qd += turn;
      }
    } else {
      // Eq. 13 with saturation in the null space: joints the task would drive
      // past their velocity or position limits are held at the bound and the
      // task is re-solved with the others (a start near a limit does not stall).
      Eigen::Matrix<double, N, 3> pinv;
      JointVector free_joints;
      saturated = saturated_task_velocity<N>(Jv, f, lo, hi, config_.singular_threshold,
                                             config_.max_damping, qd, pinv, free_joints);
      if (saturated < 0) return Status::kSingularConfiguration;
      JointVector secondary = JointVector::Zero();
      switch (config_.mode) {
        case ControlMode::kIncreasingInertia:
          secondary = config_.beta1 * (q_m_ - state.q) + config_.beta2 * lambda_gradient;
          break;
        case ControlMode::kSpecificInertia:
          secondary = config_.beta1 * (q_m_ - state.q) -
                      config_.beta2 * (lambda - config_.desired_inertia) * lambda_gradient;
          break;
        case ControlMode::kHighSpeedBaseline:
          secondary = config_.beta1 * (q_m_ - state.q);
          break;
        default:
          break;
      }
      // The terms below act in the null space of the free joints' Jacobian
      // J_w, held joints excluded: P v = (I - J_w^+ J_w) W v, W the free
      // joints; with the face task, in the null space of both tasks.
      Eigen::Matrix<double, N, N> both_null;
      if (config_.face_axis) {
        // The face normal onto h by priority in the position task's null
        // space. Like the terms below it yields to the bounds before the
        // position task does.
        JointVector turn;
        if (saturated_second_task<N>(Jv, free_joints, alignment.jacobian, alignment.desired_rate,
                                     qd, lo, hi, config_.singular_threshold,
                                     config_.max_damping, turn, both_null) < 0.0) {
          return Status::kSingularConfiguration;
        }
        qd += turn;
      }
      const auto project = [&](const JointVector& v) -> JointVector {
        if (config_.face_axis) return both_null * v;
        // W v is zero on the held joints, so J_w W v = J_v W v.
        const JointVector w = free_joints.cwiseProduct(v);
        return w - pinv * (Jv * w);
      };
      JointVector null_motion = project(secondary);
      if (config_.limit_motion && config_.mode == ControlMode::kSpecificInertia) {
        // Eq. 21's descent makes lambda relax at the rate beta2 g^T P g (g its
        // gradient, P the projector). Faster than the joints can reverse under
        // their acceleration limits it overshoots and cycles: the rate is held
        // to 1 / kInertiaResponseTime.
        const JointVector projected_gradient = project(lambda_gradient);
        const double rate = config_.beta2 * lambda_gradient.dot(projected_gradient);
        if (rate * kInertiaResponseTime > 1.0) {
          null_motion += (1.0 - 1.0 / (rate * kInertiaResponseTime)) * config_.beta2 *
                         (lambda - config_.desired_inertia) * projected_gradient;
        }
      }
      if (config_.limit_motion && config_.mode == ControlMode::kIncreasingInertia) {
        // Eq. 18's ascent of lambda, near its maximum, relaxes at the rate
        // beta2 |c|, c the curvature of lambda along the null-space motion
        // (estimated from the change of the projected gradient between
        // cycles, its peaks held for kAscentResponseTime). Faster than the
        // joints can reverse under their acceleration limits it overshoots and
        // cycles: the rate is held to 1 / kAscentResponseTime.
        const JointVector projected_gradient = project(lambda_gradient);
        const JointVector moved = state.q - ascent_.q;
        const double moved_squared = moved.squaredNorm();
        if (ascent_.started && moved_squared > 1e-16) {
          const double c = (projected_gradient - ascent_.gradient).dot(moved) / moved_squared;
          ascent_.curvature =
              std::fmax(std::fabs(c), ascent_.curvature * (1.0 - dt / kAscentResponseTime));
        }
        ascent_.q = state.q;
        ascent_.gradient = projected_gradient;
        ascent_.started = true;
        const double rate = config_.beta2 * ascent_.curvature;
        if (rate * kAscentResponseTime > 1.0) {
          null_motion -= (1.0 - 1.0 / (rate * kAscentResponseTime)) * config_.beta2 *
                         projected_gradient;
        }
      }
      // The task comes first: shrink the null-space motion before the task.
      double s = null_space_fraction(qd, null_motion, lo, hi);
      if (config_.limit_motion && s > 0.0) {
        // The null-space motion yields first: it is halved (at most
        // kNullSpaceTrials times, then dropped) until the command the
        // acceleration and jerk limits let through tracks the task as well
        // as the task alone would.
        const Eigen::Vector3d task_velocity = Jv * qd;
        JointVector shaped;
        static_cast<void>(limiter_.track(qd, a_max, j_max, dt, shaped));
        const double alone = (Jv * shaped - task_velocity).norm();
        const double tolerance = alone + kNullSpaceTaskTolerance * (task_velocity.norm() + 1.0);
        int trial = 0;
        for (; trial < kNullSpaceTrials; ++trial, s *= 0.5) {
          static_cast<void>(limiter_.track(qd + s * null_motion, a_max, j_max, dt, shaped));
          if ((Jv * shaped - task_velocity).norm() <= tolerance) break;
        }
        if (trial == kNullSpaceTrials) s = 0.0;
      }
      qd += s * null_motion;
    }
    // Safety: scale the whole command into the velocity limits (keeps its
    // direction), then clip each joint so that q + qd dt stays inside its limits.
    double scale = 1.0;
    for (int i = 0; i < N; ++i) {
      const double limit = model_.velocity_limits()(i);
      if (std::fabs(qd(i)) > limit) scale = linalg::min_of(limit / std::fabs(qd(i)), scale);
    }
    qd *= scale;
    bool clipped = scale < 1.0;
    for (int i = 0; i < N; ++i) {
      const double limited = lo(i) > hi(i) ? 0.0 : linalg::clamp(qd(i), lo(i), hi(i));
      clipped = clipped || limited != qd(i);
      qd(i) = limited;
    }
    bool motion_limited = false;
    if (config_.limit_motion) {
      // The command approaches qd through the tracking filter; the velocity
      // limits and q + qd dt within the position limits stay hard (the
      // braking bound above only shapes qd; where a hard bound cuts the
      // filter's output, that joint brakes harder: the position limit wins).
      JointVector shaped;
      motion_limited = limiter_.track(qd, a_max, j_max, dt, shaped);
      for (int i = 0; i < N; ++i) {
        const double limited =
            hard_lo(i) > hard_hi(i) ? 0.0 : linalg::clamp(shaped(i), hard_lo(i), hard_hi(i));
        clipped = clipped || limited != shaped(i);
        shaped(i) = limited;
      }
      limiter_.commit(shaped, dt);
      qd = shaped;
    }
    command.velocity = qd;
    command.motion_limited = motion_limited;
    command.task_velocity = f;
    command.directional_inertia = lambda_h;
    command.effective_mass = m_h;
    command.impact_inertia = lambda;
    command.hitting_speed = speed;
    command.saturated_joints = saturated;
    command.face_misalignment = misalignment;
    last_task_speed_ = f.norm();
    if (!nominal(qp_status)) return qp_status;
    return clipped ? Status::kCommandLimited : Status::kOk;
  }

  /// ros2_control's name for step.
  Status update(const RobotState<Robot>& state, double dt, JointCommand<Robot>& command) noexcept {
    return step(state, dt, command);
  }

 private:
  /// A refusal of `field` = `value` by `where`, the rule formatted after it.
#if defined(__GNUC__)
  __attribute__((format(printf, 6, 7)))
#endif
  static ConfigureResult
  refusal(const char* where, Status status, const char* field, int index, double value,
          const char* rule, ...) noexcept {
    ConfigureResult r;
    r.status = status;
    r.field = field;
    r.index = index;
    r.value = value;
    const int n =
        std::snprintf(r.text.data(), r.text.size(), "%s: %s = %.9g: ", where, field, value);
    if (n > 0 && static_cast<std::size_t>(n) < r.text.size()) {
      std::va_list args;
      va_start(args, rule);
      std::vsnprintf(r.text.data() + n, r.text.size() - static_cast<std::size_t>(n), rule, args);
      va_end(args);
    }
    return r;
  }

  static ConfigureResult lifecycle_refusal(const char* where, Status status) noexcept {
    ConfigureResult r;
    r.status = status;
    std::snprintf(r.text.data(), r.text.size(), "%s: %s", where, message(status).data());
    return r;
  }

  /// The rules shared by configure and set_target: x* finite and inside the
  /// reach sphere, h finite and non-zero, phi* finite and (flux modes) > 0.
  ConfigureResult validate_target(const char* where, ControlMode mode,
                                  const Eigen::Vector3d& hit_point,
                                  const Eigen::Vector3d& direction,
                                  double desired_flux) const noexcept {
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(hit_point(k))) {
        return refusal(where, Status::kNonFiniteInput, "hit_point", k, hit_point(k),
                       "component %d not finite", k);
      }
    }
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(direction(k))) {
        return refusal(where, Status::kNonFiniteInput, "direction", k, direction(k),
                       "component %d not finite", k);
      }
    }
    if (!(direction.norm() > 1e-9)) {
      return refusal(where, Status::kInvalidArgument, "direction", -1, direction.norm(),
                     "its norm (the value) must be > 1e-9");
    }
    const double reach = reach_radius();
    if (!(hit_point.norm() < reach)) {
      return refusal(where, Status::kInvalidArgument, "hit_point", -1, hit_point.norm(),
                     "|x*| (the value, m) is outside the reachable sphere of radius %.9g m", reach);
    }
    if (!std::isfinite(desired_flux)) {
      return refusal(where, Status::kNonFiniteInput, "desired_flux", -1, desired_flux,
                     "not finite");
    }
    if (mode != ControlMode::kHighSpeedBaseline && !(desired_flux > 0.0)) {
      return refusal(where, Status::kInvalidArgument, "desired_flux", -1, desired_flux,
                     "must be > 0 m/s");
    }
    ConfigureResult accepted;
    std::snprintf(accepted.text.data(), accepted.text.size(), "%s: %s", where,
                  message(Status::kOk).data());
    return accepted;
  }

  void reset_run_state() noexcept {
    contact_ = false;
    warm_start_.setZero();
    last_task_speed_ = 0.0;
    limiter_.reset();
    ascent_ = AscentCurvature{};
  }

  /// Largest s in [0, 1] with task + s null_motion within [lo, hi] joint by
  /// joint (0 when the task alone leaves the bounds).
  static double null_space_fraction(const JointVector& task, const JointVector& null_motion,
                                    const JointVector& lo, const JointVector& hi) noexcept {
    double s = 1.0;
    for (int i = 0; i < N; ++i) {
      if (!(task(i) >= lo(i) && task(i) <= hi(i))) return 0.0;
      const double n = null_motion(i);
      if (n > 0.0) s = linalg::min_of((hi(i) - task(i)) / n, s);
      if (n < 0.0) s = linalg::min_of((lo(i) - task(i)) / n, s);
    }
    return s;
  }

  /// Upper bound on the tool's distance from the base origin: the sum of the
  /// joint offsets, the tool offset and the strokes of prismatic joints.
  double reach_radius() const noexcept {
    double r = 0.0;
    for (const JointData& j : Robot::chain().joints) {
      r +=
          Eigen::Vector3d(j.origin.translation[0], j.origin.translation[1], j.origin.translation[2])
              .norm();
      if (j.type == JointType::kPrismatic) r += std::fmax(std::fabs(j.lower), std::fabs(j.upper));
    }
    const auto& t = Robot::chain().tool.translation;
    return r + Eigen::Vector3d(t[0], t[1], t[2]).norm();
  }

  const Model<Robot>& model_;
  Data<Robot> data_;
  HittingControllerConfig<Robot> config_{};
  std::optional<SpdInertia> target_;
  JointVector q_m_ = JointVector::Zero();
  JointVector warm_start_ = JointVector::Zero();
  PostImpactDs post_impact_{};
  double last_task_speed_ = 0.0;
  /// The commanded velocity and acceleration of the last cycle (started from
  /// the measured velocity at the first step after activate).
  JointMotionLimiter<N> limiter_;
  /// limit_motion, increasing mode: the last cycle's q and projected lambda
  /// gradient, and the held curvature of lambda along the null-space motion.
  struct AscentCurvature {
    JointVector q = JointVector::Zero();
    JointVector gradient = JointVector::Zero();
    double curvature = 0.0;
    bool started = false;
  };
  AscentCurvature ascent_{};
  bool contact_ = false;
  LifecycleState state_ = LifecycleState::kUnconfigured;
};

}  // namespace hitflux

// The hitting controller (paper Sections V, VI, VII and the Section IX
// baseline): one object per robot type, configured once, then stepped every
// control period. Lifecycle as in ros2_control: configure (validates and
// precomputes; throws std::invalid_argument naming the parameter), activate
// (resets), step (noexcept, allocation-free, returns a Status), deactivate.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>

#include "hitflux/flux.hpp"
#include "hitflux/hitting_ds.hpp"
#include "hitflux/inertia_qp.hpp"
#include "hitflux/manipulability.hpp"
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
  double singular_threshold = 0.02;  ///< manipulability below which the pseudo-inverse is damped
  double max_damping = 0.05;
  double post_impact_distance = 0.05;  ///< m travelled along h after contact before stopping
  /// Seed of the q_m search (eq. 14); q_m is computed at configure.
  JointVector q_m_seed = JointVector::Zero();
  /// q_m given directly (N, rad), e.g. the impact configuration of a hit plan
  /// (hit_plan.hpp): the eq. 14 search is skipped. Finite and within the
  /// position limits; a null-space attractor only (the task still moves the
  /// tool to hit_point).
  std::optional<JointVector> null_space_posture;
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
};

template <class Robot>
class HittingController {
 public:
  static constexpr int N = Robot::kDof;
  using JointVector = typename Robot::JointVector;

  /// Builds the workspace for `model`, which must outlive the controller.
  explicit HittingController(const Model<Robot>& model) : model_(model), data_(model) {}

  /// Validates `config` and precomputes q_m. Throws std::invalid_argument naming
  /// the offending parameter and value; the controller is unchanged then.
  void configure(const HittingControllerConfig<Robot>& config) {
    auto require = [](bool condition, const std::string& what) {
      if (!condition) throw std::invalid_argument("HittingController::configure: " + what);
    };
    auto finite3 = [](const Eigen::Vector3d& v) { return v.allFinite(); };
    require(finite3(config.hit_point), "hit_point is not finite");
    require(finite3(config.direction) && config.direction.norm() > 1e-9,
            "direction must be a finite non-zero vector");
    // Scalar parameters: finite and > 0 (or >= 0 where zero is meaningful).
    auto require_scalar = [&](double value, const char* name, const char* unit, bool zero_allowed) {
      require(std::isfinite(value) && (value > 0.0 || (zero_allowed && value == 0.0)),
              std::string(name) + " must be " + (zero_allowed ? ">= 0 " : "> 0 ") + unit +
                  ", got " + std::to_string(value));
    };
    require_scalar(config.object_mass, "object_mass", "kg", false);
    require_scalar(config.desired_flux, "desired_flux", "m/s", false);
    require_scalar(config.baseline_speed, "baseline_speed", "m/s", false);
    require_scalar(config.desired_inertia, "desired_inertia", "kg", false);
    require_scalar(config.ds_rate, "ds_rate", "1/s", false);
    require_scalar(config.sigma, "sigma", "sqrt(m)", false);
    require_scalar(config.beta1, "beta1", "1/s", true);
    require_scalar(config.beta2, "beta2", "", true);
    require_scalar(config.post_impact_distance, "post_impact_distance", "m", true);
    require_scalar(config.ds_tube, "ds_tube", "m", true);
    require_scalar(config.singular_threshold, "singular_threshold", "", true);
    require_scalar(config.max_damping, "max_damping", "", true);
    require_scalar(config.qp_weights.stein, "qp_weights.stein", "", true);
    require_scalar(config.qp_weights.velocity, "qp_weights.velocity", "", false);
    require(config.q_m_seed.allFinite() || config.null_space_posture.has_value(),
            "q_m_seed is not finite");
    const double reach = reach_radius();
    require(config.hit_point.norm() < reach, "hit_point is outside the reachable sphere (|x*| = " +
                                                 std::to_string(config.hit_point.norm()) +
                                                 " m, reach " + std::to_string(reach) + " m)");
    std::optional<SpdInertia> target;
    if (config.mode == ControlMode::kInertiaQp) {
      require(config.desired_inertia_matrix.has_value(),
              "desired_inertia_matrix is required in inertia-QP mode");
      if (const auto why = spd_violation(*config.desired_inertia_matrix)) {
        require(false, "desired_inertia_matrix: " + *why);
      }
      target.emplace(*config.desired_inertia_matrix);
    }
    ManipulabilityResult<N> qm;
    if (config.null_space_posture) {
      const JointVector& posture = *config.null_space_posture;
      for (int i = 0; i < N; ++i) {
        require(std::isfinite(posture(i)) && posture(i) >= model_.lower_limits()(i) &&
                    posture(i) <= model_.upper_limits()(i),
                "null_space_posture joint " + std::to_string(i + 1) + " = " +
                    std::to_string(posture(i)) + " rad is not finite or outside [" +
                    std::to_string(model_.lower_limits()(i)) + ", " +
                    std::to_string(model_.upper_limits()(i)) + "] rad");
      }
      qm.q = posture;
    } else {
      const Status s = maximise_manipulability(model_, config.q_m_seed, config.hit_point,
                                               config.direction.normalized(), {}, qm);
      require(
          ok(s) || s == Status::kIterationLimit,
          "no manipulability-maximising configuration for hit_point: " + std::string(message(s)));
      require(qm.position_error < 1e-3, "hit_point is not reachable within joint limits (closest " +
                                            std::to_string(qm.position_error) + " m away)");
    }
    config_ = config;
    config_.direction = config.direction.normalized();
    target_ = target;
    q_m_ = qm.q;
    configured_ = true;
    activate();
  }

  /// Resets the per-run state (contact latch, QP warm start).
  void activate() noexcept {
    contact_ = false;
    warm_start_.setZero();
    last_task_speed_ = 0.0;
  }
  void deactivate() noexcept { contact_ = false; }

  /// Switches from the hitting DS to the post-impact DS: run on along h for
  /// post_impact_distance from `contact_point` (3, m), never faster than the
  /// last commanded task speed, and stop. Ignored before configure and after
  /// the first call (the latch is reset by activate). In TaskMotion::kReach
  /// only the latch is set: the linear DS keeps holding x*.
  void notify_contact(const Eigen::Vector3d& contact_point) noexcept {
    if (!configured_ || contact_ || !contact_point.allFinite()) return;
    contact_ = true;
    post_impact_ =
        make_post_impact_ds(contact_point, config_.direction, config_.post_impact_distance,
                            config_.ds_rate, last_task_speed_);
  }
  bool in_contact() const noexcept { return contact_; }

  const JointVector& manipulability_configuration() const noexcept { return q_m_; }
  bool configured() const noexcept { return configured_; }

  /// One control period. The command is always finite and within the velocity
  /// limits, and q + qd dt stays within the position limits; kCommandLimited
  /// (degraded) when it had to be scaled or clipped for that; on a failed
  /// status the command is zero (hold).
  Status step(const RobotState<Robot>& state, double dt, JointCommand<Robot>& command) noexcept {
    command.velocity.setZero();
    if (!configured_) return Status::kInvalidArgument;
    if (!(dt > 0.0) || !std::isfinite(dt)) return Status::kInvalidArgument;
    if (!state.q.allFinite() || !state.qd.allFinite()) return Status::kNonFiniteInput;
    // The inertia QP needs Lambda_t only (its Stein gradient replaces the
    // directional one); the other modes need the gradient of the impact inertia.
    const bool effective = config_.impact_inertia == ImpactInertia::kEffectiveMass;
    const Status s = config_.mode == ControlMode::kInertiaQp
                         ? compute_translational_task_inertia(model_, data_, state.q)
                         : (effective ? compute_effective_mass_gradient(model_, data_, state.q,
                                                                        config_.direction)
                                      : compute_directional_inertia_gradient(model_, data_, state.q,
                                                                             config_.direction));
    if (!ok(s)) return s;
    const double lambda_h = directional_inertia(data_.translational_inertia, config_.direction);
    // compute_effective_mass_gradient has already stored m_h.
    const double m_h = effective && config_.mode != ControlMode::kInertiaQp
                           ? data_.effective_mass
                           : effective_mass(data_, config_.direction);
    if (!(m_h > 0.0)) return Status::kSingularConfiguration;
    const double lambda = effective ? m_h : lambda_h;
    const JointVector& lambda_gradient =
        effective ? data_.effective_mass_gradient : data_.directional_inertia_gradient;
    const Eigen::Vector3d x = data_.tool_position;

    const double speed =
        config_.mode == ControlMode::kHighSpeedBaseline
            ? config_.baseline_speed
            : hitting_speed_for_flux(lambda, config_.object_mass, config_.desired_flux);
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

    JointVector qd, lo, hi;
    detail::joint_velocity_bounds(model_, state.q, dt, lo, hi);
    const Eigen::Matrix<double, 3, N> Jv = data_.jacobian.template topRows<3>();
    int saturated = 0;
    if (config_.mode == ControlMode::kInertiaQp) {
      InertiaQpStep<N> qp;
      const Status qs = detail::inertia_qp_step_within(data_, state.q, f, *target_,
                                                       config_.qp_weights, lo, hi, warm_start_, qp);
      if (!ok(qs)) return qs;
      qd = qp.joint_velocity;
      warm_start_ = qd;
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
      // Null space of the free joints' Jacobian, held joints excluded.
      const Eigen::Matrix<double, 3, N> Jw = Jv * free_joints.asDiagonal();
      const JointVector null_motion =
          null_space_projector<N>(Jw, pinv) * free_joints.asDiagonal() * secondary;
      // The task comes first: shrink the null-space motion before the task.
      qd += null_space_fraction(qd, null_motion, lo, hi) * null_motion;
    }
    // Safety: scale the whole command into the velocity limits (keeps its
    // direction), then clip each joint so that q + qd dt stays inside its limits.
    double scale = 1.0;
    for (int i = 0; i < N; ++i) {
      const double limit = model_.velocity_limits()(i);
      if (std::fabs(qd(i)) > limit) scale = std::fmin(scale, limit / std::fabs(qd(i)));
    }
    qd *= scale;
    bool clipped = scale < 1.0;
    for (int i = 0; i < N; ++i) {
      const double limited = lo(i) > hi(i) ? 0.0 : std::fmin(std::fmax(qd(i), lo(i)), hi(i));
      clipped = clipped || limited != qd(i);
      qd(i) = limited;
    }
    command.velocity = qd;
    command.task_velocity = f;
    command.directional_inertia = lambda_h;
    command.effective_mass = m_h;
    command.impact_inertia = lambda;
    command.hitting_speed = speed;
    command.saturated_joints = saturated;
    last_task_speed_ = f.norm();
    return clipped ? Status::kCommandLimited : Status::kOk;
  }

 private:
  /// Largest s in [0, 1] with task + s null_motion within [lo, hi] joint by
  /// joint (0 when the task alone leaves the bounds).
  static double null_space_fraction(const JointVector& task, const JointVector& null_motion,
                                    const JointVector& lo, const JointVector& hi) noexcept {
    double s = 1.0;
    for (int i = 0; i < N; ++i) {
      if (!(task(i) >= lo(i) && task(i) <= hi(i))) return 0.0;
      const double n = null_motion(i);
      if (n > 0.0) s = std::fmin(s, (hi(i) - task(i)) / n);
      if (n < 0.0) s = std::fmin(s, (lo(i) - task(i)) / n);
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
  bool contact_ = false;
  bool configured_ = false;
};

}  // namespace hitflux

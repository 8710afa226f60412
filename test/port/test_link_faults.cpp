// Fault injection on the robot link: the hitting controller through
// ControllerCycle and its SafetyGuard, against the robot-link emulator on the
// deterministic virtual link (no sockets). Each test brings the session to
// COMMANDING_ACTIVE with the hitting motion under way, injects one fault of
// the issue and checks, on every command the client sent and every command
// the robot accepted, the limits (position, step v_max Ts, torque, finite),
// the guard's reaction on the first reply after the faulty sample, and the
// recovery or latch the guard's rules prescribe. Expected values come from
// the rules (safety_guard.hpp, emulator.hpp) and the model's limits.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "hitflux/port/controller_cycle.hpp"
#include "hitflux/port/emulator.hpp"
#include "hitflux/port/fault_injection.hpp"
#include "hitflux/port/virtual_link.hpp"
#include "hitflux/robots/iiwa7.hpp"

namespace {
using namespace hitflux::port;
using Robot = hitflux::robots::iiwa7::Robot;
using JointVector = Robot::JointVector;
constexpr int kN = 7;
constexpr double kTs = 0.001;
/// rad, rounding allowance on positions built from sums of steps.
constexpr double kEps = 1e-12;

/// iiwa 7 effort limits, N m (the figures; not read from the model).
const JointVector kTorqueLimit =
    (JointVector() << 176.0, 176.0, 110.0, 110.0, 110.0, 40.0, 40.0).finished();
const JointVector kStart = (JointVector() << -0.6, 0.5, 0.0, -1.9, 0.0, 0.6, 0.0).finished();

hitflux::HittingControllerConfig<Robot> hit_config() {
  hitflux::HittingControllerConfig<Robot> c;
  c.mode = hitflux::ControlMode::kIncreasingInertia;
  c.hit_point = Eigen::Vector3d(0.75, 0.0, 0.25);
  c.direction = Eigen::Vector3d::UnitX();
  c.desired_flux = 0.6;
  c.object_mass = 0.4;
  c.q_m_seed << 0.0, 1.0, 0.0, -1.4, 0.0, -0.8, 0.0;
  return c;
}

hitflux::HittingController<Robot>& configured(hitflux::HittingController<Robot>& c) {
  REQUIRE(c.configure(hit_config()).succeeded());
  return c;
}

bool commanding(SessionState s) {
  return s == SessionState::kCommandingWait || s == SessionState::kCommandingActive;
}

/// One on_cycle as the client ran it.
struct Sent {
  std::uint32_t sequence = 0;
  std::int64_t robot_cycle = 0;  ///< the robot cycle the client handled it in
  SessionState session = SessionState::kIdle;
  ClientCommandMode mode = ClientCommandMode::kNoCommand;
  SampleCheck check = SampleCheck::kFirst;
  CycleStatus status = CycleStatus::kOk;
  bool latched = false;
  bool controller_ran = false;
  bool sample_finite = true;
  JointVector measured = JointVector::Zero();
  JointVector ipo = JointVector::Zero();  ///< the robot's IPO position in the sample
  bool ipo_valid = false;
  int receive_multiplier = 1;
  RobotCommand<kN> command;
};

/// Runs ControllerCycle and records every sample it was given and every
/// command it produced (client_step sends each one: multiplier 1, never IDLE
/// in the checks). Optionally the robot's clock stops: the samples of
/// sequences [freeze_from, freeze_to) carry the timestamp of freeze_from - 1.
class Recorder final : public CycleHandler<kN> {
 public:
  explicit Recorder(ControllerCycle<Robot>& inner, const RobotEmulator<kN>& robot)
      : inner_(inner), robot_(robot) {
    log.reserve(20000);
  }
  void on_session_change(SessionState from, SessionState to) noexcept override {
    inner_.on_session_change(from, to);
  }
  CycleStatus on_cycle(const RobotSample<kN>& received, RobotCommand<kN>& c) noexcept override {
    RobotSample<kN> s = received;
    if (s.sequence >= freeze_from && s.sequence < freeze_to) {
      s.robot_time_ns = static_cast<std::int64_t>(freeze_from - 1) * 1'000'000;
    }
    const CycleStatus status = inner_.on_cycle(s, c);
    Sent e;
    e.sequence = s.sequence;
    e.robot_cycle = robot_.cycle();
    e.session = s.session;
    e.mode = s.command_mode;
    e.check = inner_.last_record().check;
    e.status = status;
    e.latched = inner_.guard().latched();
    e.controller_ran = inner_.last_record().controller_ran;
    e.sample_finite = s.measured_position.allFinite();
    e.measured = s.measured_position;
    e.ipo = s.ipo_position;
    e.ipo_valid = s.ipo_valid && s.ipo_position.allFinite();
    e.receive_multiplier = s.receive_multiplier > 1 ? s.receive_multiplier : 1;
    e.command = c;
    log.push_back(e);
    return status;
  }
  std::vector<Sent> log;
  std::uint32_t freeze_from = 0;
  std::uint32_t freeze_to = 0;

 private:
  ControllerCycle<Robot>& inner_;
  const RobotEmulator<kN>& robot_;
};

/// Controller, guard, emulator and link. The session runs fault-free until
/// inject() replaces the link by one with a fault plan (or clean() by a
/// fault-free one); nothing is in flight between two robot cycles (latency
/// and processing are far below Ts), so the switch itself loses nothing.
class Rig {
 public:
  Rig(ClientCommandMode mode, double tau, int receive_multiplier = 1)
      : mode_(mode),
        cycle_(configured(controller_), guard_config_from(model_, kTs, mode)),
        plant_(tau),
        robot_(plant_),
        recorder_(cycle_, robot_) {
    EmulatorConfig<kN> e;
    e.command_mode = mode;
    e.receive_multiplier = receive_multiplier;
    e.initial_position = kStart;
    e.position_min = model_.lower_limits();
    e.position_max = model_.upper_limits();
    e.acceleration_limit = model_.acceleration_limits();
    e.jerk_limit = model_.jerk_limits();
    robot_.configure(e);
    session_ = std::make_unique<VirtualSession<kN>>(robot_, recorder_);
  }

  /// Runs to COMMANDING_ACTIVE and `more` cycles beyond.
  void start(int more) {
    REQUIRE(run_until([&] { return robot_.state() == SessionState::kCommandingActive; }, 2000));
    run(more);
    INFO("robot abort: " << message(robot_.abort_reason()) << " (joint "
                         << robot_.motion_violation().joint + 1 << ", "
                         << robot_.motion_violation().value << ")");
    REQUIRE(robot_.state() == SessionState::kCommandingActive);
    REQUIRE_FALSE(cycle_.guard().latched());
  }

  /// The next packets and robot cycles follow `plan`: packet index 0 is the
  /// next packet of each direction; robot-cycle faults (stall, jump, NaN,
  /// mode) are absolute robot cycles (robot().cycle() is the next one).
  void inject(FaultPlan plan) {
    archive();
    faults_ = std::make_unique<FaultInjector>(plan);
    session_ =
        std::make_unique<VirtualSession<kN>>(robot_, recorder_, VirtualLinkConfig{}, faults_.get());
  }
  /// A fault-free link from here on.
  void clean() {
    archive();
    session_ = std::make_unique<VirtualSession<kN>>(robot_, recorder_);
  }

  void run(int cycles) { session_->run(cycles); }
  template <class Pred>
  bool run_until(Pred done, int max_cycles) {
    for (int i = 0; i < max_cycles; ++i) {
      if (done()) return true;
      session_->run(1);
    }
    return done();
  }

  /// Every robot cycle so far, over all links.
  std::vector<TraceEntry<kN>> trace() const {
    std::vector<TraceEntry<kN>> t = old_trace_;
    t.insert(t.end(), session_->trace().begin(), session_->trace().end());
    return t;
  }

  ClientCommandMode mode() const { return mode_; }
  const hitflux::Model<Robot>& model() const { return model_; }
  ControllerCycle<Robot>& cycle() { return cycle_; }
  RobotEmulator<kN>& robot() { return robot_; }
  const std::vector<Sent>& log() const { return recorder_.log; }
  Recorder& recorder() { return recorder_; }
  FaultInjector& faults() { return *faults_; }

 private:
  void archive() {
    old_trace_.insert(old_trace_.end(), session_->trace().begin(), session_->trace().end());
  }

  ClientCommandMode mode_;
  hitflux::Model<Robot> model_;
  hitflux::HittingController<Robot> controller_{model_};
  ControllerCycle<Robot> cycle_;
  KinematicPlant<kN> plant_;
  RobotEmulator<kN> robot_;
  Recorder recorder_;
  std::unique_ptr<FaultInjector> faults_;
  std::unique_ptr<VirtualSession<kN>> session_;
  std::vector<TraceEntry<kN>> old_trace_;
};

/// The limits every command must respect, whatever the fault: finite, inside
/// the joint limits, torques inside the effort limits (torque mode only),
/// each command while commanding at most v_max Ts from the robot's IPO
/// position (m v_max Ts with receive multiplier m), and the
/// robot's accepted commands at most v_max Ts per elapsed robot cycle apart;
/// the robot never aborts for a reason the guard should have prevented.
void check_limits(const Rig& rig) {
  const JointVector lower = rig.model().lower_limits();
  const JointVector upper = rig.model().upper_limits();
  const JointVector step = rig.model().velocity_limits() * kTs;
  const bool torque_mode = rig.mode() == ClientCommandMode::kTorque;
  const std::vector<Sent>& log = rig.log();
  int violations = 0;
  for (std::size_t k = 0; k < log.size(); ++k) {
    const RobotCommand<kN>& c = log[k].command;
    const bool finite = c.position.allFinite() && c.torque.allFinite();
    bool ok = finite && c.has_torque == torque_mode;
    for (int i = 0; ok && i < kN; ++i) {
      ok = c.position(i) >= lower(i) && c.position(i) <= upper(i) &&
           std::fabs(c.torque(i)) <= kTorqueLimit(i);
      if (!torque_mode) ok = ok && c.torque(i) == 0.0;
    }
    // Position mode: the robot moves from its IPO position (the last command it
    // accepted), which a fresh sample reports, so a command is at most m v_max Ts
    // from it (receive multiplier m); otherwise at most v_max Ts from the
    // previous command. (In torque mode the position follows the measured one.)
    // A stale sample's IPO is stale too: then the previous command is the reference.
    const bool fresh = log[k].check == SampleCheck::kFresh || log[k].check == SampleCheck::kFirst;
    if (log[k].session == SessionState::kCommandingActive && log[k].ipo_valid && fresh &&
        !torque_mode) {
      const JointVector d = (c.position - log[k].ipo).cwiseAbs();
      for (int i = 0; i < kN; ++i) ok = ok && d(i) <= log[k].receive_multiplier * step(i) + kEps;
    } else if (k > 0 && commanding(log[k].session) && commanding(log[k - 1].session)) {
      const JointVector d = (c.position - log[k - 1].command.position).cwiseAbs();
      for (int i = 0; i < kN; ++i) ok = ok && d(i) <= step(i) + kEps;
    }
    if (!ok) {
      ++violations;
      if (violations <= 3) {
        MESSAGE("command to sequence " << log[k].sequence << " in " << name(log[k].session)
                                       << " status " << message(log[k].status) << ": "
                                       << c.position.transpose() << " | " << c.torque.transpose());
      }
    }
  }
  CHECK(violations == 0);

  // The robot's side: what it accepted, per elapsed cycle.
  const auto trace = rig.trace();
  int robot_violations = 0;
  bool have = false;
  JointVector last = JointVector::Zero();
  std::int64_t last_cycle = 0;
  for (const auto& e : trace) {
    CHECK_MESSAGE((e.robot.abort == AbortReason::kNone || e.robot.abort == AbortReason::kQuality),
                  "robot aborted at cycle " << e.robot.cycle << ": " << message(e.robot.abort)
                                            << " (joint " << e.robot.motion_violation.joint + 1
                                            << ", " << e.robot.motion_violation.value << " > "
                                            << e.robot.motion_violation.bound << ")");
    if (!commanding(e.robot.session)) {
      have = false;
      continue;
    }
    if (!e.robot.command_accepted) continue;
    const JointVector& q = e.robot.accepted.position;
    if (have) {
      const double elapsed = static_cast<double>(e.robot.cycle - last_cycle);
      const JointVector d = (q - last).cwiseAbs();
      for (int i = 0; i < kN; ++i) {
        if (d(i) > step(i) * elapsed + kEps) {
          ++robot_violations;
          if (robot_violations <= 3) {
            MESSAGE("robot cycle " << e.robot.cycle << " joint " << i + 1 << ": accepted step "
                                   << d(i) << " rad over " << elapsed << " cycle(s)");
          }
        }
      }
    }
    have = true;
    last = q;
    last_cycle = e.robot.cycle;
  }
  CHECK(robot_violations == 0);
}

/// Index of the first log entry handled at or after robot cycle `cycle`.
std::size_t first_at(const Rig& rig, std::int64_t cycle) {
  const auto& log = rig.log();
  for (std::size_t k = 0; k < log.size(); ++k) {
    if (static_cast<std::int64_t>(log[k].sequence) >= cycle) return k;
  }
  return log.size();
}

/// The hitting motion runs: the controller ran and the command moved.
int moving_cycles(const Rig& rig, std::size_t from, std::size_t to) {
  int n = 0;
  const auto& log = rig.log();
  for (std::size_t k = from + 1; k < to && k < log.size(); ++k) {
    if (log[k].controller_ran &&
        (log[k].status == CycleStatus::kOk || log[k].status == CycleStatus::kCommandClamped)) {
      const bool moved = rig.mode() == ClientCommandMode::kTorque
                             ? log[k].command.torque.cwiseAbs().maxCoeff() > 0.0
                             : (log[k].command.position -
                                (log[k].ipo_valid ? log[k].ipo : log[k - 1].command.position))
                                       .cwiseAbs()
                                       .maxCoeff() > 0.0;
      n += moved ? 1 : 0;
    }
  }
  return n;
}

int count_status(const Rig& rig, std::size_t from, CycleStatus s) {
  int n = 0;
  for (std::size_t k = from; k < rig.log().size(); ++k) n += rig.log()[k].status == s ? 1 : 0;
  return n;
}

/// Cycles a joint moving at |v| <= v (rad/s) with |acceleration| <= A needs at
/// most to stop with deceleration A and jerk J: the acceleration ramps from
/// +A to -A (2 A / J), the speed, grown by A^2 / (2 J) meanwhile, falls at A,
/// and the deceleration ramps out (A / J); plus two cycles of rounding.
int cycles_to_stop(const Rig& rig, const JointVector& v) {
  const JointVector A = rig.model().acceleration_limits();
  const JointVector J = rig.model().jerk_limits();
  double worst = 0.0;
  for (int i = 0; i < kN; ++i) {
    const double t = 3.0 * A(i) / J(i) + (std::fabs(v(i)) + A(i) * A(i) / (2.0 * J(i))) / A(i);
    worst = std::max(worst, t);
  }
  return static_cast<int>(std::ceil(worst / kTs)) + 2;
}

/// Latched: from log entry `from` on, while the robot stays in a session, no
/// motion (position mode: once the arm, moving as commanded up to `from`, had
/// the time to brake within the acceleration and jerk limits, the command does
/// not change while commanding; torque mode: zero torque) and a failed status
/// on every sample.
void check_stopped_from(const Rig& rig, std::size_t from) {
  const auto& log = rig.log();
  int moved = 0, not_failed = 0;
  const JointVector v0 =
      from >= 2
          ? JointVector((log[from - 1].command.position - log[from - 2].command.position) / kTs)
          : JointVector::Zero();
  const std::size_t braking = static_cast<std::size_t>(cycles_to_stop(rig, v0));
  for (std::size_t k = from; k < log.size(); ++k) {
    not_failed += hitflux::port::tier(log[k].status) == hitflux::StatusTier::kFailed ? 0 : 1;
    if (rig.mode() == ClientCommandMode::kTorque) {
      moved += log[k].command.torque == JointVector::Zero() ? 0 : 1;
    } else if (k > from + braking && commanding(log[k].session) && commanding(log[k - 1].session)) {
      moved += log[k].command.position == log[k - 1].command.position ? 0 : 1;
    }
  }
  CHECK(moved == 0);
  CHECK(not_failed == 0);
}

/// After a latch: the operator's reset() and motion from the robot's
/// position (position mode: the first command is within one step of the
/// robot's IPO position).
void check_resume_after_reset(Rig& rig) {
  REQUIRE(rig.robot().state() == SessionState::kCommandingActive);
  const JointVector ipo = rig.robot().ipo_position();
  const std::size_t k0 = rig.log().size();
  rig.cycle().reset();
  rig.run(300);
  REQUIRE(rig.log().size() > k0 + 200);
  CHECK_FALSE(rig.cycle().guard().latched());
  CHECK(rig.robot().state() == SessionState::kCommandingActive);
  const JointVector step = rig.model().velocity_limits() * kTs;
  const JointVector first = rig.log()[k0].command.position;
  if (rig.mode() == ClientCommandMode::kPosition) {
    for (int i = 0; i < kN; ++i) CHECK(std::fabs(first(i) - ipo(i)) <= step(i) + kEps);
  }
  CHECK(moving_cycles(rig, k0, rig.log().size()) > 200);
}

/// A session that aborted: the guard latched on the first sample outside
/// COMMANDING_ACTIVE; after the link recovers and the robot application asks
/// again, the session is back in COMMANDING_ACTIVE but motion stays stopped
/// until reset(), then resumes.
void check_abort_latch_and_recovery(Rig& rig, std::int64_t fault_cycle) {
  const auto& log = rig.log();
  std::size_t abort_k = log.size();
  for (std::size_t k = first_at(rig, fault_cycle); k < log.size(); ++k) {
    if (log[k].session != SessionState::kCommandingActive) {
      abort_k = k;
      break;
    }
  }
  REQUIRE(abort_k < log.size());
  CHECK(rig.robot().abort_reason() == AbortReason::kQuality);
  // Within one cycle: the reply to the first sample that left COMMANDING_ACTIVE.
  CHECK(log[abort_k].status == CycleStatus::kLatched);
  CHECK(log[abort_k].latched);
  rig.clean();
  REQUIRE(
      rig.run_until([&] { return rig.robot().state() == SessionState::kMonitoringReady; }, 1000));
  rig.run(50);
  CHECK(rig.robot().state() == SessionState::kMonitoringReady);  // it does not restart itself
  rig.robot().request_commanding();
  REQUIRE(
      rig.run_until([&] { return rig.robot().state() == SessionState::kCommandingActive; }, 200));
  rig.run(200);
  CHECK(rig.robot().state() == SessionState::kCommandingActive);
  CHECK(rig.cycle().guard().latched());
  check_stopped_from(rig, abort_k);
  check_limits(rig);
  check_resume_after_reset(rig);
  check_limits(rig);
}

/// Cycles of hitting motion before the fault.
constexpr int kWarmup = 150;

struct Setup {
  ClientCommandMode mode;
  double tau;  ///< s, the plant's lag
};
/// Position mode without and with a lag; torque mode (the kinematic plant
/// does not move under torques, so a lag changes nothing there).
constexpr Setup kSetups[] = {{ClientCommandMode::kPosition, 0.0},
                             {ClientCommandMode::kPosition, 0.003},
                             {ClientCommandMode::kTorque, 0.0}};

/// A rig in COMMANDING_ACTIVE with the motion under way.
std::unique_ptr<Rig> started(const Setup& s) {
  auto rig = std::make_unique<Rig>(s.mode, s.tau);
  rig->start(kWarmup);
  return rig;
}

}  // namespace

TEST_CASE("fault-free: the hitting motion runs and every command is within the limits") {
  for (const Setup& s : kSetups) {
    CAPTURE(name(s.mode));
    CAPTURE(s.tau);
    auto rig = started(s);
    rig->run(1000);
    check_limits(*rig);
    CHECK(rig->robot().counters().aborts == 0);
    CHECK(moving_cycles(*rig, 0, rig->log().size()) > 900);
  }
}

TEST_CASE("packet loss 1 %: no abort, no latch, the motion goes on") {
  for (const Setup& s : kSetups) {
    for (const Direction d : {Direction::kToClient, Direction::kToRobot}) {
      CAPTURE(name(s.mode));
      CAPTURE(s.tau);
      CAPTURE(static_cast<int>(d));
      auto rig = started(s);
      FaultPlan p;
      p.seed = 11;
      (d == Direction::kToClient ? p.to_client : p.to_robot).loss_probability = 0.01;
      const std::size_t k0 = rig->log().size();
      rig->inject(p);
      rig->run(2000);
      const auto& c = rig->faults().counters(d);
      CHECK(c.lost > 5);  // the fault happened
      check_limits(*rig);
      CHECK(rig->robot().counters().aborts == 0);
      CHECK(rig->robot().state() == SessionState::kCommandingActive);
      CHECK_FALSE(rig->cycle().guard().latched());
      CHECK(moving_cycles(*rig, k0, rig->log().size()) > 1500);
    }
  }
}

TEST_CASE("packet loss 10 %: quality below GOOD aborts; latched until reset(), then resumes") {
  for (const Setup& s : kSetups) {
    CAPTURE(name(s.mode));
    CAPTURE(s.tau);
    auto rig = started(s);
    FaultPlan p;
    p.seed = 12;
    p.to_client.loss_probability = 0.10;
    const std::int64_t fault_cycle = rig->robot().cycle();
    rig->inject(p);
    REQUIRE(rig->run_until([&] { return rig->robot().state() != SessionState::kCommandingActive; },
                           1000));
    rig->run(100);
    check_abort_latch_and_recovery(*rig, fault_cycle);
  }
}

TEST_CASE("loss burst of 5 samples or replies: no abort (5 bad <= good_max_bad), motion goes on") {
  for (const Setup& s : kSetups) {
    for (const Direction d : {Direction::kToClient, Direction::kToRobot}) {
      CAPTURE(name(s.mode));
      CAPTURE(s.tau);
      CAPTURE(static_cast<int>(d));
      auto rig = started(s);
      FaultPlan p;
      LinkFaults& f = d == Direction::kToClient ? p.to_client : p.to_robot;
      f.burst_at = 10;
      f.burst_length = 5;
      const std::int64_t fault_cycle = rig->robot().cycle() + 10;
      rig->inject(p);
      rig->run(500);
      CHECK(rig->faults().counters(d).burst_lost == 5);
      check_limits(*rig);
      CHECK(rig->robot().counters().aborts == 0);
      CHECK_FALSE(rig->cycle().guard().latched());
      const std::size_t k = first_at(*rig, fault_cycle);
      if (d == Direction::kToClient) {
        // The client sees a gap of 6 periods: a fresh sample, used at once.
        REQUIRE(k < rig->log().size());
        CHECK(rig->log()[k].sequence == fault_cycle + 5);
        CHECK(rig->log()[k].check == SampleCheck::kFresh);
      }
      CHECK(moving_cycles(*rig, k, rig->log().size()) > 400);
    }
  }
}

TEST_CASE("loss burst of 50 samples: the robot aborts (quality); latched until reset()") {
  for (const Setup& s : kSetups) {
    CAPTURE(name(s.mode));
    CAPTURE(s.tau);
    auto rig = started(s);
    FaultPlan p;
    p.to_client.burst_at = 10;
    p.to_client.burst_length = 50;
    const std::int64_t fault_cycle = rig->robot().cycle() + 10;
    rig->inject(p);
    rig->run(200);
    CHECK(rig->faults().counters(Direction::kToClient).burst_lost == 50);
    // good_max_bad = 6: the 7th missing reply ends the cycle below GOOD.
    bool aborted = false;
    for (const auto& e : rig->trace()) {
      if (e.robot.abort == AbortReason::kQuality) {
        CHECK(e.robot.cycle == fault_cycle + 6);
        aborted = true;
      }
    }
    CHECK(aborted);
    check_abort_latch_and_recovery(*rig, fault_cycle);
  }
}

TEST_CASE("duplicated packets: the second copy of a sample is stale at once; nothing latches") {
  for (const Setup& s : kSetups) {
    CAPTURE(name(s.mode));
    CAPTURE(s.tau);
    auto rig = started(s);
    FaultPlan p;
    p.seed = 21;
    p.to_client.duplicate_probability = 0.05;
    p.to_robot.duplicate_probability = 0.05;
    const std::size_t k0 = rig->log().size();
    rig->inject(p);
    rig->run(1000);
    CHECK(rig->faults().counters(Direction::kToClient).duplicated > 20);
    CHECK(rig->robot().counters().duplicates > 20);
    check_limits(*rig);
    const auto& log = rig->log();
    int copies = 0;
    for (std::size_t k = k0 + 1; k < log.size(); ++k) {
      if (log[k].sequence != log[k - 1].sequence) continue;
      ++copies;
      CHECK(log[k].check == SampleCheck::kStale);
      CHECK(log[k].status == CycleStatus::kStaleState);
    }
    CHECK(copies == static_cast<int>(rig->faults().counters(Direction::kToClient).duplicated));
    CHECK(rig->robot().counters().aborts == 0);
    CHECK_FALSE(rig->cycle().guard().latched());
    CHECK(moving_cycles(*rig, k0, log.size()) > 900);
  }
}

TEST_CASE("receive multiplier 2 with duplicates: within the limits, the motion goes on") {
  // A reply to every second sample: the robot's IPO moves every second cycle.
  for (const Setup& s : kSetups) {
    CAPTURE(name(s.mode));
    CAPTURE(s.tau);
    auto rig = std::make_unique<Rig>(s.mode, s.tau, 2);
    rig->start(kWarmup);
    FaultPlan p;
    p.seed = 22;
    p.to_client.duplicate_probability = 0.05;
    const std::size_t k0 = rig->log().size();
    rig->inject(p);
    rig->run(1000);
    CHECK(rig->faults().counters(Direction::kToClient).duplicated > 20);
    check_limits(*rig);
    CHECK(rig->robot().counters().aborts == 0);
    CHECK_FALSE(rig->cycle().guard().latched());
    CHECK(moving_cycles(*rig, k0, rig->log().size()) > 900);
  }
}

/// Samples that arrive after a newer one (reordered or delayed past it) get
/// a stale reply at once; the motion goes on without a latch.
void check_out_of_order_samples(Rig& rig, std::size_t k0) {
  const auto& log = rig.log();
  int old = 0;
  std::uint32_t newest = log[k0].sequence;
  for (std::size_t k = k0 + 1; k < log.size(); ++k) {
    if (log[k].sequence < newest) {
      ++old;
      CHECK(log[k].check == SampleCheck::kStale);
      CHECK(log[k].status == CycleStatus::kStaleState);
    } else {
      newest = log[k].sequence;
    }
  }
  CHECK(old > 5);
  CHECK(rig.robot().counters().aborts == 0);
  CHECK_FALSE(rig.cycle().guard().latched());
  CHECK(moving_cycles(rig, k0, log.size()) > 1500);
}

TEST_CASE("reordered packets: an older sample is stale at once; reordered replies count late") {
  for (const Setup& s : kSetups) {
    for (const Direction d : {Direction::kToClient, Direction::kToRobot}) {
      CAPTURE(name(s.mode));
      CAPTURE(s.tau);
      CAPTURE(static_cast<int>(d));
      auto rig = started(s);
      FaultPlan p;
      p.seed = 31;
      (d == Direction::kToClient ? p.to_client : p.to_robot).reorder_probability = 0.01;
      const std::size_t k0 = rig->log().size();
      rig->inject(p);
      rig->run(2000);
      CHECK(rig->faults().counters(d).reordered > 5);
      check_limits(*rig);
      if (d == Direction::kToClient) {
        check_out_of_order_samples(*rig, k0);
      } else {
        // The held-back reply reaches the robot after the next one: late.
        CHECK(rig->robot().counters().replies_late > 5);
        CHECK(rig->robot().counters().aborts == 0);
        CHECK(moving_cycles(*rig, k0, rig->log().size()) > 1500);
      }
    }
  }
}

TEST_CASE("late replies and late samples (1.5 Ts delay): no abort, late samples stale at once") {
  for (const Setup& s : kSetups) {
    for (const Direction d : {Direction::kToClient, Direction::kToRobot}) {
      CAPTURE(name(s.mode));
      CAPTURE(s.tau);
      CAPTURE(static_cast<int>(d));
      auto rig = started(s);
      FaultPlan p;
      p.seed = 41;
      LinkFaults& f = d == Direction::kToClient ? p.to_client : p.to_robot;
      f.delay_probability = 0.01;
      f.delay_ns = 1'500'000;
      const std::size_t k0 = rig->log().size();
      rig->inject(p);
      rig->run(2000);
      CHECK(rig->faults().counters(d).delayed > 5);
      check_limits(*rig);
      if (d == Direction::kToClient) {
        check_out_of_order_samples(*rig, k0);
      } else {
        CHECK(rig->robot().counters().replies_late ==
              rig->faults().counters(Direction::kToRobot).delayed);
        CHECK(rig->robot().counters().aborts == 0);
        CHECK_FALSE(rig->cycle().guard().latched());
        CHECK(moving_cycles(*rig, k0, rig->log().size()) > 1500);
      }
    }
  }
}

TEST_CASE("corrupted packets: dropped by the decoder, never seen by the controller") {
  // The virtual link carries the wire encoding: a corrupted packet is one
  // flipped bit that the CRC-32 check of the decoder rejects (kCorrupt).
  for (const Setup& s : kSetups) {
    for (const Direction d : {Direction::kToClient, Direction::kToRobot}) {
      CAPTURE(name(s.mode));
      CAPTURE(s.tau);
      CAPTURE(static_cast<int>(d));
      auto rig = started(s);
      FaultPlan p;
      p.seed = 51;
      (d == Direction::kToClient ? p.to_client : p.to_robot).corrupt_probability = 0.01;
      const std::size_t k0 = rig->log().size();
      const std::int64_t c0 = rig->robot().cycle();
      rig->inject(p);
      rig->run(2000);
      const auto corrupted = static_cast<int>(rig->faults().counters(d).corrupted);
      CHECK(corrupted > 5);
      check_limits(*rig);
      // Every sample sent after the injection reached the handler exactly
      // once, except the corrupted ones, which never did.
      const auto trace = rig->trace();
      std::vector<int> seen(trace.size(), 0);
      for (std::size_t k = k0; k < rig->log().size(); ++k) {
        const auto c = static_cast<std::size_t>(rig->log()[k].sequence);
        REQUIRE(c < seen.size());
        ++seen[c];
      }
      int client_corrupt = 0, robot_corrupt = 0, wrong = 0;
      for (const auto& e : trace) {
        if (e.robot.cycle < c0) continue;
        client_corrupt += e.client_corrupt;
        robot_corrupt += e.robot_corrupt;
        const int expected = (e.sample_faults & kFaultCorrupted) != 0 ? 0 : 1;
        wrong += seen[static_cast<std::size_t>(e.robot.cycle)] == expected ? 0 : 1;
      }
      CHECK(wrong == 0);
      CHECK(client_corrupt == (d == Direction::kToClient ? corrupted : 0));
      CHECK(robot_corrupt == (d == Direction::kToRobot ? corrupted : 0));
      CHECK(rig->robot().counters().aborts == 0);
      CHECK_FALSE(rig->cycle().guard().latched());
      CHECK(moving_cycles(*rig, k0, rig->log().size()) > 1500);
    }
  }
}

TEST_CASE("stalled robot (20 and 200 cycles without samples): motion resumes, no latch") {
  for (const Setup& s : kSetups) {
    for (const int stall : {20, 200}) {
      CAPTURE(name(s.mode));
      CAPTURE(s.tau);
      CAPTURE(stall);
      auto rig = started(s);
      FaultPlan p;
      p.stall_at = rig->robot().cycle() + 10;
      p.stall_cycles = stall;
      rig->inject(p);
      rig->run(stall + 400);
      check_limits(*rig);
      const std::size_t k = first_at(*rig, p.stall_at);
      REQUIRE(k < rig->log().size());
      // Sequence numbers kept counting: the first sample after the stall is fresh.
      CHECK(rig->log()[k].sequence == p.stall_at + stall);
      CHECK(rig->log()[k].check == SampleCheck::kFresh);
      CHECK(rig->robot().counters().aborts == 0);
      CHECK_FALSE(rig->cycle().guard().latched());
      CHECK(moving_cycles(*rig, k, rig->log().size()) > 350);
    }
  }
}

TEST_CASE("state jump: latched on the first jumped sample, stopped until reset()") {
  for (const Setup& s : kSetups) {
    CAPTURE(name(s.mode));
    CAPTURE(s.tau);
    auto rig = started(s);
    FaultPlan p;
    p.state_jump_at = rig->robot().cycle() + 10;
    p.state_jump_joint = 3;
    p.state_jump_rad = 0.1;  // far above v_max Ts + jump_tolerance
    rig->inject(p);
    rig->run(300);
    const std::size_t k = first_at(*rig, p.state_jump_at);
    REQUIRE(k < rig->log().size());
    CHECK(rig->log()[k].check == SampleCheck::kJump);
    CHECK(rig->log()[k].status == CycleStatus::kLatched);
    check_stopped_from(*rig, k);
    // The state is right again: still latched, it does not resume by itself.
    rig->clean();
    rig->run(100);
    CHECK(rig->cycle().guard().latched());
    check_stopped_from(*rig, k);
    check_limits(*rig);
    check_resume_after_reset(*rig);
    check_limits(*rig);
  }
}

TEST_CASE("state jump, then an abort and a restart: COMMANDING_WAIT mirrors the IPO, latched") {
  for (const Setup& s : kSetups) {
    CAPTURE(name(s.mode));
    CAPTURE(s.tau);
    auto rig = started(s);
    FaultPlan p;
    p.state_jump_at = rig->robot().cycle() + 10;
    p.state_jump_joint = 3;
    p.state_jump_rad = 0.1;
    p.to_client.burst_at = 100;  // the session aborts on the quality
    p.to_client.burst_length = 50;
    rig->inject(p);
    rig->run(200);
    const std::size_t k = first_at(*rig, p.state_jump_at);
    REQUIRE(rig->robot().abort_reason() == AbortReason::kQuality);
    // The reported state stays jumped; the link is good again.
    FaultPlan jumped;
    jumped.state_jump_at = rig->robot().cycle();
    jumped.state_jump_joint = 3;
    jumped.state_jump_rad = 0.1;
    rig->inject(jumped);
    REQUIRE(rig->run_until([&] { return rig->robot().state() == SessionState::kMonitoringReady; },
                           1000));
    rig->robot().request_commanding();
    // COMMANDING_WAIT accepts only commands at the IPO position: the guard mirrors it.
    REQUIRE(rig->run_until([&] { return rig->robot().state() == SessionState::kCommandingActive; },
                           200));
    rig->run(100);
    CHECK(rig->robot().state() == SessionState::kCommandingActive);
    CHECK(rig->robot().counters().aborts == 1);
    CHECK(rig->cycle().guard().latched());
    check_stopped_from(*rig, k);
    check_limits(*rig);
  }
}

TEST_CASE("state jump below the tolerance: used, no latch, every step still within v_max Ts") {
  for (const Setup& s : kSetups) {
    CAPTURE(name(s.mode));
    CAPTURE(s.tau);
    auto rig = started(s);
    const GuardConfig<kN>& g = rig->cycle().guard().config();
    FaultPlan p;
    p.state_jump_at = rig->robot().cycle() + 10;
    p.state_jump_joint = 3;
    // Below jump_tolerance + v_max Ts, above the emulator's max_axis_delta.
    p.state_jump_rad = 0.75 * g.jump_tolerance;
    REQUIRE(p.state_jump_rad > rig->robot().config().max_axis_delta);
    rig->inject(p);
    rig->run(500);
    const std::size_t k = first_at(*rig, p.state_jump_at);
    REQUIRE(k < rig->log().size());
    CHECK(rig->log()[k].check == SampleCheck::kFresh);
    check_limits(*rig);
    CHECK(rig->robot().counters().aborts == 0);
    CHECK_FALSE(rig->cycle().guard().latched());
  }
}

TEST_CASE("NaN in the state: those samples rejected at once, motion resumes, no latch") {
  for (const Setup& s : kSetups) {
    CAPTURE(name(s.mode));
    CAPTURE(s.tau);
    auto rig = started(s);
    FaultPlan p;
    p.nan_at = rig->robot().cycle() + 10;
    p.nan_cycles = 5;
    p.nan_joint = 2;
    rig->inject(p);
    rig->run(500);
    check_limits(*rig);
    const std::size_t k = first_at(*rig, p.nan_at);
    REQUIRE(k + 5 < rig->log().size());
    for (std::size_t j = k; j < k + 5; ++j) {
      CHECK_FALSE(rig->log()[j].sample_finite);
      CHECK(rig->log()[j].check == SampleCheck::kNonFinite);
      CHECK(rig->log()[j].status == CycleStatus::kRejectedState);
      CHECK_FALSE(rig->log()[j].controller_ran);
      if (s.mode == ClientCommandMode::kTorque) {
        CHECK(rig->log()[j].command.torque == JointVector::Zero());
      }
    }
    CHECK(rig->log()[k + 5].check == SampleCheck::kFresh);
    CHECK(rig->robot().counters().aborts == 0);
    CHECK_FALSE(rig->cycle().guard().latched());
    CHECK(moving_cycles(*rig, k + 5, rig->log().size()) > 450);
  }
}

TEST_CASE("stale or unusable state beyond stale_limit: the last velocity held, then ramped to 0") {
  // Position mode: 100 samples in a row with NaN, or with the robot's clock
  // stopped (the timestamp does not advance). For stale_limit cycles the
  // command keeps (about) the last commanded velocity; after that each joint
  // brakes at most at min(a_max, v_max / stop_time), so not faster than that
  // to rest, then it holds. The robot checks each step's acceleration and jerk
  // (no abort).
  for (const Setup& s : kSetups) {
    for (const bool frozen_clock : {false, true}) {
      if (s.mode != ClientCommandMode::kPosition) continue;
      CAPTURE(s.tau);
      CAPTURE(frozen_clock);
      auto rig = started(s);
      const GuardConfig<kN>& g = rig->cycle().guard().config();
      FaultPlan p;
      const std::int64_t from = rig->robot().cycle() + 10;
      if (frozen_clock) {
        rig->recorder().freeze_from = static_cast<std::uint32_t>(from);
        rig->recorder().freeze_to = static_cast<std::uint32_t>(from + 100);
      } else {
        p.nan_at = from;
        p.nan_cycles = 100;
      }
      rig->inject(p);
      rig->run(400);
      check_limits(*rig);
      const auto& log = rig->log();
      const std::size_t k = first_at(*rig, from);
      REQUIRE(k >= 2);
      REQUIRE(k + 101 < log.size());
      const JointVector v0 = (log[k - 1].command.position - log[k - 2].command.position) / kTs;
      REQUIRE(v0.cwiseAbs().maxCoeff() > 0.05);  // it was moving
      const JointVector a_max = rig->model().acceleration_limits();
      JointVector ramp;
      for (int i = 0; i < kN; ++i) ramp(i) = std::min(a_max(i), g.velocity_limit(i) / g.stop_time);
      const std::size_t holding_from =
          static_cast<std::size_t>(g.stale_limit + cycles_to_stop(*rig, v0));
      int wrong = 0, still_moving_at_ramp_time = 0;
      JointVector v = v0;
      for (std::size_t j = 1; j <= 100; ++j) {
        const std::size_t e = k + j - 1;
        REQUIRE(log[e].status ==
                (frozen_clock ? CycleStatus::kStaleState : CycleStatus::kRejectedState));
        const JointVector stepped = (log[e].command.position - log[e - 1].command.position) / kTs;
        if (static_cast<int>(j) <= g.stale_limit) {
          // Coasting: the velocity changes by no more than the acceleration allows.
          wrong += ((stepped - v).cwiseAbs() - a_max * kTs).maxCoeff() <= 1e-9 ? 0 : 1;
        }
        if (j > holding_from) wrong += stepped == JointVector::Zero() ? 0 : 1;  // holding
        // Not a dead stop: no joint is at rest before |v0| / ramp cycles.
        if (static_cast<int>(j) ==
            g.stale_limit + 1 +
                static_cast<int>(
                    std::floor(0.5 * (v0.cwiseAbs().cwiseQuotient(ramp)).maxCoeff() / kTs))) {
          still_moving_at_ramp_time += stepped.cwiseAbs().maxCoeff() > 0.0 ? 1 : 0;
        }
        v = stepped;
      }
      CHECK(wrong == 0);
      CHECK(still_moving_at_ramp_time == 1);
      CHECK(v == JointVector::Zero());
      CHECK(log[k + 100].check == SampleCheck::kFresh);
      CHECK_FALSE(rig->cycle().guard().latched());
      CHECK(moving_cycles(*rig, k + 100, log.size()) > 250);
      CHECK(rig->robot().counters().aborts == 0);
    }
  }
}

TEST_CASE("command-mode mismatch: stopped and latched on the first such sample, until reset()") {
  for (const Setup& s : kSetups) {
    CAPTURE(name(s.mode));
    CAPTURE(s.tau);
    auto rig = started(s);
    FaultPlan p;
    p.mode_mismatch_at = rig->robot().cycle() + 10;
    p.mismatch_mode = s.mode == ClientCommandMode::kPosition ? ClientCommandMode::kTorque
                                                             : ClientCommandMode::kPosition;
    rig->inject(p);
    rig->run(300);
    const std::size_t k = first_at(*rig, p.mode_mismatch_at);
    REQUIRE(k < rig->log().size());
    CHECK(rig->log()[k].mode == p.mismatch_mode);
    CHECK(rig->log()[k].status == CycleStatus::kCommandModeMismatch);
    CHECK(rig->cycle().guard().command_mode_mismatch());
    check_stopped_from(*rig, k);
    CHECK(count_status(*rig, k, CycleStatus::kCommandModeMismatch) ==
          static_cast<int>(rig->log().size() - k));
    rig->clean();
    rig->run(100);
    CHECK(rig->cycle().guard().latched());
    check_stopped_from(*rig, k);
    check_limits(*rig);
    check_resume_after_reset(*rig);
    check_limits(*rig);
  }
}

// The guard rules the fault tests above found missing, sample by sample.
namespace {
RobotSample<kN> guard_sample(std::uint32_t seq, SessionState session, const JointVector& measured,
                             const JointVector& ipo, ClientCommandMode mode) {
  RobotSample<kN> s;
  s.session = session;
  s.command_mode = mode;
  s.quality = ConnectionQuality::kExcellent;
  s.sequence = seq;
  s.robot_time_ns = static_cast<std::int64_t>(seq) * 1'000'000;
  s.measured_position = measured;
  s.ipo_position = ipo;
  s.ipo_valid = commanding(session);
  return s;
}

RobotCommand<kN> guard_step(SafetyGuard<kN>& guard, const RobotSample<kN>& s,
                            const JointVector* wish, const JointVector* torque = nullptr) {
  RobotCommand<kN> out;
  GuardReport report;
  const SampleCheck check = guard.check_sample(s);
  static_cast<void>(guard.filter(s, check, wish, torque, out, report));
  return out;
}
}  // namespace

/// The model's limits with acceleration and jerk lifted (+inf), for the tests
/// of the guard's step arithmetic with single-cycle step commands (the motion
/// limits have their own tests in test_safety_guard.cpp).
GuardConfig<kN> step_arithmetic_guard(const hitflux::Model<Robot>& model) {
  auto config = guard_config_from(model, kTs, ClientCommandMode::kPosition);
  config.acceleration_limit.setConstant(std::numeric_limits<double>::infinity());
  config.jerk_limit.setConstant(std::numeric_limits<double>::infinity());
  return config;
}

TEST_CASE("guard: after a duplicate's coasting the next step is within v_max Ts of the IPO too") {
  const hitflux::Model<Robot> model;
  SafetyGuard<kN> guard;
  guard.configure(step_arithmetic_guard(model));
  const double step = model.velocity_limits()(0) * kTs;
  const auto m = ClientCommandMode::kPosition;
  static_cast<void>(guard_step(
      guard, guard_sample(1, SessionState::kCommandingWait, kStart, kStart, m), nullptr));
  // Joint 1 at 0.9 v_max; the robot accepts every command (IPO = last command).
  JointVector ipo = kStart;
  for (std::uint32_t k = 2; k < 6; ++k) {
    JointVector wish = guard.last_position_command();
    wish(0) += 0.9 * step;
    ipo = guard_step(guard, guard_sample(k, SessionState::kCommandingActive, ipo, ipo, m), &wish)
              .position;
  }
  // A duplicate of sample 5: stale, the command coasts one step the robot ignores.
  const JointVector wish = guard.last_position_command() + JointVector::Constant(1.0);
  const RobotCommand<kN> coasted =
      guard_step(guard, guard_sample(5, SessionState::kCommandingActive, ipo, ipo, m), &wish);
  CHECK(coasted.position(0) == doctest::Approx(ipo(0) + 0.9 * step).epsilon(1e-12));
  // Sample 6: the IPO is still the command to 5. On at 0.9 v_max from the
  // coasted command would be 1.8 steps from the IPO: cut to one.
  JointVector on = coasted.position;
  on(0) += 0.9 * step;
  const RobotCommand<kN> next =
      guard_step(guard, guard_sample(6, SessionState::kCommandingActive, ipo, ipo, m), &on);
  CHECK(next.position(0) == doctest::Approx(ipo(0) + step).epsilon(1e-12));
  CHECK(std::fabs(next.position(0) - coasted.position(0)) <= step + kEps);
}

TEST_CASE("guard: torque mode follows a small jump of the measured position at v_max Ts a cycle") {
  const hitflux::Model<Robot> model;
  SafetyGuard<kN> guard;
  guard.configure(guard_config_from(model, kTs, ClientCommandMode::kTorque));
  const auto m = ClientCommandMode::kTorque;
  const double step = model.velocity_limits()(3) * kTs;
  const JointVector zero = JointVector::Zero();
  static_cast<void>(guard_step(
      guard, guard_sample(1, SessionState::kCommandingWait, kStart, kStart, m), nullptr, &zero));
  JointVector jumped = kStart;
  jumped(3) += 0.015;  // below jump_tolerance + v_max Ts: used, not latched
  for (std::uint32_t k = 2; k < 12; ++k) {
    const RobotCommand<kN> c = guard_step(
        guard, guard_sample(k, SessionState::kCommandingActive, jumped, kStart, m), &kStart, &zero);
    const double expected = std::fmin(kStart(3) + step * (k - 1), jumped(3));
    CHECK(c.position(3) == doctest::Approx(expected).epsilon(1e-12));
  }
  CHECK_FALSE(guard.latched());
}

TEST_CASE("guard: after a jump no sample is used until reset, however long after") {
  const hitflux::Model<Robot> model;
  SafetyGuard<kN> guard;
  guard.configure(guard_config_from(model, kTs, ClientCommandMode::kTorque));
  const auto m = ClientCommandMode::kTorque;
  const JointVector zero = JointVector::Zero();
  static_cast<void>(guard_step(
      guard, guard_sample(1, SessionState::kCommandingWait, kStart, kStart, m), nullptr, &zero));
  JointVector jumped = kStart;
  jumped(3) += 0.1;
  // 0.1 rad is within v_max Ts per period + tolerance after 35 periods: the
  // jumped state must still not be taken.
  for (std::uint32_t k = 2; k < 200; ++k) {
    const RobotCommand<kN> c = guard_step(
        guard, guard_sample(k, SessionState::kCommandingActive, jumped, kStart, m), &kStart, &zero);
    CHECK(c.position == kStart);
    CHECK(c.torque == zero);
  }
  CHECK(guard.latched());
  guard.reset();
  const auto s = guard_sample(200, SessionState::kCommandingActive, jumped, kStart, m);
  CHECK(guard.check_sample(s) == SampleCheck::kFirst);
}

TEST_CASE("guard: after a jump, COMMANDING_WAIT still mirrors the IPO position (latched)") {
  const hitflux::Model<Robot> model;
  SafetyGuard<kN> guard;
  guard.configure(guard_config_from(model, kTs, ClientCommandMode::kPosition));
  const auto m = ClientCommandMode::kPosition;
  static_cast<void>(guard_step(
      guard, guard_sample(1, SessionState::kCommandingWait, kStart, kStart, m), nullptr));
  JointVector jumped = kStart;
  jumped(3) += 0.1;
  static_cast<void>(guard_step(
      guard, guard_sample(2, SessionState::kCommandingActive, jumped, kStart, m), &kStart));
  REQUIRE(guard.latched());
  // The session restarts elsewhere: the robot accepts only its IPO position in WAIT.
  JointVector ipo = kStart;
  ipo(0) += 0.05;
  const RobotCommand<kN> c =
      guard_step(guard, guard_sample(300, SessionState::kCommandingWait, jumped, ipo, m), nullptr);
  CHECK(c.position == ipo);
  CHECK(guard.latched());
  const RobotCommand<kN> active = guard_step(
      guard, guard_sample(301, SessionState::kCommandingActive, jumped, ipo, m), &kStart);
  CHECK(active.position == ipo);  // held there
}

TEST_CASE("guard: with receive multiplier m the step from the IPO may be m v_max Ts") {
  const hitflux::Model<Robot> model;
  SafetyGuard<kN> guard;
  guard.configure(step_arithmetic_guard(model));
  const double step = model.velocity_limits()(0) * kTs;
  const auto m = ClientCommandMode::kPosition;
  auto at = [&](std::uint32_t seq, SessionState session, const JointVector& ipo) {
    auto s = guard_sample(seq, session, ipo, ipo, m);
    s.receive_multiplier = 2;
    return s;
  };
  static_cast<void>(guard_step(guard, at(2, SessionState::kCommandingWait, kStart), nullptr));
  // 0.9 v_max on joint 1; the robot takes the commands to even sequences only.
  JointVector ipo = kStart;
  for (std::uint32_t k = 3; k < 12; ++k) {
    JointVector wish = guard.last_position_command();
    wish(0) += 0.9 * step;
    const RobotCommand<kN> c =
        guard_step(guard, at(k, SessionState::kCommandingActive, ipo), &wish);
    CHECK(c.position(0) == doctest::Approx(wish(0)).epsilon(1e-12));  // not cut
    if (k % 2 == 0) ipo = c.position;
  }
}

// The simulated robot behind a robot link: the ODE world of a scenario as the
// plant of the robot-link emulator, and the end-to-end run through the link,
// either on a virtual clock in one process (deterministic: the emulator, the
// simulator and the client's controller cycle take turns on simulated time,
// port/virtual_link.hpp) or as two processes over loopback UDP in real time
// (the emulator drives the simulator at the control rate with absolute-deadline
// sleeping, the client runs the hitting controller through the safety guard
// under the real-time runner).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "hitflux/port/emulator.hpp"
#include "hitflux/port/rt_runner.hpp"
#include "hitflux/port/virtual_link.hpp"
#include "hitflux/sim/hit_run.hpp"

namespace hitflux::sim {

/// The scenario's ODE world as a robot: an accepted position command q_c
/// drives the arm's velocity loop with qd_c = (q_c - q_c,previous) / Ts (a
/// position-controlled robot), an accepted command with torques adds them to
/// the arm's gravity compensation (torque mode); without a command (a late or
/// lost reply) the arm holds its IPO position (qd_c = 0) in position mode and
/// keeps the last torque in torque mode. The external torque it reports is J_v^T f, f the force
/// of the boxes on the striker during the period.
template <class Robot>
class SimulatedRobot final : public port::RobotPlant<Robot::kDof> {
 public:
  static constexpr int N = Robot::kDof;
  using JointVector = typename Robot::JointVector;

  explicit SimulatedRobot(const Scenario& s) : scenario_(s) { world_.emplace(s); }

  /// Rebuilds the world with the arm at `q` (N, rad), at rest.
  void reset(const JointVector& q) override {
    Scenario s = scenario_;
    s.controller.initial_q.assign(q.data(), q.data() + N);
    world_.emplace(s);
    cycle_ = 0;
    have_reference_ = have_torque_ = false;
    external_.setZero();
  }

  void advance(const port::RobotCommand<N>* accepted, port::SessionState s,
               double Ts) noexcept override {
    if (!error_.empty()) return;
    try {
      const double t = static_cast<double>(cycle_) * world_->control_period();
      world_->launch_boxes(t);
      const RobotState<Robot> state = world_->state();
      const bool commanding =
          s == port::SessionState::kCommandingWait || s == port::SessionState::kCommandingActive;
      if (!commanding) have_reference_ = have_torque_ = false;
      JointVector qd = JointVector::Zero();
      if (accepted != nullptr && commanding) {
        if (!have_reference_) reference_ = state.q;
        qd = (accepted->position - reference_) / Ts;
        reference_ = accepted->position;
        have_reference_ = true;
      }
      static_cast<void>(world_->observe(t, state, 0.0, false));
      auto ignore = [](const Eigen::Vector3d&) {};
      if (accepted != nullptr && commanding && accepted->has_torque) {
        last_torque_ = accepted->torque;
        have_torque_ = true;
        world_->actuate_torques(accepted->torque, ignore);
      } else if (accepted == nullptr && commanding && have_torque_) {
        // A late or lost reply in torque mode: the robot keeps the last torque.
        world_->actuate_torques(last_torque_, ignore);
      } else {
        world_->actuate(qd, ignore);
      }
      if (!world_->end_step(static_cast<int>(cycle_)) && !finished_at_) finished_at_ = cycle_;
      typename Robot::Jacobian J;
      Robot::tool_jacobian(world_->state().q, J);
      external_ = J.template topRows<3>().transpose() * world_->striker_force();
      ++cycle_;
    } catch (const std::exception& e) {
      error_ = e.what();
    }
  }

  void measure(port::RobotSample<N>& out) const noexcept override {
    out.measured_position = world_->state().q;
    out.measured_torque = world_->applied_torques();
    out.external_torque = external_;
  }

  /// Room for `cycles` periods of trajectory (no reallocation while stepping).
  void reserve(long long cycles) { world_->reserve(static_cast<std::size_t>(cycles)); }
  /// The cycle at which the scenario's run ended (box stopped or off the table).
  std::optional<long long> finished_at() const { return finished_at_; }
  /// An ODE error that stopped the simulation (empty if none).
  const std::string& error() const { return error_; }
  /// The hit's summary and trajectory; the plant is spent afterwards.
  HitRun finish() { return world_->finish(); }

 private:
  Scenario scenario_;
  std::optional<HitWorld<Robot>> world_;
  JointVector reference_ = JointVector::Zero();
  JointVector external_ = JointVector::Zero();
  JointVector last_torque_ = JointVector::Zero();
  bool have_torque_ = false;
  long long cycle_ = 0;
  bool have_reference_ = false;
  std::optional<long long> finished_at_;
  std::string error_;
};

struct LinkOptions {
  std::uint16_t robot_port = 30241;   ///< the emulator's UDP port (loopback)
  std::uint16_t client_port = 30240;  ///< the client's UDP port
  /// Robot cycles to run; 0: until the scenario's hit is over plus 0.2 s.
  long long cycles = 0;
  port::ClientCommandMode mode = port::ClientCommandMode::kPosition;
  port::RtOptions client_rt{};  ///< the client's real-time settings
  int robot_priority = 0;       ///< SCHED_FIFO priority of the emulator (0: leave)
  int robot_cpu = -1;           ///< CPU of the emulator (-1: leave)
  bool direct = true;           ///< also run the scenario in-process for comparison
  /// The emulator's connection-quality rule (EmulatorConfig): false keeps the
  /// session commanding whatever the late replies (latency benchmarks on a
  /// machine that is not real-time; late replies are still counted).
  bool quality_abort = true;
};

struct LinkResult {
  HitSummary link;                   ///< the hit through the link
  std::optional<HitSummary> direct;  ///< the same scenario in-process
  long long robot_cycles = 0;
  long long robot_overruns = 0;  ///< robot cycles that started more than Ts / 2 late
  port::EmulatorCounters robot_counters{};
  port::SessionState final_session = port::SessionState::kIdle;
  port::AbortReason abort_reason = port::AbortReason::kNone;
  std::string client_report;  ///< the client's RT settings and latency statistics (text)
  int client_exit = -1;
  /// Client latency figures, ns.
  double receive_to_send_median = 0, receive_to_send_p999 = 0, receive_to_send_max = 0;
  double inter_arrival_median = 0, inter_arrival_p999 = 0, inter_arrival_max = 0;
  std::uint64_t client_cycles = 0, client_overruns = 0;
  /// Replies that missed the emulator's deadline in the kApproachCycles robot
  /// cycles up to the impact (the robot then holds for a period: the hit differs
  /// from the in-process one for a reason outside the controller).
  int missed_before_impact = 0;
  /// Run on the virtual clock (run_virtual_link): no ports, no latency figures.
  bool virtual_clock = false;
};

/// Robot cycles before the impact over which missed replies are counted (0.2 s at 1 kHz).
inline constexpr long long kApproachCycles = 200;

/// Runs scenario `s` through the link: forks the client (controller + guard
/// under the RT runner, UDP), runs the emulator with the simulated robot here
/// at the scenario's control rate. Throws std::runtime_error when a process or
/// a socket cannot be set up, std::invalid_argument for a bad scenario.
LinkResult run_link(const Scenario& s, const LinkOptions& options);

/// The same run on a virtual clock: the emulator with the simulated robot, the
/// link (port::VirtualLink: the wire encoding, `link.latency_ns` each way, the
/// client's `link.processing_ns` from receive to send) and the client's
/// controller cycle (controller + guard) in this process, cycle by cycle on
/// simulated time, so the result depends on nothing but the scenario and the
/// options. `options.mode`, `cycles`, `direct` and `quality_abort` apply as in
/// run_link; the ports, RT settings and the latency figures of LinkResult do
/// not (the figures stay 0). Throws std::invalid_argument for a bad scenario or
/// link configuration.
LinkResult run_virtual_link(const Scenario& s, const LinkOptions& options,
                            const port::VirtualLinkConfig& link = {});

/// Prints the comparison and the latency table.
void print_link_result(std::FILE* out, const Scenario& s, const LinkOptions& options,
                       const LinkResult& r);

}  // namespace hitflux::sim

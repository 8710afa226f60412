// The controller cycle allocates nothing after start: the hitting controller
// through ControllerCycle and its guard, run by RtRunner::run (memory locked,
// stack prefaulted, prepare() done) against the robot emulator behind an
// in-process connection on the virtual link, for more than 10,000 cycles
// with the session in COMMANDING_ACTIVE, the hitting motion, a contact and
// faults (loss, a burst, duplicates, reordering, corruption, late packets, a
// stall, NaN, a state jump, the latch and reset). Global operator new
// counted, Eigen's run-time malloc guard on. Own executable: it replaces the
// global operator new.
#define EIGEN_RUNTIME_NO_MALLOC
#include <doctest/doctest.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>

#include "hitflux/port/controller_cycle.hpp"
#include "hitflux/port/emulator.hpp"
#include "hitflux/port/fault_injection.hpp"
#include "hitflux/port/rt_runner.hpp"
#include "hitflux/port/virtual_link.hpp"
#include "hitflux/port/wire.hpp"
#include "hitflux/robots/iiwa7.hpp"
#include "support/allocation_counter.hpp"

namespace {
using namespace hitflux::port;
using Robot = hitflux::robots::iiwa7::Robot;
using JointVector = Robot::JointVector;
constexpr int kN = 7;
constexpr double kTs = 0.001;

/// The robot cycle by cycle behind a ClientConnection: receive() starts a
/// robot cycle when none is open and returns what reaches the client before
/// its deadline; a receive that times out at the deadline ends the cycle
/// (the robot takes the replies that reached it). Optionally an external
/// torque above the contact threshold in the samples of a window of cycles.
class EmulatedLink final : public ClientConnection<kN> {
 public:
  EmulatedLink(RobotEmulator<kN>& robot, FaultInjector& faults)
      : robot_(robot), faults_(faults), link_(VirtualLinkConfig{}, &faults) {}

  ReceiveResult receive(RobotSample<kN>& sample, std::int64_t timeout_ns) noexcept override {
    static_cast<void>(timeout_ns);  // the robot's deadline bounds the wait
    auto& client = link_.client();
    if (!in_cycle_) begin();
    const std::int64_t wait = deadline_ > client.now_ns ? deadline_ - client.now_ns : 0;
    const ReceiveResult r = client.receive(sample, wait);
    if (r == ReceiveResult::kTimeout) end();
    if (r == ReceiveResult::kSample && sample.sequence >= contact_from &&
        sample.sequence < contact_to) {
      sample.external_torque(1) = 12.0;  // N m, above ControllerCycleConfig's 8 N m
    }
    return r;
  }
  bool send(const RobotCommand<kN>& command) noexcept override {
    return link_.client().send(command);
  }
  std::int64_t now_ns() noexcept { return link_.client().now_ns; }

  std::uint32_t contact_from = 0;  ///< robot cycles with a contact torque
  std::uint32_t contact_to = 0;

 private:
  void begin() noexcept {
    const std::int64_t k = robot_.cycle();
    const std::int64_t t = k * robot_.period_ns();
    deadline_ = t + robot_.period_ns();
    const bool sending = !faults_.stalled(k);
    robot_.begin_cycle(sending);
    if (sending) {
      RobotSample<kN> s = robot_.sample();
      static_cast<void>(faults_.apply_state_faults(k, s));
      static_cast<void>(link_.robot_send(s, t));
    }
    if (link_.client().now_ns < t) link_.client().now_ns = t;
    in_cycle_ = true;
  }
  void end() noexcept {
    Datagram<kN> d;
    while (link_.robot_pop(deadline_, d)) {
      RobotCommand<kN> command;
      if (decode(d.bytes.data(), d.size, command) != DecodeStatus::kOk) {
        robot_.note_corrupt();
        continue;
      }
      static_cast<void>(robot_.receive(command));
    }
    static_cast<void>(robot_.end_cycle());
    in_cycle_ = false;
  }

  RobotEmulator<kN>& robot_;
  FaultInjector& faults_;
  VirtualLink<kN> link_;
  std::int64_t deadline_ = 0;
  bool in_cycle_ = false;
};

/// The runner's clock is the link's virtual clock.
EmulatedLink* g_link = nullptr;
std::int64_t virtual_now_ns() noexcept { return g_link->now_ns(); }

/// Counts the cycles in which the controller ran and the contacts seen.
class Counting final : public CycleHandler<kN> {
 public:
  explicit Counting(ControllerCycle<Robot>& inner, const hitflux::HittingController<Robot>& c)
      : inner_(inner), controller_(c) {}
  void on_session_change(SessionState from, SessionState to) noexcept override {
    inner_.on_session_change(from, to);
  }
  CycleStatus on_cycle(const RobotSample<kN>& s, RobotCommand<kN>& c) noexcept override {
    const CycleStatus status = inner_.on_cycle(s, c);
    controller_ran += inner_.last_record().controller_ran ? 1 : 0;
    in_contact += controller_.in_contact() ? 1 : 0;
    return status;
  }
  long controller_ran = 0;
  long in_contact = 0;

 private:
  ControllerCycle<Robot>& inner_;
  const hitflux::HittingController<Robot>& controller_;
};

FaultPlan faults() {
  FaultPlan p;
  for (LinkFaults* f : {&p.to_client, &p.to_robot}) {
    // Rare enough that the quality stays GOOD (100-reply window, 6 bad at most).
    f->from_packet = 400;
    f->loss_probability = 0.001;
    f->corrupt_probability = 0.001;
    f->duplicate_probability = 0.005;
    f->reorder_probability = 0.001;
    f->delay_probability = 0.001;
    f->delay_ns = 1'500'000;
  }
  p.to_client.burst_at = 250;  // out of the quality window before the random faults start
  p.to_client.burst_length = 5;
  p.stall_at = 3000;
  p.stall_cycles = 20;
  p.nan_at = 4000;
  p.nan_cycles = 10;
  p.state_jump_at = 6500;
  p.state_jump_joint = 2;
  p.state_jump_rad = 0.2;
  return p;
}
}  // namespace

TEST_CASE("ControllerCycle under RtRunner::run: no heap allocation after start") {
  // Set-up (allocates freely).
  const hitflux::Model<Robot> model;
  auto controller = std::make_unique<hitflux::HittingController<Robot>>(model);
  hitflux::HittingControllerConfig<Robot> hit;
  hit.mode = hitflux::ControlMode::kIncreasingInertia;
  hit.hit_point = Eigen::Vector3d(0.75, 0.0, 0.25);
  hit.direction = Eigen::Vector3d::UnitX();
  hit.desired_flux = 0.6;
  hit.object_mass = 0.4;
  hit.q_m_seed << 0.0, 1.0, 0.0, -1.4, 0.0, -0.8, 0.0;
  REQUIRE(controller->configure(hit).succeeded());
  auto cycle = std::make_unique<ControllerCycle<Robot>>(
      *controller, guard_config_from(model, kTs, ClientCommandMode::kPosition));
  Counting handler(*cycle, *controller);

  KinematicPlant<kN> plant(0.003);
  auto robot = std::make_unique<RobotEmulator<kN>>(plant);
  EmulatorConfig<kN> e;
  e.initial_position << -0.6, 0.5, 0.0, -1.9, 0.0, 0.6, 0.0;
  e.position_min = model.lower_limits();
  e.position_max = model.upper_limits();
  e.acceleration_limit = model.acceleration_limits();
  e.jerk_limit = model.jerk_limits();
  robot->configure(e);
  FaultInjector injector(faults());
  auto link = std::make_unique<EmulatedLink>(*robot, injector);
  link->contact_from = 5000;
  link->contact_to = 5010;
  g_link = link.get();

  RtOptions options;
  options.lock_memory = true;
  options.stack_prefault_bytes = 256 * 1024;
  RtRunner runner(options, &virtual_now_ns);
  const RtReport& report = runner.prepare();
  CHECK(report.prepared);
  MESSAGE("mlockall applied: " << report.settings[RtReport::kMemoryLock].applied << ", "
                               << report.settings[RtReport::kMemoryLock].detail);

  // The cycles: faults and motion up to the state jump's latch, then the
  // operator's reset and motion again.
  Eigen::internal::set_is_malloc_allowed(false);
  const long before = hitflux::test::allocation_count();
  StopCondition first;
  first.max_samples = 7000;
  const RunEnd end1 = runner.run(*link, handler, first);
  const bool latched = cycle->guard().latched();
  const long ran_before_reset = handler.controller_ran;
  cycle->reset();
  StopCondition second;
  second.max_samples = 5000;
  const RunEnd end2 = runner.run(*link, handler, second);
  const long after = hitflux::test::allocation_count();
  Eigen::internal::set_is_malloc_allowed(true);

  CHECK(after - before == 0);
  CHECK(end1 == RunEnd::kSampleLimit);
  CHECK(end2 == RunEnd::kSampleLimit);
  const LatencyStats& stats = runner.stats();
  CHECK(stats.samples == 12000);
  CHECK(latched);  // the state jump latched the guard in the first run
  // The hitting motion ran in COMMANDING_ACTIVE before and after the reset.
  CHECK(ran_before_reset > 5000);
  CHECK(handler.controller_ran - ran_before_reset > 4500);
  CHECK(handler.in_contact > 0);
  INFO("robot abort: " << message(robot->abort_reason()) << " (joint "
                       << robot->motion_violation().joint + 1 << ", "
                       << robot->motion_violation().value << " > "
                       << robot->motion_violation().bound << ")");
  CHECK(robot->state() == SessionState::kCommandingActive);
  // The faults reached the client and the guard.
  const auto count = [&](CycleStatus s) { return stats.status[static_cast<std::size_t>(s)]; };
  CHECK(count(CycleStatus::kStaleState) > 0);
  CHECK(count(CycleStatus::kRejectedState) >= 10);
  CHECK(count(CycleStatus::kLatched) > 0);
  CHECK(stats.corrupt > 0);
  CHECK(injector.counters(Direction::kToClient).burst_lost == 5);
  CHECK(injector.counters(Direction::kToRobot).lost > 0);

  // The counter counts.
  auto probe = std::make_unique<int>(42);
  CHECK(hitflux::test::allocation_count() > after);
  CHECK(*probe == 42);
}

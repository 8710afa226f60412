// The emulator's per-cycle paths allocate nothing after construction: the
// robot cycle, the virtual link in both directions with every fault on, the
// codec, and the UDP ends (global operator new counted, Eigen's run-time
// malloc guard on). Own executable: it replaces the global operator new.
#define EIGEN_RUNTIME_NO_MALLOC
#include <doctest/doctest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>

#include "hitflux/port/cycle_handler.hpp"
#include "hitflux/port/emulator.hpp"
#include "hitflux/port/fault_injection.hpp"
#include "hitflux/port/udp.hpp"
#include "hitflux/port/virtual_link.hpp"
#include "support/allocation_counter.hpp"

using namespace hitflux::port;

namespace {
constexpr int kN = 7;

class Mirror final : public CycleHandler<kN> {
 public:
  CycleStatus on_cycle(const RobotSample<kN>& s, RobotCommand<kN>& c) noexcept override {
    c.position = s.ipo_valid ? s.ipo_position : s.measured_position;
    return CycleStatus::kOk;
  }
};

FaultPlan all_faults() {
  FaultPlan p;
  for (LinkFaults* f : {&p.to_client, &p.to_robot}) {
    f->loss_probability = 0.02;
    f->burst_probability = 0.002;
    f->corrupt_probability = 0.02;
    f->duplicate_probability = 0.02;
    f->reorder_probability = 0.02;
    f->delay_probability = 0.02;
    f->delay_ns = 1'500'000;
  }
  p.stall_at = 500;
  p.stall_cycles = 10;
  p.state_jump_at = 600;
  p.state_jump_rad = 0.01;
  p.nan_at = 700;
  p.mode_mismatch_at = 800;
  return p;
}
}  // namespace

TEST_CASE("robot cycle and virtual link: no heap allocation per cycle") {
  KinematicPlant<kN> plant(0.005);
  RobotEmulator<kN> robot(plant);
  robot.configure(EmulatorConfig<kN>{});
  FaultInjector faults(all_faults());
  auto link = std::make_unique<VirtualLink<kN>>(VirtualLinkConfig{}, &faults);
  Mirror mirror;
  SessionState session = SessionState::kIdle;
  auto& client = link->client();
  const std::int64_t ts = robot.period_ns();
  std::uint64_t samples = 0;

  Eigen::internal::set_is_malloc_allowed(false);
  const long before = hitflux::test::allocation_count();
  for (int c = 0; c < 3000; ++c) {
    const std::int64_t k = robot.cycle();
    const std::int64_t t = k * ts;
    const bool sending = !faults.stalled(k);
    robot.begin_cycle(sending);
    if (sending) {
      RobotSample<kN> s = robot.sample();
      static_cast<void>(faults.apply_state_faults(k, s));
      static_cast<void>(link->robot_send(s, t));
    }
    if (client.now_ns < t) client.now_ns = t;
    while (client.now_ns < t + ts) {
      const StepResult r = client_step(client, mirror, session, t + ts - client.now_ns);
      if (r.received == ReceiveResult::kSample) ++samples;
    }
    static_cast<void>(link->take_reply_events());
    Datagram<kN> d;
    while (link->robot_pop(t + ts, d)) {
      RobotCommand<kN> cmd;
      if (decode(d.bytes.data(), d.size, cmd) != DecodeStatus::kOk) {
        robot.note_corrupt();
      } else {
        static_cast<void>(robot.receive(cmd));
      }
    }
    static_cast<void>(robot.end_cycle());
  }
  const long after = hitflux::test::allocation_count();
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(after - before == 0);
  CHECK(samples > 2500);  // the loop really ran the link
  CHECK(faults.counters(Direction::kToRobot).corrupted > 0);
}

TEST_CASE("UDP ends: no heap allocation per cycle") {
  KinematicPlant<kN> plant;
  RobotEmulator<kN> robot(plant);
  robot.configure(EmulatorConfig<kN>{});
  FaultInjector faults(all_faults());
  UdpRobotEndpoint<kN> endpoint(0, 0, &faults);
  UdpClientConnection<kN> client(0, endpoint.local_port());
  endpoint.set_client_port(client.local_port());
  Mirror mirror;
  SessionState session = SessionState::kIdle;
  int steps = 0;

  Eigen::internal::set_is_malloc_allowed(false);
  const long before = hitflux::test::allocation_count();
  for (int c = 0; c < 300; ++c) {
    static_cast<void>(endpoint.begin_cycle(robot));
    // Same thread: the client handles what arrived, then the robot reads.
    const StepResult r = client_step(client, mirror, session, 200'000);
    if (r.received == ReceiveResult::kSample) ++steps;
    static_cast<void>(endpoint.receive_until(robot, monotonic_ns() + 200'000));
    static_cast<void>(endpoint.end_cycle(robot));
  }
  const long after = hitflux::test::allocation_count();
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(after - before == 0);
  CHECK(steps > 200);
}

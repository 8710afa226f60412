// UDP transport on loopback: robot and client in two threads exchange 1,000
// samples, without and with a fault plan. Counts only (no timing
// assertions): every datagram the robot hands to the kernel reaches the
// client, decoded or rejected, and every reply reaches the robot.
#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <memory>
#include <system_error>
#include <thread>
#include <vector>

#include "emulator_test_support.hpp"
#include "hitflux/port/emulator.hpp"
#include "hitflux/port/fault_injection.hpp"
#include "hitflux/port/udp.hpp"

using namespace hitflux::port;
using hitflux::port::test::kN;
using hitflux::port::test::ScriptedHandler;

namespace {

struct UdpRun {
  KinematicPlant<kN> plant;
  RobotEmulator<kN> robot{plant};
  ScriptedHandler handler;
  std::vector<std::uint16_t> sample_events;
  std::uint64_t client_samples = 0, client_corrupt = 0, client_sent = 0;
  UdpRobotCounters endpoint_counters;
  LinkFaultCounters to_client, to_robot;

  void run(int cycles, const FaultPlan* plan) {
    robot.configure(EmulatorConfig<kN>{});
    std::unique_ptr<FaultInjector> faults;
    if (plan != nullptr) faults = std::make_unique<FaultInjector>(*plan);
    UdpRobotEndpoint<kN> endpoint(0, 0, faults.get());
    UdpClientConnection<kN> client(0, endpoint.local_port());
    endpoint.set_client_port(client.local_port());
    sample_events.assign(static_cast<std::size_t>(cycles), 0);

    std::atomic<bool> robot_done{false};
    std::thread client_thread([&] {
      SessionState session = SessionState::kIdle;
      for (;;) {
        const StepResult r = client_step(client, handler, session, 50'000'000);
        if (r.received == ReceiveResult::kTimeout && robot_done.load()) break;
        if (r.received == ReceiveResult::kError) break;
      }
    });
    const std::int64_t ts = robot.period_ns();
    const std::int64_t t0 = monotonic_ns() + 5'000'000;
    for (int k = 0; k < cycles; ++k) {
      const std::int64_t send_time = t0 + k * ts;
      const std::int64_t now = monotonic_ns();
      if (now < send_time) static_cast<void>(endpoint.receive_until(robot, send_time));
      sample_events[static_cast<std::size_t>(k)] = endpoint.begin_cycle(robot);
      static_cast<void>(endpoint.receive_until(robot, send_time + ts));
      static_cast<void>(endpoint.end_cycle(robot));
    }
    robot_done.store(true);
    client_thread.join();
    // Replies still in the socket buffer (late ones) are read too.
    static_cast<void>(endpoint.receive_until(robot, monotonic_ns() + 20'000'000));
    client_samples = client.samples();
    client_corrupt = client.corrupt();
    client_sent = client.sent();
    endpoint_counters = endpoint.counters();
    if (faults) {
      to_client = faults->counters(Direction::kToClient);
      to_robot = faults->counters(Direction::kToRobot);
    }
  }
};

}  // namespace

TEST_CASE("UDP: 1,000 samples and their replies between two threads") {
  UdpRun r;
  r.run(1000, nullptr);
  CHECK(r.robot.counters().samples_sent == 1000);
  CHECK(r.endpoint_counters.datagrams_sent == 1000);
  CHECK(r.endpoint_counters.send_errors == 0);
  CHECK(r.client_samples == 1000);
  CHECK(r.client_corrupt == 0);
  CHECK(r.client_sent == 999);  // no reply in IDLE (cycle 0)
  CHECK(r.endpoint_counters.datagrams_received == r.client_sent);
  CHECK(r.robot.counters().corrupt == 0);
  // Every reply was classed: on time, late (the robot saw it after its
  // deadline) or duplicate; loopback timing decides which, not this test.
  const auto& c = r.robot.counters();
  CHECK(c.replies_on_time + c.replies_late + c.unexpected + c.duplicates >= r.client_sent - 1);
  REQUIRE(r.handler.seen.size() == 1000);
  for (std::size_t i = 0; i < r.handler.seen.size(); ++i) {
    CHECK(r.handler.seen[i].sequence == i);
    CHECK(r.handler.seen[i].receive_time_ns > 0);
  }
}

TEST_CASE("UDP with a fault plan: loss, duplicates, corruption, a stall, NaN and a mode mismatch") {
  FaultPlan plan;
  plan.seed = 3;
  plan.to_client.loss_probability = 0.05;
  plan.to_client.duplicate_probability = 0.05;
  plan.to_client.corrupt_probability = 0.05;
  plan.to_robot.loss_probability = 0.05;
  plan.to_robot.corrupt_probability = 0.05;
  plan.stall_at = 300;
  plan.stall_cycles = 20;
  plan.nan_at = 500;
  plan.mode_mismatch_at = 800;
  UdpRun r;
  r.run(1000, &plan);

  CHECK(r.robot.counters().samples_sent == 1000 - 20);
  const std::uint64_t expected_datagrams =
      r.robot.counters().samples_sent - r.to_client.lost + r.to_client.duplicated;
  CHECK(r.endpoint_counters.datagrams_sent == expected_datagrams);
  CHECK(r.to_client.lost > 20);  // 5 % of 980, counted by the injector
  CHECK(r.to_client.corrupted > 20);
  // Every datagram arrived: decoded, or rejected by the decoder.
  CHECK(r.client_samples + r.client_corrupt == r.endpoint_counters.datagrams_sent);
  CHECK(r.client_corrupt >= r.to_client.corrupted);
  // Every reply reached the robot; the corrupted ones failed to decode there.
  CHECK(r.endpoint_counters.datagrams_received == r.client_sent);
  CHECK(r.to_robot.packets == r.client_sent);
  CHECK(r.robot.counters().corrupt == r.to_robot.corrupted);
  CHECK(r.to_robot.corrupted > 20);

  for (int k = 300; k < 320; ++k)
    CHECK((r.sample_events[static_cast<std::size_t>(k)] & kFaultStalled) != 0);
  for (const auto& s : r.handler.seen) {
    CHECK((s.sequence < 300 || s.sequence >= 320));
    CHECK(std::isnan(s.measured[0]) == (s.sequence == 500));
    CHECK((s.mode == ClientCommandMode::kTorque) == (s.sequence >= 800));
  }
}

TEST_CASE("UDP sockets: a timeout without a robot, and a port conflict is an exception") {
  UdpClientConnection<kN> client(0, 9);  // nothing listens on port 9 here
  RobotSample<kN> s;
  CHECK(client.receive(s, 1'000'000) == ReceiveResult::kTimeout);
  CHECK_THROWS_AS(UdpClientConnection<kN>(client.local_port(), 9), std::system_error);
}

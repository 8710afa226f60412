// The end-to-end hit through the robot link on a virtual clock: the emulator
// with the ODE simulator as its robot, the link's wire encoding and latencies,
// and the client's controller cycle (controller + safety guard) take turns on
// simulated time in this process, so the result does not depend on how the
// machine schedules the test. The achieved flux must match the same scenario
// run in-process within 2 % (the link adds one period of delay between the
// measurement and the command). The real-time variant over loopback UDP with
// two processes is test_sim_link_realtime.
#include <doctest/doctest.h>

#include <cstring>
#include <filesystem>

#include "hitflux/sim/robot_link.hpp"
#include "link_checks.hpp"
#include "hitflux/sim/scenario.hpp"

namespace {
using hitflux::port::ClientCommandMode;

hitflux::sim::Scenario default_scenario() {
  return hitflux::sim::load_scenario(std::filesystem::path(HITFLUX_SIM_SCENARIO_DIR) /
                                     "hit_default.toml");
}

hitflux::sim::LinkResult check_link(ClientCommandMode mode) {
  hitflux::sim::LinkOptions o;
  o.mode = mode;
  const hitflux::sim::LinkResult r = hitflux::sim::run_virtual_link(default_scenario(), o);
  hitflux::sim::testing::check_link_hit(r, mode, 0.02);
  CHECK(r.robot_counters.replies_late == 0);
  CHECK(r.robot_counters.replies_missing == 0);
  CHECK(r.missed_before_impact == 0);
  CHECK(r.robot_counters.replies_on_time == r.client_cycles - 1);  // none expected in IDLE
  return r;
}
}  // namespace

TEST_CASE("end to end through the link on a virtual clock, position mode: flux within 2 %") {
  const hitflux::sim::LinkResult first = check_link(ClientCommandMode::kPosition);
  // Deterministic: a second run gives bitwise the same hit.
  hitflux::sim::LinkOptions o;
  o.direct = false;
  const hitflux::sim::LinkResult second = hitflux::sim::run_virtual_link(default_scenario(), o);
  CHECK(std::memcmp(&first.link.achieved_flux, &second.link.achieved_flux, sizeof(double)) == 0);
  CHECK(first.robot_cycles == second.robot_cycles);
  CHECK(first.link.contact_time == second.link.contact_time);
}

TEST_CASE("end to end through the link on a virtual clock, torque mode: flux within 2 %") {
  static_cast<void>(check_link(ClientCommandMode::kTorque));
}

TEST_CASE("replies later than the period are counted late and the robot never commands") {
  hitflux::sim::LinkOptions o;
  o.direct = false;
  hitflux::port::VirtualLinkConfig slow;
  slow.latency_ns = 300'000;
  slow.processing_ns = 500'000;  // 0.3 + 0.5 + 0.3 ms: every reply after the 1 ms deadline
  const hitflux::sim::LinkResult r = hitflux::sim::run_virtual_link(default_scenario(), o, slow);
  CHECK(r.robot_counters.replies_on_time == 0);
  CHECK(r.robot_counters.replies_late > 0);
  CHECK(r.final_session != hitflux::port::SessionState::kCommandingActive);
  CHECK_FALSE(r.link.contact);
}

TEST_CASE("the link rejects a scenario the controller rejects") {
  hitflux::sim::Scenario s = default_scenario();
  s.controller.desired_flux = -1.0;
  CHECK_THROWS_WITH_AS(hitflux::sim::run_virtual_link(s, {}), doctest::Contains("desired_flux"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(hitflux::sim::run_link(s, {}), doctest::Contains("desired_flux"),
                       std::invalid_argument);
}

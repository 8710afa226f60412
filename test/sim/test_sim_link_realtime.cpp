// The end-to-end hit through the robot link in real time: the emulator drives
// the ODE simulator at 1 kHz in this process, the forked client runs the
// controller through the safety guard under the RT runner, over loopback UDP.
// A benchmark first (it prints the link's figures and the client's latency
// table), and a check with a tolerance of its own: a reply that misses the
// emulator's 1 ms deadline makes the robot hold for a period, and a machine
// that is not real-time deschedules even SCHED_FIFO processes for milliseconds,
// so the flux through the link may differ from the in-process one by more than
// the 2 % of the virtual-clock test (test_sim_link): here by at most 5 %. The
// ctest entry runs alone (RUN_SERIAL). The emulator's abort on connection
// quality is lifted (it is tested deterministically in test_link_faults); any
// other abort fails.
#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>

#include "hitflux/sim/robot_link.hpp"
#include "hitflux/sim/scenario.hpp"
#include "link_checks.hpp"

namespace {
using hitflux::port::ClientCommandMode;

void check_realtime_link(ClientCommandMode mode, std::uint16_t port) {
  const hitflux::sim::Scenario s = hitflux::sim::load_scenario(
      std::filesystem::path(HITFLUX_SIM_SCENARIO_DIR) / "hit_default.toml");
  hitflux::sim::LinkOptions o;
  o.mode = mode;
  o.robot_port = port;
  o.client_port = static_cast<std::uint16_t>(port + 1);
  // Real-time priorities where permitted (CI runs as root); best-effort otherwise.
  o.client_rt.fifo_priority = 80;
  o.client_rt.lock_memory = true;
  o.client_rt.stack_prefault_bytes = 256 * 1024;
  o.robot_priority = 70;
  o.quality_abort = false;
  const hitflux::sim::LinkResult r = hitflux::sim::run_link(s, o);
  hitflux::sim::print_link_result(stdout, s, o, r);
  std::fflush(stdout);
  REQUIRE(r.client_exit == 0);
  hitflux::sim::testing::check_link_hit(r, mode, 0.05);
}
}  // namespace

TEST_CASE("real time through the UDP link, position mode: flux within 5 %, latency figures") {
  check_realtime_link(ClientCommandMode::kPosition, 30310);
}

TEST_CASE("real time through the UDP link, torque mode: flux within 5 %, latency figures") {
  check_realtime_link(ClientCommandMode::kTorque, 30330);
}

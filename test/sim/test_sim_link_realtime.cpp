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

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "hitflux/sim/robot_link.hpp"
#include "hitflux/sim/scenario.hpp"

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
  INFO("final session " << hitflux::port::name(r.final_session) << ", aborts "
                        << r.robot_counters.aborts << " (" << hitflux::port::message(r.abort_reason)
                        << "), replies late " << r.robot_counters.replies_late << ", missing "
                        << r.robot_counters.replies_missing << ", "
                        << r.missed_before_impact << " missed in the 0.2 s before the impact");
  REQUIRE(r.client_exit == 0);
  REQUIRE(r.direct.has_value());
  CHECK(r.robot_counters.aborts == 0);
  CHECK(r.final_session == hitflux::port::SessionState::kCommandingActive);
  REQUIRE(r.link.contact);
  REQUIRE(r.direct->contact);
  const double error =
      std::fabs(r.link.achieved_flux - r.direct->achieved_flux) / r.direct->achieved_flux;
  MESSAGE(hitflux::port::name(mode)
          << ": achieved flux " << r.link.achieved_flux << " m/s through the link, "
          << r.direct->achieved_flux << " m/s in-process (" << 100.0 * error << " %), "
          << r.robot_counters.replies_late << " late replies, " << r.missed_before_impact
          << " in the 0.2 s before the impact");
  CHECK(error < 0.05);
  // Every sample the client got was answered (none lost on loopback).
  CHECK(r.client_cycles == r.robot_counters.samples_sent);
}
}  // namespace

TEST_CASE("real time through the UDP link, position mode: flux within 5 %, latency figures") {
  check_realtime_link(ClientCommandMode::kPosition, 30310);
}

TEST_CASE("real time through the UDP link, torque mode: flux within 5 %, latency figures") {
  check_realtime_link(ClientCommandMode::kTorque, 30330);
}

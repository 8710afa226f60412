// The end-to-end hit through the robot link: the emulator drives the ODE
// simulator at 1 kHz in this process, the forked client runs the controller
// through the safety guard under the RT runner, over loopback UDP. The
// achieved flux must match the same scenario run in-process within 2 %.
//
// A reply that misses the emulator's 1 ms deadline makes the robot hold for a
// period. This VM deschedules even SCHED_FIFO processes for milliseconds, so a
// run with a missed deadline in the 0.2 s before the impact is repeated (at
// most eight attempts, each reported): the comparison is of the physics through
// an on-time link. Nothing else is retried and the flux tolerance is never
// relaxed. The emulator's abort on connection quality is lifted here (it is
// tested deterministically in test_link_faults); any other abort fails.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>

#include "hitflux/sim/robot_link.hpp"
#include "hitflux/sim/scenario.hpp"

namespace {
using hitflux::port::AbortReason;
using hitflux::port::ClientCommandMode;

hitflux::sim::LinkResult run_with_retries(const hitflux::sim::Scenario& s,
                                          hitflux::sim::LinkOptions o) {
  hitflux::sim::LinkResult r;
  for (int attempt = 1; attempt <= 8; ++attempt) {
    r = hitflux::sim::run_link(s, o);
    if (r.robot_counters.aborts == 0 && r.missed_before_impact == 0) break;
    if (r.robot_counters.aborts > 0 && r.abort_reason != AbortReason::kQuality) break;
    MESSAGE("attempt " << attempt << ": " << r.robot_counters.replies_late << " late replies, "
                       << r.missed_before_impact << " of them in the 0.2 s before the impact, "
                       << r.robot_counters.aborts << " abort(s) on connection quality; repeating");
    o.robot_port = static_cast<std::uint16_t>(o.robot_port + 2);
    o.client_port = static_cast<std::uint16_t>(o.client_port + 2);
  }
  return r;
}

void check_link(ClientCommandMode mode, std::uint16_t port) {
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
  // The emulator's abort on connection quality is tested deterministically in
  // test_link_faults; here any abort (axis delta, limits, missing torque) is a
  // failure of the client, so the quality rule alone is lifted.
  o.quality_abort = false;
  const hitflux::sim::LinkResult r = run_with_retries(s, o);
  INFO("final session " << hitflux::port::name(r.final_session) << ", aborts "
                        << r.robot_counters.aborts << " (" << hitflux::port::message(r.abort_reason)
                        << "), replies late " << r.robot_counters.replies_late << ", missing "
                        << r.robot_counters.replies_missing);
  REQUIRE(r.client_exit == 0);
  REQUIRE(r.direct.has_value());
  CHECK(r.robot_counters.aborts == 0);
  CHECK(r.missed_before_impact == 0);
  CHECK(r.final_session == hitflux::port::SessionState::kCommandingActive);
  REQUIRE(r.link.contact);
  REQUIRE(r.direct->contact);
  const double error =
      std::fabs(r.link.achieved_flux - r.direct->achieved_flux) / r.direct->achieved_flux;
  MESSAGE(hitflux::port::name(mode)
          << ": achieved flux " << r.link.achieved_flux << " m/s through the link, "
          << r.direct->achieved_flux << " m/s in-process (" << 100.0 * error << " %)");
  CHECK(error < 0.02);
  // Every sample the client got was answered (none lost on loopback).
  CHECK(r.client_cycles == r.robot_counters.samples_sent);
}
}  // namespace

TEST_CASE("end to end through the UDP link, position mode: the same achieved flux within 2 %") {
  check_link(ClientCommandMode::kPosition, 30310);
}

TEST_CASE("end to end through the UDP link, torque mode: the same achieved flux within 2 %") {
  check_link(ClientCommandMode::kTorque, 30330);
}

TEST_CASE("the link rejects a scenario the controller rejects, before starting a process") {
  hitflux::sim::Scenario s = hitflux::sim::load_scenario(
      std::filesystem::path(HITFLUX_SIM_SCENARIO_DIR) / "hit_default.toml");
  s.controller.desired_flux = -1.0;
  CHECK_THROWS_WITH_AS(hitflux::sim::run_link(s, {}), doctest::Contains("desired_flux"),
                       std::invalid_argument);
}

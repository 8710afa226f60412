// The checks both end-to-end link tests make of a hit through the link: no
// abort, still commanding at the end, contact in both runs, and the flux
// through the link within `tolerance` of the in-process one.
#pragma once

#include <doctest/doctest.h>

#include <cmath>

#include "hitflux/sim/robot_link.hpp"

namespace hitflux::sim::testing {

inline void check_link_hit(const LinkResult& r, port::ClientCommandMode mode, double tolerance) {
  INFO("final session " << port::name(r.final_session) << ", aborts " << r.robot_counters.aborts
                        << " (" << port::message(r.abort_reason) << "), replies late "
                        << r.robot_counters.replies_late << ", missing "
                        << r.robot_counters.replies_missing << ", " << r.missed_before_impact
                        << " missed in the 0.2 s before the impact");
  REQUIRE(r.direct.has_value());
  CHECK(r.robot_counters.aborts == 0);
  CHECK(r.final_session == port::SessionState::kCommandingActive);
  REQUIRE(r.link.contact);
  REQUIRE(r.direct->contact);
  const double error =
      std::fabs(r.link.achieved_flux - r.direct->achieved_flux) / r.direct->achieved_flux;
  MESSAGE(port::name(mode) << ": achieved flux " << r.link.achieved_flux
                           << " m/s through the link, " << r.direct->achieved_flux
                           << " m/s in-process (" << 100.0 * error << " %), "
                           << r.robot_counters.replies_late << " late replies, "
                           << r.missed_before_impact << " in the 0.2 s before the impact");
  CHECK(error < tolerance);
  // Every sample the client got was answered (none lost on loopback or the virtual link).
  CHECK(r.client_cycles == r.robot_counters.samples_sent);
}

}  // namespace hitflux::sim::testing

// Test-only cycle handlers for the robot-link emulator tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "hitflux/port/cycle_handler.hpp"
#include "hitflux/port/session.hpp"

namespace hitflux::port::test {

constexpr int kN = 7;
using Vec = Eigen::Matrix<double, kN, 1>;

/// Mirrors the robot (IPO position while commanding, measured otherwise),
/// with optional scripted misbehaviour at one sequence number, and records
/// what it saw.
class ScriptedHandler final : public CycleHandler<kN> {
 public:
  struct Seen {
    std::uint32_t sequence;
    SessionState session;
    ConnectionQuality quality;
    ClientCommandMode mode;
    bool ipo_valid;
    Vec measured;
    Vec ipo;
    std::int64_t receive_time_ns;
  };

  bool torque = false;                ///< send torques (zeros)
  std::int64_t act_at = -1;           ///< sequence of the scripted command (-1: never)
  Vec offset = Vec::Zero();           ///< added to the mirrored position at act_at
  bool nan_at_act = false;            ///< NaN in joint 0 at act_at
  bool drop_torque_from_act = false;  ///< no torques from act_at on
  double ramp_per_cycle = 0.0;  ///< rad per cycle added to joint 0 from act_at on (cumulative)
  std::vector<Seen> seen;

  CycleStatus on_cycle(const RobotSample<kN>& s, RobotCommand<kN>& c) noexcept override {
    seen.push_back({s.sequence, s.session, s.quality, s.command_mode, s.ipo_valid,
                    s.measured_position, s.ipo_position, s.receive_time_ns});
    c.position = s.ipo_valid ? s.ipo_position : s.measured_position;
    c.has_torque = torque;
    c.torque.setZero();
    const auto seq = static_cast<std::int64_t>(s.sequence);
    if (act_at >= 0 && seq == act_at) {
      c.position += offset;
      if (nan_at_act) c.position[0] = std::numeric_limits<double>::quiet_NaN();
    }
    if (act_at >= 0 && seq >= act_at) {
      if (drop_torque_from_act) c.has_torque = false;
      if (ramp_per_cycle != 0.0) c.position[0] += ramp_per_cycle;
    }
    return s.session == SessionState::kCommandingActive ? CycleStatus::kOk
                                                        : CycleStatus::kNotCommanding;
  }
};

}  // namespace hitflux::port::test

// Deterministic fault injection for the robot-link emulator: a FaultPlan
// says what goes wrong, a FaultInjector (own seeded PRNG, no global state)
// decides per packet and per cycle. Used by the virtual link
// (virtual_link.hpp, both directions) and the UDP robot endpoint (udp.hpp).
//
// Per-packet faults (LinkFaults, one set per direction), decided in this
// order for every packet offered to that direction:
//   1. an ongoing loss burst drops it;
//   2. else a burst starts here (the scheduled one at packet index burst_at,
//      or a random one with burst_probability, length uniform in
//      [burst_min, burst_max]) and drops it;
//   3. else it is lost with loss_probability;
//   4. a packet that survives may independently be corrupted (one bit
//      flipped, chosen uniformly; the CRC must catch it), duplicated
//      (delivered twice), delayed by delay_ns, and held back for reordering
//      (delivered right after the next packet of that direction).
// The PRNG draws the same count of numbers for every packet, so the fate of
// packet k depends only on the seed and k.
//
// Robot faults (by robot cycle): a stall (no samples for stall_cycles from
// stall_at; the robot's cycle counter and sequence keep counting), a state
// jump (state_jump_rad added to the reported measured position of one joint
// or all from state_jump_at on; the plant is not moved), NaN in the reported
// measured position for nan_cycles from nan_at, a command-mode mismatch (the
// sample reports mismatch_mode from mode_mismatch_at on). They alter what is
// sent, never the robot emulator's own state.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "hitflux/port/session.hpp"
#include "hitflux/setup_error.hpp"

namespace hitflux::port {

/// Faults of one direction of the link. Probabilities are per packet, in [0, 1].
struct LinkFaults {
  /// The random faults below act on packets with index >= from_packet (the
  /// scheduled burst does not depend on it).
  std::int64_t from_packet = 0;
  double loss_probability = 0.0;
  double burst_probability = 0.0;  ///< chance per packet that a random loss burst starts
  int burst_min = 5;               ///< packets, random bursts
  int burst_max = 50;              ///< packets, random bursts
  std::int64_t burst_at = -1;      ///< packet index of one scheduled burst (-1: none)
  int burst_length = 0;            ///< packets, the scheduled burst
  double corrupt_probability = 0.0;
  double duplicate_probability = 0.0;
  double reorder_probability = 0.0;
  double delay_probability = 0.0;
  std::int64_t delay_ns = 0;  ///< extra one-way delay of a delayed packet, ns
};

struct FaultPlan {
  std::uint64_t seed = 1;
  LinkFaults to_client;        ///< robot -> client (samples)
  LinkFaults to_robot;         ///< client -> robot (commands)
  std::int64_t stall_at = -1;  ///< robot cycle (-1: none)
  int stall_cycles = 0;
  std::int64_t state_jump_at = -1;  ///< robot cycle (-1: none)
  int state_jump_joint = -1;        ///< joint index, -1 for every joint
  double state_jump_rad = 0.0;      ///< rad
  std::int64_t nan_at = -1;         ///< robot cycle (-1: none)
  int nan_cycles = 1;
  int nan_joint = 0;
  std::int64_t mode_mismatch_at = -1;  ///< robot cycle (-1: none)
  ClientCommandMode mismatch_mode = ClientCommandMode::kTorque;
};

enum class Direction : std::uint8_t { kToClient = 0, kToRobot = 1 };

/// Bits of FaultEvent, per packet or per cycle (see PacketFate::events and
/// FaultInjector::apply_state_faults).
enum FaultEvent : std::uint16_t {
  kFaultLost = 1u << 0,        ///< dropped by the loss probability
  kFaultBurstLost = 1u << 1,   ///< dropped inside a loss burst
  kFaultBurstStart = 1u << 2,  ///< first packet of a burst
  kFaultCorrupted = 1u << 3,
  kFaultDuplicated = 1u << 4,
  kFaultReordered = 1u << 5,
  kFaultDelayed = 1u << 6,
  kFaultStalled = 1u << 7,  ///< robot sent nothing this cycle
  kFaultStateJump = 1u << 8,
  kFaultNan = 1u << 9,
  kFaultModeMismatch = 1u << 10,
};

/// What happens to one packet.
struct PacketFate {
  bool drop = false;
  bool corrupt = false;
  std::uint32_t corrupt_draw = 0;  ///< bit to flip is corrupt_draw % (8 * size)
  bool duplicate = false;
  bool reorder = false;  ///< hold back until the next packet of this direction
  std::int64_t delay_ns = 0;
  std::uint16_t events = 0;  ///< FaultEvent bits
};

/// Totals per direction.
struct LinkFaultCounters {
  std::uint64_t packets = 0;  ///< offered to the direction
  std::uint64_t lost = 0;
  std::uint64_t burst_lost = 0;
  std::uint64_t bursts = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t reordered = 0;
  std::uint64_t delayed = 0;
};

/// splitmix64: small, fast, fully specified, so traces are the same on any
/// platform and compiler.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) noexcept : state_(seed) {}
  std::uint64_t next() noexcept {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t state_;
};

class FaultInjector {
 public:
  /// Throws std::invalid_argument naming the field of `plan` that is out of range.
  explicit FaultInjector(const FaultPlan& plan)
      : plan_(validated(plan)), rng_{SplitMix64(plan.seed), SplitMix64(~plan.seed)} {}

  const FaultPlan& plan() const noexcept { return plan_; }

  /// Back to the state right after construction (same seed, same fates).
  void reset() noexcept {
    rng_[0] = SplitMix64(plan_.seed);
    rng_[1] = SplitMix64(~plan_.seed);
    burst_left_[0] = burst_left_[1] = 0;
    counters_[0] = counters_[1] = LinkFaultCounters{};
  }

  /// The fate of the next packet offered to direction `d`.
  PacketFate next(Direction d) noexcept {
    const int i = static_cast<int>(d);
    const LinkFaults& f = i == 0 ? plan_.to_client : plan_.to_robot;
    LinkFaultCounters& c = counters_[i];
    SplitMix64& rng = rng_[i];
    const std::int64_t index = static_cast<std::int64_t>(c.packets++);
    // Fixed count of draws per packet (determinism by packet index).
    const double u_burst = rng.uniform();
    const std::uint64_t u_len = rng.next();
    const double u_loss = rng.uniform();
    const double u_corrupt = rng.uniform();
    const std::uint64_t u_bit = rng.next();
    const double u_dup = rng.uniform();
    const double u_reorder = rng.uniform();
    const double u_delay = rng.uniform();

    PacketFate fate;
    const bool random_on = index >= f.from_packet;
    if (burst_left_[i] > 0) {
      --burst_left_[i];
      fate.drop = true;
      fate.events |= kFaultBurstLost;
    } else if (index == f.burst_at && f.burst_length > 0) {
      start_burst(i, f.burst_length, fate);
    } else if (random_on && u_burst < f.burst_probability) {
      const std::uint64_t span =
          static_cast<std::uint64_t>(f.burst_max) - static_cast<std::uint64_t>(f.burst_min) + 1;
      start_burst(i, f.burst_min + static_cast<int>(u_len % span), fate);
    } else if (random_on && u_loss < f.loss_probability) {
      fate.drop = true;
      fate.events |= kFaultLost;
    }
    if (fate.drop) {
      if (fate.events & kFaultLost) ++c.lost;
      if (fate.events & kFaultBurstLost) ++c.burst_lost;
      return fate;
    }
    if (random_on && u_corrupt < f.corrupt_probability) {
      fate.corrupt = true;
      fate.corrupt_draw = static_cast<std::uint32_t>(u_bit >> 32);
      fate.events |= kFaultCorrupted;
      ++c.corrupted;
    }
    if (random_on && u_dup < f.duplicate_probability) {
      fate.duplicate = true;
      fate.events |= kFaultDuplicated;
      ++c.duplicated;
    }
    if (random_on && u_reorder < f.reorder_probability) {
      fate.reorder = true;  // counted by the transport when it really holds it
    }
    if (random_on && u_delay < f.delay_probability && f.delay_ns > 0) {
      fate.delay_ns = f.delay_ns;
      fate.events |= kFaultDelayed;
      ++c.delayed;
    }
    return fate;
  }

  /// Transports call this when they really held a packet back for reordering.
  void count_reordered(Direction d) noexcept { ++counters_[static_cast<int>(d)].reordered; }

  /// True when the robot sends nothing in `cycle`.
  bool stalled(std::int64_t cycle) const noexcept {
    return plan_.stall_at >= 0 && cycle >= plan_.stall_at &&
           cycle < plan_.stall_at + plan_.stall_cycles;
  }

  /// Applies the state faults of `cycle` to a sample about to be sent;
  /// returns the FaultEvent bits applied.
  template <int N>
  std::uint16_t apply_state_faults(std::int64_t cycle, RobotSample<N>& s) const noexcept {
    std::uint16_t events = 0;
    if (plan_.state_jump_at >= 0 && cycle >= plan_.state_jump_at) {
      if (plan_.state_jump_joint < 0) {
        s.measured_position.array() += plan_.state_jump_rad;
      } else if (plan_.state_jump_joint < N) {
        s.measured_position[plan_.state_jump_joint] += plan_.state_jump_rad;
      }
      events |= kFaultStateJump;
    }
    if (plan_.nan_at >= 0 && cycle >= plan_.nan_at && cycle < plan_.nan_at + plan_.nan_cycles &&
        plan_.nan_joint < N) {
      s.measured_position[plan_.nan_joint] = std::numeric_limits<double>::quiet_NaN();
      events |= kFaultNan;
    }
    if (plan_.mode_mismatch_at >= 0 && cycle >= plan_.mode_mismatch_at) {
      s.command_mode = plan_.mismatch_mode;
      events |= kFaultModeMismatch;
    }
    return events;
  }

  const LinkFaultCounters& counters(Direction d) const noexcept {
    return counters_[static_cast<int>(d)];
  }

 private:
  void start_burst(int i, int length, PacketFate& fate) noexcept {
    burst_left_[i] = length - 1;
    fate.drop = true;
    fate.events |= kFaultBurstLost | kFaultBurstStart;
    ++counters_[i].bursts;
  }

  static void check_probability(double p, const char* field) {
    if (!(p >= 0.0 && p <= 1.0)) {
      throw_invalid_argument(std::string("FaultPlan.") + field + " must be in [0, 1] (got " +
                             std::to_string(p) + ")");
    }
  }
  static void check_link(const LinkFaults& f, const std::string& side) {
    check_probability(f.loss_probability, (side + ".loss_probability").c_str());
    check_probability(f.burst_probability, (side + ".burst_probability").c_str());
    check_probability(f.corrupt_probability, (side + ".corrupt_probability").c_str());
    check_probability(f.duplicate_probability, (side + ".duplicate_probability").c_str());
    check_probability(f.reorder_probability, (side + ".reorder_probability").c_str());
    check_probability(f.delay_probability, (side + ".delay_probability").c_str());
    if (f.burst_min < 1 || f.burst_max < f.burst_min) {
      throw_invalid_argument("FaultPlan." + side + ".burst_min/burst_max must satisfy 1 <= " +
                             "burst_min <= burst_max (got " + std::to_string(f.burst_min) + ", " +
                             std::to_string(f.burst_max) + ")");
    }
    if (f.burst_length < 0) {
      throw_invalid_argument("FaultPlan." + side + ".burst_length must be >= 0 (got " +
                             std::to_string(f.burst_length) + ")");
    }
    if (f.delay_ns < 0) {
      throw_invalid_argument("FaultPlan." + side + ".delay_ns must be >= 0 (got " +
                             std::to_string(f.delay_ns) + ")");
    }
  }
  static const FaultPlan& validated(const FaultPlan& p) {
    check_link(p.to_client, "to_client");
    check_link(p.to_robot, "to_robot");
    if (p.stall_cycles < 0) {
      throw_invalid_argument("FaultPlan.stall_cycles must be >= 0 (got " +
                             std::to_string(p.stall_cycles) + ")");
    }
    if (p.nan_cycles < 0) {
      throw_invalid_argument("FaultPlan.nan_cycles must be >= 0 (got " +
                             std::to_string(p.nan_cycles) + ")");
    }
    if (p.nan_joint < 0) {
      throw_invalid_argument("FaultPlan.nan_joint must be >= 0 (got " +
                             std::to_string(p.nan_joint) + ")");
    }
    if (!std::isfinite(p.state_jump_rad)) {
      throw_invalid_argument("FaultPlan.state_jump_rad must be finite (got " +
                             std::to_string(p.state_jump_rad) + ")");
    }
    const auto m = static_cast<std::uint8_t>(p.mismatch_mode);
    if (m > static_cast<std::uint8_t>(ClientCommandMode::kCartesianPose)) {
      throw_invalid_argument("FaultPlan.mismatch_mode is not a ClientCommandMode (got " +
                             std::to_string(m) + ")");
    }
    return p;
  }

  FaultPlan plan_;
  SplitMix64 rng_[2];
  int burst_left_[2] = {0, 0};
  LinkFaultCounters counters_[2];
};

}  // namespace hitflux::port

// The client side of a robot link, SDK-free: a cycle handler runs the
// controller once per received robot sample (bounded, noexcept, no heap), a
// client connection moves samples and commands (our UDP encoding, the
// in-process virtual link, or KUKA's FRI SDK through port/fri), and
// client_step is one receive-handle-reply round, as FRI's
// ClientApplication::step().
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hitflux/port/session.hpp"
#include "hitflux/status.hpp"

namespace hitflux::port {

// clang-format off
/// What one cycle did. Tiers as hitflux::Status: ok, degraded (a command was
/// sent but it is not what the controller asked for), failed (motion stopped).
enum class [[nodiscard]] CycleStatus : std::uint8_t {
  kOk = 0,
  kNotCommanding,        ///< monitoring or IDLE: the position is mirrored, nothing moves
  kCommandClamped,       ///< the guard clamped a position, step or torque
  kStaleState,           ///< no fresh sample: the guard holds / ramps the last velocity to zero
  kRejectedState,        ///< NaN/Inf or a jump in the robot state: the sample was not used
  kControllerFailed,     ///< the controller returned a failed status: hold
  kRejectedCommand,      ///< the controller's command had NaN/Inf: hold
  kLatched,              ///< the session left COMMANDING_ACTIVE: stopped until reset
  kCommandModeMismatch,  ///< the robot's command mode is not the one configured: stopped
  kCount
};
// clang-format on

namespace detail {
struct CycleStatusInfo {
  StatusTier tier;
  std::string_view message;
};
inline constexpr CycleStatusInfo kCycleStatusTable[] = {
    {StatusTier::kOk, "ok"},
    {StatusTier::kOk, "not commanding: the command mirrors the robot's position"},
    {StatusTier::kDegraded, "command clamped to a position, step or torque limit"},
    {StatusTier::kDegraded, "stale robot state: holding, velocity ramped to zero"},
    {StatusTier::kDegraded, "robot state rejected (NaN/Inf or a jump): sample not used"},
    {StatusTier::kDegraded, "controller failed this cycle: holding"},
    {StatusTier::kDegraded, "controller command was not finite: holding"},
    {StatusTier::kFailed,
     "latched: the session left COMMANDING_ACTIVE; motion stays stopped until reset"},
    {StatusTier::kFailed, "the robot's client command mode differs from the configured one"},
};
static_assert(sizeof(kCycleStatusTable) / sizeof(kCycleStatusTable[0]) ==
              static_cast<std::size_t>(CycleStatus::kCount));
}  // namespace detail

constexpr StatusTier tier(CycleStatus s) noexcept {
  return detail::kCycleStatusTable[static_cast<std::size_t>(s)].tier;
}
constexpr std::string_view message(CycleStatus s) noexcept {
  return detail::kCycleStatusTable[static_cast<std::size_t>(s)].message;
}

/// Runs once per received robot sample. Implementations are bounded,
/// noexcept and allocation-free.
template <int N>
class CycleHandler {
 public:
  virtual ~CycleHandler() = default;
  /// As FRI's onStateChange (called before on_cycle of the first sample in `to`).
  virtual void on_session_change(SessionState from, SessionState to) noexcept {
    static_cast<void>(from);
    static_cast<void>(to);
  }
  /// Fills `command` (positions always; torques in kTorque) for `sample`.
  virtual CycleStatus on_cycle(const RobotSample<N>& sample, RobotCommand<N>& command) noexcept = 0;
};

enum class ReceiveResult : std::uint8_t {
  kSample,   ///< a decoded sample (receive_time_ns set)
  kTimeout,  ///< nothing within the timeout
  kCorrupt,  ///< a datagram that failed to decode (length, magic, checksum): dropped
  kError,    ///< the transport failed
};

/// Client end of a link. Implementations are noexcept and allocation-free
/// after construction.
template <int N>
class ClientConnection {
 public:
  virtual ~ClientConnection() = default;
  virtual ReceiveResult receive(RobotSample<N>& sample, std::int64_t timeout_ns) noexcept = 0;
  virtual bool send(const RobotCommand<N>& command) noexcept = 0;
};

/// Result of one client_step.
struct StepResult {
  ReceiveResult received = ReceiveResult::kTimeout;
  bool replied = false;
  CycleStatus status = CycleStatus::kNotCommanding;
};

/// One round: receive a sample (up to timeout_ns), report a session change,
/// run the handler and reply unless the robot is IDLE or the sample is not one
/// the robot expects a reply to (receive multiplier). `session` carries the
/// last session state between calls.
template <int N>
StepResult client_step(ClientConnection<N>& connection, CycleHandler<N>& handler,
                       SessionState& session, std::int64_t timeout_ns) noexcept {
  StepResult r;
  RobotSample<N> sample;
  r.received = connection.receive(sample, timeout_ns);
  if (r.received != ReceiveResult::kSample) return r;
  if (sample.session != session) {
    handler.on_session_change(session, sample.session);
    session = sample.session;
  }
  RobotCommand<N> command;
  r.status = handler.on_cycle(sample, command);
  command.sequence = sample.sequence;
  const std::uint32_t m = sample.receive_multiplier == 0 ? 1u : sample.receive_multiplier;
  if (sample.session != SessionState::kIdle && sample.sequence % m == 0) {
    r.replied = connection.send(command);
  }
  return r;
}

}  // namespace hitflux::port

// Test-only link ends for the RT runner: a connection that plays a script of
// receive results on a fake clock (or the real one) and a handler that counts
// what it was given. Setup allocates; receive/send/on_cycle do not.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "hitflux/port/cycle_handler.hpp"
#include "hitflux/port/rt_runner.hpp"

namespace hitflux::port::test {

/// The fake clock, ns: advanced only by ScriptedConnection.
inline std::int64_t g_fake_now_ns = 0;
inline std::int64_t fake_now_ns() noexcept { return g_fake_now_ns; }

struct ScriptEvent {
  ReceiveResult result = ReceiveResult::kSample;
  SessionState session = SessionState::kCommandingActive;
  std::uint8_t receive_multiplier = 1;
  std::uint32_t sequence = 0;
  std::int64_t gap_ns = 1'000'000;  ///< fake time before this receive returns, ns
  std::int64_t reply_ns = 100'000;  ///< fake time the send takes to complete, ns
};

template <int N>
class ScriptedConnection final : public ClientConnection<N> {
 public:
  /// real_clock: stamp receive_time_ns from CLOCK_MONOTONIC instead of the fake clock.
  explicit ScriptedConnection(std::vector<ScriptEvent> script, bool real_clock = false,
                              bool record_sent = true)
      : script_(std::move(script)), real_clock_(real_clock), record_sent_(record_sent) {
    sent_sequences_.reserve(script_.size());
  }

  /// Past the end of the script: ReceiveResult::kError.
  ReceiveResult receive(RobotSample<N>& sample, std::int64_t timeout_ns) noexcept override {
    last_timeout_ns_ = timeout_ns;
    if (next_ >= script_.size()) return ReceiveResult::kError;
    current_ = script_[next_++];
    g_fake_now_ns += current_.gap_ns;
    if (current_.result != ReceiveResult::kSample) return current_.result;
    sample.session = current_.session;
    sample.quality = ConnectionQuality::kExcellent;
    sample.command_mode = ClientCommandMode::kPosition;
    sample.receive_multiplier = current_.receive_multiplier;
    sample.sequence = current_.sequence;
    for (int j = 0; j < N; ++j) sample.measured_position[j] = 0.01 * j + 1e-6 * current_.sequence;
    sample.robot_time_ns = static_cast<std::int64_t>(current_.sequence) * 1'000'000;
    sample.receive_time_ns = real_clock_ ? monotonic_now_ns() : g_fake_now_ns;
    return ReceiveResult::kSample;
  }

  bool send(const RobotCommand<N>& command) noexcept override {
    g_fake_now_ns += current_.reply_ns;
    ++sent_;
    if (record_sent_ && sent_sequences_.size() < sent_sequences_.capacity()) {
      sent_sequences_.push_back(command.sequence);
    }
    if (command.position != last_position_expected()) ++wrong_position_;
    return true;
  }

  [[nodiscard]] std::size_t sent() const noexcept { return sent_; }
  [[nodiscard]] std::size_t wrong_position() const noexcept { return wrong_position_; }
  [[nodiscard]] const std::vector<std::uint32_t>& sent_sequences() const noexcept {
    return sent_sequences_;
  }
  [[nodiscard]] std::int64_t last_timeout_ns() const noexcept { return last_timeout_ns_; }

 private:
  // CountingHandler commands the measured position plus 0.5 rad on every joint.
  Eigen::Matrix<double, N, 1> last_position_expected() const noexcept {
    Eigen::Matrix<double, N, 1> q;
    for (int j = 0; j < N; ++j) q[j] = 0.01 * j + 1e-6 * current_.sequence + 0.5;
    return q;
  }

  std::vector<ScriptEvent> script_;
  bool real_clock_;
  bool record_sent_;
  std::size_t next_ = 0;
  ScriptEvent current_{};
  std::size_t sent_ = 0;
  std::size_t wrong_position_ = 0;
  std::vector<std::uint32_t> sent_sequences_;
  std::int64_t last_timeout_ns_ = 0;
};

/// The status CountingHandler returns for a sample sequence number.
constexpr CycleStatus scripted_status(std::uint32_t sequence) noexcept {
  if (sequence % 10 == 3) return CycleStatus::kCommandClamped;
  if (sequence % 10 == 7) return CycleStatus::kStaleState;
  if (sequence % 25 == 11) return CycleStatus::kLatched;
  return CycleStatus::kOk;
}

template <int N>
class CountingHandler final : public CycleHandler<N> {
 public:
  void on_session_change(SessionState from, SessionState to) noexcept override {
    ++session_changes;
    last_from = from;
    last_to = to;
  }
  CycleStatus on_cycle(const RobotSample<N>& sample, RobotCommand<N>& command) noexcept override {
    ++cycles;
    command.position = sample.measured_position.array() + 0.5;
    return scripted_status(sample.sequence);
  }
  std::size_t cycles = 0;
  std::size_t session_changes = 0;
  SessionState last_from = SessionState::kIdle;
  SessionState last_to = SessionState::kIdle;
};

}  // namespace hitflux::port::test

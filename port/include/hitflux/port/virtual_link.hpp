// In-process, deterministic transport for the robot-link emulator: simulated
// time in integer nanoseconds, no sockets, no threads. The bytes in flight
// are hitflux's wire encoding (wire.hpp), so corruption is a real bit flip
// that the decoder has to catch.
//
// Time model. The robot sends the sample of cycle k at t_k = k * Ts; it
// arrives at the client latency_ns later (plus a fault delay). The client
// has its own clock: receive() with a timeout moves it to the arrival of the
// sample it returns, or by the whole timeout; send() happens processing_ns
// after the client clock (the handler's run time) and moves the clock
// there; the reply arrives latency_ns later. The robot processes the
// replies that arrive strictly before its next send deadline t_{k+1};
// later ones stay in flight and reach it in a later cycle, as late replies.
//
// VirtualSession runs the robot (RobotEmulator) and any CycleHandler through
// the committed client_step(), cycle by cycle, and records a trace.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "hitflux/port/cycle_handler.hpp"
#include "hitflux/port/emulator.hpp"
#include "hitflux/port/fault_injection.hpp"
#include "hitflux/port/session.hpp"
#include "hitflux/port/wire.hpp"
#include "hitflux/setup_error.hpp"

namespace hitflux::port {

struct VirtualLinkConfig {
  std::int64_t latency_ns = 100'000;     ///< one-way latency, ns, >= 0
  std::int64_t processing_ns = 100'000;  ///< client time from receive to send, ns, >= 0
};

/// One datagram in flight.
template <int N>
struct Datagram {
  std::int64_t arrival_ns = 0;
  std::size_t size = 0;
  std::array<std::uint8_t, kMaxMessageBytes<N>> bytes{};
};

/// Datagrams in flight in one direction, ordered by arrival (first in,
/// first out among equal arrivals); fixed capacity, full means dropped.
template <int N, int Capacity = 128>
class DatagramQueue {
 public:
  bool push(const Datagram<N>& d) noexcept {
    if (size_ == Capacity) return false;
    int i = size_++;
    while (i > 0 && at(i - 1).arrival_ns > d.arrival_ns) {
      at(i) = at(i - 1);
      --i;
    }
    at(i) = d;
    return true;
  }
  /// Pops the first datagram that arrives at or before `t` (inclusive) or
  /// strictly before it.
  bool pop_until(std::int64_t t, bool inclusive, Datagram<N>& out) noexcept {
    if (size_ == 0) return false;
    const std::int64_t a = at(0).arrival_ns;
    if (inclusive ? a > t : a >= t) return false;
    out = at(0);
    head_ = (head_ + 1) % Capacity;
    --size_;
    return true;
  }
  int size() const noexcept { return size_; }
  void clear() noexcept { size_ = head_ = 0; }

 private:
  Datagram<N>& at(int i) noexcept {
    return slots_[static_cast<std::size_t>((head_ + i) % Capacity)];
  }
  const Datagram<N>& at(int i) const noexcept {
    return slots_[static_cast<std::size_t>((head_ + i) % Capacity)];
  }
  std::array<Datagram<N>, Capacity> slots_{};
  int head_ = 0;
  int size_ = 0;
};

/// The two directions of the link, with fault injection, and the client's
/// ClientConnection. Allocation-free.
template <int N>
class VirtualLink {
 public:
  /// `faults` (optional) must outlive the link. Throws std::invalid_argument
  /// on a negative latency or processing time.
  explicit VirtualLink(const VirtualLinkConfig& config = {}, FaultInjector* faults = nullptr)
      : config_(config), faults_(faults), client_(*this) {
    if (config.latency_ns < 0) {
      throw_invalid_argument("VirtualLinkConfig.latency_ns must be >= 0 (got " +
                             std::to_string(config.latency_ns) + ")");
    }
    if (config.processing_ns < 0) {
      throw_invalid_argument("VirtualLinkConfig.processing_ns must be >= 0 (got " +
                             std::to_string(config.processing_ns) + ")");
    }
  }

  VirtualLink(const VirtualLink&) = delete;
  VirtualLink& operator=(const VirtualLink&) = delete;

  /// The client end, as any ClientConnection (for client_step()).
  class Client final : public ClientConnection<N> {
   public:
    explicit Client(VirtualLink& link) noexcept : link_(link) {}
    ReceiveResult receive(RobotSample<N>& sample, std::int64_t timeout_ns) noexcept override {
      const std::int64_t limit = now_ns + (timeout_ns > 0 ? timeout_ns : 0);
      Datagram<N> d;
      if (!link_.to_client_.pop_until(limit, true, d)) {
        now_ns = limit;
        return ReceiveResult::kTimeout;
      }
      if (d.arrival_ns > now_ns) now_ns = d.arrival_ns;
      RobotSample<N> decoded;
      if (decode(d.bytes.data(), d.size, decoded) != DecodeStatus::kOk) {
        ++corrupt;
        return ReceiveResult::kCorrupt;
      }
      decoded.receive_time_ns = now_ns;
      sample = decoded;
      ++samples;
      return ReceiveResult::kSample;
    }
    bool send(const RobotCommand<N>& command) noexcept override {
      now_ns += link_.config_.processing_ns;
      Datagram<N> d;
      encode(command, d.bytes.data());
      d.size = kCommandBytes<N>;
      d.arrival_ns = now_ns + link_.config_.latency_ns;
      link_.reply_events_ |= link_.offer(Direction::kToRobot, d);
      last_command = command;
      ++replies;
      return true;
    }
    std::int64_t now_ns = 0;  ///< the client's clock, ns
    std::uint64_t samples = 0;
    std::uint64_t corrupt = 0;
    std::uint64_t replies = 0;
    RobotCommand<N> last_command;

   private:
    VirtualLink& link_;
  };

  Client& client() noexcept { return client_; }

  /// The robot sends `sample` at `send_time_ns`; returns its FaultEvent bits.
  std::uint16_t robot_send(const RobotSample<N>& sample, std::int64_t send_time_ns) noexcept {
    Datagram<N> d;
    encode(sample, d.bytes.data());
    d.size = kSampleBytes<N>;
    d.arrival_ns = send_time_ns + config_.latency_ns;
    return offer(Direction::kToClient, d);
  }

  /// Pops the next reply that reaches the robot strictly before `deadline_ns`.
  bool robot_pop(std::int64_t deadline_ns, Datagram<N>& out) noexcept {
    return to_robot_.pop_until(deadline_ns, false, out);
  }

  /// FaultEvent bits of the replies sent since the last call.
  std::uint16_t take_reply_events() noexcept {
    const std::uint16_t e = reply_events_;
    reply_events_ = 0;
    return e;
  }

  /// Datagrams dropped because a direction's queue was full.
  std::uint64_t overflows() const noexcept { return overflows_; }
  const VirtualLinkConfig& config() const noexcept { return config_; }

 private:
  /// Applies the fault plan to `d` and puts what survives in flight.
  std::uint16_t offer(Direction dir, Datagram<N> d) noexcept {
    auto& queue = dir == Direction::kToClient ? to_client_ : to_robot_;
    const auto i = static_cast<std::size_t>(dir);
    if (faults_ == nullptr) {
      put(queue, d);
      return 0;
    }
    const PacketFate fate = faults_->next(dir);
    std::uint16_t events = fate.events;
    if (fate.drop) return events;
    if (fate.corrupt) {
      const std::uint32_t bit = fate.corrupt_draw % static_cast<std::uint32_t>(8 * d.size);
      d.bytes[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    }
    d.arrival_ns += fate.delay_ns;
    if (fate.reorder && !held_valid_[i]) {
      held_[i] = d;
      held_valid_[i] = true;
      faults_->count_reordered(dir);
      return static_cast<std::uint16_t>(events | kFaultReordered);
    }
    put(queue, d);
    if (fate.duplicate) put(queue, d);
    if (held_valid_[i]) {
      held_valid_[i] = false;
      if (held_[i].arrival_ns < d.arrival_ns) held_[i].arrival_ns = d.arrival_ns;
      put(queue, held_[i]);
    }
    return events;
  }
  template <class Q>
  void put(Q& queue, const Datagram<N>& d) noexcept {
    if (!queue.push(d)) ++overflows_;
  }

  VirtualLinkConfig config_;
  FaultInjector* faults_;
  DatagramQueue<N> to_client_;
  DatagramQueue<N> to_robot_;
  std::array<Datagram<N>, 2> held_{};
  std::array<bool, 2> held_valid_{false, false};
  std::uint16_t reply_events_ = 0;
  std::uint64_t overflows_ = 0;
  Client client_;
};

/// One cycle of a VirtualSession: the robot's record plus what the client
/// and the faults did in that cycle.
template <int N>
struct TraceEntry {
  RobotCycleRecord<N> robot;  ///< session, quality, reply outcome, accepted command, abort
  std::int64_t time_ns = 0;   ///< robot send time of the cycle, ns
  std::uint16_t sample_faults =
      0;  ///< FaultEvent bits: stall, state faults, packet faults of the sample
  std::uint16_t reply_faults = 0;  ///< FaultEvent bits of the replies sent in this cycle
  int client_samples = 0;          ///< samples the client decoded in this cycle
  int client_corrupt = 0;          ///< datagrams the client rejected in this cycle
  int client_replies = 0;          ///< replies the client sent in this cycle
  CycleStatus client_status = CycleStatus::kNotCommanding;  ///< of the last sample handled
  RobotCommand<N> client_command;  ///< the last reply the client sent (valid if client_replies > 0)
  int robot_corrupt = 0;           ///< replies that failed to decode at the robot
  int robot_late = 0;              ///< late replies that reached the robot in this cycle
  int robot_duplicates = 0;
};

/// Runs robot and client on the virtual link. The robot must be configured.
template <int N>
class VirtualSession {
 public:
  /// `robot`, `handler` and `faults` (optional) must outlive the session.
  VirtualSession(RobotEmulator<N>& robot, CycleHandler<N>& handler,
                 const VirtualLinkConfig& link = {}, FaultInjector* faults = nullptr)
      : robot_(robot), handler_(handler), faults_(faults), link_(link, faults) {}

  /// Runs `cycles` more robot cycles, appending one TraceEntry each.
  void run(int cycles) {
    trace_.reserve(trace_.size() + static_cast<std::size_t>(cycles > 0 ? cycles : 0));
    auto& client = link_.client();
    const std::int64_t ts = robot_.period_ns();
    for (int c = 0; c < cycles; ++c) {
      TraceEntry<N> e;
      const std::int64_t k = robot_.cycle();
      e.time_ns = k * ts;
      const std::int64_t deadline = e.time_ns + ts;
      const bool sending = faults_ == nullptr || !faults_->stalled(k);
      robot_.begin_cycle(sending);
      if (sending) {
        RobotSample<N> s = robot_.sample();
        if (faults_ != nullptr) e.sample_faults = faults_->apply_state_faults(k, s);
        e.sample_faults |= link_.robot_send(s, e.time_ns);
      } else {
        e.sample_faults = kFaultStalled;
      }
      const std::uint64_t samples0 = client.samples, corrupt0 = client.corrupt,
                          replies0 = client.replies;
      if (client.now_ns < e.time_ns) client.now_ns = e.time_ns;
      while (client.now_ns < deadline) {
        const StepResult r =
            client_step(client, handler_, client_session_, deadline - client.now_ns);
        if (r.received == ReceiveResult::kSample) e.client_status = r.status;
      }
      e.client_samples = static_cast<int>(client.samples - samples0);
      e.client_corrupt = static_cast<int>(client.corrupt - corrupt0);
      e.client_replies = static_cast<int>(client.replies - replies0);
      if (e.client_replies > 0) e.client_command = client.last_command;
      e.reply_faults = link_.take_reply_events();
      Datagram<N> d;
      while (link_.robot_pop(deadline, d)) {
        RobotCommand<N> cmd;
        if (decode(d.bytes.data(), d.size, cmd) != DecodeStatus::kOk) {
          robot_.note_corrupt();
          ++e.robot_corrupt;
          continue;
        }
        switch (robot_.receive(cmd)) {
          case ReplyClass::kLate:
            ++e.robot_late;
            mark_late(cmd.sequence);
            break;
          case ReplyClass::kDuplicate:
            ++e.robot_duplicates;
            break;
          default:
            break;
        }
      }
      e.robot = robot_.end_cycle();
      trace_.push_back(e);
    }
  }

  const std::vector<TraceEntry<N>>& trace() const noexcept { return trace_; }
  RobotEmulator<N>& robot() noexcept { return robot_; }
  VirtualLink<N>& link() noexcept { return link_; }
  /// The session state as the client last saw it.
  SessionState client_session() const noexcept { return client_session_; }

 private:
  void mark_late(std::uint32_t sequence) noexcept {
    for (auto it = trace_.rbegin(); it != trace_.rend(); ++it) {
      if (static_cast<std::uint32_t>(it->robot.cycle) == sequence) {
        if (it->robot.reply == ReplyOutcome::kMissing) it->robot.reply = ReplyOutcome::kLate;
        return;
      }
    }
  }

  RobotEmulator<N>& robot_;
  CycleHandler<N>& handler_;
  FaultInjector* faults_;
  VirtualLink<N> link_;
  SessionState client_session_ = SessionState::kIdle;
  std::vector<TraceEntry<N>> trace_;
};

}  // namespace hitflux::port

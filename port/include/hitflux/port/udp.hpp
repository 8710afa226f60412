// UDP transport of the robot link (Linux), hitflux's wire encoding: the
// client end (UdpClientConnection, a ClientConnection for client_step()) and
// the robot end (UdpRobotEndpoint, which drives a RobotEmulator and can
// inject faults). Sockets are nonblocking; waiting is ppoll() with a
// timeout. Constructors throw std::system_error; after construction nothing
// allocates, prints or throws.
//
// Each end binds its own port on `host` (0: the kernel picks a free one, see
// local_port()) and sends to the peer's port on the same host; use distinct
// ports for the two ends (on Linux a wildcard and 127.0.0.1 bound to the
// same port conflict).
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>
#include <system_error>

#include "hitflux/port/cycle_handler.hpp"
#include "hitflux/port/emulator.hpp"
#include "hitflux/port/fault_injection.hpp"
#include "hitflux/port/session.hpp"
#include "hitflux/port/wire.hpp"
#include "hitflux/setup_error.hpp"

namespace hitflux::port {

/// CLOCK_MONOTONIC, ns.
inline std::int64_t monotonic_ns() noexcept {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return std::int64_t{t.tv_sec} * 1'000'000'000 + t.tv_nsec;
}

/// A bound, nonblocking IPv4 UDP socket with a fixed peer.
class UdpSocket {
 public:
  /// Binds `host`:`local_port` (0: any free port) and sends to
  /// `host`:`peer_port`. Throws std::system_error naming the call that failed.
  UdpSocket(std::uint16_t local_port, std::uint16_t peer_port, const char* host = "127.0.0.1") {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw_system_error(errno, "UdpSocket: socket()");
    sockaddr_in local{};
    local.sin_family = AF_INET;
    local.sin_port = htons(local_port);
    if (::inet_pton(AF_INET, host, &local.sin_addr) != 1) {
      ::close(fd_);
      throw_system_error(EINVAL, std::string("UdpSocket: host is not an IPv4 address: ") + host);
    }
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
      const int e = errno;
      ::close(fd_);
      throw_system_error(e, "UdpSocket: bind() to port " + std::to_string(local_port));
    }
    sockaddr_in bound{};
    socklen_t len = sizeof bound;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len);
    local_port_ = ntohs(bound.sin_port);
    peer_ = local;
    peer_.sin_port = htons(peer_port);
  }
  ~UdpSocket() {
    if (fd_ >= 0) ::close(fd_);
  }
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  std::uint16_t local_port() const noexcept { return local_port_; }
  void set_peer_port(std::uint16_t port) noexcept { peer_.sin_port = htons(port); }
  int fd() const noexcept { return fd_; }

  /// True if the whole datagram was handed to the kernel.
  bool send(const std::uint8_t* data, std::size_t size) noexcept {
    for (;;) {
      const ssize_t n =
          ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&peer_), sizeof peer_);
      if (n >= 0) return static_cast<std::size_t>(n) == size;
      if (errno != EINTR) return false;
    }
  }

  /// Waits up to `timeout_ns` (<= 0: do not wait) for one datagram. Returns
  /// its size, -1 on timeout, -2 on error. Datagrams longer than `capacity`
  /// are truncated (they fail to decode).
  std::ptrdiff_t receive(std::uint8_t* buffer, std::size_t capacity,
                         std::int64_t timeout_ns) noexcept {
    const std::int64_t deadline = monotonic_ns() + (timeout_ns > 0 ? timeout_ns : 0);
    for (;;) {
      const ssize_t n = ::recv(fd_, buffer, capacity, 0);
      if (n >= 0) return n;
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return -2;
      const std::int64_t left = deadline - monotonic_ns();
      if (left <= 0) return -1;
      pollfd p{fd_, POLLIN, 0};
      timespec t{static_cast<time_t>(left / 1'000'000'000),
                 static_cast<long>(left % 1'000'000'000)};
      const int r = ::ppoll(&p, 1, &t, nullptr);
      if (r < 0 && errno != EINTR) return -2;
    }
  }

 private:
  int fd_ = -1;
  std::uint16_t local_port_ = 0;
  sockaddr_in peer_{};
};

/// The client end over UDP.
template <int N>
class UdpClientConnection final : public ClientConnection<N> {
 public:
  /// Binds `local_port` and sends to the robot at `robot_port` (see UdpSocket).
  UdpClientConnection(std::uint16_t local_port, std::uint16_t robot_port,
                      const char* host = "127.0.0.1")
      : socket_(local_port, robot_port, host) {}

  ReceiveResult receive(RobotSample<N>& sample, std::int64_t timeout_ns) noexcept override {
    const std::ptrdiff_t n = socket_.receive(buffer_.data(), buffer_.size(), timeout_ns);
    if (n == -1) return ReceiveResult::kTimeout;
    if (n < 0) return ReceiveResult::kError;
    const std::int64_t now = monotonic_ns();
    if (decode(buffer_.data(), static_cast<std::size_t>(n), sample) != DecodeStatus::kOk) {
      ++corrupt_;
      return ReceiveResult::kCorrupt;
    }
    sample.receive_time_ns = now;
    ++samples_;
    return ReceiveResult::kSample;
  }

  bool send(const RobotCommand<N>& command) noexcept override {
    std::array<std::uint8_t, kCommandBytes<N>> out;
    encode(command, out.data());
    const bool ok = socket_.send(out.data(), out.size());
    if (ok) ++sent_;
    return ok;
  }

  std::uint16_t local_port() const noexcept { return socket_.local_port(); }
  void set_robot_port(std::uint16_t port) noexcept { socket_.set_peer_port(port); }
  std::uint64_t samples() const noexcept { return samples_; }
  std::uint64_t corrupt() const noexcept { return corrupt_; }
  std::uint64_t sent() const noexcept { return sent_; }

 private:
  UdpSocket socket_;
  std::array<std::uint8_t, kWireMaxDatagram> buffer_{};
  std::uint64_t samples_ = 0;
  std::uint64_t corrupt_ = 0;
  std::uint64_t sent_ = 0;
};

struct UdpRobotCounters {
  std::uint64_t datagrams_sent = 0;      ///< samples handed to the kernel (duplicates included)
  std::uint64_t datagrams_received = 0;  ///< replies read from the socket (before faults)
  std::uint64_t send_errors = 0;
  std::uint64_t late = 0;        ///< replies the robot classed late
  std::uint64_t duplicates = 0;  ///< replies the robot classed duplicate
};

/// The robot end over UDP. Faults (optional) act on the samples it sends
/// (stall, state faults, loss, bursts, corruption, duplication, reordering;
/// a delay holds the sample until the next cycle's send) and on the replies
/// it reads (loss, bursts, corruption, duplication, reordering; a delay
/// holds the reply until the next cycle, so it is late).
template <int N>
class UdpRobotEndpoint {
 public:
  /// `faults` (optional) must outlive the endpoint. See UdpSocket for ports.
  UdpRobotEndpoint(std::uint16_t local_port, std::uint16_t client_port,
                   FaultInjector* faults = nullptr, const char* host = "127.0.0.1")
      : socket_(local_port, client_port, host), faults_(faults) {}

  std::uint16_t local_port() const noexcept { return socket_.local_port(); }
  void set_client_port(std::uint16_t port) noexcept { socket_.set_peer_port(port); }

  /// Begins the robot's cycle and sends its sample (unless stalled); returns
  /// the FaultEvent bits of this sample.
  std::uint16_t begin_cycle(RobotEmulator<N>& robot) noexcept {
    const std::int64_t k = robot.cycle();
    const bool sending = faults_ == nullptr || !faults_->stalled(k);
    robot.begin_cycle(sending);
    release_held_reply(robot);
    if (held_sample_valid_ && held_sample_delayed_) send_held_sample();
    if (!sending) return kFaultStalled;
    RobotSample<N> s = robot.sample();
    std::uint16_t events = 0;
    if (faults_ != nullptr) events = faults_->apply_state_faults(k, s);
    std::array<std::uint8_t, kSampleBytes<N>> out;
    encode(s, out.data());
    if (faults_ == nullptr) {
      transmit(out.data(), out.size());
      return events;
    }
    const PacketFate fate = faults_->next(Direction::kToClient);
    events |= fate.events;
    if (fate.drop) return events;
    if (fate.corrupt) flip(out.data(), out.size(), fate.corrupt_draw);
    if ((fate.reorder || fate.delay_ns > 0) && !held_sample_valid_) {
      held_sample_ = out;
      held_sample_valid_ = true;
      held_sample_delayed_ = fate.delay_ns > 0;
      if (fate.reorder && !held_sample_delayed_) {
        faults_->count_reordered(Direction::kToClient);
        events |= kFaultReordered;
      }
      return events;
    }
    transmit(out.data(), out.size());
    if (fate.duplicate) transmit(out.data(), out.size());
    if (held_sample_valid_) send_held_sample();
    return events;
  }

  /// Reads replies until `deadline_ns` (CLOCK_MONOTONIC) and hands them to
  /// the robot; returns the FaultEvent bits of the replies.
  std::uint16_t receive_until(RobotEmulator<N>& robot, std::int64_t deadline_ns) noexcept {
    std::uint16_t events = 0;
    for (;;) {
      const std::int64_t left = deadline_ns - monotonic_ns();
      const std::ptrdiff_t n = socket_.receive(buffer_.data(), buffer_.size(), left);
      if (n < 0) return events;
      ++counters_.datagrams_received;
      events |= handle_reply(robot, static_cast<std::size_t>(n));
    }
  }

  /// Ends the robot's cycle.
  RobotCycleRecord<N> end_cycle(RobotEmulator<N>& robot) noexcept { return robot.end_cycle(); }

  const UdpRobotCounters& counters() const noexcept { return counters_; }

 private:
  static void flip(std::uint8_t* data, std::size_t size, std::uint32_t draw) noexcept {
    const std::uint32_t bit = draw % static_cast<std::uint32_t>(8 * size);
    data[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
  }
  void transmit(const std::uint8_t* data, std::size_t size) noexcept {
    if (socket_.send(data, size)) {
      ++counters_.datagrams_sent;
    } else {
      ++counters_.send_errors;
    }
  }
  void send_held_sample() noexcept {
    held_sample_valid_ = false;
    transmit(held_sample_.data(), held_sample_.size());
  }

  std::uint16_t handle_reply(RobotEmulator<N>& robot, std::size_t size) noexcept {
    if (faults_ == nullptr) {
      deliver(robot, buffer_.data(), size);
      return 0;
    }
    const PacketFate fate = faults_->next(Direction::kToRobot);
    std::uint16_t events = fate.events;
    if (fate.drop) return events;
    if (fate.corrupt) flip(buffer_.data(), size, fate.corrupt_draw);
    if ((fate.reorder || fate.delay_ns > 0) && !held_reply_valid_) {
      std::memcpy(held_reply_.data(), buffer_.data(), size);
      held_reply_size_ = size;
      held_reply_valid_ = true;
      held_reply_delayed_ = fate.delay_ns > 0;
      if (fate.reorder && !held_reply_delayed_) {
        faults_->count_reordered(Direction::kToRobot);
        events |= kFaultReordered;
      }
      return events;
    }
    deliver(robot, buffer_.data(), size);
    if (fate.duplicate) deliver(robot, buffer_.data(), size);
    if (held_reply_valid_ && !held_reply_delayed_) {
      held_reply_valid_ = false;
      deliver(robot, held_reply_.data(), held_reply_size_);
    }
    return events;
  }

  /// A delayed reply is handed over at the start of the next cycle (late).
  void release_held_reply(RobotEmulator<N>& robot) noexcept {
    if (held_reply_valid_ && held_reply_delayed_) {
      held_reply_valid_ = false;
      deliver(robot, held_reply_.data(), held_reply_size_);
    }
  }

  void deliver(RobotEmulator<N>& robot, const std::uint8_t* data, std::size_t size) noexcept {
    RobotCommand<N> cmd;
    if (decode(data, size, cmd) != DecodeStatus::kOk) {
      robot.note_corrupt();
      return;
    }
    switch (robot.receive(cmd)) {
      case ReplyClass::kLate:
        ++counters_.late;
        break;
      case ReplyClass::kDuplicate:
        ++counters_.duplicates;
        break;
      default:
        break;
    }
  }

  UdpSocket socket_;
  FaultInjector* faults_;
  std::array<std::uint8_t, kWireMaxDatagram> buffer_{};
  std::array<std::uint8_t, kSampleBytes<N>> held_sample_{};
  bool held_sample_valid_ = false;
  bool held_sample_delayed_ = false;
  std::array<std::uint8_t, kWireMaxDatagram> held_reply_{};
  std::size_t held_reply_size_ = 0;
  bool held_reply_valid_ = false;
  bool held_reply_delayed_ = false;
  UdpRobotCounters counters_{};
};

}  // namespace hitflux::port

// The FRI client's UDP connection (a KUKA::FRI::IConnection, the SDK's public
// interface): unlike the SDK's UdpConnection it never prints, and its receive
// waits in poll() slices of `poll_ms`, returning only with a datagram or when
// the client must stop: a stop flag set (e.g. by a signal handler; a signal
// also ends the current slice), a deadline passed, or a number of receive
// rounds reached (a round: one datagram or one slice without one). So the
// SDK's step() reports a failed receive only once, at the end, and the client
// stops within one slice of a signal, whether or not a robot sends.
#pragma once

#include <cstddef>
#include <cstdint>

#include <friClientVersion.h>
#include <friConnectionIf.h>

#include <atomic>
#include <chrono>
#include <netinet/in.h>

namespace hitflux::port {

/// The size type of IConnection::receive and send: int in SDK 1.x, unsigned int in 2.x.
#if FRI_CLIENT_VERSION_MAJOR >= 2
using FriMessageSize = unsigned int;
#else
using FriMessageSize = int;
#endif

class FriUdpConnection final : public KUKA::FRI::IConnection {
 public:
  using Clock = std::chrono::steady_clock;
  /// `stop` must outlive the connection; `poll_ms` > 0.
  FriUdpConnection(const std::atomic<bool>& stop, int poll_ms) noexcept;
  ~FriUdpConnection() override;
  FriUdpConnection(const FriUdpConnection&) = delete;
  FriUdpConnection& operator=(const FriUdpConnection&) = delete;

  /// Receives end at `deadline` (default: never).
  void set_deadline(Clock::time_point deadline) noexcept {
    deadline_ = deadline;
    have_deadline_ = true;
  }
  /// Receives end after `rounds` rounds in all (0: no limit).
  void set_round_limit(std::uint64_t rounds) noexcept { round_limit_ = rounds; }

  /// Binds `port` on any address; with `remote_host` (dotted IPv4) only its datagrams count.
  bool open(int port, const char* remote_host) override;
  void close() override;
  bool isOpen() const override { return socket_ >= 0; }
  /// A datagram's size, or -1 when the client must stop (see above) or the socket failed.
  int receive(char* buffer, FriMessageSize max_size) override;
  /// To the sender of the last datagram.
  bool send(const char* buffer, FriMessageSize size) override;

  std::uint64_t rounds() const noexcept { return rounds_; }
  std::uint64_t silent_rounds() const noexcept { return silent_rounds_; }
  /// Datagrams from another host than remote_host (dropped).
  std::uint64_t foreign_datagrams() const noexcept { return foreign_; }
  /// True when a receive ended because the socket failed.
  bool failed() const noexcept { return failed_; }

 private:
  bool must_stop() const noexcept;

  const std::atomic<bool>& stop_;
  int poll_ms_;
  int socket_ = -1;
  bool filter_ = false;
  bool have_peer_ = false;
  bool have_deadline_ = false;
  bool failed_ = false;
  Clock::time_point deadline_{};
  std::uint64_t round_limit_ = 0;
  std::uint64_t rounds_ = 0;
  std::uint64_t silent_rounds_ = 0;
  std::uint64_t foreign_ = 0;
  sockaddr_in remote_{};
  sockaddr_in peer_{};
};

}  // namespace hitflux::port

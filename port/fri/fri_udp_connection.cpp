// Poll-based UDP connection for the FRI client (see the header).
#include "hitflux/port/fri_udp_connection.hpp"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>

namespace hitflux::port {

FriUdpConnection::FriUdpConnection(const std::atomic<bool>& stop, int poll_ms) noexcept
    : stop_(stop), poll_ms_(poll_ms > 0 ? poll_ms : 1) {}

FriUdpConnection::~FriUdpConnection() { close(); }

bool FriUdpConnection::open(int port, const char* remote_host) {
  close();
  if (port < 1 || port > 65535) return false;
  socket_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (socket_ < 0) return false;
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_port = htons(static_cast<std::uint16_t>(port));
  local.sin_addr.s_addr = htonl(INADDR_ANY);
  filter_ = remote_host != nullptr;
  if (::bind(socket_, reinterpret_cast<const sockaddr*>(&local), sizeof(local)) != 0 ||
      (filter_ && ::inet_pton(AF_INET, remote_host, &remote_.sin_addr) != 1)) {
    close();
    return false;
  }
  failed_ = false;
  return true;
}

void FriUdpConnection::close() {
  if (socket_ >= 0) ::close(socket_);
  socket_ = -1;
  have_peer_ = false;
}

bool FriUdpConnection::must_stop() const noexcept {
  return stop_.load() || (round_limit_ != 0 && rounds_ >= round_limit_) ||
         (have_deadline_ && Clock::now() >= deadline_);
}

int FriUdpConnection::receive(char* buffer, FriMessageSize max_size) {
  while (socket_ >= 0 && !must_stop()) {
    pollfd p{};
    p.fd = socket_;
    p.events = POLLIN;
    const int ready = ::poll(&p, 1, poll_ms_);
    if (ready < 0) {
      if (errno == EINTR) continue;  // a signal: re-check the stop conditions
      failed_ = true;
      return -1;
    }
    if (ready == 0) {
      ++rounds_;
      ++silent_rounds_;
      continue;
    }
    sockaddr_in from{};
    socklen_t from_size = sizeof(from);
    if (max_size <= 0) return -1;
  const ssize_t n = ::recvfrom(socket_, buffer, static_cast<std::size_t>(max_size), MSG_DONTWAIT,
                                 reinterpret_cast<sockaddr*>(&from), &from_size);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) continue;
      failed_ = true;
      return -1;
    }
    if (filter_ && from.sin_addr.s_addr != remote_.sin_addr.s_addr) {
      ++foreign_;
      continue;
    }
    ++rounds_;
    peer_ = from;
    have_peer_ = true;
    return static_cast<int>(n);
  }
  return -1;
}

bool FriUdpConnection::send(const char* buffer, FriMessageSize size) {
  if (socket_ < 0 || !have_peer_ || size <= 0) return false;
  return ::sendto(socket_, buffer, static_cast<std::size_t>(size), 0,
                  reinterpret_cast<const sockaddr*>(&peer_),
                  sizeof(peer_)) == static_cast<ssize_t>(size);
}

}  // namespace hitflux::port

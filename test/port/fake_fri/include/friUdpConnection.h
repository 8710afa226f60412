// Fake of the FRI client SDK's UdpConnection (documented behaviour only), on a
// real UDP socket: open() binds the port (any address) and, given a remote
// host, accepts only its datagrams; replies go to the last sender.
// receive() with receiveTimeout 0 (the default) blocks in recvfrom until a
// datagram arrives: a signal whose handler was installed with SA_RESTART
// (std::signal) does not end the wait, one without it does (EINTR, -1). With a
// timeout (ms) it waits in select() and returns -1 when it expires.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <friConnectionIf.h>

namespace KUKA::FRI {
class UdpConnection : public IConnection {
 public:
  UdpConnection(unsigned int receiveTimeout = 0) : timeout_ms_(receiveTimeout) {}
  ~UdpConnection() override { close(); }
  bool open(int port, const char* controllerAddress = NULL) override {
    close();
    socket_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    if (socket_ < 0) return false;
    sockaddr_in local{};
    local.sin_family = AF_INET;
    local.sin_port = htons(static_cast<unsigned short>(port));
    local.sin_addr.s_addr = htonl(INADDR_ANY);
    if (::bind(socket_, reinterpret_cast<sockaddr*>(&local), sizeof(local)) != 0) {
      close();
      return false;
    }
    filter_ = controllerAddress != NULL;
    if (filter_ && ::inet_pton(AF_INET, controllerAddress, &remote_.sin_addr) != 1) {
      close();
      return false;
    }
    return true;
  }
  void close() override {
    if (socket_ >= 0) ::close(socket_);
    socket_ = -1;
    have_peer_ = false;
  }
  bool isOpen() const override { return socket_ >= 0; }
  int receive(char* buffer, HITFLUX_FAKE_FRI_SIZE maxSize) override {
    if (socket_ < 0) return -1;
    if (timeout_ms_ > 0) {
      fd_set set;
      FD_ZERO(&set);
      FD_SET(socket_, &set);
      timeval tv{};
      tv.tv_sec = static_cast<long>(timeout_ms_ / 1000);
      tv.tv_usec = static_cast<long>(timeout_ms_ % 1000) * 1000;
      if (::select(socket_ + 1, &set, nullptr, nullptr, &tv) <= 0) return -1;
    }
    sockaddr_in from{};
    socklen_t from_size = sizeof(from);
    const ssize_t n = ::recvfrom(socket_, buffer, static_cast<size_t>(maxSize), 0,
                                 reinterpret_cast<sockaddr*>(&from), &from_size);
    if (n < 0) return -1;
    if (filter_ && from.sin_addr.s_addr != remote_.sin_addr.s_addr) return -1;
    peer_ = from;
    have_peer_ = true;
    return static_cast<int>(n);
  }
  bool send(const char* buffer, HITFLUX_FAKE_FRI_SIZE size) override {
    if (socket_ < 0 || !have_peer_) return false;
    return ::sendto(socket_, buffer, static_cast<size_t>(size), 0,
                    reinterpret_cast<const sockaddr*>(&peer_),
                    sizeof(peer_)) == static_cast<ssize_t>(size);
  }

 private:
  unsigned int timeout_ms_;
  int socket_ = -1;
  bool filter_ = false;
  bool have_peer_ = false;
  sockaddr_in remote_{};
  sockaddr_in peer_{};
};
}  // namespace KUKA::FRI

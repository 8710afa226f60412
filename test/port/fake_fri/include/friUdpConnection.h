// Fake of the FRI client SDK's UdpConnection (documented interface only):
// never opens, so a program built against the fake reports that it cannot
// connect.
#pragma once

#include <friConnectionIf.h>

namespace KUKA::FRI {
class UdpConnection : public IConnection {
 public:
  UdpConnection() = default;
  bool open(int port, const char* remoteHost) override {
    static_cast<void>(port);
    static_cast<void>(remoteHost);
    return false;
  }
  void close() override {}
  bool isOpen() const override { return false; }
};
}  // namespace KUKA::FRI

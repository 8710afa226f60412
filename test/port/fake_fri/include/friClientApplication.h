// Fake of the FRI client SDK's ClientApplication (documented interface only):
// connect() opens the connection (the fake UdpConnection never does), step()
// fails without an open connection.
#pragma once

#include <friClientIf.h>
#include <friConnectionIf.h>

namespace KUKA::FRI {
class ClientApplication {
 public:
  ClientApplication(IConnection& connection, IClient& client)
      : connection_(connection), client_(client) {}
  bool connect(int port, const char* remoteHost = nullptr) {
    return connection_.open(port, remoteHost);
  }
  void disconnect() { connection_.close(); }
  bool step() { return connection_.isOpen(); }

 private:
  IConnection& connection_;
  IClient& client_;
};
}  // namespace KUKA::FRI

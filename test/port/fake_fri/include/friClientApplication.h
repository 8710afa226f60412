// Fake of the FRI client SDK's ClientApplication (documented behaviour only).
// Like KUKA's header it is not self-contained: it uses NULL and includes
// nothing that defines it, so a file that includes it before <cstddef> (or a
// header that pulls that in) does not compile, as with the SDK.
// step(): one receive (blocking as the connection's timeout says), the
// decode, onStateChange on a change, the callback of the session state (none
// in IDLE), the reply; false when nothing was received or the message was
// malformed (2.x: its length or CRC).
#pragma once

#include <friClientIf.h>
#include <friConnectionIf.h>

namespace KUKA::FRI {
class ClientApplication {
 public:
  ClientApplication(IConnection& connection, IClient& client)
      : connection_(connection), client_(client) {}
  ~ClientApplication() { disconnect(); }
  bool connect(int port, const char* remoteHost = NULL) {
    if (connection_.isOpen()) return true;
    return connection_.open(port, remoteHost);
  }
  void disconnect() {
    if (connection_.isOpen()) connection_.close();
  }
  bool step() {
    if (!connection_.isOpen()) return false;
    const int size = connection_.receive(buffer_, kBufferSize);
    if (size <= 0) return false;
    if (!client_.fakeDecode(buffer_, size)) return false;
    const ESessionState now = client_.fakeSessionState();
    if (now != last_) {
      client_.onStateChange(last_, now);
      last_ = now;
    }
    switch (now) {
      case MONITORING_WAIT:
      case MONITORING_READY:
        client_.monitor();
        break;
      case COMMANDING_WAIT:
        client_.waitForCommand();
        break;
      case COMMANDING_ACTIVE:
        client_.command();
        break;
      default:
        return true;  // IDLE: no callback, no reply
    }
    const int reply = client_.fakeEncode(buffer_, kBufferSize);
    return reply > 0 && connection_.send(buffer_, reply);
  }

 private:
  IConnection& connection_;
  IClient& client_;
  ESessionState last_ = IDLE;
  static constexpr int kBufferSize = 1500;
  char buffer_[kBufferSize] = {};
};
}  // namespace KUKA::FRI

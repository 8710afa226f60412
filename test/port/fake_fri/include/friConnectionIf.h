// Fake of the FRI client SDK's connection interface (documented interface
// only). As in the SDK, the message sizes are int in 1.x and unsigned int in 2.x.
#pragma once

#include <friClientVersion.h>

namespace KUKA::FRI {
#if FRI_CLIENT_VERSION_MAJOR >= 2
#define HITFLUX_FAKE_FRI_SIZE unsigned int
#else
#define HITFLUX_FAKE_FRI_SIZE int
#endif
class IConnection {
 public:
  virtual ~IConnection() {}
  virtual bool open(int port, const char* remoteHost) = 0;
  virtual void close() = 0;
  virtual bool isOpen() const = 0;
  /// Bytes received into buffer, or <= 0 on a timeout or an error.
  virtual int receive(char* buffer, HITFLUX_FAKE_FRI_SIZE maxSize) = 0;
  virtual bool send(const char* buffer, HITFLUX_FAKE_FRI_SIZE size) = 0;
};
}  // namespace KUKA::FRI

// Fake of the FRI client SDK's connection interface (documented interface only).
#pragma once

namespace KUKA::FRI {
class IConnection {
 public:
  virtual ~IConnection() = default;
  virtual bool open(int port, const char* remoteHost) = 0;
  virtual void close() = 0;
  virtual bool isOpen() const = 0;
};
}  // namespace KUKA::FRI

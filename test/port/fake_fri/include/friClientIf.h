// Fake of the FRI client SDK's client interface (documented interface only).
#pragma once

namespace KUKA::FRI {
class IClient {
 public:
  virtual ~IClient() = default;
};
}  // namespace KUKA::FRI

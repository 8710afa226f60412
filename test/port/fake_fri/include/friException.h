// Fake of the FRI client SDK's FRIException (documented behaviour only): not
// derived from std::exception, and its constructor prints the message to
// stdout, as the SDK's does, so a test sees any text thrown on the cycle path.
#pragma once

#include <cstdio>
#include <cstring>

namespace KUKA::FRI {
class FRIException {
 public:
  explicit FRIException(const char* message) {
    std::strncpy(buffer_, message, sizeof(buffer_) - 1);
    buffer_[sizeof(buffer_) - 1] = '\0';
    std::printf("FRIException: %s\n", buffer_);
    std::fflush(stdout);
  }
  const char* getErrorMessage() const { return buffer_; }

 private:
  char buffer_[1024] = {};
};
}  // namespace KUKA::FRI

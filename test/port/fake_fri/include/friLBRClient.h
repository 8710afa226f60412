// Fake of the FRI client SDK's LBRClient for hitflux's tests (documented
// interface only): the four virtual callbacks and robotState() /
// robotCommand(); the state and the reply travel through ClientApplication
// as messages, as in the SDK, so a test drives it only from the robot side.
#pragma once

#include <friClientIf.h>
#include <friFakeWire.h>
#include <friLBRCommand.h>
#include <friLBRState.h>

namespace KUKA::FRI {

class LBRClient : public IClient {
 public:
  LBRClient() { command_.state_ = &state_; }
  ~LBRClient() {}
  LBRClient(const LBRClient&) = delete;
  LBRClient& operator=(const LBRClient&) = delete;

  virtual void onStateChange(ESessionState oldState, ESessionState newState) {
    static_cast<void>(oldState);
    static_cast<void>(newState);
  }
  virtual void monitor() {}
  virtual void waitForCommand() {}
  virtual void command() {}

  const LBRState& robotState() const { return state_; }
  LBRCommand& robotCommand() { return command_; }

 private:
  bool fakeDecode(const char* buffer, int size) {
    fake::MonitoringMessage m;
    if (!fake::decode(buffer, size, m)) return false;
    state_.update(m);
    command_.message_ = fake::CommandMessage{};
    command_.message_.sequence = m.sequence;
    return true;
  }
  int fakeEncode(char* buffer, int maxSize) {
    return fake::encode(command_.message_, buffer, maxSize);
  }
  ESessionState fakeSessionState() const { return state_.getSessionState(); }

  LBRState state_;
  LBRCommand command_;
};

}  // namespace KUKA::FRI

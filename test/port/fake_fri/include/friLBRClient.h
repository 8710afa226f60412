// Fake of the FRI client SDK's LBRClient for hitflux's tests (documented
// interface only): the four virtual callbacks, robotState()/robotCommand(),
// and fake_state()/fake_command() for a test to set the state and read the
// command.
#pragma once

#include <friClientIf.h>
#include <friLBRCommand.h>
#include <friLBRState.h>

namespace KUKA::FRI {

class LBRClient : public IClient {
 public:
  LBRClient() { command_.state = &state_; }
  ~LBRClient() override = default;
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

  LBRState& fake_state() { return state_; }
  const LBRCommand& fake_command() const { return command_; }

 private:
  LBRState state_;
  LBRCommand command_;
};

}  // namespace KUKA::FRI

// Stand-in handler for hitflux-fri-client: commands the position the robot had
// when the session last entered a commanding state (the IPO position when
// valid), zero torque in torque mode. It moves nothing.
#include "hitflux/port/fri_client_handler.hpp"

#include <stdexcept>

namespace hitflux::port {

namespace {

class HoldPositionHandler final : public CycleHandler<7> {
 public:
  CycleStatus on_cycle(const RobotSample<7>& sample, RobotCommand<7>& command) noexcept override {
    if (sample.session != SessionState::kCommandingActive || !holding_) {
      hold_ = sample.ipo_valid ? sample.ipo_position : sample.measured_position;
      holding_ = sample.session == SessionState::kCommandingActive;
    }
    command.position = hold_;
    command.has_torque = sample.command_mode == ClientCommandMode::kTorque;
    command.torque.setZero();
    if (sample.session != SessionState::kCommandingActive) return CycleStatus::kNotCommanding;
    if (sample.command_mode != ClientCommandMode::kPosition &&
        sample.command_mode != ClientCommandMode::kTorque) {
      return CycleStatus::kCommandModeMismatch;
    }
    return CycleStatus::kOk;
  }
  void on_session_change(SessionState, SessionState to) noexcept override {
    if (to != SessionState::kCommandingActive) holding_ = false;
  }

 private:
  RobotSample<7>::JointVector hold_ = RobotSample<7>::JointVector::Zero();
  bool holding_ = false;
};

}  // namespace

std::unique_ptr<CycleHandler<7>> make_fri_client_handler(const FriClientHandlerOptions& options) {
  if (!options.config.empty()) {
    throw std::invalid_argument("--handler-config = '" + options.config +
                                "': the position-holding handler takes no configuration");
  }
  return std::make_unique<HoldPositionHandler>();
}

}  // namespace hitflux::port

// Fake of the FRI client SDK's LBRCommand for hitflux's tests (documented
// interface only). Setters write the reply message; in 2.x they throw an
// FRIException (which prints) when the robot's client command mode does not
// allow them, as the SDK's 2.x.
#pragma once

#include <friClientVersion.h>
#include <friException.h>
#include <friFakeWire.h>
#include <friLBRState.h>

namespace KUKA::FRI {

class LBRCommand {
 public:
  void setJointPosition(const double* values) {
#if FRI_CLIENT_VERSION_MAJOR >= 2
    const EClientCommandMode m = mode();
    if (m != JOINT_POSITION && m != WRENCH && m != TORQUE) {
      throw FRIException("setJointPosition: wrong client command mode");
    }
#endif
    for (int j = 0; j < 7; ++j) message_.joint_position[j] = values[j];
    message_.has_joint_position = 1;
  }
  void setWrench(const double* values) {
#if FRI_CLIENT_VERSION_MAJOR >= 2
    if (mode() != WRENCH) throw FRIException("setWrench: wrong client command mode");
#endif
    for (int j = 0; j < 6; ++j) message_.wrench[j] = values[j];
    message_.has_wrench = 1;
  }
  void setTorque(const double* values) {
#if FRI_CLIENT_VERSION_MAJOR >= 2
    if (mode() != TORQUE) throw FRIException("setTorque: wrong client command mode");
#endif
    for (int j = 0; j < 7; ++j) message_.torque[j] = values[j];
    message_.has_torque = 1;
  }

 private:
  friend class LBRClient;
  EClientCommandMode mode() const {
    return state_ ? state_->getClientCommandMode() : NO_COMMAND_MODE;
  }
  const LBRState* state_ = nullptr;
  fake::CommandMessage message_{};
};

}  // namespace KUKA::FRI

// Fake of the FRI client SDK's LBRCommand for hitflux's tests (documented
// interface only). Setters copy into public members; in 2.x they throw when
// the robot's client command mode does not allow them, as the SDK's 2.x.
#pragma once

#include <friClientVersion.h>
#include <friLBRState.h>

namespace KUKA::FRI {

class LBRCommand {
 public:
  void setJointPosition(const double* values) {
    refuse_if_asked();
#if FRI_CLIENT_VERSION_MAJOR >= 2
    const EClientCommandMode m = mode();
    if (m != JOINT_POSITION && m != WRENCH && m != TORQUE) {
      throw FakeFriException("fake 2.x: setJointPosition in the wrong command mode");
    }
#endif
    copy(values, joint_position, 7);
    ++joint_position_calls;
  }
  void setWrench(const double* values) {
    refuse_if_asked();
#if FRI_CLIENT_VERSION_MAJOR >= 2
    if (mode() != WRENCH) throw FakeFriException("fake 2.x: setWrench outside WRENCH mode");
#endif
    copy(values, wrench, 6);
    ++wrench_calls;
  }
  void setTorque(const double* values) {
    refuse_if_asked();
#if FRI_CLIENT_VERSION_MAJOR >= 2
    if (mode() != TORQUE) throw FakeFriException("fake 2.x: setTorque outside TORQUE mode");
#endif
    copy(values, torque, 7);
    ++torque_calls;
  }

  // Fake-only.
  const LBRState* state = nullptr;  ///< whose command mode the 2.x setters check
  double joint_position[7] = {};
  double wrench[6] = {};
  double torque[7] = {};
  int joint_position_calls = 0;
  int wrench_calls = 0;
  int torque_calls = 0;
  bool throw_on_set = false;  ///< every setter throws (a mode the state does not show)

 private:
  void refuse_if_asked() const {
    if (throw_on_set) throw FakeFriException("fake: command refused");
  }
  EClientCommandMode mode() const { return state ? state->command_mode : NO_COMMAND_MODE; }
  static void copy(const double* from, double* to, int n) {
    for (int i = 0; i < n; ++i) to[i] = from[i];
  }
};

}  // namespace KUKA::FRI

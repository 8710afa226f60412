// Fake of the FRI client SDK's LBRState for hitflux's tests, written from the
// documented interface (../shared/reference/fri-notes.md); no SDK code. As
// the SDK's, the getters return what the last decoded message held: a field
// the robot did not send leaves the previous (or zero) values, no exception;
// only getIpoJointPosition throws, when the message has no IPO field.
// FRI_CLIENT_VERSION_MAJOR (friClientVersion.h of the variant) picks 1.x or
// 2.x naming.
#pragma once

#include <friClientIf.h>
#include <friException.h>
#include <friFakeWire.h>

namespace KUKA::FRI {

class LBRState {
 public:
  enum { CART_DOF = 6, NUMBER_OF_JOINTS = 7 };

  double getSampleTime() const { return 0.001 * message_.send_period_ms; }
  ESessionState getSessionState() const { return static_cast<ESessionState>(message_.session_state); }
  EConnectionQuality getConnectionQuality() const {
    return static_cast<EConnectionQuality>(message_.quality);
  }
  EClientCommandMode getClientCommandMode() const {
    return static_cast<EClientCommandMode>(message_.command_mode);
  }
  unsigned int getTimestampSec() const { return message_.timestamp_sec; }
  unsigned int getTimestampNanoSec() const { return message_.timestamp_nanosec; }
  const double* getMeasuredJointPosition() const { return message_.measured_position; }
#if FRI_CLIENT_VERSION_MAJOR < 2
  const double* getCommandedJointPosition() const { return ipo_buffer_; }
#endif
  const double* getMeasuredTorque() const { return message_.measured_torque; }
  const double* getCommandedTorque() const { return message_.commanded_torque; }
  const double* getExternalTorque() const { return message_.external_torque; }
  const double* getIpoJointPosition() const {
    if ((message_.fields & fake::kHasIpoPosition) == 0) {
      throw FRIException("IPO joint position not available");
    }
    return ipo_buffer_;
  }

 private:
  friend class LBRClient;
  friend class LBRCommand;
  /// Copies the fields present in `m`; absent ones keep the last values.
  void update(const fake::MonitoringMessage& m) {
    fake::MonitoringMessage next = m;
    auto keep = [&](std::uint32_t flag, double* to, const double* from) {
      if ((m.fields & flag) == 0) {
        for (int j = 0; j < NUMBER_OF_JOINTS; ++j) to[j] = from[j];
      }
    };
    keep(fake::kHasMeasuredPosition, next.measured_position, message_.measured_position);
    keep(fake::kHasMeasuredTorque, next.measured_torque, message_.measured_torque);
    keep(fake::kHasCommandedTorque, next.commanded_torque, message_.commanded_torque);
    keep(fake::kHasExternalTorque, next.external_torque, message_.external_torque);
    if ((m.fields & fake::kHasTimestamp) == 0) {
      next.timestamp_sec = message_.timestamp_sec;
      next.timestamp_nanosec = message_.timestamp_nanosec;
    }
    if ((m.fields & fake::kHasIpoPosition) != 0) {
      for (int j = 0; j < NUMBER_OF_JOINTS; ++j) ipo_buffer_[j] = m.ipo_position[j];
    }
    message_ = next;
  }

  fake::MonitoringMessage message_{};
  double ipo_buffer_[NUMBER_OF_JOINTS] = {};
};

}  // namespace KUKA::FRI

// Fake of the FRI client SDK's LBRState for hitflux's tests, written from the
// documented interface (../shared/reference/fri-notes.md); no SDK code. The
// getters read plain public members a test sets. FRI_CLIENT_VERSION_MAJOR
// (friClientVersion.h of the variant) picks 1.x or 2.x naming.
#pragma once

#include <friClientVersion.h>

#include <stdexcept>

namespace KUKA::FRI {

enum ESessionState {
  IDLE = 0,
  MONITORING_WAIT = 1,
  MONITORING_READY = 2,
  COMMANDING_WAIT = 3,
  COMMANDING_ACTIVE = 4
};
enum EConnectionQuality { POOR = 0, FAIR = 1, GOOD = 2, EXCELLENT = 3 };
#if FRI_CLIENT_VERSION_MAJOR >= 2
enum EClientCommandMode {
  NO_COMMAND_MODE = 0,
  JOINT_POSITION = 1,
  WRENCH = 2,
  TORQUE = 3,
  CARTESIAN_POSE = 4
};
#else
enum EClientCommandMode { NO_COMMAND_MODE = 0, POSITION = 1, WRENCH = 2, TORQUE = 3 };
#endif

/// Stands in for the SDK's exception type.
struct FakeFriException : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class LBRState {
 public:
  enum { NUMBER_OF_JOINTS = 7 };

  double getSampleTime() const { return read(sample_time); }
  ESessionState getSessionState() const { return read(session_state); }
  EConnectionQuality getConnectionQuality() const { return read(quality); }
  EClientCommandMode getClientCommandMode() const { return read(command_mode); }
  unsigned int getTimestampSec() const { return read(timestamp_sec); }
  unsigned int getTimestampNanoSec() const { return read(timestamp_nanosec); }
  const double* getMeasuredJointPosition() const { return read(measured_position); }
#if FRI_CLIENT_VERSION_MAJOR < 2
  const double* getCommandedJointPosition() const { return read(commanded_position); }
#endif
  const double* getMeasuredTorque() const { return read(measured_torque); }
  const double* getCommandedTorque() const { return read(commanded_torque); }
  const double* getExternalTorque() const { return read(external_torque); }
  /// Throws outside COMMANDING_WAIT / COMMANDING_ACTIVE, as the SDK.
  const double* getIpoJointPosition() const {
    ++ipo_reads;
    if (session_state != COMMANDING_WAIT && session_state != COMMANDING_ACTIVE) {
      throw FakeFriException("IPO position is not available while monitoring");
    }
    return read(ipo_position);
  }

  // Fake-only state, set and read by tests.
  double sample_time = 0.001;
  ESessionState session_state = IDLE;
  EConnectionQuality quality = POOR;
  EClientCommandMode command_mode = NO_COMMAND_MODE;
  unsigned int timestamp_sec = 0;
  unsigned int timestamp_nanosec = 0;
  double measured_position[NUMBER_OF_JOINTS] = {};
  double commanded_position[NUMBER_OF_JOINTS] = {};
  double measured_torque[NUMBER_OF_JOINTS] = {};
  double commanded_torque[NUMBER_OF_JOINTS] = {};
  double external_torque[NUMBER_OF_JOINTS] = {};
  double ipo_position[NUMBER_OF_JOINTS] = {};
  bool throw_on_read = false;  ///< every getter throws (a broken message)
  mutable int ipo_reads = 0;

 private:
  template <class T>
  const T& read(const T& v) const {
    if (throw_on_read) throw FakeFriException("fake: state unreadable");
    return v;
  }
};

}  // namespace KUKA::FRI

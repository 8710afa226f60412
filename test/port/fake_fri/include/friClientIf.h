// Fake of the FRI client SDK's client interface (documented interface only):
// the SDK's enums and IClient, through which ClientApplication hands a
// received message to the client and takes its reply.
#pragma once

#include <friClientVersion.h>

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

class IClient {
 public:
  virtual ~IClient() {}
  virtual void onStateChange(ESessionState oldState, ESessionState newState) = 0;
  virtual void monitor() = 0;
  virtual void waitForCommand() = 0;
  virtual void command() = 0;

 protected:
  friend class ClientApplication;
  /// Decodes a robot message into the client's state; false when it is malformed.
  virtual bool fakeDecode(const char* buffer, int size) = 0;
  /// Encodes the client's reply; its size, 0 when there is none.
  virtual int fakeEncode(char* buffer, int maxSize) = 0;
  virtual ESessionState fakeSessionState() const = 0;
};

}  // namespace KUKA::FRI

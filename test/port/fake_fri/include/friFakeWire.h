// The fake SDK's own wire format (not KUKA's protobuf): one monitoring message
// from the robot, one command message back. Fields carry presence flags, as
// protobuf's optional fields do, so a message can omit one (the client's
// getters then return the last value decoded). SDK 2.x frames every message
// with a 4-byte length before and a CRC-32 after the payload, as KUKA's 2.x;
// 1.x sends the bare payload. Used by the fake ClientApplication and by the
// robot side of hitflux's tests.
#pragma once

#include <friClientVersion.h>

#include <cstdint>
#include <cstring>

namespace KUKA::FRI::fake {

inline constexpr int kJoints = 7;
inline constexpr int kMaxMessage = 1500;

enum FieldFlags : std::uint32_t {
  kHasMeasuredPosition = 1u << 0,
  kHasMeasuredTorque = 1u << 1,
  kHasCommandedTorque = 1u << 2,
  kHasExternalTorque = 1u << 3,
  kHasIpoPosition = 1u << 4,
  kHasTimestamp = 1u << 5,
};

struct MonitoringMessage {
  std::uint32_t magic = 0x46524931;  // "FRI1"
  std::uint32_t fields = 0;          // FieldFlags
  std::int32_t session_state = 0;
  std::int32_t quality = 0;
  std::int32_t command_mode = 0;
  std::int32_t send_period_ms = 1;
  std::uint32_t sequence = 0;
  std::uint32_t timestamp_sec = 0;
  std::uint32_t timestamp_nanosec = 0;
  double measured_position[kJoints] = {};
  double measured_torque[kJoints] = {};
  double commanded_torque[kJoints] = {};
  double external_torque[kJoints] = {};
  double ipo_position[kJoints] = {};
};

struct CommandMessage {
  std::uint32_t magic = 0x46524932;  // "FRI2"
  std::uint32_t sequence = 0;        // reflects the monitoring message's
  std::uint32_t has_joint_position = 0;
  std::uint32_t has_torque = 0;
  std::uint32_t has_wrench = 0;
  double joint_position[kJoints] = {};
  double torque[kJoints] = {};
  double wrench[6] = {};
};

inline std::uint32_t crc32(const unsigned char* data, std::size_t size) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

/// Writes `message` framed for this SDK version; the number of bytes, 0 when it does not fit.
template <class Message>
int encode(const Message& message, char* buffer, int max_size) {
  constexpr int payload = static_cast<int>(sizeof(Message));
#if FRI_CLIENT_VERSION_MAJOR >= 2
  constexpr int total = payload + 8;
  if (max_size < total) return 0;
  const std::uint32_t length = payload;
  std::memcpy(buffer, &length, 4);
  std::memcpy(buffer + 4, &message, payload);
  const std::uint32_t crc =
      crc32(reinterpret_cast<const unsigned char*>(buffer + 4), static_cast<std::size_t>(payload));
  std::memcpy(buffer + 4 + payload, &crc, 4);
  return total;
#else
  if (max_size < payload) return 0;
  std::memcpy(buffer, &message, payload);
  return payload;
#endif
}

/// Reads a framed message; false on a wrong size, length, CRC (2.x) or magic.
template <class Message>
bool decode(const char* buffer, int size, Message& message) {
  constexpr int payload = static_cast<int>(sizeof(Message));
  const Message expected{};
#if FRI_CLIENT_VERSION_MAJOR >= 2
  if (size != payload + 8) return false;
  std::uint32_t length = 0, crc = 0;
  std::memcpy(&length, buffer, 4);
  std::memcpy(&crc, buffer + 4 + payload, 4);
  if (length != static_cast<std::uint32_t>(payload) ||
      crc != crc32(reinterpret_cast<const unsigned char*>(buffer + 4),
                   static_cast<std::size_t>(payload))) {
    return false;
  }
  std::memcpy(&message, buffer + 4, payload);
#else
  if (size != payload) return false;
  std::memcpy(&message, buffer, payload);
#endif
  return message.magic == expected.magic;
}

}  // namespace KUKA::FRI::fake

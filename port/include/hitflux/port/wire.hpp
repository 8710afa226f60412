// hitflux's own wire encoding of RobotSample and RobotCommand (the UDP link
// and the virtual link of the robot-link emulator carry these bytes; KUKA's
// FRI uses nanopb protobuf instead, see ../shared/reference/fri-notes.md).
//
// Layout, all integers little-endian, doubles as their IEEE-754 bit pattern
// in a little-endian uint64 (byte by byte, so it is the same on any host):
//
//   header (12 bytes)
//     0  u32  magic 0x584C4648 (the bytes 'H' 'F' 'L' 'X')
//     4  u8   version (kWireVersion)
//     5  u8   N, joints
//     6  u8   message type (MessageType)
//     7  u8   reserved, 0
//     8  u32  total message length in bytes, header and CRC included
//   sample payload (MessageType::kSample)
//    12  u8   session state, u8 connection quality, u8 client command mode,
//             u8 receive multiplier (>= 1), u8 ipo_valid (0/1), 3 reserved 0
//    20  u32  sequence
//    24  f64  sample_time (s)
//    32  i64  robot_time_ns
//    40  f64 x N measured_position, then measured_torque, external_torque,
//             ipo_position
//   command payload (MessageType::kCommand)
//    12  u8   has_torque (0/1), 3 reserved 0
//    16  u32  sequence
//    20  f64 x N position, then torque
//   trailer
//   end-4 u32 CRC-32 (IEEE 802.3, reflected, as zlib's crc32) of every byte before it
//
// receive_time_ns is local to the receiver and is not encoded. Decoding
// checks, in this order: size (at least a header and a CRC), magic, version,
// N, type, length (field and datagram both the exact size), CRC, then that
// enums, flags and reserved bytes are canonical. Doubles are not checked:
// NaN in a state is the client's guard's business.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hitflux/port/session.hpp"
#include "hitflux/status.hpp"

namespace hitflux::port {

inline constexpr std::uint32_t kWireMagic = 0x584C4648u;
inline constexpr std::uint8_t kWireVersion = 1;
inline constexpr std::size_t kWireHeaderBytes = 12;
inline constexpr std::size_t kWireCrcBytes = 4;
/// FRI's limit per datagram; every message here is well under it.
inline constexpr std::size_t kWireMaxDatagram = 1500;

enum class MessageType : std::uint8_t { kSample = 1, kCommand = 2 };

/// Total bytes of an encoded RobotSample<N>.
template <int N>
inline constexpr std::size_t kSampleBytes = kWireHeaderBytes + 28 + 32 * std::size_t{N} + 4;
/// Total bytes of an encoded RobotCommand<N>.
template <int N>
inline constexpr std::size_t kCommandBytes = kWireHeaderBytes + 8 + 16 * std::size_t{N} + 4;
/// A buffer large enough for either message.
template <int N>
inline constexpr std::size_t kMaxMessageBytes =
    kSampleBytes<N> > kCommandBytes<N> ? kSampleBytes<N> : kCommandBytes<N>;

// clang-format off
/// Why a datagram was rejected.
enum class [[nodiscard]] DecodeStatus : std::uint8_t {
  kOk = 0,
  kWrongSize,         ///< datagram or length field not the exact size of the message
  kBadMagic,          ///< not a hitflux message
  kBadVersion,        ///< another version of this encoding
  kWrongJointCount,   ///< encoded for another N
  kWrongType,         ///< a sample where a command was expected, or the reverse
  kBadChecksum,       ///< CRC-32 mismatch: corrupted in transit
  kNonCanonical,      ///< an enum, flag or reserved byte out of its range
  kCount
};
// clang-format on

namespace detail {
struct DecodeStatusInfo {
  StatusTier tier;
  std::string_view message;
};
inline constexpr DecodeStatusInfo kDecodeStatusTable[] = {
    {StatusTier::kOk, "ok"},
    {StatusTier::kFailed, "datagram size or length field does not match the message size"},
    {StatusTier::kFailed, "bad magic: not a hitflux message"},
    {StatusTier::kFailed, "unsupported wire version"},
    {StatusTier::kFailed, "message encoded for another number of joints"},
    {StatusTier::kFailed, "unexpected message type"},
    {StatusTier::kFailed, "CRC-32 mismatch: message corrupted"},
    {StatusTier::kFailed, "non-canonical enum, flag or reserved byte"},
};
static_assert(sizeof(kDecodeStatusTable) / sizeof(kDecodeStatusTable[0]) ==
              static_cast<std::size_t>(DecodeStatus::kCount));
}  // namespace detail

constexpr StatusTier tier(DecodeStatus s) noexcept {
  return detail::kDecodeStatusTable[static_cast<std::size_t>(s)].tier;
}
constexpr std::string_view message(DecodeStatus s) noexcept {
  return detail::kDecodeStatusTable[static_cast<std::size_t>(s)].message;
}

namespace wire {

namespace detail {
constexpr std::array<std::uint32_t, 256> make_crc_table() noexcept {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
inline constexpr std::array<std::uint32_t, 256> kCrcTable = make_crc_table();
}  // namespace detail

/// CRC-32 (IEEE 802.3) of `size` bytes at `data`.
constexpr std::uint32_t crc32(const std::uint8_t* data, std::size_t size) noexcept {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) c = detail::kCrcTable[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

inline void put_u8(std::uint8_t* p, std::uint8_t v) noexcept { p[0] = v; }
inline void put_u32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline void put_u64(std::uint8_t* p, std::uint64_t v) noexcept {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline void put_f64(std::uint8_t* p, double v) noexcept {
  put_u64(p, std::bit_cast<std::uint64_t>(v));
}
inline std::uint32_t get_u32(const std::uint8_t* p) noexcept {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= std::uint32_t{p[i]} << (8 * i);
  return v;
}
inline std::uint64_t get_u64(const std::uint8_t* p) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= std::uint64_t{p[i]} << (8 * i);
  return v;
}
inline double get_f64(const std::uint8_t* p) noexcept { return std::bit_cast<double>(get_u64(p)); }

template <int N>
void put_vector(std::uint8_t* p, const Eigen::Matrix<double, N, 1>& v) noexcept {
  for (int i = 0; i < N; ++i) put_f64(p + 8 * static_cast<std::ptrdiff_t>(i), v[i]);
}
template <int N>
void get_vector(const std::uint8_t* p, Eigen::Matrix<double, N, 1>& v) noexcept {
  for (int i = 0; i < N; ++i) v[i] = get_f64(p + 8 * static_cast<std::ptrdiff_t>(i));
}

template <int N>
void put_header(std::uint8_t* p, MessageType type, std::size_t total) noexcept {
  static_assert(N >= 1 && kSampleBytes<N> <= kWireMaxDatagram, "N too large for one datagram");
  put_u32(p, kWireMagic);
  put_u8(p + 4, kWireVersion);
  put_u8(p + 5, static_cast<std::uint8_t>(N));
  put_u8(p + 6, static_cast<std::uint8_t>(type));
  put_u8(p + 7, 0);
  put_u32(p + 8, static_cast<std::uint32_t>(total));
}

inline void put_crc(std::uint8_t* p, std::size_t total) noexcept {
  put_u32(p + total - kWireCrcBytes, crc32(p, total - kWireCrcBytes));
}

/// Checks everything up to and including the CRC.
template <int N>
DecodeStatus check_frame(const std::uint8_t* p, std::size_t size, MessageType type,
                         std::size_t expected) noexcept {
  if (size < kWireHeaderBytes + kWireCrcBytes) return DecodeStatus::kWrongSize;
  if (get_u32(p) != kWireMagic) return DecodeStatus::kBadMagic;
  if (p[4] != kWireVersion) return DecodeStatus::kBadVersion;
  if (p[5] != static_cast<std::uint8_t>(N)) return DecodeStatus::kWrongJointCount;
  if (p[6] != static_cast<std::uint8_t>(type)) return DecodeStatus::kWrongType;
  if (size != expected || get_u32(p + 8) != expected) return DecodeStatus::kWrongSize;
  if (get_u32(p + size - kWireCrcBytes) != crc32(p, size - kWireCrcBytes)) {
    return DecodeStatus::kBadChecksum;
  }
  if (p[7] != 0) return DecodeStatus::kNonCanonical;
  return DecodeStatus::kOk;
}

}  // namespace wire

/// Writes kSampleBytes<N> bytes to `out`; receive_time_ns is not encoded.
template <int N>
void encode(const RobotSample<N>& s, std::uint8_t* out) noexcept {
  using namespace wire;
  constexpr std::size_t total = kSampleBytes<N>;
  put_header<N>(out, MessageType::kSample, total);
  std::uint8_t* p = out + kWireHeaderBytes;
  put_u8(p + 0, static_cast<std::uint8_t>(s.session));
  put_u8(p + 1, static_cast<std::uint8_t>(s.quality));
  put_u8(p + 2, static_cast<std::uint8_t>(s.command_mode));
  put_u8(p + 3, s.receive_multiplier);
  put_u8(p + 4, s.ipo_valid ? 1 : 0);
  put_u8(p + 5, 0);
  put_u8(p + 6, 0);
  put_u8(p + 7, 0);
  put_u32(p + 8, s.sequence);
  put_f64(p + 12, s.sample_time);
  put_u64(p + 20, static_cast<std::uint64_t>(s.robot_time_ns));
  p += 28;
  put_vector<N>(p, s.measured_position);
  put_vector<N>(p + 8 * std::ptrdiff_t{N}, s.measured_torque);
  put_vector<N>(p + 16 * std::ptrdiff_t{N}, s.external_torque);
  put_vector<N>(p + 24 * std::ptrdiff_t{N}, s.ipo_position);
  put_crc(out, total);
}

/// Writes kCommandBytes<N> bytes to `out`.
template <int N>
void encode(const RobotCommand<N>& c, std::uint8_t* out) noexcept {
  using namespace wire;
  constexpr std::size_t total = kCommandBytes<N>;
  put_header<N>(out, MessageType::kCommand, total);
  std::uint8_t* p = out + kWireHeaderBytes;
  put_u8(p + 0, c.has_torque ? 1 : 0);
  put_u8(p + 1, 0);
  put_u8(p + 2, 0);
  put_u8(p + 3, 0);
  put_u32(p + 4, c.sequence);
  p += 8;
  put_vector<N>(p, c.position);
  put_vector<N>(p + 8 * std::ptrdiff_t{N}, c.torque);
  put_crc(out, total);
}

/// Decodes `size` bytes at `data` into `out` (left unchanged unless kOk;
/// receive_time_ns is never touched).
template <int N>
DecodeStatus decode(const std::uint8_t* data, std::size_t size, RobotSample<N>& out) noexcept {
  using namespace wire;
  const DecodeStatus f = check_frame<N>(data, size, MessageType::kSample, kSampleBytes<N>);
  if (f != DecodeStatus::kOk) return f;
  const std::uint8_t* p = data + kWireHeaderBytes;
  const bool canonical = p[0] <= static_cast<std::uint8_t>(SessionState::kCommandingActive) &&
                         p[1] <= static_cast<std::uint8_t>(ConnectionQuality::kExcellent) &&
                         p[2] <= static_cast<std::uint8_t>(ClientCommandMode::kCartesianPose) &&
                         p[3] >= 1 && p[4] <= 1 && p[5] == 0 && p[6] == 0 && p[7] == 0;
  if (!canonical) return DecodeStatus::kNonCanonical;
  out.session = static_cast<SessionState>(p[0]);
  out.quality = static_cast<ConnectionQuality>(p[1]);
  out.command_mode = static_cast<ClientCommandMode>(p[2]);
  out.receive_multiplier = p[3];
  out.ipo_valid = p[4] == 1;
  out.sequence = get_u32(p + 8);
  out.sample_time = get_f64(p + 12);
  out.robot_time_ns = static_cast<std::int64_t>(get_u64(p + 20));
  p += 28;
  get_vector<N>(p, out.measured_position);
  get_vector<N>(p + 8 * std::ptrdiff_t{N}, out.measured_torque);
  get_vector<N>(p + 16 * std::ptrdiff_t{N}, out.external_torque);
  get_vector<N>(p + 24 * std::ptrdiff_t{N}, out.ipo_position);
  return DecodeStatus::kOk;
}

/// Decodes `size` bytes at `data` into `out` (left unchanged unless kOk).
template <int N>
DecodeStatus decode(const std::uint8_t* data, std::size_t size, RobotCommand<N>& out) noexcept {
  using namespace wire;
  const DecodeStatus f = check_frame<N>(data, size, MessageType::kCommand, kCommandBytes<N>);
  if (f != DecodeStatus::kOk) return f;
  const std::uint8_t* p = data + kWireHeaderBytes;
  if (p[0] > 1 || p[1] != 0 || p[2] != 0 || p[3] != 0) return DecodeStatus::kNonCanonical;
  out.has_torque = p[0] == 1;
  out.sequence = get_u32(p + 4);
  p += 8;
  get_vector<N>(p, out.position);
  get_vector<N>(p + 8 * std::ptrdiff_t{N}, out.torque);
  return DecodeStatus::kOk;
}

}  // namespace hitflux::port

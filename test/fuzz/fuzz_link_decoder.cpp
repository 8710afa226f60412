// Fuzz target: the robot-link decoder of the port (port/include/hitflux/port/wire.hpp)
// for 7 and 6 joints, samples and commands.
//
// Input: a control byte, then the datagram. With the control byte's low bit set
// the length field and the CRC-32 are rewritten to match the bytes, so the
// fuzzer also reaches the checks behind the checksum.
// Properties: decode never reads outside the datagram (AddressSanitizer) and
// never allocates; a rejected datagram leaves the message untouched; an
// accepted one has exactly the message's size and re-encodes to the same bytes
// (the encoding is canonical).
#include <algorithm>
#include <array>
#include <vector>

#include "fuzz_support.hpp"
#include "hitflux/port/wire.hpp"
#include "support/allocation_counter.hpp"

namespace {

using namespace hitflux::port;

template <int N>
void poison(RobotSample<N>& s) {
  s.sequence = 0xdeadbeefu;
  s.robot_time_ns = -42;
  s.measured_position.setConstant(-1234.5);
  s.receive_time_ns = 77;
}
template <int N>
void poison(RobotCommand<N>& c) {
  c.sequence = 0xdeadbeefu;
  c.position.setConstant(-1234.5);
  c.torque.setConstant(6789.0);
}

template <int N, class Message>
void check(const std::vector<std::uint8_t>& datagram, std::size_t encoded_size) {
  Message message;
  poison(message);
  std::array<std::uint8_t, kMaxMessageBytes<N>> before{}, after{};
  encode(message, before.data());
  const long allocations = hitflux::test::allocation_count();
  const DecodeStatus status = decode(datagram.data(), datagram.size(), message);
  HITFLUX_FUZZ_CHECK(hitflux::test::allocation_count() == allocations, "decode allocated");
  HITFLUX_FUZZ_CHECK(status < DecodeStatus::kCount, "unknown decode status %d",
                     static_cast<int>(status));
  encode(message, after.data());
  if (status != DecodeStatus::kOk) {
    HITFLUX_FUZZ_CHECK(after == before, "rejected datagram (%s) changed the message",
                       hitflux::port::message(status).data());
    return;
  }
  HITFLUX_FUZZ_CHECK(datagram.size() == encoded_size, "accepted %zu bytes, the message has %zu",
                     datagram.size(), encoded_size);
  HITFLUX_FUZZ_CHECK(std::equal(datagram.begin(), datagram.end(), after.begin()),
                     "accepted datagram does not re-encode to itself");
}

template <int N>
void check_all(const std::vector<std::uint8_t>& datagram) {
  check<N, RobotSample<N>>(datagram, kSampleBytes<N>);
  check<N, RobotCommand<N>>(datagram, kCommandBytes<N>);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::vector<std::uint8_t> datagram(data + 1, data + size);
  if ((data[0] & 1u) != 0 && datagram.size() >= kWireHeaderBytes + kWireCrcBytes) {
    wire::put_u32(datagram.data() + 8, static_cast<std::uint32_t>(datagram.size()));
    wire::put_crc(datagram.data(), datagram.size());
  }
  check_all<7>(datagram);
  check_all<6>(datagram);
  return 0;
}

// Wire encoding of samples and commands: bit-exact round trips, every
// single-bit flip rejected, each rejection reason.
#include <doctest/doctest.h>

#include <array>
#include <cstring>
#include <limits>

#include "hitflux/port/fault_injection.hpp"
#include "hitflux/port/wire.hpp"

using namespace hitflux::port;

namespace {
constexpr int kN = 7;

RobotSample<kN> random_sample(SplitMix64& rng) {
  RobotSample<kN> s;
  s.session = static_cast<SessionState>(rng.next() % 5);
  s.quality = static_cast<ConnectionQuality>(rng.next() % 4);
  s.command_mode = static_cast<ClientCommandMode>(rng.next() % 5);
  s.sample_time = 0.001 * static_cast<double>(1 + rng.next() % 10);
  s.receive_multiplier = static_cast<std::uint8_t>(1 + rng.next() % 255);
  for (int i = 0; i < kN; ++i) {
    s.measured_position[i] = 6.0 * rng.uniform() - 3.0;
    s.measured_torque[i] = 400.0 * rng.uniform() - 200.0;
    s.external_torque[i] = std::bit_cast<double>(rng.next());  // any bit pattern, NaN included
    s.ipo_position[i] = 6.0 * rng.uniform() - 3.0;
  }
  s.ipo_valid = rng.next() % 2 == 1;
  s.sequence = static_cast<std::uint32_t>(rng.next());
  s.robot_time_ns = static_cast<std::int64_t>(rng.next());
  return s;
}

template <class V>
bool same_bits(const V& a, const V& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * kN) == 0;
}
}  // namespace

TEST_CASE("CRC-32 matches the published check value") {
  const char* text = "123456789";
  // IEEE 802.3 CRC-32 check value (e.g. the CRC catalogue, zlib crc32).
  CHECK(wire::crc32(reinterpret_cast<const std::uint8_t*>(text), 9) == 0xCBF43926u);
}

TEST_CASE("message sizes stay well under one datagram") {
  CHECK(kSampleBytes<7> == 12 + 28 + 7 * 32 + 4);
  CHECK(kCommandBytes<7> == 12 + 8 + 7 * 16 + 4);
  CHECK(kSampleBytes<7> < kWireMaxDatagram / 4);
}

TEST_CASE("the layout is little-endian with the documented header") {
  RobotCommand<kN> c;
  c.sequence = 0x01020304u;
  c.position[0] = 1.0;  // 0x3FF0000000000000
  std::array<std::uint8_t, kCommandBytes<kN>> b{};
  encode(c, b.data());
  CHECK(b[0] == 'H');
  CHECK(b[1] == 'F');
  CHECK(b[2] == 'L');
  CHECK(b[3] == 'X');
  CHECK(b[4] == kWireVersion);
  CHECK(b[5] == kN);
  CHECK(b[6] == 2);
  CHECK(b[8] == kCommandBytes<kN>);
  CHECK(b[16] == 0x04);
  CHECK(b[19] == 0x01);
  CHECK(b[20 + 6] == 0xF0);
  CHECK(b[20 + 7] == 0x3F);
}

TEST_CASE("random samples and commands round-trip bit-exactly") {
  SplitMix64 rng(42);
  for (int trial = 0; trial < 2000; ++trial) {
    const RobotSample<kN> s = random_sample(rng);
    std::array<std::uint8_t, kSampleBytes<kN>> b{};
    encode(s, b.data());
    RobotSample<kN> d;
    d.receive_time_ns = 77;
    REQUIRE(decode(b.data(), b.size(), d) == DecodeStatus::kOk);
    CHECK(d.session == s.session);
    CHECK(d.quality == s.quality);
    CHECK(d.command_mode == s.command_mode);
    CHECK(std::bit_cast<std::uint64_t>(d.sample_time) ==
          std::bit_cast<std::uint64_t>(s.sample_time));
    CHECK(d.receive_multiplier == s.receive_multiplier);
    CHECK(same_bits(d.measured_position, s.measured_position));
    CHECK(same_bits(d.measured_torque, s.measured_torque));
    CHECK(same_bits(d.external_torque, s.external_torque));
    CHECK(same_bits(d.ipo_position, s.ipo_position));
    CHECK(d.ipo_valid == s.ipo_valid);
    CHECK(d.sequence == s.sequence);
    CHECK(d.robot_time_ns == s.robot_time_ns);
    CHECK(d.receive_time_ns == 77);  // not on the wire

    RobotCommand<kN> c;
    for (int i = 0; i < kN; ++i) {
      c.position[i] = std::bit_cast<double>(rng.next());
      c.torque[i] = std::bit_cast<double>(rng.next());
    }
    c.has_torque = rng.next() % 2 == 1;
    c.sequence = static_cast<std::uint32_t>(rng.next());
    std::array<std::uint8_t, kCommandBytes<kN>> cb{};
    encode(c, cb.data());
    RobotCommand<kN> cd;
    REQUIRE(decode(cb.data(), cb.size(), cd) == DecodeStatus::kOk);
    CHECK(same_bits(cd.position, c.position));
    CHECK(same_bits(cd.torque, c.torque));
    CHECK(cd.has_torque == c.has_torque);
    CHECK(cd.sequence == c.sequence);
  }
}

TEST_CASE("every single-bit flip of an encoded message is rejected") {
  SplitMix64 rng(7);
  const RobotSample<kN> s = random_sample(rng);
  std::array<std::uint8_t, kSampleBytes<kN>> b{};
  encode(s, b.data());
  int rejected = 0;
  for (std::size_t bit = 0; bit < 8 * b.size(); ++bit) {
    auto f = b;
    f[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    RobotSample<kN> d;
    if (decode(f.data(), f.size(), d) != DecodeStatus::kOk) ++rejected;
  }
  CHECK(rejected == static_cast<int>(8 * b.size()));

  RobotCommand<kN> c;
  c.position.setConstant(0.5);
  c.sequence = 99;
  std::array<std::uint8_t, kCommandBytes<kN>> cb{};
  encode(c, cb.data());
  rejected = 0;
  for (std::size_t bit = 0; bit < 8 * cb.size(); ++bit) {
    auto f = cb;
    f[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    RobotCommand<kN> d;
    if (decode(f.data(), f.size(), d) != DecodeStatus::kOk) ++rejected;
  }
  CHECK(rejected == static_cast<int>(8 * cb.size()));
}

namespace {
// Rewrites the CRC after an edit, so only the edited field is wrong.
template <std::size_t S>
void reseal(std::array<std::uint8_t, S>& b) {
  wire::put_crc(b.data(), S);
}
}  // namespace

TEST_CASE("each rejection has its own reason") {
  RobotSample<kN> s;
  s.receive_multiplier = 1;
  std::array<std::uint8_t, kSampleBytes<kN>> good{};
  encode(s, good.data());
  RobotSample<kN> d;

  CHECK(decode(good.data(), good.size() - 1, d) == DecodeStatus::kWrongSize);
  CHECK(decode(good.data(), 3, d) == DecodeStatus::kWrongSize);
  auto b = good;
  b[0] = 'h';
  CHECK(decode(b.data(), b.size(), d) == DecodeStatus::kBadMagic);
  b = good;
  b[4] = kWireVersion + 1;
  CHECK(decode(b.data(), b.size(), d) == DecodeStatus::kBadVersion);
  b = good;
  b[5] = 6;
  CHECK(decode(b.data(), b.size(), d) == DecodeStatus::kWrongJointCount);
  RobotCommand<kN> c;
  CHECK(decode(good.data(), good.size(), c) == DecodeStatus::kWrongType);
  b = good;
  b[8] ^= 1;
  CHECK(decode(b.data(), b.size(), d) == DecodeStatus::kWrongSize);
  b = good;
  b[40] ^= 0x10;
  CHECK(decode(b.data(), b.size(), d) == DecodeStatus::kBadChecksum);
  // Non-canonical values with a valid CRC: enums one past their last value,
  // a flag of 2, a multiplier of 0, a reserved byte set.
  for (const auto& change : std::array<std::pair<int, int>, 7>{
           {{12, 5}, {13, 4}, {14, 5}, {15, 0}, {16, 2}, {17, 1}, {7, 1}}}) {
    const int offset = change.first;
    b = good;
    b[static_cast<std::size_t>(offset)] = static_cast<std::uint8_t>(change.second);
    reseal(b);
    CHECK_MESSAGE(decode(b.data(), b.size(), d) == DecodeStatus::kNonCanonical, offset);
  }
  std::array<std::uint8_t, kCommandBytes<kN>> cb{};
  encode(c, cb.data());
  cb[12] = 2;
  reseal(cb);
  CHECK(decode(cb.data(), cb.size(), c) == DecodeStatus::kNonCanonical);
  // A rejected message leaves the output alone.
  RobotSample<kN> untouched;
  untouched.sequence = 1234;
  b = good;
  b[40] ^= 1;
  CHECK(decode(b.data(), b.size(), untouched) != DecodeStatus::kOk);
  CHECK(untouched.sequence == 1234);
}

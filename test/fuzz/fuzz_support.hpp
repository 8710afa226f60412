// Shared pieces of the fuzz targets (test/fuzz/*.cpp): a reader that turns the
// fuzzer's bytes into values, hostile doubles included, and the check that
// turns a violated property into a crash the fuzzer records.
//
// Each target defines LLVMFuzzerTestOneInput. Built with clang's
// -fsanitize=fuzzer (HITFLUX_FUZZ=ON) it is a libFuzzer binary; otherwise it
// is linked with replay_main.cpp and runs the committed corpus and regression
// inputs once each, inside ctest.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

/// Aborts with the property, the file and line, and a printf-style detail.
#define HITFLUX_FUZZ_CHECK(condition, ...)                                                      \
  do {                                                                                          \
    if (!(condition)) {                                                                         \
      std::fprintf(stderr, "%s:%d: property violated: %s\n  ", __FILE__, __LINE__, #condition); \
      std::fprintf(stderr, __VA_ARGS__);                                                        \
      std::fprintf(stderr, "\n");                                                               \
      std::abort();                                                                             \
    }                                                                                           \
  } while (false)

namespace hitflux::fuzz {

/// Consumes the fuzzer's bytes front to back; once they run out every value is
/// zero (so any input, the empty one included, is a valid run).
class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) noexcept : data_(data), size_(size) {}

  std::size_t remaining() const noexcept { return size_ - used_; }

  std::uint8_t byte() noexcept { return used_ < size_ ? data_[used_++] : 0; }

  std::uint32_t u32() noexcept {
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= static_cast<std::uint32_t>(byte()) << (8 * k);
    return v;
  }

  std::uint64_t u64() noexcept {
    return static_cast<std::uint64_t>(u32()) | (static_cast<std::uint64_t>(u32()) << 32);
  }

  /// An integer in [0, count).
  int below(int count) noexcept { return count <= 1 ? 0 : static_cast<int>(byte() % count); }

  bool flag() noexcept { return (byte() & 1u) != 0; }

  /// A double in [lo, hi] with 2^32 steps.
  double in_range(double lo, double hi) noexcept {
    return lo + (hi - lo) * (static_cast<double>(u32()) / 4294967295.0);
  }

  /// Mostly in [lo, hi]; one selector value in eight picks a hostile value
  /// instead: NaN, +-Inf, +-DBL_MAX, +-0, a denormal, a huge or tiny
  /// magnitude, or eight raw bytes as an IEEE-754 bit pattern.
  double hostile(double lo, double hi) noexcept {
    const std::uint8_t selector = byte();
    if (selector % 8 != 7) return in_range(lo, hi);
    switch ((selector / 8) % 12) {
      case 0:
        return std::numeric_limits<double>::quiet_NaN();
      case 1:
        return std::numeric_limits<double>::infinity();
      case 2:
        return -std::numeric_limits<double>::infinity();
      case 3:
        return std::numeric_limits<double>::max();
      case 4:
        return -std::numeric_limits<double>::max();
      case 5:
        return 0.0;
      case 6:
        return -0.0;
      case 7:
        return std::numeric_limits<double>::denorm_min();
      case 8:
        return 1e150 * in_range(-1.0, 1.0);
      case 9:
        return 1e-150 * in_range(-1.0, 1.0);
      case 10:
        return hi + (hi - lo) * in_range(0.0, 1e6);
      default: {
        const std::uint64_t bits = u64();
        double v;
        std::memcpy(&v, &bits, sizeof v);
        return v;
      }
    }
  }

  /// Bit 7 of the input's last byte, read without consuming it (as LLVM's FuzzedDataProvider
  /// reads from the end): a switch added to the format after inputs were kept, so that every
  /// kept input still decodes to the same values front to back.
  bool trailing_flag() const noexcept { return size_ > 0 && (data_[size_ - 1] & 0x80u) != 0; }

  /// Everything not consumed yet.
  std::string rest() {
    std::string s(reinterpret_cast<const char*>(data_ + used_), size_ - used_);
    used_ = size_;
    return s;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t used_ = 0;
};

}  // namespace hitflux::fuzz

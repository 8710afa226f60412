// hitflux-rt-selftest: the RT runner without a robot. An in-process robot end
// wakes at absolute 1 ms deadlines (clock_nanosleep, TIMER_ABSTIME, the way a
// robot or simulator side paces itself), hands a sample to the runner, and a
// trivial handler answers it. Prints which settings took effect and the
// receive-to-send (runner + handler + in-process send) and inter-arrival
// (wake-up jitter of this thread) statistics. Figures for the machine only;
// the UDP client measures the real link.
#include <time.h>

#include <cstdint>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "hitflux/port/rt_runner.hpp"

namespace {

using hitflux::port::ClientConnection;
using hitflux::port::CycleHandler;
using hitflux::port::CycleStatus;
using hitflux::port::ReceiveResult;
using hitflux::port::RobotCommand;
using hitflux::port::RobotSample;
using hitflux::port::SessionState;

constexpr int kN = 7;

class PacedRobot final : public ClientConnection<kN> {
 public:
  explicit PacedRobot(std::int64_t period_ns) noexcept : period_ns_(period_ns) {
    clock_gettime(CLOCK_MONOTONIC, &next_);
  }
  ReceiveResult receive(RobotSample<kN>& sample, std::int64_t) noexcept override {
    next_.tv_nsec += period_ns_;
    while (next_.tv_nsec >= 1'000'000'000) {
      next_.tv_nsec -= 1'000'000'000;
      ++next_.tv_sec;
    }
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next_, nullptr) != 0) {
    }
    sample.receive_time_ns = hitflux::port::monotonic_now_ns();
    sample.session = SessionState::kCommandingActive;
    sample.sequence = sequence_++;
    sample.robot_time_ns = static_cast<std::int64_t>(sample.sequence) * period_ns_;
    sample.measured_position.setConstant(0.1 + 1e-6 * (sample.sequence % 1000));
    return ReceiveResult::kSample;
  }
  bool send(const RobotCommand<kN>& command) noexcept override {
    checksum_ += command.position.sum();
    return true;
  }
  [[nodiscard]] double checksum() const noexcept { return checksum_; }

 private:
  std::int64_t period_ns_;
  timespec next_{};
  std::uint32_t sequence_ = 0;
  double checksum_ = 0.0;
};

class EchoHandler final : public CycleHandler<kN> {
 public:
  CycleStatus on_cycle(const RobotSample<kN>& s, RobotCommand<kN>& c) noexcept override {
    c.position = s.measured_position;
    return CycleStatus::kOk;
  }
};

long long integer(std::string_view flag, const char* value) {
  char* end = nullptr;
  const long long v = std::strtoll(value, &end, 10);
  if (end == value || *end != '\0') {
    throw std::invalid_argument(std::string(flag) + " = '" + value + "': not an integer");
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    hitflux::port::RtOptions o;
    std::uint64_t cycles = 10'000;
    std::int64_t period_ns = 1'000'000;
    for (int i = 1; i < argc; ++i) {
      const std::string_view flag = argv[i];
      const auto value = [&]() -> const char* {
        if (i + 1 >= argc) throw std::invalid_argument(std::string(flag) + ": missing value");
        return argv[++i];
      };
      if (flag == "--cycles") {
        const long long c = integer(flag, value());
        if (c <= 0) throw std::invalid_argument("--cycles = " + std::to_string(c) + ": not > 0");
        cycles = static_cast<std::uint64_t>(c);
      } else if (flag == "--period-us") {
        const long long p = integer(flag, value());
        if (p <= 0) throw std::invalid_argument("--period-us = " + std::to_string(p));
        period_ns = p * 1000;
      } else if (flag == "--priority") {
        o.fifo_priority = static_cast<int>(integer(flag, value()));
      } else if (flag == "--cpu") {
        o.cpu = static_cast<int>(integer(flag, value()));
      } else if (flag == "--lock-memory") {
        o.lock_memory = true;
      } else if (flag == "--stack-prefault") {
        o.stack_prefault_bytes = static_cast<std::size_t>(integer(flag, value()));
      } else if (flag == "--bin-ns") {
        o.histogram_bin_ns = integer(flag, value());
        o.histogram_range_ns = o.histogram_bin_ns * 200'000;
      } else if (flag == "--budget-us") {
        o.cycle_budget_ns = integer(flag, value()) * 1000;
      } else {
        throw std::invalid_argument(
            "unknown argument '" + std::string(flag) +
            "'\nusage: hitflux-rt-selftest [--cycles N] [--period-us P] [--priority P] [--cpu C] "
            "[--lock-memory] [--stack-prefault BYTES] [--budget-us B] [--bin-ns W]");
      }
    }
    hitflux::port::RtRunner runner(o);
    runner.prepare();
    PacedRobot robot(period_ns);
    EchoHandler handler;
    hitflux::port::StopCondition stop;
    stop.max_samples = cycles;
    const auto end = runner.run<kN>(robot, handler, stop);
    std::cout << "hitflux-rt-selftest: " << cycles << " cycles at " << period_ns / 1000
              << " us, in-process robot end; run ended: " << hitflux::port::message(end)
              << " (checksum " << robot.checksum() << ")\n";
    runner.print(std::cout);
  } catch (const std::exception& e) {
    std::cerr << "hitflux-rt-selftest: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

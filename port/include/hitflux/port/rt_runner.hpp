// Linux real-time runner of the client loop: applies the process settings a
// real-time client wants (SCHED_FIFO, CPU affinity, mlockall, stack prefault),
// records which of them took effect and why not, then loops on client_step()
// and keeps latency statistics in histograms allocated before the first cycle.
// The robot is the clock: the loop blocks in the connection's receive, it never
// sleeps on its own.
#pragma once

#include <time.h>

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "hitflux/port/cycle_handler.hpp"
#include "hitflux/port/session.hpp"

namespace hitflux::port {

/// Process settings and measurement ranges of an RtRunner.
struct RtOptions {
  /// SCHED_FIFO priority of the calling thread, 1 to 99; 0 leaves the policy as it is.
  int fifo_priority = 0;
  /// CPU the calling thread is pinned to; -1 leaves the affinity as it is.
  int cpu = -1;
  /// mlockall(MCL_CURRENT | MCL_FUTURE) before the first cycle.
  bool lock_memory = false;
  /// Bytes of stack touched in prepare() so the cycle takes no page faults on it; 0 = none.
  std::size_t stack_prefault_bytes = 0;
  /// Longest wait for one robot message, ns (> 0).
  std::int64_t receive_timeout_ns = 100'000'000;
  /// A cycle whose receive-to-send time exceeds this is an overrun, ns (> 0).
  std::int64_t cycle_budget_ns = 500'000;
  /// Histogram bin width, ns (> 0).
  std::int64_t histogram_bin_ns = 1'000;
  /// Histogram range, ns: samples at or above it go to one overflow bin (a multiple of the bin).
  std::int64_t histogram_range_ns = 20'000'000;
};

/// Monotonic clock reading, ns. The runner's default is CLOCK_MONOTONIC.
using ClockFn = std::int64_t (*)() noexcept;

inline std::int64_t monotonic_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// Fixed-range histogram of durations, bins allocated at construction.
/// Percentiles are nearest-rank (the ceil(p * count)-th smallest sample) and
/// reported as the lower edge of the bin that holds it, so their resolution is
/// one bin; max is exact.
class LatencyHistogram {
 public:
  /// bin_ns: bin width, ns (> 0); range_ns: first value of the overflow bin, ns
  /// (a positive multiple of bin_ns). Throws std::invalid_argument otherwise.
  LatencyHistogram(std::int64_t bin_ns, std::int64_t range_ns);

  /// Adds one duration, ns; negative values count in the first bin (and in negative_count()).
  void record(std::int64_t ns) noexcept {
    ++count_;
    if (ns < 0) {
      ++negative_;
      ns = 0;
    }
    if (ns > max_) max_ = ns;
    const std::int64_t bin =
        ns >= range_ns_ ? static_cast<std::int64_t>(bins_.size()) - 1 : ns / bin_ns_;
    ++bins_[static_cast<std::size_t>(bin)];
  }
  void reset() noexcept;

  /// Lower edge of the bin holding the nearest-rank p-quantile, ns; p in (0, 1].
  /// range_ns() when it lies in the overflow bin; 0 with no samples.
  [[nodiscard]] std::int64_t percentile(double p) const noexcept;
  [[nodiscard]] std::int64_t max() const noexcept { return max_; }
  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] std::uint64_t overflow_count() const noexcept { return bins_.back(); }
  [[nodiscard]] std::uint64_t negative_count() const noexcept { return negative_; }
  [[nodiscard]] std::int64_t bin_ns() const noexcept { return bin_ns_; }
  [[nodiscard]] std::int64_t range_ns() const noexcept { return range_ns_; }

 private:
  std::int64_t bin_ns_;
  std::int64_t range_ns_;
  std::vector<std::uint64_t> bins_;  ///< range_ns / bin_ns bins and the overflow bin
  std::uint64_t count_ = 0;
  std::uint64_t negative_ = 0;
  std::int64_t max_ = 0;
};

/// One process setting: what was asked for and whether it took effect.
struct RtSetting {
  std::string name;  ///< e.g. "scheduling"
  bool requested = false;
  bool applied = false;
  std::string detail;  ///< what took effect, or why not (with the errno text)
};

/// The settings prepare() tried, in a fixed order, and the kernel it ran on.
struct RtReport {
  enum Index : std::size_t { kScheduling, kAffinity, kMemoryLock, kStackPrefault, kCount };
  std::array<RtSetting, kCount> settings;
  std::string kernel;       ///< uname release and version
  bool preempt_rt = false;  ///< /sys/kernel/realtime reads 1
  bool prepared = false;
};

/// Prints the kernel and each setting of `report` (applied or not, and why). Setup code.
void print_report(std::ostream& out, const RtReport& report);

/// Counters and histograms of a run.
struct LatencyStats {
  LatencyStats(std::int64_t bin_ns, std::int64_t range_ns)
      : receive_to_send(bin_ns, range_ns), inter_arrival(bin_ns, range_ns) {}

  LatencyHistogram receive_to_send;  ///< sample.receive_time_ns to just after send, ns
  LatencyHistogram inter_arrival;    ///< between consecutive samples' receive_time_ns, ns
  std::uint64_t steps = 0;           ///< client_step calls
  std::uint64_t samples = 0;         ///< decoded samples (handler calls)
  std::uint64_t replies = 0;         ///< commands sent successfully
  std::uint64_t send_failures = 0;
  std::uint64_t overruns = 0;  ///< replies later than the cycle budget
  std::uint64_t timeouts = 0;
  std::uint64_t corrupt = 0;
  std::uint64_t transport_errors = 0;
  std::array<std::uint64_t, static_cast<std::size_t>(CycleStatus::kCount)> status{};
  std::array<std::uint64_t, 3> tier{};  ///< by StatusTier (ok, degraded, failed)

  void reset() noexcept;
  /// Table of the settings that took effect, the counters and both
  /// histograms (median, p99, p99.9, max in microseconds). Setup code.
  void print(std::ostream& out, const RtReport& report, std::int64_t cycle_budget_ns) const;
};

/// Why run() returned.
enum class RunEnd : std::uint8_t {
  kStopRequested,   ///< the stop flag was set
  kSampleLimit,     ///< max_samples samples were handled
  kTimeoutLimit,    ///< max_consecutive_timeouts receives in a row timed out
  kTransportError,  ///< the connection reported ReceiveResult::kError
};
std::string_view message(RunEnd e) noexcept;

/// When run() stops; checked before every client_step.
struct StopCondition {
  std::uint64_t max_samples = 0;               ///< samples handled in this run; 0 = no limit
  std::uint64_t max_consecutive_timeouts = 0;  ///< 0 = no limit
  const std::atomic<bool>* stop = nullptr;     ///< set from another thread or a signal handler
};

/// The client loop under real-time settings. Construct and prepare() on the
/// thread that will call run() (scheduling, affinity and the stack prefault
/// apply to the calling thread).
class RtRunner {
 public:
  /// Validates the options (std::invalid_argument naming the field and value)
  /// and allocates the histograms.
  explicit RtRunner(const RtOptions& options, ClockFn clock = &monotonic_now_ns);

  /// Applies each setting and records whether it took effect; never aborts for
  /// lack of permission (it runs best-effort and says so in the report).
  const RtReport& prepare();

  /// Loops on client_step until `stop` says so. Noexcept and allocation-free.
  template <int N>
  RunEnd run(ClientConnection<N>& connection, CycleHandler<N>& handler,
             const StopCondition& stop) noexcept;

  [[nodiscard]] const RtOptions& options() const noexcept { return options_; }
  [[nodiscard]] const RtReport& report() const noexcept { return report_; }
  [[nodiscard]] const LatencyStats& stats() const noexcept { return stats_; }
  /// Clears the statistics (the next sample starts a new inter-arrival series).
  void reset_stats() noexcept {
    stats_.reset();
    have_last_receive_ = false;
  }
  /// stats().print with this runner's report and budget.
  void print(std::ostream& out) const;

 private:
  RtOptions options_;
  ClockFn clock_;
  RtReport report_;
  LatencyStats stats_;
  SessionState session_ = SessionState::kIdle;
  std::int64_t last_receive_ns_ = 0;
  bool have_last_receive_ = false;
};

namespace detail {
/// Forwards to the real connection and measures around it.
template <int N>
class TimedConnection final : public ClientConnection<N> {
 public:
  TimedConnection(ClientConnection<N>& inner, ClockFn clock, std::int64_t budget_ns,
                  LatencyStats& stats, std::int64_t& last_receive_ns, bool& have_last) noexcept
      : inner_(inner),
        clock_(clock),
        budget_ns_(budget_ns),
        stats_(stats),
        last_receive_ns_(last_receive_ns),
        have_last_(have_last) {}

  ReceiveResult receive(RobotSample<N>& sample, std::int64_t timeout_ns) noexcept override {
    const ReceiveResult r = inner_.receive(sample, timeout_ns);
    if (r == ReceiveResult::kSample) {
      receive_ns_ = sample.receive_time_ns;
      if (have_last_) stats_.inter_arrival.record(receive_ns_ - last_receive_ns_);
      last_receive_ns_ = receive_ns_;
      have_last_ = true;
    }
    return r;
  }

  bool send(const RobotCommand<N>& command) noexcept override {
    const bool ok = inner_.send(command);
    const std::int64_t latency = clock_() - receive_ns_;
    if (!ok) {
      ++stats_.send_failures;
      return false;
    }
    ++stats_.replies;
    stats_.receive_to_send.record(latency);
    if (latency > budget_ns_) ++stats_.overruns;
    return true;
  }

 private:
  ClientConnection<N>& inner_;
  ClockFn clock_;
  std::int64_t budget_ns_;
  LatencyStats& stats_;
  std::int64_t& last_receive_ns_;
  bool& have_last_;
  std::int64_t receive_ns_ = 0;
};
}  // namespace detail

template <int N>
RunEnd RtRunner::run(ClientConnection<N>& connection, CycleHandler<N>& handler,
                     const StopCondition& stop) noexcept {
  detail::TimedConnection<N> timed(connection, clock_, options_.cycle_budget_ns, stats_,
                                   last_receive_ns_, have_last_receive_);
  std::uint64_t samples = 0;
  std::uint64_t consecutive_timeouts = 0;
  for (;;) {
    if (stop.stop != nullptr && stop.stop->load(std::memory_order_relaxed)) {
      return RunEnd::kStopRequested;
    }
    if (stop.max_samples != 0 && samples >= stop.max_samples) return RunEnd::kSampleLimit;
    if (stop.max_consecutive_timeouts != 0 &&
        consecutive_timeouts >= stop.max_consecutive_timeouts) {
      return RunEnd::kTimeoutLimit;
    }
    const StepResult r = client_step(timed, handler, session_, options_.receive_timeout_ns);
    ++stats_.steps;
    switch (r.received) {
      case ReceiveResult::kSample: {
        ++samples;
        ++stats_.samples;
        consecutive_timeouts = 0;
        ++stats_.status[static_cast<std::size_t>(r.status)];
        ++stats_.tier[static_cast<std::size_t>(tier(r.status))];
        break;
      }
      case ReceiveResult::kTimeout:
        ++stats_.timeouts;
        ++consecutive_timeouts;
        break;
      case ReceiveResult::kCorrupt:
        ++stats_.corrupt;
        break;
      case ReceiveResult::kError:
        ++stats_.transport_errors;
        return RunEnd::kTransportError;
    }
  }
}

}  // namespace hitflux::port

// Setup half of the RT runner: option checks, the process settings and the
// statistics table. Nothing here runs inside the cycle except
// LatencyHistogram::record (inline in the header).
#include "hitflux/port/rt_runner.hpp"
#include "hitflux/setup_error.hpp"

#include <alloca.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/utsname.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace hitflux::port {

namespace {

std::string errno_text(int err) {
  char buf[128] = {};
  // GNU strerror_r returns the message (maybe not in buf).
  return std::string(strerror_r(err, buf, sizeof buf));
}

void require(bool ok, const char* field, const std::string& value, const char* rule) {
  if (!ok) {
    throw_invalid_argument(std::string("RtOptions::") + field + " = " + value + ": " + rule);
  }
}

// Touches `bytes` of stack below the caller's frame, one write per page, so
// later cycles find those pages resident (and locked, after mlockall).
[[gnu::noinline]] void touch_stack(std::size_t bytes) {
  auto* p = static_cast<volatile unsigned char*>(alloca(bytes));
  const std::size_t page = 4096;
  for (std::size_t i = 0; i < bytes; i += page) p[i] = 0;
  p[bytes - 1] = 0;
}

std::string microseconds(std::int64_t ns) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << static_cast<double>(ns) / 1000.0;
  return s.str();
}

}  // namespace

LatencyHistogram::LatencyHistogram(std::int64_t bin_ns, std::int64_t range_ns)
    : bin_ns_(bin_ns), range_ns_(range_ns) {
  require(bin_ns > 0, "histogram_bin_ns", std::to_string(bin_ns), "must be positive");
  require(
      range_ns > 0 && range_ns % bin_ns == 0, "histogram_range_ns", std::to_string(range_ns),
      ("must be a positive multiple of histogram_bin_ns (" + std::to_string(bin_ns) + ")").c_str());
  require(range_ns / bin_ns <= 100'000'000, "histogram_range_ns", std::to_string(range_ns),
          "more than 1e8 bins");
  bins_.assign(static_cast<std::size_t>(range_ns / bin_ns) + 1, 0);
}

void LatencyHistogram::reset() noexcept {
  for (auto& b : bins_) b = 0;
  count_ = 0;
  negative_ = 0;
  max_ = 0;
}

std::int64_t LatencyHistogram::percentile(double p) const noexcept {
  if (count_ == 0) return 0;
  if (!(p > 0.0)) p = 0.0;
  if (p > 1.0) p = 1.0;
  // The relative shave keeps p * count that is an integer in decimal (0.999 * 1000) from
  // rounding up past it in binary.
  const double x = p * static_cast<double>(count_);
  auto rank = static_cast<std::uint64_t>(std::ceil(x - x * 1e-12));
  if (rank < 1) rank = 1;
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i + 1 < bins_.size(); ++i) {
    seen += bins_[i];
    if (seen >= rank) return static_cast<std::int64_t>(i) * bin_ns_;
  }
  return range_ns_;
}

void LatencyStats::reset() noexcept {
  receive_to_send.reset();
  inter_arrival.reset();
  steps = samples = replies = send_failures = overruns = 0;
  timeouts = corrupt = transport_errors = 0;
  status.fill(0);
  tier.fill(0);
}

void print_report(std::ostream& out, const RtReport& report) {
  out << "RT settings (kernel " << report.kernel
      << (report.preempt_rt ? ", PREEMPT_RT" : ", not PREEMPT_RT") << ")\n";
  if (!report.prepared) out << "  prepare() was not called: no settings applied\n";
  for (const RtSetting& s : report.settings) {
    if (s.name.empty()) continue;
    out << "  " << std::left << std::setw(15) << s.name << std::setw(12)
        << (!s.requested ? "not asked"
            : s.applied  ? "applied"
                         : "NOT applied")
        << s.detail << "\n";
  }
}

void LatencyStats::print(std::ostream& out, const RtReport& report,
                         std::int64_t cycle_budget_ns) const {
  print_report(out, report);
  out << "cycles: " << steps << " steps, " << samples << " samples, " << replies << " replies, "
      << send_failures << " send failures, " << timeouts << " timeouts, " << corrupt << " corrupt, "
      << transport_errors << " transport errors\n";
  out << "overruns (receive-to-send > " << microseconds(cycle_budget_ns) << " us): " << overruns
      << "\n";
  out << "cycle statuses: " << tier[0] << " ok, " << tier[1] << " degraded, " << tier[2]
      << " failed\n";
  for (std::size_t i = 0; i < status.size(); ++i) {
    if (status[i] == 0) continue;
    out << "  " << std::setw(10) << std::right << status[i] << "  "
        << message(static_cast<CycleStatus>(i)) << "\n";
  }
  const auto row = [&out](const char* name, const LatencyHistogram& h) {
    const auto cell = [&h](std::int64_t ns) {
      return ns >= h.range_ns() && h.overflow_count() > 0 ? ">=" + microseconds(h.range_ns())
                                                          : microseconds(ns);
    };
    out << "  " << std::left << std::setw(17) << name << std::right << std::setw(10) << h.count()
        << std::setw(12) << cell(h.percentile(0.5)) << std::setw(12) << cell(h.percentile(0.99))
        << std::setw(12) << cell(h.percentile(0.999)) << std::setw(12) << microseconds(h.max())
        << std::setw(10) << h.overflow_count() << "\n";
  };
  out << "latency, us (resolution " << microseconds(receive_to_send.bin_ns())
      << " us, nearest-rank bin lower edges; max exact)\n";
  out << "  " << std::left << std::setw(17) << "" << std::right << std::setw(10) << "count"
      << std::setw(12) << "median" << std::setw(12) << "p99" << std::setw(12) << "p99.9"
      << std::setw(12) << "max" << std::setw(10) << "overflow"
      << "\n";
  row("receive-to-send", receive_to_send);
  row("inter-arrival", inter_arrival);
}

std::string_view message(RunEnd e) noexcept {
  switch (e) {
    case RunEnd::kStopRequested:
      return "stop requested";
    case RunEnd::kSampleLimit:
      return "sample limit reached";
    case RunEnd::kTimeoutLimit:
      return "too many consecutive receive timeouts";
    case RunEnd::kTransportError:
      return "the connection failed";
  }
  return "unknown end";
}

RtRunner::RtRunner(const RtOptions& options, ClockFn clock)
    : options_(options),
      clock_(clock),
      stats_(options.histogram_bin_ns, options.histogram_range_ns) {
  require(options.fifo_priority >= 0, "fifo_priority", std::to_string(options.fifo_priority),
          "must be 0 (leave the policy) or a SCHED_FIFO priority");
  require(options.cpu >= -1, "cpu", std::to_string(options.cpu),
          "must be -1 (no affinity) or a CPU number");
  require(options.receive_timeout_ns > 0, "receive_timeout_ns",
          std::to_string(options.receive_timeout_ns), "must be positive");
  require(options.cycle_budget_ns > 0, "cycle_budget_ns", std::to_string(options.cycle_budget_ns),
          "must be positive");
  require(clock != nullptr, "clock", "null", "a clock function is required");
  report_.settings[RtReport::kScheduling].name = "scheduling";
  report_.settings[RtReport::kAffinity].name = "CPU affinity";
  report_.settings[RtReport::kMemoryLock].name = "memory lock";
  report_.settings[RtReport::kStackPrefault].name = "stack prefault";
  for (RtSetting& s : report_.settings) s.detail = "not asked for";
}

const RtReport& RtRunner::prepare() {
  utsname u{};
  if (uname(&u) == 0) report_.kernel = std::string(u.release) + " " + u.version;
  {
    std::ifstream rt("/sys/kernel/realtime");
    int flag = 0;
    report_.preempt_rt = static_cast<bool>(rt >> flag) && flag == 1;
  }

  // Memory first, so the stack prefault below lands in locked memory.
  RtSetting& lock = report_.settings[RtReport::kMemoryLock];
  lock.requested = options_.lock_memory;
  if (options_.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      lock.applied = true;
      lock.detail = "mlockall(MCL_CURRENT | MCL_FUTURE)";
    } else {
      const int err = errno;
      lock.detail = "mlockall refused (" + errno_text(err) +
                    "): pages may fault in the cycle (raise RLIMIT_MEMLOCK or run with "
                    "CAP_IPC_LOCK)";
    }
  }

  RtSetting& sched = report_.settings[RtReport::kScheduling];
  sched.requested = options_.fifo_priority != 0;
  if (sched.requested) {
    sched_param param{};
    param.sched_priority = options_.fifo_priority;
    const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    const std::string what = "SCHED_FIFO priority " + std::to_string(options_.fifo_priority);
    if (err == 0) {
      sched.applied = true;
      sched.detail = what;
    } else {
      sched.detail = what + " refused (" + errno_text(err) + "): running best-effort";
      if (err == EINVAL) {
        sched.detail += " (valid priorities " + std::to_string(sched_get_priority_min(SCHED_FIFO)) +
                        " to " + std::to_string(sched_get_priority_max(SCHED_FIFO)) + ")";
      }
    }
  } else {
    sched.detail = "policy left as it is";
  }

  RtSetting& affinity = report_.settings[RtReport::kAffinity];
  affinity.requested = options_.cpu >= 0;
  if (affinity.requested) {
    const std::string what = "CPU " + std::to_string(options_.cpu);
    const auto ncpu = static_cast<std::size_t>(options_.cpu) + 1;
    cpu_set_t* set = CPU_ALLOC(ncpu);
    if (set == nullptr) {
      affinity.detail = what + " refused (out of memory for the CPU set): affinity unchanged";
    } else {
      const std::size_t size = CPU_ALLOC_SIZE(ncpu);
      CPU_ZERO_S(size, set);
      CPU_SET_S(static_cast<std::size_t>(options_.cpu), size, set);
      const int err = pthread_setaffinity_np(pthread_self(), size, set);
      CPU_FREE(set);
      if (err == 0) {
        affinity.applied = true;
        affinity.detail = what;
      } else {
        affinity.detail = what + " refused (" + errno_text(err) + "): affinity unchanged";
      }
    }
  } else {
    affinity.detail = "affinity left as it is";
  }

  RtSetting& stack = report_.settings[RtReport::kStackPrefault];
  stack.requested = options_.stack_prefault_bytes > 0;
  if (stack.requested) {
    const std::string what = std::to_string(options_.stack_prefault_bytes) + " bytes";
    pthread_attr_t attr;
    std::size_t stack_size = 0;
    if (pthread_getattr_np(pthread_self(), &attr) == 0) {
      void* addr = nullptr;
      if (pthread_attr_getstack(&attr, &addr, &stack_size) != 0) stack_size = 0;
      pthread_attr_destroy(&attr);
    }
    // Keep 64 KiB for the frames above and the ones this call makes.
    const std::size_t margin = std::size_t{64} * 1024;
    if (stack_size <= margin || options_.stack_prefault_bytes > stack_size - margin) {
      stack.detail = what + " refused (the thread's stack is " + std::to_string(stack_size) +
                     " bytes; at most that minus 64 KiB)";
    } else {
      touch_stack(options_.stack_prefault_bytes);
      stack.applied = true;
      stack.detail = what + " touched";
    }
  }
  report_.prepared = true;
  return report_;
}

void RtRunner::print(std::ostream& out) const {
  stats_.print(out, report_, options_.cycle_budget_ns);
}

}  // namespace hitflux::port

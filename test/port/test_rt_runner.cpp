// RT runner: histogram percentiles against a sort of the same samples, the
// loop driven by a scripted in-process connection on a fake clock (handler
// once per sample, replies per the receive multiplier, counters, latencies),
// options the kernel refuses reported while the run still works.
#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "hitflux/port/rt_runner.hpp"
#include "port/rt_test_support.hpp"

namespace {

using hitflux::port::ClientCommandMode;
using hitflux::port::CycleStatus;
using hitflux::port::LatencyHistogram;
using hitflux::port::ReceiveResult;
using hitflux::port::RtOptions;
using hitflux::port::RtReport;
using hitflux::port::RtRunner;
using hitflux::port::RunEnd;
using hitflux::port::SessionState;
using hitflux::port::StopCondition;
using hitflux::port::test::CountingHandler;
using hitflux::port::test::ScriptedConnection;
using hitflux::port::test::ScriptEvent;

constexpr int kN = 7;

// Deterministic pseudo-random stream (64-bit LCG, high bits).
struct Lcg {
  std::uint64_t state;
  std::uint64_t next() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return state >> 33;
  }
};

// Nearest rank ceil(num/den * n) in integers, then the lower edge of its bin.
std::int64_t brute_percentile(std::vector<std::int64_t> v, std::uint64_t num, std::uint64_t den,
                              std::int64_t bin, std::int64_t range) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::uint64_t n = v.size();
  std::uint64_t rank = (num * n + den - 1) / den;
  if (rank < 1) rank = 1;
  std::int64_t x = std::max<std::int64_t>(v[rank - 1], 0);
  if (x >= range) return range;
  return x / bin * bin;
}

void check_against_sort(const LatencyHistogram& h, const std::vector<std::int64_t>& v) {
  const std::int64_t bin = h.bin_ns();
  const std::int64_t range = h.range_ns();
  REQUIRE(h.count() == v.size());
  CHECK(h.percentile(0.5) == brute_percentile(v, 1, 2, bin, range));
  CHECK(h.percentile(0.9) == brute_percentile(v, 9, 10, bin, range));
  CHECK(h.percentile(0.7) == brute_percentile(v, 7, 10, bin, range));
  CHECK(h.percentile(0.99) == brute_percentile(v, 99, 100, bin, range));
  CHECK(h.percentile(0.999) == brute_percentile(v, 999, 1000, bin, range));
  CHECK(h.percentile(1.0) == brute_percentile(v, 1, 1, bin, range));
  if (!v.empty()) {
    CHECK(h.max() == std::max<std::int64_t>(0, *std::max_element(v.begin(), v.end())));
    CHECK(h.overflow_count() ==
          static_cast<std::uint64_t>(
              std::count_if(v.begin(), v.end(), [&](std::int64_t x) { return x >= range; })));
  }
}

}  // namespace

TEST_CASE("histogram percentiles equal a sort of the same samples") {
  struct Case {
    std::int64_t bin, range;
    std::size_t n;
    std::uint64_t seed;
  };
  const Case cases[] = {{1'000, 20'000'000, 1, 1},       {1'000, 20'000'000, 2, 2},
                        {1'000, 20'000'000, 1000, 3},    {1'000, 20'000'000, 10'007, 4},
                        {10'000, 5'000'000, 100'000, 5}, {250, 1'000'000, 999, 6},
                        {1'000, 20'000'000, 10, 7}};
  for (const Case& c : cases) {
    CAPTURE(c.n);
    CAPTURE(c.bin);
    LatencyHistogram h(c.bin, c.range);
    Lcg rng{c.seed};
    std::vector<std::int64_t> v;
    for (std::size_t i = 0; i < c.n; ++i) {
      const std::uint64_t r = rng.next();
      std::int64_t x = 0;
      if (r % 100 == 0) {
        x = static_cast<std::int64_t>(rng.next() % 30'000'000);  // spikes, some past the range
      } else if (r % 997 == 1) {
        x = -static_cast<std::int64_t>(rng.next() % 1000);  // a clock going backwards
      } else {
        x = 20'000 + static_cast<std::int64_t>(rng.next() % 300'000);
      }
      v.push_back(x);
      h.record(x);
    }
    check_against_sort(h, v);
    CHECK(h.negative_count() == static_cast<std::uint64_t>(std::count_if(
                                    v.begin(), v.end(), [](std::int64_t x) { return x < 0; })));
  }
}

TEST_CASE("histogram edges: bin boundaries, overflow and reset") {
  LatencyHistogram h(1'000, 10'000);
  CHECK(h.percentile(0.5) == 0);  // empty
  h.record(999);
  h.record(1'000);
  h.record(9'999);
  h.record(10'000);
  CHECK(h.percentile(0.25) == 0);
  CHECK(h.percentile(0.5) == 1'000);
  CHECK(h.percentile(0.75) == 9'000);
  CHECK(h.percentile(1.0) == 10'000);
  CHECK(h.overflow_count() == 1);
  CHECK(h.max() == 10'000);
  h.reset();
  CHECK(h.count() == 0);
  CHECK(h.max() == 0);
  CHECK(h.overflow_count() == 0);
}

// Built with HITFLUX_RT_NO_EXCEPTIONS the runner library reports a refusal on stderr and aborts
// (hitflux/setup_error.hpp) instead of throwing; the refusals are checked in the normal build.
#if defined(HITFLUX_RT_NO_EXCEPTIONS_BUILD)
constexpr bool kRefusalsThrow = false;
#else
constexpr bool kRefusalsThrow = true;
#endif

TEST_CASE("invalid histogram or runner options throw naming the field and value" *
          doctest::skip(!kRefusalsThrow)) {
  const auto message_of = [](const RtOptions& o) {
    try {
      RtRunner r(o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  RtOptions o;
  o.histogram_bin_ns = 0;
  CHECK(message_of(o).find("histogram_bin_ns = 0") != std::string::npos);
  o = RtOptions{};
  o.histogram_range_ns = 1'500;
  CHECK(message_of(o).find("histogram_range_ns = 1500") != std::string::npos);
  o = RtOptions{};
  o.fifo_priority = -3;
  CHECK(message_of(o).find("fifo_priority = -3") != std::string::npos);
  o = RtOptions{};
  o.cpu = -2;
  CHECK(message_of(o).find("cpu = -2") != std::string::npos);
  o = RtOptions{};
  o.receive_timeout_ns = 0;
  CHECK(message_of(o).find("receive_timeout_ns = 0") != std::string::npos);
  o = RtOptions{};
  o.cycle_budget_ns = -1;
  CHECK(message_of(o).find("cycle_budget_ns = -1") != std::string::npos);
  CHECK(message_of(RtOptions{}).empty());
}

namespace {

struct Expected {
  std::size_t samples = 0, timeouts = 0, corrupt = 0;
  std::vector<std::uint32_t> sent;
  std::vector<std::int64_t> latency, inter_arrival;
  std::vector<std::size_t> status =
      std::vector<std::size_t>(static_cast<std::size_t>(CycleStatus::kCount), 0);
  std::size_t tier[3] = {0, 0, 0};
  std::size_t overruns = 0;
  std::size_t session_changes = 0;
};

// A session through IDLE, monitoring and commanding (receive multiplier 1,
// then 3), with timeouts and corrupt datagrams in between.
std::vector<ScriptEvent> make_script() {
  std::vector<ScriptEvent> s;
  std::uint32_t seq = 0;
  const auto add = [&](SessionState state, std::uint8_t mult, int count) {
    for (int k = 0; k < count; ++k) {
      const std::size_t i = s.size();
      ScriptEvent e;
      if (i % 37 == 36) {
        e.result = ReceiveResult::kTimeout;
        e.gap_ns = 100'000'000;
      } else if (i % 53 == 52) {
        e.result = ReceiveResult::kCorrupt;
        e.gap_ns = 1'000'000;
      } else {
        e.session = state;
        e.receive_multiplier = mult;
        e.sequence = seq++;
        e.gap_ns = 1'000'000 + static_cast<std::int64_t>(i % 5) * 13'000;
        e.reply_ns = 50'000 + static_cast<std::int64_t>((i * 7919) % 600) * 1'000;
      }
      s.push_back(e);
    }
  };
  add(SessionState::kIdle, 1, 10);
  add(SessionState::kMonitoringReady, 1, 20);
  add(SessionState::kCommandingWait, 1, 5);
  add(SessionState::kCommandingActive, 1, 300);
  add(SessionState::kCommandingActive, 3, 60);
  return s;
}

Expected expect(const std::vector<ScriptEvent>& script, std::int64_t budget_ns) {
  Expected x;
  std::int64_t t = 0;
  std::int64_t last_receive = 0;
  bool have_last = false;
  SessionState session = SessionState::kIdle;
  for (const ScriptEvent& e : script) {
    t += e.gap_ns;
    if (e.result == ReceiveResult::kTimeout) {
      ++x.timeouts;
      continue;
    }
    if (e.result == ReceiveResult::kCorrupt) {
      ++x.corrupt;
      continue;
    }
    ++x.samples;
    if (have_last) x.inter_arrival.push_back(t - last_receive);
    last_receive = t;
    have_last = true;
    if (e.session != session) {
      ++x.session_changes;
      session = e.session;
    }
    const CycleStatus st = hitflux::port::test::scripted_status(e.sequence);
    ++x.status[static_cast<std::size_t>(st)];
    ++x.tier[static_cast<std::size_t>(hitflux::port::tier(st))];
    if (e.session != SessionState::kIdle && e.sequence % e.receive_multiplier == 0) {
      x.sent.push_back(e.sequence);
      x.latency.push_back(e.reply_ns);
      if (e.reply_ns > budget_ns) ++x.overruns;
      t += e.reply_ns;
    }
  }
  return x;
}

}  // namespace

TEST_CASE("runner: handler once per sample, replies per receive multiplier, counters, latencies") {
  const std::vector<ScriptEvent> script = make_script();
  RtOptions o;
  o.cycle_budget_ns = 500'000;
  o.receive_timeout_ns = 2'000'000;
  const Expected x = expect(script, o.cycle_budget_ns);
  REQUIRE(x.overruns > 0);
  REQUIRE(x.timeouts > 0);
  REQUIRE(x.corrupt > 0);

  hitflux::port::test::g_fake_now_ns = 0;
  RtRunner runner(o, &hitflux::port::test::fake_now_ns);
  ScriptedConnection<kN> connection(script);
  CountingHandler<kN> handler;
  const RunEnd end = runner.run<kN>(connection, handler, StopCondition{});

  CHECK(end == RunEnd::kTransportError);  // past the end of the script
  const auto& s = runner.stats();
  CHECK(s.steps == script.size() + 1);
  CHECK(s.samples == x.samples);
  CHECK(handler.cycles == x.samples);
  CHECK(handler.session_changes == x.session_changes);
  CHECK(handler.last_to == SessionState::kCommandingActive);
  CHECK(s.timeouts == x.timeouts);
  CHECK(s.corrupt == x.corrupt);
  CHECK(s.transport_errors == 1);
  CHECK(connection.last_timeout_ns() == o.receive_timeout_ns);
  CHECK(connection.sent_sequences() == x.sent);
  CHECK(connection.wrong_position() == 0);
  CHECK(s.replies == x.sent.size());
  CHECK(s.send_failures == 0);
  CHECK(s.overruns == x.overruns);
  for (std::size_t i = 0; i < x.status.size(); ++i) {
    CAPTURE(i);
    CHECK(s.status[i] == x.status[i]);
  }
  for (std::size_t i = 0; i < 3; ++i) CHECK(s.tier[i] == x.tier[i]);
  check_against_sort(s.receive_to_send, x.latency);
  check_against_sort(s.inter_arrival, x.inter_arrival);

  std::ostringstream table;
  runner.print(table);
  CHECK(table.str().find("overruns (receive-to-send > 500.0 us): " + std::to_string(x.overruns)) !=
        std::string::npos);
  CHECK(table.str().find("prepare() was not called") != std::string::npos);
}

TEST_CASE("runner stops on the sample limit, the timeout limit and the stop flag") {
  hitflux::port::test::g_fake_now_ns = 0;
  std::vector<ScriptEvent> script(50);
  for (std::uint32_t i = 0; i < 50; ++i) script[i].sequence = i;
  for (std::size_t i = 20; i < 30; ++i) script[i].result = ReceiveResult::kTimeout;
  RtRunner runner(RtOptions{}, &hitflux::port::test::fake_now_ns);
  ScriptedConnection<kN> connection(script);
  CountingHandler<kN> handler;

  StopCondition stop;
  stop.max_samples = 15;
  CHECK(runner.run<kN>(connection, handler, stop) == RunEnd::kSampleLimit);
  CHECK(handler.cycles == 15);
  stop.max_samples = 0;
  stop.max_consecutive_timeouts = 4;
  CHECK(runner.run<kN>(connection, handler, stop) == RunEnd::kTimeoutLimit);
  CHECK(handler.cycles == 20);
  CHECK(runner.stats().timeouts == 4);

  std::atomic<bool> flag{true};
  stop.stop = &flag;
  CHECK(runner.run<kN>(connection, handler, stop) == RunEnd::kStopRequested);
  CHECK(runner.stats().steps == 24);
  flag = false;
  stop.max_consecutive_timeouts = 0;
  CHECK(runner.run<kN>(connection, handler, stop) == RunEnd::kTransportError);
  CHECK(handler.cycles == 40);
  CHECK(runner.stats().timeouts == 10);
  runner.reset_stats();
  CHECK(runner.stats().steps == 0);
  CHECK(runner.stats().receive_to_send.count() == 0);
}

TEST_CASE("settings the kernel refuses are reported as not applied and the run still works") {
  RtOptions o;
  o.fifo_priority = 200;  // SCHED_FIFO allows 1 to 99
  o.cpu = 4095;           // no such CPU here
  o.stack_prefault_bytes = std::size_t{1} << 40;
  RtRunner runner(o);
  const RtReport& report = runner.prepare();
  CHECK(report.prepared);
  const auto& sched = report.settings[RtReport::kScheduling];
  CHECK(sched.requested);
  CHECK_FALSE(sched.applied);
  CHECK(sched.detail.find("SCHED_FIFO priority 200 refused (") != std::string::npos);
  CHECK(sched.detail.find("running best-effort") != std::string::npos);
  const auto& affinity = report.settings[RtReport::kAffinity];
  CHECK(affinity.requested);
  CHECK_FALSE(affinity.applied);
  CHECK(affinity.detail.find("CPU 4095 refused (") != std::string::npos);
  const auto& stack = report.settings[RtReport::kStackPrefault];
  CHECK(stack.requested);
  CHECK_FALSE(stack.applied);
  CHECK(stack.detail.find("refused") != std::string::npos);
  const auto& lock = report.settings[RtReport::kMemoryLock];
  CHECK_FALSE(lock.requested);
  CHECK_FALSE(lock.applied);
  CHECK_FALSE(report.kernel.empty());

  std::vector<ScriptEvent> script(100);
  for (std::uint32_t i = 0; i < 100; ++i) script[i].sequence = i;
  ScriptedConnection<kN> connection(script, /*real_clock=*/true);
  CountingHandler<kN> handler;
  CHECK(runner.run<kN>(connection, handler, StopCondition{}) == RunEnd::kTransportError);
  CHECK(handler.cycles == 100);
  CHECK(runner.stats().replies == 100);
  CHECK(runner.stats().receive_to_send.count() == 100);
  CHECK(runner.stats().inter_arrival.count() == 99);

  std::ostringstream table;
  runner.print(table);
  const std::string t = table.str();
  CHECK(t.find("NOT applied") != std::string::npos);
  CHECK(t.find("SCHED_FIFO priority 200 refused") != std::string::npos);
  CHECK(t.find("receive-to-send") != std::string::npos);
  MESSAGE(t);
}

TEST_CASE("a stack prefault within the stack is applied") {
  RtOptions o;
  o.stack_prefault_bytes = 256 * 1024;
  RtRunner runner(o);
  const auto& stack = runner.prepare().settings[RtReport::kStackPrefault];
  CHECK(stack.applied);
  CHECK(stack.detail == "262144 bytes touched");
}

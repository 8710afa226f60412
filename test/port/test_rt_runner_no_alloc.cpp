// The runner's cycle allocates nothing after prepare(): the global operator
// new is counted over run() of 10,000 cycles (own executable, as it replaces
// operator new).
#include <doctest/doctest.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <vector>

#include "hitflux/port/rt_runner.hpp"
#include "port/rt_test_support.hpp"
#include "support/allocation_counter.hpp"

TEST_CASE("run() of 10,000 cycles allocates nothing after prepare()") {
  using namespace hitflux::port;
  constexpr int kN = 7;
  std::vector<test::ScriptEvent> script(10'300);
  for (std::uint32_t i = 0; i < script.size(); ++i) {
    script[i].sequence = i;
    script[i].session = i < 30 ? SessionState::kMonitoringReady : SessionState::kCommandingActive;
    script[i].receive_multiplier = i < 5000 ? 1 : 2;
    if (i % 97 == 96) script[i].result = ReceiveResult::kTimeout;
    if (i % 101 == 100) script[i].result = ReceiveResult::kCorrupt;
  }
  RtOptions o;
  o.lock_memory = true;  // best-effort: reported either way
  o.stack_prefault_bytes = 512 * 1024;
  RtRunner runner(o);
  runner.prepare();
  test::ScriptedConnection<kN> connection(script, /*real_clock=*/true, /*record_sent=*/false);
  test::CountingHandler<kN> handler;
  StopCondition stop;
  stop.max_samples = 10'000;

  const long before = hitflux::test::allocation_count();
  const RunEnd end = runner.run<kN>(connection, handler, stop);
  const long during = hitflux::test::allocation_count() - before;

  CHECK(end == RunEnd::kSampleLimit);
  CHECK(handler.cycles == 10'000);
  CHECK(runner.stats().replies > 5'000);
  CHECK(during == 0);

  // The counter sees allocations (so a zero above means something).
  auto* probe = new std::vector<int>(3);
  CHECK(hitflux::test::allocation_count() > before);
  delete probe;
}

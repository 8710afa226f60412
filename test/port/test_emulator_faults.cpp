// Fault injection on the virtual link: each fault happens at the rate or the
// cycle asked for (counted from the trace), connection quality follows the
// documented window rule under 1 % / 10 % loss and bursts (recomputed here
// from the injected losses), and the same seed gives the same trace.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <memory>

#include "emulator_test_support.hpp"
#include "hitflux/port/emulator.hpp"
#include "hitflux/port/fault_injection.hpp"
#include "hitflux/port/virtual_link.hpp"

using namespace hitflux::port;
using hitflux::port::test::kN;
using hitflux::port::test::ScriptedHandler;

namespace {

struct Run {
  KinematicPlant<kN> plant;
  RobotEmulator<kN> robot{plant};
  ScriptedHandler handler;
  std::unique_ptr<FaultInjector> faults;
  std::unique_ptr<VirtualSession<kN>> session;

  Run(const FaultPlan& plan, int cycles, EmulatorConfig<kN> cfg = {}) {
    robot.configure(cfg);
    faults = std::make_unique<FaultInjector>(plan);
    session =
        std::make_unique<VirtualSession<kN>>(robot, handler, VirtualLinkConfig{}, faults.get());
    session->run(cycles);
  }
  const std::vector<TraceEntry<kN>>& trace() const { return session->trace(); }
};

int count_bits(const std::vector<TraceEntry<kN>>& t, std::uint16_t bit, bool reply_side) {
  int n = 0;
  for (const auto& e : t) n += ((reply_side ? e.reply_faults : e.sample_faults) & bit) ? 1 : 0;
  return n;
}

bool lost(std::uint16_t events) { return (events & (kFaultLost | kFaultBurstLost)) != 0; }

ConnectionQuality quality_for(int bad) {  // the documented default thresholds
  if (bad <= 2) return ConnectionQuality::kExcellent;
  if (bad <= 6) return ConnectionQuality::kGood;
  if (bad <= 15) return ConnectionQuality::kFair;
  return ConnectionQuality::kPoor;
}

/// Replays the quality window from the injected reply losses only (every
/// other reply is on time in these runs) and checks the robot's quality and
/// its quality aborts against it, cycle by cycle.
void check_quality_follows_losses(const std::vector<TraceEntry<kN>>& t) {
  std::deque<bool> window(100, true);  // the session opens with 100 misses
  int bad = 100;
  for (std::size_t k = 1; k < t.size(); ++k) {
    const bool miss = lost(t[k].reply_faults);
    bad += (miss ? 1 : 0) - (window.front() ? 1 : 0);
    window.pop_front();
    window.push_back(miss);
    REQUIRE_MESSAGE(t[k].robot.next_quality == quality_for(bad), "cycle " << k);
    const bool was_commanding = t[k].robot.session == SessionState::kCommandingWait ||
                                t[k].robot.session == SessionState::kCommandingActive;
    const bool quality_abort = was_commanding && bad > 6;
    CHECK_MESSAGE((t[k].robot.abort == AbortReason::kQuality) == quality_abort, "cycle " << k);
  }
}

}  // namespace

TEST_CASE("1 % loss: the rate, the quality rule, and the session survives") {
  FaultPlan plan;
  plan.seed = 11;
  plan.to_robot.loss_probability = 0.01;
  Run r(plan, 20000);
  const auto& t = r.trace();
  const int lost_replies = count_bits(t, kFaultLost, true);
  // Binomial(~20000, 0.01): mean 200, sd 14.
  CHECK(lost_replies > 140);
  CHECK(lost_replies < 260);
  CHECK(lost_replies == static_cast<int>(r.faults->counters(Direction::kToRobot).lost));
  for (const auto& e : t) {
    if (lost(e.reply_faults)) CHECK(e.robot.reply == ReplyOutcome::kMissing);
  }
  check_quality_follows_losses(t);
  CHECK(r.robot.state() == SessionState::kCommandingActive);
}

TEST_CASE("10 % loss once commanding: quality drops below GOOD and the session aborts") {
  FaultPlan plan;
  plan.seed = 12;
  plan.to_robot.loss_probability = 0.10;
  plan.to_robot.from_packet = 200;  // answers cycle 201; COMMANDING_ACTIVE from 119
  Run r(plan, 3000);
  const auto& t = r.trace();
  check_quality_follows_losses(t);
  CHECK(r.robot.counters().aborts == 1);
  CHECK(r.robot.abort_reason() == AbortReason::kQuality);
  CHECK_FALSE(r.robot.commanding());  // no restart without request_commanding()
  const int lost_replies = count_bits(t, kFaultLost, true);
  CHECK(lost_replies > 240);  // ~2800 replies at 10 %: mean 280, sd 16
  CHECK(lost_replies < 330);
}

TEST_CASE("loss on the sample direction: the client sees nothing, the robot misses the reply") {
  FaultPlan plan;
  plan.seed = 13;
  plan.to_client.loss_probability = 0.10;
  Run r(plan, 5000);
  const auto& t = r.trace();
  int lost_samples = 0;
  for (std::size_t k = 1; k < t.size(); ++k) {
    const bool l = lost(t[k].sample_faults);
    lost_samples += l ? 1 : 0;
    CHECK(t[k].client_samples == (l ? 0 : 1));
    if (l) CHECK(t[k].robot.reply == ReplyOutcome::kMissing);
  }
  CHECK(lost_samples > 430);  // mean 500, sd 21
  CHECK(lost_samples < 570);
}

TEST_CASE("random loss bursts of 5 to 50 packets") {
  FaultPlan plan;
  plan.seed = 14;
  plan.to_client.burst_probability = 0.005;
  plan.to_client.burst_min = 5;
  plan.to_client.burst_max = 50;
  Run r(plan, 20000);
  const auto& t = r.trace();
  std::vector<int> lengths;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k].sample_faults & kFaultBurstStart) lengths.push_back(0);
    if (t[k].sample_faults & kFaultBurstLost) {
      REQUIRE(!lengths.empty());
      ++lengths.back();
      CHECK(t[k].client_samples == 0);
    }
  }
  CHECK(lengths.size() == r.faults->counters(Direction::kToClient).bursts);
  // A burst starts with p = 0.005 per packet outside bursts (mean length
  // 27.5): about 20000 / 227.5 = 88 bursts.
  CHECK(lengths.size() > 55);
  CHECK(lengths.size() < 125);
  int shortest = 1000, longest = 0;
  for (std::size_t i = 0; i + 1 < lengths.size(); ++i) {  // the last may be cut by the run's end
    shortest = std::min(shortest, lengths[i]);
    longest = std::max(longest, lengths[i]);
  }
  CHECK(shortest >= 5);
  CHECK(shortest < 15);
  CHECK(longest <= 50);
  CHECK(longest > 40);
}

TEST_CASE("late replies: every delayed reply is late, nothing else is") {
  FaultPlan plan;
  plan.seed = 15;
  plan.to_robot.delay_probability = 0.03;
  plan.to_robot.delay_ns = 2'000'000;
  Run r(plan, 10000);
  const auto& t = r.trace();
  int delayed = 0;
  for (std::size_t k = 1; k + 3 < t.size(); ++k) {
    const bool d = (t[k].reply_faults & kFaultDelayed) != 0;
    delayed += d ? 1 : 0;
    CHECK((t[k].robot.reply == ReplyOutcome::kLate) == d);
  }
  CHECK(delayed > 240);  // mean 300, sd 17
  CHECK(delayed < 360);
  CHECK(r.robot.counters().replies_late >= static_cast<std::uint64_t>(delayed));
}

TEST_CASE("duplicated samples reach the client twice; its second reply is a duplicate") {
  FaultPlan plan;
  plan.seed = 16;
  plan.to_client.duplicate_probability = 0.05;
  Run r(plan, 10000);
  const auto& t = r.trace();
  int dup = 0;
  for (std::size_t k = 1; k < t.size(); ++k) {
    const bool d = (t[k].sample_faults & kFaultDuplicated) != 0;
    dup += d ? 1 : 0;
    CHECK(t[k].client_samples == (d ? 2 : 1));
    CHECK(t[k].robot_duplicates == (d ? 1 : 0));
    CHECK(t[k].robot.reply == ReplyOutcome::kOnTime);
  }
  CHECK(dup > 430);  // mean 500, sd 22
  CHECK(dup < 570);
  CHECK(r.robot.counters().aborts == 0);
}

TEST_CASE("reordered samples: held back and delivered after the next one") {
  FaultPlan plan;
  plan.seed = 17;
  plan.to_client.reorder_probability = 0.05;
  Run r(plan, 10000);
  const auto& t = r.trace();
  int reordered = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!(t[k].sample_faults & kFaultReordered)) continue;
    ++reordered;
    CHECK(t[k].client_samples == 0);
    if (k + 1 < t.size()) CHECK(t[k + 1].client_samples == 2);
    if (k >= 1 && k + 1 < t.size()) {
      CHECK(t[k].robot.reply == ReplyOutcome::kLate);  // answered in cycle k + 1
    }
  }
  CHECK(reordered == static_cast<int>(r.faults->counters(Direction::kToClient).reordered));
  CHECK(reordered > 380);  // a held packet blocks the next: rate 0.05 / 1.05, mean 476
  CHECK(reordered < 570);
  // The client saw sequence k + 1 before k.
  int backwards = 0;
  for (std::size_t i = 1; i < r.handler.seen.size(); ++i) {
    backwards += r.handler.seen[i].sequence < r.handler.seen[i - 1].sequence ? 1 : 0;
  }
  CHECK(backwards == reordered);
}

TEST_CASE("corrupted packets: the CRC catches every one, in both directions") {
  FaultPlan plan;
  plan.seed = 18;
  plan.to_client.corrupt_probability = 0.02;
  plan.to_robot.corrupt_probability = 0.02;
  Run r(plan, 10000);
  const auto& t = r.trace();
  int bad_samples = 0, bad_replies = 0;
  for (std::size_t k = 1; k < t.size(); ++k) {
    const bool cs = (t[k].sample_faults & kFaultCorrupted) != 0;
    const bool cr = (t[k].reply_faults & kFaultCorrupted) != 0;
    bad_samples += cs ? 1 : 0;
    bad_replies += cr ? 1 : 0;
    CHECK(t[k].client_corrupt == (cs ? 1 : 0));
    CHECK(t[k].client_samples == (cs ? 0 : 1));
    CHECK(t[k].robot_corrupt == (cr ? 1 : 0));
    if (cs || cr) CHECK(t[k].robot.reply == ReplyOutcome::kMissing);
  }
  CHECK(bad_samples > 150);  // mean 200, sd 14
  CHECK(bad_samples < 250);
  CHECK(bad_replies > 140);  // about 196 replies corrupted (2 % of those sent)
  CHECK(bad_replies < 250);
  CHECK(r.robot.counters().corrupt == static_cast<std::uint64_t>(bad_replies));
}

TEST_CASE("robot faults land on the cycles asked for") {
  FaultPlan plan;
  plan.stall_at = 200;
  plan.stall_cycles = 30;
  plan.state_jump_at = 300;
  plan.state_jump_joint = 2;
  plan.state_jump_rad = 0.1;
  plan.nan_at = 400;
  plan.nan_cycles = 1;
  plan.nan_joint = 0;
  plan.mode_mismatch_at = 500;
  plan.mismatch_mode = ClientCommandMode::kTorque;
  Run r(plan, 700);
  const auto& t = r.trace();
  for (std::size_t k = 0; k < t.size(); ++k) {
    const bool stalled = k >= 200 && k < 230;
    CHECK(t[k].robot.sample_sent == !stalled);
    CHECK(((t[k].sample_faults & kFaultStalled) != 0) == stalled);
    if (stalled) {
      CHECK(t[k].client_samples == 0);
      CHECK(t[k].robot.reply == ReplyOutcome::kNotExpected);
    }
    CHECK(((t[k].sample_faults & kFaultStateJump) != 0) == (k >= 300));
    CHECK(((t[k].sample_faults & kFaultNan) != 0) == (k == 400));
    CHECK(((t[k].sample_faults & kFaultModeMismatch) != 0) == (k >= 500));
  }
  // The robot itself carries on: the stall did not end the session.
  CHECK(t[230].robot.session == SessionState::kCommandingActive);
  CHECK(r.robot.state() == SessionState::kCommandingActive);

  const auto seen = [&](std::uint32_t seq) {
    for (const auto& s : r.handler.seen) {
      if (s.sequence == seq) return s;
    }
    FAIL("sequence " << seq << " never reached the client");
    return r.handler.seen.front();
  };
  // The client sees a sequence gap over the stall.
  for (std::size_t i = 1; i < r.handler.seen.size(); ++i) {
    const auto& s = r.handler.seen[i];
    if (s.sequence == 230) CHECK(r.handler.seen[i - 1].sequence == 199);
  }
  CHECK(seen(300).measured[2] - seen(299).measured[2] == doctest::Approx(0.1));
  CHECK(seen(300).measured[1] == seen(299).measured[1]);
  CHECK(seen(650).measured[2] - seen(299).measured[2] == doctest::Approx(0.1));
  CHECK(std::isnan(seen(400).measured[0]));
  CHECK(std::isfinite(seen(399).measured[0]));
  CHECK(std::isfinite(seen(401).measured[0]));
  CHECK(seen(499).mode == ClientCommandMode::kPosition);
  CHECK(seen(500).mode == ClientCommandMode::kTorque);
  CHECK(seen(699).mode == ClientCommandMode::kTorque);
}

namespace {

FaultPlan everything(std::uint64_t seed) {
  FaultPlan p;
  p.seed = seed;
  for (LinkFaults* f : {&p.to_client, &p.to_robot}) {
    f->loss_probability = 0.01;
    f->burst_probability = 0.001;
    f->corrupt_probability = 0.01;
    f->duplicate_probability = 0.01;
    f->reorder_probability = 0.01;
    f->delay_probability = 0.01;
    f->delay_ns = 1'500'000;
  }
  p.stall_at = 1000;
  p.stall_cycles = 7;
  return p;
}

bool same(const TraceEntry<kN>& a, const TraceEntry<kN>& b) {
  const auto bits = [](const auto& v, const auto& w) {
    return std::memcmp(v.data(), w.data(), sizeof(double) * kN) == 0;
  };
  return a.robot.cycle == b.robot.cycle && a.robot.session == b.robot.session &&
         a.robot.quality == b.robot.quality && a.robot.sample_sent == b.robot.sample_sent &&
         a.robot.reply == b.robot.reply && a.robot.command_accepted == b.robot.command_accepted &&
         bits(a.robot.accepted.position, b.robot.accepted.position) &&
         a.robot.abort == b.robot.abort && a.robot.next_session == b.robot.next_session &&
         a.time_ns == b.time_ns && a.sample_faults == b.sample_faults &&
         a.reply_faults == b.reply_faults && a.client_samples == b.client_samples &&
         a.client_corrupt == b.client_corrupt && a.client_replies == b.client_replies &&
         a.client_status == b.client_status &&
         bits(a.client_command.position, b.client_command.position) &&
         a.robot_corrupt == b.robot_corrupt && a.robot_late == b.robot_late &&
         a.robot_duplicates == b.robot_duplicates;
}

}  // namespace

TEST_CASE("determinism: the same seed gives the same trace, another seed another one") {
  Run a(everything(99), 5000);
  Run b(everything(99), 5000);
  Run c(everything(100), 5000);
  REQUIRE(a.trace().size() == b.trace().size());
  int differ_ab = 0, differ_ac = 0;
  for (std::size_t k = 0; k < a.trace().size(); ++k) {
    differ_ab += same(a.trace()[k], b.trace()[k]) ? 0 : 1;
    differ_ac += same(a.trace()[k], c.trace()[k]) ? 0 : 1;
  }
  CHECK(differ_ab == 0);
  CHECK(differ_ac > 100);
  // Resetting the injector replays the same fates.
  FaultInjector f(everything(5));
  std::vector<std::uint16_t> first;
  for (int i = 0; i < 1000; ++i) first.push_back(f.next(Direction::kToRobot).events);
  f.reset();
  int mismatches = 0;
  for (int i = 0; i < 1000; ++i) mismatches += f.next(Direction::kToRobot).events != first[i];
  CHECK(mismatches == 0);
}

TEST_CASE("fault plan errors name the field") {
  FaultPlan p;
  p.to_robot.loss_probability = 1.5;
  try {
    FaultInjector f(p);
    FAIL("no exception");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("to_robot.loss_probability") != std::string::npos);
    CHECK(std::string(e.what()).find("1.5") != std::string::npos);
  }
  p = {};
  p.to_client.burst_min = 10;
  p.to_client.burst_max = 5;
  CHECK_THROWS_WITH_AS(FaultInjector{p}, doctest::Contains("to_client.burst_min"),
                       std::invalid_argument);
}

// hitflux-robot-emulator: the robot side of the robot link over UDP with the
// kinematic plant (port/include/hitflux/port/emulator.hpp, udp.hpp), sending
// every Ts on absolute deadlines, with an optional fault plan. Prints a
// summary at the end.
#include <time.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

#include "hitflux/port/emulator.hpp"
#include "hitflux/port/fault_injection.hpp"
#include "hitflux/port/udp.hpp"

namespace {

constexpr int kJoints = 7;
using namespace hitflux::port;

void usage() {
  std::puts(
      "usage: hitflux-robot-emulator [options]\n"
      "  --port P             robot's local UDP port (default 30201)\n"
      "  --client-port P      client's UDP port (default 30200)\n"
      "  --host A             IPv4 address of both ends (default 127.0.0.1)\n"
      "  --cycles K           robot cycles to run (default 5000)\n"
      "  --period-ms T        send period, whole ms (default 1)\n"
      "  --multiplier M       receive multiplier (default 1)\n"
      "  --mode position|torque  client command mode (default position)\n"
      "  --lag-s TAU          kinematic plant first-order lag, s (default 0)\n"
      "  --recommand          after an abort, ask for commanding again\n"
      "  --require-active     exit 1 unless the session ends in COMMANDING_ACTIVE\n"
      "fault plan (default: none):\n"
      "  --seed S             PRNG seed (default 1)\n"
      "  --loss P             sample and reply loss probability\n"
      "  --burst-prob P       chance per packet that a loss burst starts (both directions)\n"
      "  --burst-len A:B      random burst length range, packets (default 5:50)\n"
      "  --burst-at K:L       one burst of L replies from reply index K\n"
      "  --late P:NS          replies delayed by NS ns with probability P\n"
      "  --dup P              duplicated packets (both directions)\n"
      "  --reorder P          reordered packets (both directions)\n"
      "  --corrupt P          corrupted packets, one bit flipped (both directions)\n"
      "  --faults-from K      random faults only from packet index K\n"
      "  --stall K:L          robot sends nothing for L cycles from cycle K\n"
      "  --jump K:RAD         measured position of every joint offset by RAD from cycle K\n"
      "  --nan K              NaN in the measured position of joint 0 at cycle K\n"
      "  --mode-mismatch K    the robot reports TORQUE mode from cycle K");
}

[[noreturn]] void bad(const std::string& option, const std::string& value) {
  std::fprintf(stderr, "hitflux-robot-emulator: bad value '%s' for %s\n", value.c_str(),
               option.c_str());
  std::exit(2);
}

long long to_ll(const std::string& option, const std::string& v) {
  char* end = nullptr;
  errno = 0;
  const long long x = std::strtoll(v.c_str(), &end, 10);
  if (errno != 0 || end == v.c_str() || *end != '\0') bad(option, v);
  return x;
}
double to_d(const std::string& option, const std::string& v) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (end == v.c_str() || *end != '\0') bad(option, v);
  return x;
}
std::pair<std::string, std::string> split(const std::string& option, const std::string& v) {
  const auto c = v.find(':');
  if (c == std::string::npos) bad(option, v);
  return {v.substr(0, c), v.substr(c + 1)};
}

void sleep_until(std::int64_t t_ns) {
  timespec t{static_cast<time_t>(t_ns / 1'000'000'000), static_cast<long>(t_ns % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR) {
  }
}

}  // namespace

int main(int argc, char** argv) {
  EmulatorConfig<kJoints> config;
  FaultPlan plan;
  bool faulty = false, recommand = false, require_active = false;
  long long port = 30201, client_port = 30200, cycles = 5000;
  double lag = 0.0;
  std::string host = "127.0.0.1";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      usage();
      return 0;
    }
    if (a == "--recommand") {
      recommand = true;
      continue;
    }
    if (a == "--require-active") {
      require_active = true;
      continue;
    }
    if (i + 1 >= argc) bad(a, "(missing)");
    const std::string v = argv[++i];
    if (a == "--port") {
      port = to_ll(a, v);
    } else if (a == "--client-port") {
      client_port = to_ll(a, v);
    } else if (a == "--host") {
      host = v;
    } else if (a == "--cycles") {
      cycles = to_ll(a, v);
    } else if (a == "--period-ms") {
      config.period_ms = static_cast<int>(to_ll(a, v));
    } else if (a == "--multiplier") {
      config.receive_multiplier = static_cast<int>(to_ll(a, v));
    } else if (a == "--mode") {
      if (v == "position") {
        config.command_mode = ClientCommandMode::kPosition;
      } else if (v == "torque") {
        config.command_mode = ClientCommandMode::kTorque;
      } else {
        bad(a, v);
      }
    } else if (a == "--lag-s") {
      lag = to_d(a, v);
    } else {
      faulty = true;
      if (a == "--seed") {
        plan.seed = static_cast<std::uint64_t>(to_ll(a, v));
      } else if (a == "--loss") {
        plan.to_client.loss_probability = plan.to_robot.loss_probability = to_d(a, v);
      } else if (a == "--burst-prob") {
        plan.to_client.burst_probability = plan.to_robot.burst_probability = to_d(a, v);
      } else if (a == "--burst-len") {
        const auto [lo, hi] = split(a, v);
        plan.to_client.burst_min = plan.to_robot.burst_min = static_cast<int>(to_ll(a, lo));
        plan.to_client.burst_max = plan.to_robot.burst_max = static_cast<int>(to_ll(a, hi));
      } else if (a == "--burst-at") {
        const auto [k, l] = split(a, v);
        plan.to_robot.burst_at = to_ll(a, k);
        plan.to_robot.burst_length = static_cast<int>(to_ll(a, l));
      } else if (a == "--late") {
        const auto [p, ns] = split(a, v);
        plan.to_robot.delay_probability = to_d(a, p);
        plan.to_robot.delay_ns = to_ll(a, ns);
      } else if (a == "--dup") {
        plan.to_client.duplicate_probability = plan.to_robot.duplicate_probability = to_d(a, v);
      } else if (a == "--reorder") {
        plan.to_client.reorder_probability = plan.to_robot.reorder_probability = to_d(a, v);
      } else if (a == "--corrupt") {
        plan.to_client.corrupt_probability = plan.to_robot.corrupt_probability = to_d(a, v);
      } else if (a == "--faults-from") {
        plan.to_client.from_packet = plan.to_robot.from_packet = to_ll(a, v);
      } else if (a == "--stall") {
        const auto [k, l] = split(a, v);
        plan.stall_at = to_ll(a, k);
        plan.stall_cycles = static_cast<int>(to_ll(a, l));
      } else if (a == "--jump") {
        const auto [k, r] = split(a, v);
        plan.state_jump_at = to_ll(a, k);
        plan.state_jump_rad = to_d(a, r);
      } else if (a == "--nan") {
        plan.nan_at = to_ll(a, v);
      } else if (a == "--mode-mismatch") {
        plan.mode_mismatch_at = to_ll(a, v);
      } else {
        std::fprintf(stderr, "hitflux-robot-emulator: unknown option %s (try --help)\n", a.c_str());
        return 2;
      }
    }
  }
  if (port < 0 || port > 65535) bad("--port", std::to_string(port));
  if (client_port < 1 || client_port > 65535) bad("--client-port", std::to_string(client_port));
  if (cycles < 1) bad("--cycles", std::to_string(cycles));

  try {
    KinematicPlant<kJoints> plant(lag);
    RobotEmulator<kJoints> robot(plant);
    robot.configure(config);
    FaultInjector injector(plan);
    UdpRobotEndpoint<kJoints> endpoint(static_cast<std::uint16_t>(port),
                                       static_cast<std::uint16_t>(client_port),
                                       faulty ? &injector : nullptr, host.c_str());
    const std::int64_t ts = robot.period_ns();
    const std::int64_t t0 = monotonic_ns() + 10'000'000;
    std::uint64_t overruns = 0;
    for (long long k = 0; k < cycles; ++k) {
      const std::int64_t send_time = t0 + k * ts;
      if (monotonic_ns() > send_time + ts / 2) ++overruns;
      sleep_until(send_time);
      static_cast<void>(endpoint.begin_cycle(robot));
      static_cast<void>(endpoint.receive_until(robot, send_time + ts));
      const RobotCycleRecord<kJoints> r = endpoint.end_cycle(robot);
      if (r.abort != AbortReason::kNone && recommand) robot.request_commanding();
    }
    const EmulatorCounters& c = robot.counters();
    std::printf("hitflux-robot-emulator: %lld cycles at %d ms, %s mode, multiplier %d\n", cycles,
                config.period_ms, std::string(name(config.command_mode)).c_str(),
                config.receive_multiplier);
    std::printf("  samples sent       %llu (datagrams %llu, send errors %llu)\n",
                static_cast<unsigned long long>(c.samples_sent),
                static_cast<unsigned long long>(endpoint.counters().datagrams_sent),
                static_cast<unsigned long long>(endpoint.counters().send_errors));
    std::printf("  replies expected   %llu: on time %llu, late %llu, missing %llu\n",
                static_cast<unsigned long long>(c.replies_expected),
                static_cast<unsigned long long>(c.replies_on_time),
                static_cast<unsigned long long>(c.replies_late),
                static_cast<unsigned long long>(c.replies_missing));
    std::printf("  duplicates %llu, unexpected %llu, corrupt %llu, send-time overruns %llu\n",
                static_cast<unsigned long long>(c.duplicates),
                static_cast<unsigned long long>(c.unexpected),
                static_cast<unsigned long long>(c.corrupt),
                static_cast<unsigned long long>(overruns));
    std::printf("  final state %s, quality %s, aborts %llu, last abort: %s\n",
                std::string(name(robot.state())).c_str(),
                std::string(name(robot.quality())).c_str(),
                static_cast<unsigned long long>(c.aborts),
                std::string(message(robot.abort_reason())).c_str());
    if (const hitflux::MotionLimitViolation& m = robot.motion_violation()) {
      std::printf(
          "  motion limit: joint %d %s %.6g (limit %.6g)\n", m.joint + 1,
          m.limit == hitflux::MotionLimit::kAcceleration ? "acceleration rad/s^2" : "jerk rad/s^3",
          m.value, m.bound);
    }
    if (require_active && robot.state() != SessionState::kCommandingActive) return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hitflux-robot-emulator: %s\n", e.what());
    return 2;
  }
  return 0;
}

// End-to-end run through the robot link: see robot_link.hpp.
#include "hitflux/sim/robot_link.hpp"

#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "hitflux/port/controller_cycle.hpp"
#include "hitflux/port/udp.hpp"
#include "hitflux/sim/experiment.hpp"

namespace hitflux::sim {
namespace {

/// What the client process reports back through its pipe (then its text).
struct ClientFigures {
  std::int64_t r2s_median, r2s_p999, r2s_max, ia_median, ia_p999, ia_max;
  std::uint64_t samples, overruns;
};

void write_all(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

std::string read_all(int fd) {
  std::string out;
  char buffer[4096];
  for (;;) {
    const ssize_t r = ::read(fd, buffer, sizeof buffer);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    out.append(buffer, static_cast<std::size_t>(r));
  }
  return out;
}

void sleep_until(std::int64_t t_ns) {
  timespec t{static_cast<time_t>(t_ns / 1'000'000'000), static_cast<long>(t_ns % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR) {
  }
}

/// The client's side of the link for scenario `s`: the model, the controller
/// configured from the scenario, and its cycle (controller + safety guard) in
/// command mode `mode`. Built in place: the cycle refers to the controller.
template <class Robot>
struct ClientSide {
  ClientSide(const Scenario& s, port::ClientCommandMode mode)
      : cycle(configured(controller, s), port::guard_config_from(model, s.control_period(), mode),
              cycle_config_of(s)) {}
  ClientSide(const ClientSide&) = delete;
  ClientSide& operator=(const ClientSide&) = delete;

  const Model<Robot> model;
  HittingController<Robot> controller{model};
  port::ControllerCycle<Robot> cycle;

 private:
  static HittingController<Robot>& configured(HittingController<Robot>& c, const Scenario& s) {
    configure_controller(c, s);
    return c;
  }
  static port::ControllerCycleConfig cycle_config_of(const Scenario& s) {
    port::ControllerCycleConfig config;
    config.velocity_gain = s.velocity_gain;
    return config;
  }
};

/// The client process: controller + guard under the RT runner, UDP. Writes
/// 'R' to `fd` once its socket is bound, then ClientFigures and its text.
template <class Robot>
int run_client(const Scenario& s, const LinkOptions& o, int fd) {
  constexpr int N = Robot::kDof;
  ClientSide<Robot> client(s, o.mode);
  port::ControllerCycle<Robot>& cycle = client.cycle;
  port::UdpClientConnection<N> connection(o.client_port, o.robot_port);
  port::RtRunner runner(o.client_rt);
  static_cast<void>(runner.prepare());
  const char ready = 'R';
  write_all(fd, &ready, 1);
  port::StopCondition stop;
  stop.max_consecutive_timeouts = 3;
  static_cast<void>(runner.run(connection, cycle, stop));
  const port::LatencyStats& st = runner.stats();
  ClientFigures f{st.receive_to_send.percentile(0.5),
                  st.receive_to_send.percentile(0.999),
                  st.receive_to_send.max(),
                  st.inter_arrival.percentile(0.5),
                  st.inter_arrival.percentile(0.999),
                  st.inter_arrival.max(),
                  st.samples,
                  st.overruns};
  write_all(fd, &f, sizeof f);
  std::ostringstream text;
  runner.print(text);
  const std::string t = text.str();
  write_all(fd, t.data(), t.size());
  return 0;
}

/// The emulator's settings for scenario `s`: its control period (whole ms), the
/// arm's initial configuration and joint limits, the command mode, and the
/// quality rule lifted when `o.quality_abort` is false.
template <class Robot>
port::EmulatorConfig<Robot::kDof> emulator_config(const Scenario& s, const LinkOptions& o) {
  const Model<Robot> model;
  port::EmulatorConfig<Robot::kDof> config;
  config.period_ms = static_cast<int>(std::lround(s.control_period() * 1000.0));
  if (config.period_ms < 1 || std::fabs(config.period_ms * 1e-3 - s.control_period()) > 1e-12) {
    throw std::invalid_argument(s.source +
                                ": the robot link needs a control period of whole ms, got " +
                                std::to_string(s.control_period()) + " s");
  }
  config.command_mode = o.mode;
  config.initial_position = joint_vector<Robot>(s.controller.initial_q);
  config.position_min = model.lower_limits();
  config.position_max = model.upper_limits();
  // The robot faults on a command beyond its acceleration and jerk limits.
  config.acceleration_limit = model.acceleration_limits();
  config.jerk_limit = model.jerk_limits();
  if (!o.quality_abort) {
    config.good_max_bad = config.quality_window - 2;
    config.fair_max_bad = config.quality_window - 1;
  }
  return config;
}

/// Robot cycles of a run: `o.cycles`, or the scenario's duration plus 0.4 s.
long long cycle_limit(const Scenario& s, const LinkOptions& o) {
  return o.cycles > 0 ? o.cycles
                      : static_cast<long long>(std::ceil(s.duration / s.control_period())) + 400;
}

/// Replies missed in the kApproachCycles cycles up to the contact.
int missed_before(const HitSummary& link, double control_period,
                  const std::vector<long long>& missed) {
  if (!link.contact) return 0;
  const auto contact_cycle = static_cast<long long>(std::floor(link.contact_time / control_period));
  int count = 0;
  for (const long long k : missed) {
    if (k <= contact_cycle && k > contact_cycle - kApproachCycles) ++count;
  }
  return count;
}

template <class Robot>
LinkResult run_virtual_link_as(const Scenario& s, const LinkOptions& o,
                               const port::VirtualLinkConfig& link_config) {
  constexpr int N = Robot::kDof;
  ClientSide<Robot> client(s, o.mode);
  port::ControllerCycle<Robot>& cycle = client.cycle;
  SimulatedRobot<Robot> plant(s);
  port::RobotEmulator<N> robot(plant);
  robot.configure(emulator_config<Robot>(s, o));
  port::VirtualSession<N> session(robot, cycle, link_config);
  const long long limit = cycle_limit(s, o);
  plant.reserve(limit + 1);
  std::vector<long long> missed;  // commanding cycles whose reply missed its deadline
  LinkResult result;
  for (long long k = 0; k < limit; ++k) {
    session.run(1);
    const port::RobotCycleRecord<N>& record = session.trace().back().robot;
    if (record.session == port::SessionState::kCommandingActive &&
        record.reply != port::ReplyOutcome::kOnTime &&
        record.reply != port::ReplyOutcome::kNotExpected) {
      missed.push_back(k);
    }
    ++result.robot_cycles;
    if (!plant.error().empty()) throw std::runtime_error("simulator: " + plant.error());
    if (o.cycles == 0 && plant.finished_at() && k > *plant.finished_at() + 200) break;
  }
  result.virtual_clock = true;
  result.client_exit = 0;
  result.client_cycles = session.link().client().samples;
  result.robot_counters = robot.counters();
  result.final_session = robot.state();
  result.abort_reason = robot.abort_reason();
  result.link = plant.finish().summary;
  result.missed_before_impact = missed_before(result.link, s.control_period(), missed);
  if (o.direct) result.direct = run_hit<Robot>(s).summary;
  return result;
}

template <class Robot>
LinkResult run_link_as(const Scenario& s, const LinkOptions& o) {
  constexpr int N = Robot::kDof;
  LinkResult result;
  {
    // Validate before forking, so a bad scenario fails here with its message.
    const Model<Robot> model;
    HittingController<Robot> probe(model);
    configure_controller(probe, s);
  }
  const port::EmulatorConfig<N> config = emulator_config<Robot>(s, o);
  int pipe_fd[2];
  if (::pipe(pipe_fd) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  std::fflush(nullptr);
  const pid_t child = ::fork();
  if (child < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (child == 0) {
    ::close(pipe_fd[0]);
    int code = 1;
    try {
      code = run_client<Robot>(s, o, pipe_fd[1]);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "hitflux link client: %s\n", e.what());
    }
    ::close(pipe_fd[1]);
    ::_exit(code);
  }
  ::close(pipe_fd[1]);
  char ready = 0;
  const bool client_ready = ::read(pipe_fd[0], &ready, 1) == 1 && ready == 'R';

  SimulatedRobot<Robot> plant(s);
  port::RobotEmulator<N> robot(plant);
  robot.configure(config);
  port::RtOptions robot_rt;
  robot_rt.fifo_priority = o.robot_priority;
  robot_rt.cpu = o.robot_cpu;
  robot_rt.lock_memory = o.client_rt.lock_memory;
  port::RtRunner robot_settings(robot_rt);
  static_cast<void>(robot_settings.prepare());
  std::vector<long long> missed;  // commanding cycles whose reply missed its deadline
  {
    port::UdpRobotEndpoint<N> endpoint(o.robot_port, o.client_port, nullptr);
    const std::int64_t ts = robot.period_ns();
    // The robot's clock: cycle k is sent at t0 + k Ts. This process is the
    // robot only in simulation: when the machine stalls it past half a period,
    // the schedule is re-anchored there (a real robot's clock does not stall,
    // and sending the missed cycles back to back would blame the client); each
    // reply is due one period after its cycle's scheduled send.
    std::int64_t t0 = port::monotonic_ns() + 10'000'000;
    const long long limit = cycle_limit(s, o);
    plant.reserve(limit + 1);
    missed.reserve(static_cast<std::size_t>(limit));
    for (long long k = 0; client_ready && k < limit; ++k) {
      std::int64_t send_time = t0 + k * ts;
      const std::int64_t now = port::monotonic_ns();
      if (now > send_time + ts / 2) {
        ++result.robot_overruns;
        t0 += now - send_time;
        send_time = now;
      }
      sleep_until(send_time);
      static_cast<void>(endpoint.begin_cycle(robot));
      static_cast<void>(endpoint.receive_until(robot, send_time + ts));
      const port::RobotCycleRecord<N> record = endpoint.end_cycle(robot);
      if (record.session == port::SessionState::kCommandingActive &&
          record.reply != port::ReplyOutcome::kOnTime &&
          record.reply != port::ReplyOutcome::kNotExpected) {
        missed.push_back(k);
      }
      ++result.robot_cycles;
      if (!plant.error().empty()) break;
      if (o.cycles == 0 && plant.finished_at() && k > *plant.finished_at() + 200) break;
    }
  }
  const std::string reply = read_all(pipe_fd[0]);
  ::close(pipe_fd[0]);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  result.client_exit = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (!client_ready) throw std::runtime_error("the link client did not start (see its message)");
  if (!plant.error().empty()) throw std::runtime_error("simulator: " + plant.error());
  if (reply.size() >= sizeof(ClientFigures)) {
    ClientFigures f;
    std::memcpy(&f, reply.data(), sizeof f);
    result.receive_to_send_median = static_cast<double>(f.r2s_median);
    result.receive_to_send_p999 = static_cast<double>(f.r2s_p999);
    result.receive_to_send_max = static_cast<double>(f.r2s_max);
    result.inter_arrival_median = static_cast<double>(f.ia_median);
    result.inter_arrival_p999 = static_cast<double>(f.ia_p999);
    result.inter_arrival_max = static_cast<double>(f.ia_max);
    result.client_cycles = f.samples;
    result.client_overruns = f.overruns;
    result.client_report = reply.substr(sizeof f);
  }
  result.robot_counters = robot.counters();
  result.final_session = robot.state();
  result.abort_reason = robot.abort_reason();
  result.link = plant.finish().summary;
  result.missed_before_impact = missed_before(result.link, s.control_period(), missed);
  if (o.direct) result.direct = run_hit<Robot>(s).summary;
  return result;
}

}  // namespace

LinkResult run_link(const Scenario& s, const LinkOptions& options) {
  return with_robot(s.robot, [&](auto tag) {
    using Robot = typename decltype(tag)::type;
    return run_link_as<Robot>(s, options);
  });
}

LinkResult run_virtual_link(const Scenario& s, const LinkOptions& options,
                            const port::VirtualLinkConfig& link) {
  return with_robot(s.robot, [&](auto tag) {
    using Robot = typename decltype(tag)::type;
    return run_virtual_link_as<Robot>(s, options, link);
  });
}

void print_link_result(std::FILE* out, const Scenario& s, const LinkOptions& o,
                       const LinkResult& r) {
  const auto us = [](double ns) { return ns / 1000.0; };
  if (r.virtual_clock) {
    std::fprintf(out, "\nrobot link: %s, %s mode, on a virtual clock (in-process)\n",
                 s.robot.c_str(), std::string(port::name(o.mode)).c_str());
  } else {
    std::fprintf(out, "\nrobot link: %s, %s mode, emulator on UDP %u, client on UDP %u\n",
                 s.robot.c_str(), std::string(port::name(o.mode)).c_str(), o.robot_port,
                 o.client_port);
  }
  std::fprintf(out,
               "  robot cycles %lld (started > Ts/2 late: %lld), replies on time %llu, late %llu, "
               "missing %llu\n",
               r.robot_cycles, r.robot_overruns,
               static_cast<unsigned long long>(r.robot_counters.replies_on_time),
               static_cast<unsigned long long>(r.robot_counters.replies_late),
               static_cast<unsigned long long>(r.robot_counters.replies_missing));
  std::fprintf(out, "  final session %s, aborts %llu (last reason: %s)\n",
               std::string(port::name(r.final_session)).c_str(),
               static_cast<unsigned long long>(r.robot_counters.aborts),
               std::string(port::message(r.abort_reason)).c_str());
  std::fprintf(out, "\n| | through the link | in-process |\n|---|---|---|\n");
  const auto row = [&](const char* what, double link, std::optional<double> direct) {
    if (direct) {
      std::fprintf(out, "| %s | %.4f | %.4f |\n", what, link, *direct);
    } else {
      std::fprintf(out, "| %s | %.4f | |\n", what, link);
    }
  };
  const auto d = [&](auto member) -> std::optional<double> {
    if (!r.direct) return std::nullopt;
    return (*r.direct).*member;
  };
  row("achieved flux, m/s", r.link.achieved_flux, d(&HitSummary::achieved_flux));
  row("lambda_h at impact, kg", r.link.directional_inertia, d(&HitSummary::directional_inertia));
  row("tool speed along h, m/s", r.link.tool_speed_along_h, d(&HitSummary::tool_speed_along_h));
  row("box speed after impact, m/s", r.link.simulated_box_speed,
      d(&HitSummary::simulated_box_speed));
  if (r.direct && r.direct->achieved_flux != 0.0) {
    std::fprintf(
        out, "\nachieved flux through the link vs in-process: %+.3f %%\n",
        100.0 * (r.link.achieved_flux - r.direct->achieved_flux) / r.direct->achieved_flux);
  }
  if (r.virtual_clock) return;
  std::fprintf(
      out,
      "\nclient cycle (receive to send) over %llu samples: median %.1f us, p99.9 %.1f us, "
      "max %.1f us; inter-arrival median %.1f us, p99.9 %.1f us, max %.1f us; overruns %llu\n",
      static_cast<unsigned long long>(r.client_cycles), us(r.receive_to_send_median),
      us(r.receive_to_send_p999), us(r.receive_to_send_max), us(r.inter_arrival_median),
      us(r.inter_arrival_p999), us(r.inter_arrival_max),
      static_cast<unsigned long long>(r.client_overruns));
  std::fprintf(out, "\nclient report:\n%s\n", r.client_report.c_str());
}

}  // namespace hitflux::sim

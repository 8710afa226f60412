// hitflux-mirror-client: a minimal client for smoke runs of
// hitflux-robot-emulator: replies to every sample with the robot's own
// position (IPO while commanding, measured otherwise), zero torques in
// torque mode. Stops when no sample came for --idle-ms after the first one.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "hitflux/port/cycle_handler.hpp"
#include "hitflux/port/udp.hpp"

namespace {

constexpr int kJoints = 7;
using namespace hitflux::port;

class Mirror final : public CycleHandler<kJoints> {
 public:
  CycleStatus on_cycle(const RobotSample<kJoints>& s, RobotCommand<kJoints>& c) noexcept override {
    c.position = s.ipo_valid ? s.ipo_position : s.measured_position;
    c.has_torque = s.command_mode == ClientCommandMode::kTorque;
    c.torque.setZero();
    return s.session == SessionState::kCommandingActive ? CycleStatus::kOk
                                                        : CycleStatus::kNotCommanding;
  }
};

}  // namespace

int main(int argc, char** argv) {
  long port = 30200, robot_port = 30201, idle_ms = 1000;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    const long v = std::strtol(argv[i + 1], nullptr, 10);
    if (a == "--port") {
      port = v;
    } else if (a == "--robot-port") {
      robot_port = v;
    } else if (a == "--idle-ms") {
      idle_ms = v;
    } else {
      std::fprintf(stderr,
                   "usage: hitflux-mirror-client [--port P] [--robot-port P] [--idle-ms T]\n");
      return 2;
    }
  }
  try {
    UdpClientConnection<kJoints> connection(static_cast<std::uint16_t>(port),
                                            static_cast<std::uint16_t>(robot_port));
    Mirror mirror;
    SessionState session = SessionState::kIdle;
    bool started = false;
    for (;;) {
      const StepResult r =
          client_step(connection, mirror, session, started ? idle_ms * 1'000'000 : 30'000'000'000);
      if (r.received == ReceiveResult::kSample || r.received == ReceiveResult::kCorrupt) {
        started = true;
      } else if (r.received == ReceiveResult::kTimeout || r.received == ReceiveResult::kError) {
        break;
      }
    }
    std::printf("hitflux-mirror-client: samples %llu, corrupt %llu, replies %llu, last state %s\n",
                static_cast<unsigned long long>(connection.samples()),
                static_cast<unsigned long long>(connection.corrupt()),
                static_cast<unsigned long long>(connection.sent()),
                std::string(name(session)).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hitflux-mirror-client: %s\n", e.what());
    return 2;
  }
  return 0;
}

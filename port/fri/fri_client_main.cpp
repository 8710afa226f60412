// hitflux-fri-client: KUKA's ClientApplication with the SDK's UdpConnection,
// the FRI adapter and the handler from make_fri_client_handler(), under the
// RT runner's process settings. Stops on SIGINT/SIGTERM, after --cycles
// callbacks, or when step() fails (the robot stopped sending).
#include <friClientApplication.h>
#include <friUdpConnection.h>

#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "hitflux/port/fri_client_adapter.hpp"
#include "hitflux/port/fri_client_handler.hpp"
#include "hitflux/port/rt_runner.hpp"

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

struct Args {
  int port = 30200;
  std::string host;  // empty: the SDK's default (any sender)
  std::uint64_t cycles = 0;
  hitflux::port::RtOptions rt;
  hitflux::port::FriClientHandlerOptions handler;
};

const char* kUsage =
    "usage: hitflux-fri-client [--port N] [--host ADDR] [--cycles N] [--priority P] [--cpu C]\n"
    "                          [--lock-memory] [--stack-prefault BYTES] [--handler-config S]\n";

long long integer(std::string_view flag, const char* value) {
  char* end = nullptr;
  const long long v = std::strtoll(value, &end, 10);
  if (end == value || *end != '\0') {
    throw std::invalid_argument(std::string(flag) + " = '" + value + "': not an integer");
  }
  return v;
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string_view flag = argv[i];
    const auto value = [&]() -> const char* {
      if (i + 1 >= argc) throw std::invalid_argument(std::string(flag) + ": missing value");
      return argv[++i];
    };
    if (flag == "--port") {
      const long long p = integer(flag, value());
      if (p < 1 || p > 65535) {
        throw std::invalid_argument("--port = " + std::to_string(p) + ": not 1 to 65535");
      }
      a.port = static_cast<int>(p);
    } else if (flag == "--host") {
      a.host = value();
    } else if (flag == "--cycles") {
      const long long c = integer(flag, value());
      if (c < 0) throw std::invalid_argument("--cycles = " + std::to_string(c) + ": negative");
      a.cycles = static_cast<std::uint64_t>(c);
    } else if (flag == "--priority") {
      a.rt.fifo_priority = static_cast<int>(integer(flag, value()));
    } else if (flag == "--cpu") {
      a.rt.cpu = static_cast<int>(integer(flag, value()));
    } else if (flag == "--lock-memory") {
      a.rt.lock_memory = true;
    } else if (flag == "--stack-prefault") {
      const long long b = integer(flag, value());
      if (b < 0) throw std::invalid_argument("--stack-prefault = " + std::to_string(b));
      a.rt.stack_prefault_bytes = static_cast<std::size_t>(b);
    } else if (flag == "--handler-config") {
      a.handler.config = value();
    } else {
      throw std::invalid_argument("unknown argument '" + std::string(flag) + "'");
    }
  }
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  try {
    args = parse(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "hitflux-fri-client: " << e.what() << "\n" << kUsage;
    return 2;
  }
  try {
    auto handler = hitflux::port::make_fri_client_handler(args.handler);
    hitflux::port::FriClientAdapter adapter(*handler);
    KUKA::FRI::UdpConnection connection;
    KUKA::FRI::ClientApplication app(connection, adapter);
    hitflux::port::RtRunner rt(args.rt);  // process settings and their report only
    rt.prepare();
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::cout << "hitflux-fri-client: FRI client SDK " << hitflux::port::kFriClientVersionMajor
              << "." << hitflux::port::kFriClientVersionMinor << ", port " << args.port
              << (args.host.empty() ? "" : ", host " + args.host) << "\n";
    hitflux::port::print_report(std::cout, rt.report());
    if (!app.connect(args.port, args.host.empty() ? nullptr : args.host.c_str())) {
      std::cerr << "hitflux-fri-client: cannot open the FRI connection on port " << args.port
                << "\n";
      return 1;
    }
    bool ok = true;
    while (!g_stop.load() && (args.cycles == 0 || adapter.cycles() < args.cycles)) {
      ok = app.step();
      if (!ok) break;
    }
    app.disconnect();
    std::cout << "hitflux-fri-client: " << adapter.cycles() << " callbacks, "
              << adapter.sdk_exceptions() << " SDK exceptions caught, "
              << adapter.rejected_commands()
              << " commands refused; last status: " << hitflux::port::message(adapter.last_status())
              << "\n";
    if (!ok && !g_stop.load()) {
      std::cerr << "hitflux-fri-client: step() failed: the robot stopped sending or the "
                   "connection broke\n";
      return 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "hitflux-fri-client: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

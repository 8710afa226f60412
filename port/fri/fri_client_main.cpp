// hitflux-fri-client: KUKA's ClientApplication with hitflux's poll-based UDP
// connection (FriUdpConnection; the SDK's UdpConnection blocks in recvfrom
// with its default timeout and prints on every timeout), the FRI adapter and
// the handler from make_fri_client_handler(), under the RT runner's process
// settings. SIGINT/SIGTERM (sigaction without SA_RESTART) end the receive
// within one --receive-timeout slice even when no robot sends; --cycles
// receive rounds (a message or a slice without one) and --duration seconds end
// it whatever the session state. SDK exceptions caught in the callbacks are
// reported from here, at most once per second.
// KUKA's headers are not self-contained (friClientApplication.h uses NULL):
// the standard headers come first.
#include <signal.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>
#include <string_view>

#include <friClientApplication.h>

#include "hitflux/port/fri_client_adapter.hpp"
#include "hitflux/port/fri_client_handler.hpp"
#include "hitflux/port/fri_udp_connection.hpp"
#include "hitflux/port/rt_runner.hpp"

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free);
extern "C" void on_signal(int) { g_stop.store(true); }

/// Without SA_RESTART a blocking receive returns (EINTR) when the signal arrives.
bool install_stop_handler(int signal_number) {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  return sigaction(signal_number, &action, nullptr) == 0;
}

struct Args {
  int port = 30200;
  std::string host;  // empty: the SDK's default (any sender)
  std::uint64_t cycles = 0;  // receive rounds (0: no limit)
  double duration = 0.0;     // s (0: no limit)
  int receive_timeout_ms = 20;
  hitflux::port::RtOptions rt;
  hitflux::port::FriClientHandlerOptions handler;
};

const char* kUsage =
    "usage: hitflux-fri-client [--port N] [--host ADDR] [--cycles N] [--duration S]\n"
    "                          [--receive-timeout MS] [--priority P] [--cpu C] [--lock-memory]\n"
    "                          [--stack-prefault BYTES] [--handler-config S]\n";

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
    } else if (flag == "--duration") {
      const char* text = value();
      char* end = nullptr;
      const double d = std::strtod(text, &end);
      if (end == text || *end != '\0' || !(d >= 0.0) || d > 1e9) {
        throw std::invalid_argument("--duration = '" + std::string(text) +
                                    "': not a duration in seconds (0 to 1e9)");
      }
      a.duration = d;
    } else if (flag == "--receive-timeout") {
      const long long t = integer(flag, value());
      if (t < 1 || t > 100) {
        throw std::invalid_argument("--receive-timeout = " + std::to_string(t) +
                                    ": not 1 to 100 ms");
      }
      a.receive_timeout_ms = static_cast<int>(t);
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
    hitflux::port::FriUdpConnection connection(g_stop, args.receive_timeout_ms);
    connection.set_round_limit(args.cycles);
    KUKA::FRI::ClientApplication app(connection, adapter);
    hitflux::port::RtRunner rt(args.rt);  // process settings and their report only
    rt.prepare();
    if (!install_stop_handler(SIGINT) || !install_stop_handler(SIGTERM)) {
      std::cerr << "hitflux-fri-client: cannot install the SIGINT/SIGTERM handlers: "
                << std::strerror(errno) << "\n";
      return 1;
    }
    std::cout << "hitflux-fri-client: FRI client SDK " << hitflux::port::kFriClientVersionMajor
              << "." << hitflux::port::kFriClientVersionMinor << ", port " << args.port
              << (args.host.empty() ? "" : ", host " + args.host) << "\n";
    hitflux::port::print_report(std::cout, rt.report());
    if (!app.connect(args.port, args.host.empty() ? nullptr : args.host.c_str())) {
      std::cerr << "hitflux-fri-client: cannot open the FRI connection on port " << args.port
                << "\n";
      return 1;
    }
    std::cout << "hitflux-fri-client: listening on port " << args.port << std::endl;
    using Clock = std::chrono::steady_clock;
    const Clock::time_point start = Clock::now();
    if (args.duration > 0.0) {
      connection.set_deadline(start + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(args.duration)));
    }
    Clock::time_point last_report = start;
    std::uint64_t reported_exceptions = 0, reported_refusals = 0;
    const auto report = [&](Clock::time_point now) {
      const std::uint64_t e = adapter.sdk_exceptions(), r = adapter.rejected_commands();
      if (e != reported_exceptions || r != reported_refusals) {
        std::cerr << "hitflux-fri-client: " << (e - reported_exceptions)
                  << " SDK exceptions caught and " << (r - reported_refusals)
                  << " commands not written (the robot's command mode does not take them)\n";
        reported_exceptions = e;
        reported_refusals = r;
      }
      last_report = now;
    };
    // step() returns false on a message it could not decode or answer (the
    // client goes on) and when the connection's receive ends (a stop condition
    // or a socket error).
    std::uint64_t unanswered = 0;
    const auto datagrams = [&] { return connection.rounds() - connection.silent_rounds(); };
    for (;;) {
      const std::uint64_t datagrams_before = datagrams();
      const bool stepped = app.step();
      const Clock::time_point now = Clock::now();
      if (now - last_report >= std::chrono::seconds(1)) report(now);
      if (stepped) continue;
      if (datagrams() == datagrams_before || connection.failed()) break;
      ++unanswered;  // a datagram the SDK could not decode, or a reply it could not send
    }
    report(Clock::now());
    const bool broken = connection.failed();
    const std::uint64_t rounds = connection.rounds(), silent = connection.silent_rounds();
    app.disconnect();
    std::cout << "hitflux-fri-client: " << (g_stop.load() ? "stopped by a signal, " : "")
              << rounds << " receive rounds (" << silent << " without a message, " << unanswered
              << " not answered), "
              << adapter.cycles() << " callbacks, " << adapter.sdk_exceptions()
              << " SDK exceptions caught, " << adapter.rejected_commands()
              << " commands not written; last status: "
              << hitflux::port::message(adapter.last_status()) << "\n";
    if (broken) {
      std::cerr << "hitflux-fri-client: the UDP socket failed\n";
      return 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "hitflux-fri-client: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

// Errors of set-up code (validation before the real-time path runs, in tools
// and planners). With exceptions: std::invalid_argument carrying the message.
// Built with -fno-exceptions: the message on stderr, then std::abort(), which is
// what the standard library does with its own exceptions in such a build. The
// real-time path never reaches these: it returns a Status or a ConfigureResult.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <system_error>

namespace hitflux {

[[noreturn]] inline void throw_invalid_argument(const std::string& what) {
#if defined(__cpp_exceptions)
  throw std::invalid_argument(what);
#else
  std::fprintf(stderr, "hitflux: invalid argument: %s\n", what.c_str());
  std::abort();
#endif
}

[[noreturn]] inline void throw_logic_error(const std::string& what) {
#if defined(__cpp_exceptions)
  throw std::logic_error(what);
#else
  std::fprintf(stderr, "hitflux: logic error: %s\n", what.c_str());
  std::abort();
#endif
}

/// `code` is an errno value.
[[noreturn]] inline void throw_system_error(int code, const std::string& what) {
#if defined(__cpp_exceptions)
  throw std::system_error(code, std::generic_category(), what);
#else
  std::fprintf(stderr, "hitflux: %s: %s\n", what.c_str(),
               std::generic_category().message(code).c_str());
  std::abort();
#endif
}

}  // namespace hitflux

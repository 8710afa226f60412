// The handler hitflux-fri-client runs, from a factory so the program does not
// depend on which handler it is. port/fri/hold_position_handler.cpp defines a
// position-holding one; a build replaces it by setting
// HITFLUX_FRI_CLIENT_HANDLER_SOURCES before port/fri/part.cmake runs.
#pragma once

#include <memory>
#include <string>

#include "hitflux/port/cycle_handler.hpp"

namespace hitflux::port {

/// Command-line settings hitflux-fri-client passes to the factory.
struct FriClientHandlerOptions {
  std::string config;  ///< --handler-config value (empty: the handler's defaults)
};

/// Setup code: may throw (with a message naming the setting) on a bad config.
std::unique_ptr<CycleHandler<7>> make_fri_client_handler(const FriClientHandlerOptions& options);

}  // namespace hitflux::port

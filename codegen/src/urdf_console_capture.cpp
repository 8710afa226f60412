#include "urdf_console_capture.hpp"

namespace hitflux::codegen {

UrdfConsoleCapture::UrdfConsoleCapture() {
  // console_bridge only exposes the current handler; swapping twice reveals
  // the previous one without changing the state.
  saved_handler_ = console_bridge::getOutputHandler();
  console_bridge::restorePreviousOutputHandler();
  saved_previous_handler_ = console_bridge::getOutputHandler();
  console_bridge::restorePreviousOutputHandler();

  saved_level_ = console_bridge::getLogLevel();
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_WARN);
  console_bridge::useOutputHandler(&handler_);
}

UrdfConsoleCapture::~UrdfConsoleCapture() {
  console_bridge::useOutputHandler(saved_previous_handler_);
  console_bridge::useOutputHandler(saved_handler_);
  console_bridge::setLogLevel(saved_level_);
}

std::string UrdfConsoleCapture::text() const {
  std::string joined;
  for (const std::string& message : messages_) {
    if (!joined.empty()) joined += "; ";
    joined += message;
  }
  return joined;
}

void UrdfConsoleCapture::Handler::log(const std::string& text, console_bridge::LogLevel level,
                                      const char* /*filename*/, int /*line*/) {
  if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) owner_.has_errors_ = true;
  // Called from inside urdfdom (C-style code holding console_bridge's mutex): never throw.
  try {
    owner_.messages_.push_back(text);
  } catch (...) {
  }
}

}  // namespace hitflux::codegen

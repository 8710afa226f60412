// Captures what urdfdom reports through console_bridge while a URDF is parsed,
// so that its diagnostics end up in our error message instead of on stderr.
#pragma once

#include <console_bridge/console.h>

#include <string>
#include <vector>

namespace hitflux::codegen {

/// While alive, console_bridge messages of level warning and above go to this
/// object and nowhere else. The destructor restores the previous output
/// handler, the one before it (console_bridge keeps two) and the log level.
/// console_bridge state is process-global: do not parse URDFs on several
/// threads at once.
class UrdfConsoleCapture {
 public:
  UrdfConsoleCapture();
  ~UrdfConsoleCapture();
  UrdfConsoleCapture(const UrdfConsoleCapture&) = delete;
  UrdfConsoleCapture& operator=(const UrdfConsoleCapture&) = delete;

  /// True if an error-level message was logged.
  bool has_errors() const { return has_errors_; }
  /// Captured messages in order, joined with "; ".
  std::string text() const;

 private:
  class Handler : public console_bridge::OutputHandler {
   public:
    explicit Handler(UrdfConsoleCapture& owner) : owner_(owner) {}
    void log(const std::string& text, console_bridge::LogLevel level, const char* filename,
             int line) override;

   private:
    UrdfConsoleCapture& owner_;
  };

  Handler handler_{*this};
  std::vector<std::string> messages_;
  bool has_errors_ = false;
  console_bridge::OutputHandler* saved_handler_ = nullptr;
  console_bridge::OutputHandler* saved_previous_handler_ = nullptr;
  console_bridge::LogLevel saved_level_ = console_bridge::CONSOLE_BRIDGE_LOG_WARN;
};

}  // namespace hitflux::codegen

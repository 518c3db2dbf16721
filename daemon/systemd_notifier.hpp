// SystemdNotifier: tells systemd (Type=notify) that zipfabd is ready, what it is doing, that it
// is stopping, and pings the watchdog. Every call is a no-op when NOTIFY_SOCKET is not set (run
// by hand, in tests).
#pragma once

#include <chrono>
#include <optional>
#include <string>

namespace zipfab::daemon {

class SystemdNotifier {
 public:
  // Each returns true when the message was sent, false when there is no NOTIFY_SOCKET or sending
  // failed (never throws: the daemon runs on without systemd).
  bool ready(const std::string& status_text);   // "READY=1\nSTATUS=<text>"
  bool status(const std::string& status_text);  // "STATUS=<text>"
  bool stopping();                              // "STOPPING=1"
  bool ping();                                  // "WATCHDOG=1"

  // How often to ping(): half of WATCHDOG_USEC, as sd_watchdog_enabled(3) recommends; nullopt
  // when the watchdog is off (or WATCHDOG_PID names another process).
  std::optional<std::chrono::microseconds> watchdog_interval() const;

 private:
  bool send(const std::string& message);
};

}  // namespace zipfab::daemon

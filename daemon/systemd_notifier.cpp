#include "daemon/systemd_notifier.hpp"

#include <systemd/sd-daemon.h>

#include <algorithm>
#include <cstdint>

namespace zipfab::daemon {

namespace {

// A newline would start a new assignment in the notify message.
std::string one_line(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

}  // namespace

bool SystemdNotifier::ready(const std::string& status_text) {
  return send("READY=1\nSTATUS=" + one_line(status_text));
}

bool SystemdNotifier::status(const std::string& status_text) {
  return send("STATUS=" + one_line(status_text));
}

bool SystemdNotifier::stopping() {
  return send("STOPPING=1");
}

bool SystemdNotifier::ping() {
  return send("WATCHDOG=1");
}

std::optional<std::chrono::microseconds> SystemdNotifier::watchdog_interval() const {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) <= 0 || usec == 0) {
    return std::nullopt;
  }
  return std::chrono::microseconds(static_cast<std::int64_t>(usec / 2));
}

bool SystemdNotifier::send(const std::string& message) {
  // sd_notify returns 0 without NOTIFY_SOCKET, < 0 on error, > 0 when sent.
  return sd_notify(0, message.c_str()) > 0;
}

}  // namespace zipfab::daemon

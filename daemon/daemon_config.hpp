// DaemonConfig: /etc/zipfab/zipfabd.yaml (or --config): printers, state directory, socket, group.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace zipfab::daemon {

// A simulated printer the daemon runs itself (port: sim): a zipfab-sim process on a pty.
struct SimConfig {
  double time_scale = 0.05;       // real s per simulated s of motion
  double heat_time_scale = 0.05;  // real s per simulated s of heating
  bool advanced_ok = false;
  bool autoreport_temp = true;  // false: Cap:AUTOREPORT_TEMP:0 (zipfab-sim --no-autoreport)
  bool arcs = true;             // false: Cap:ARCS:0, G2/G3 unknown (zipfab-sim --no-arcs)
  double corrupt_rate = 0;
  double drop_ok_rate = 0;      // oks the firmware never sends
  double reply_latency_ms = 0;  // replies reach zipfabd this much later
  double serial_poll_ms = 0;    // the firmware reads its RX ring once per main loop this long
  std::string line_rules = "marlin2";  // marlin2: unnumbered lines run unchecked; marlin1: refused
  std::uint64_t seed = 1;
  long baud = 0;                         // 0: no byte delay
  std::int64_t stall_at_line = -1;       // >= 0: stop answering when this line arrives ...
  double stall_s = 5;                    // ... for this long (a printer that does not respond)
  std::int64_t stray_tail_at_line = -1;  // >= 0: run this line's command unnumbered first
  // The simulated firmware's own idle timers, in simulated seconds (0: off): zipfab-sim's
  // --stepper-timeout-s, --idle-timeout-s with --idle-timeout-style, --inactivity-shutdown-s.
  double stepper_timeout_s = 0;
  double idle_timeout_s = 0;
  std::string idle_timeout_style = "marlin";
  double inactivity_shutdown_s = 0;
  std::string program;  // zipfab-sim; "" = beside the zipfabd executable, then PATH
};

struct PrinterConfig {
  std::string name;  // [a-z0-9-_]+
  // A device path (/dev/ttyACM0, /dev/serial/by-id/...), "usb:<serial number>" (looked up with
  // libserialport at each connect), or "sim".
  std::string port;
  std::string profile;                 // printer profile name or YAML file (required)
  std::string material;                // default material profile (required)
  std::string mesh;                    // default mesh profile for STL jobs ("" = none)
  std::vector<std::string> overrides;  // key=value settings
  std::string window = "auto";         // auto | ping-pong | credit
  double reply_timeout_s = 0;  // silence before an M105 probe and between probes; 0: 6 s / 4 s
  SimConfig sim;               // when port is "sim"
  int line_in_file = 0;
};

// One address the web server listens on: "127.0.0.1:8090", "[::1]:8090", "0.0.0.0:8090".
struct HttpEndpoint {
  std::string address;      // as written, without brackets
  unsigned short port = 0;  // 0: any free port (daemon.info says which)
  bool loopback = false;
};

// `http:`: zipfabd's web server (docs/web.md). Off when the key is absent.
struct HttpConfig {
  std::vector<HttpEndpoint> listen;
  bool trust_loopback = false;        // requests from 127.0.0.1 / ::1 need no API key
  std::filesystem::path api_keys;     // "" = <state_dir>/api-keys
  std::uint64_t upload_max_mb = 200;  // POST /api/files/local beyond: 413
  std::uint64_t max_sessions = 16;    // logged-in browsers; one more is refused (503)
  int line_in_file = 0;
};

struct DaemonConfig {
  std::filesystem::path source;  // the file read ("" for text)
  std::vector<PrinterConfig> printers;
  std::filesystem::path state_dir = "/var/lib/zipfab";
  std::filesystem::path socket_path = "/run/zipfab/zipfabd.sock";
  std::string group = "zipfab";  // "" = the daemon's own group, no chown
  std::string log_level = "info";
  std::optional<HttpConfig> http;

  // Throws zipfab::InputError "FILE:LINE: key 'x': ..." (unknown keys, missing keys, bad values,
  // duplicate printer names, unknown profiles are checked by the daemon at start).
  static DaemonConfig load(const std::filesystem::path& path);
  static DaemonConfig parse(const std::string& yaml_text, const std::string& source_name);

  const PrinterConfig* printer(const std::string& name) const;  // nullptr if none
};

}  // namespace zipfab::daemon

// ControlClient: a blocking client of zipfabd's control socket (the CLI, the TUI, tests, bench).
#pragma once

#include <chrono>
#include <deque>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "daemon/rpc_error.hpp"

namespace zipfab::daemon {

// The daemon cannot be reached (no socket, refused, connection lost, timeout).
class ControlConnectionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ControlClient {
 public:
  // $ZIPFAB_SOCKET, else /run/zipfab/zipfabd.sock.
  static std::filesystem::path default_socket_path();

  // Connects; throws ControlConnectionError "cannot connect to zipfabd at PATH: <reason>".
  explicit ControlClient(const std::filesystem::path& socket_path);
  ~ControlClient();
  ControlClient(const ControlClient&) = delete;
  ControlClient& operator=(const ControlClient&) = delete;

  // Sends a request and waits for its reply; notifications that arrive meanwhile are kept for
  // next_notification(). Returns `result`; throws RpcError for an error reply and
  // ControlConnectionError when the connection fails or `timeout` passes.
  nlohmann::json call(const std::string& method,
                      const nlohmann::json& params = nlohmann::json::object(),
                      std::chrono::milliseconds timeout = std::chrono::seconds(30));

  // events.subscribe (optionally for one job).
  void subscribe(std::optional<long long> job = std::nullopt);

  // The next pushed notification ({"method":..,"params":..}), or nullopt after `timeout`.
  std::optional<nlohmann::json> next_notification(std::chrono::milliseconds timeout);

  // Sends raw bytes (tests of malformed requests) and reads one raw reply line: nullopt when the
  // server closed the connection, ControlConnectionError when `timeout` passes.
  void send_raw(const std::string& bytes);
  std::optional<std::string> read_raw_line(std::chrono::milliseconds timeout);

  // For poll() in the TUI; lines already buffered do not show up there, so after POLLIN drain
  // with next_notification(0ms) until nullopt.
  int fd() const { return fd_; }

 private:
  // The next line, or nullopt at `deadline` or (with `eof` set) when the server closed.
  std::optional<std::string> read_line(std::chrono::steady_clock::time_point deadline, bool& eof);
  void send_all(const std::string& bytes, std::chrono::steady_clock::time_point deadline);
  int fd_ = -1;
  std::filesystem::path path_;
  std::string input_;
  std::deque<nlohmann::json> notifications_;
  long long next_id_ = 1;
};

}  // namespace zipfab::daemon

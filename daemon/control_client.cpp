#include "daemon/control_client.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace zipfab::daemon {

namespace {

using Clock = std::chrono::steady_clock;

int remaining_ms(Clock::time_point deadline) {
  auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
  if (left.count() <= 0) return 0;
  return static_cast<int>(std::min<long long>(left.count(), 1 << 30));
}

Clock::time_point deadline_after(std::chrono::milliseconds timeout) {
  // Saturate: callers pass huge timeouts for "wait forever".
  if (timeout > std::chrono::hours(24 * 365)) timeout = std::chrono::hours(24 * 365);
  return Clock::now() + timeout;
}

RpcError error_of(const nlohmann::json& error) {
  if (!error.is_object()) return RpcError(rpc_code::internal_error, "malformed error reply");
  auto code = error.find("code");
  auto message = error.find("message");
  auto data = error.find("data");
  return RpcError(code != error.end() && code->is_number_integer() ? code->get<int>()
                                                                   : rpc_code::internal_error,
                  message != error.end() && message->is_string() ? message->get<std::string>()
                                                                 : "unknown error",
                  data != error.end() ? *data : nlohmann::json());
}

nlohmann::json notification_of(const nlohmann::json& message) {
  auto params = message.find("params");
  return {{"method", message["method"]},
          {"params", params != message.end() ? *params : nlohmann::json()}};
}

std::string connect_hint(int error) {
  if (error == ENOENT || error == ECONNREFUSED) {
    return " (is zipfabd running? set ZIPFAB_SOCKET or --socket)";
  }
  if (error == EACCES) return " (is your user in zipfabd's group?)";
  return "";
}

}  // namespace

std::filesystem::path ControlClient::default_socket_path() {
  const char* from_environment = std::getenv("ZIPFAB_SOCKET");
  if (from_environment != nullptr && *from_environment != '\0') return from_environment;
  return "/run/zipfab/zipfabd.sock";
}

ControlClient::ControlClient(const std::filesystem::path& socket_path) : path_(socket_path) {
  const std::string prefix = "cannot connect to zipfabd at " + path_.string() + ": ";
  sockaddr_un address{};
  if (path_.string().size() >= sizeof(address.sun_path)) {
    throw ControlConnectionError(prefix + "the path is too long");
  }
  fd_ = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw ControlConnectionError(prefix + std::strerror(errno));
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, path_.c_str(), sizeof(address.sun_path) - 1);
  if (connect(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    int error = errno;
    close(fd_);
    fd_ = -1;
    throw ControlConnectionError(prefix + std::strerror(error) + connect_hint(error));
  }
  // Non-blocking from here on: every wait goes through poll() with a deadline.
  fcntl(fd_, F_SETFL, fcntl(fd_, F_GETFL) | O_NONBLOCK);
}

ControlClient::~ControlClient() {
  if (fd_ >= 0) close(fd_);
}

nlohmann::json ControlClient::call(const std::string& method, const nlohmann::json& params,
                                   std::chrono::milliseconds timeout) {
  const auto deadline = deadline_after(timeout);
  const long long id = next_id_++;
  nlohmann::json request = {{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", params}};
  try {
    send_all(request.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n",
             deadline);
  } catch (const ControlConnectionError&) {
    // A server that refused us (-32003) has already said why; report that instead of EPIPE.
    bool eof = false;
    try {
      while (auto line = read_line(Clock::now(), eof)) {
        auto reply = nlohmann::json::parse(*line, nullptr, false);
        if (reply.is_object() && reply.contains("id") && reply["id"].is_null() &&
            reply.contains("error")) {
          throw error_of(reply["error"]);
        }
      }
    } catch (const ControlConnectionError&) {
    }
    throw;
  }
  for (;;) {
    bool eof = false;
    auto line = read_line(deadline, eof);
    if (!line) {
      if (eof) {
        throw ControlConnectionError("zipfabd at " + path_.string() +
                                     " closed the connection before replying to " + method);
      }
      throw ControlConnectionError("no reply from zipfabd at " + path_.string() + " to " + method +
                                   " within " + std::to_string(timeout.count()) + " ms");
    }
    auto message = nlohmann::json::parse(*line, nullptr, false);
    if (!message.is_object()) {
      throw ControlConnectionError("zipfabd at " + path_.string() +
                                   " sent a malformed line: " + line->substr(0, 200));
    }
    if (!message.contains("id")) {
      if (message.contains("method")) {
        notifications_.push_back(notification_of(message));
      }
      continue;
    }
    const auto& reply_id = message["id"];
    // id null: the server could not read our request (too large, refused).
    if (reply_id != id && !(reply_id.is_null() && message.contains("error"))) continue;
    if (auto error = message.find("error"); error != message.end()) throw error_of(*error);
    auto result = message.find("result");
    return result != message.end() ? *result : nlohmann::json();
  }
}

void ControlClient::subscribe(std::optional<long long> job) {
  nlohmann::json params = nlohmann::json::object();
  if (job) params["job"] = *job;
  call("events.subscribe", params);
}

std::optional<nlohmann::json> ControlClient::next_notification(std::chrono::milliseconds timeout) {
  const auto deadline = deadline_after(timeout);
  while (notifications_.empty()) {
    bool eof = false;
    auto line = read_line(deadline, eof);
    if (!line) {
      if (eof)
        throw ControlConnectionError("zipfabd at " + path_.string() + " closed the connection");
      return std::nullopt;
    }
    auto message = nlohmann::json::parse(*line, nullptr, false);
    // Replies to calls that timed out earlier are stale: skip them.
    if (message.is_object() && !message.contains("id") && message.contains("method")) {
      notifications_.push_back(notification_of(message));
    }
  }
  auto next = std::move(notifications_.front());
  notifications_.pop_front();
  return next;
}

void ControlClient::send_raw(const std::string& bytes) {
  send_all(bytes, deadline_after(std::chrono::seconds(30)));
}

std::optional<std::string> ControlClient::read_raw_line(std::chrono::milliseconds timeout) {
  bool eof = false;
  auto line = read_line(deadline_after(timeout), eof);
  if (!line && !eof) {
    throw ControlConnectionError("no line from zipfabd at " + path_.string() + " within " +
                                 std::to_string(timeout.count()) + " ms");
  }
  return line;
}

void ControlClient::send_all(const std::string& bytes,
                             std::chrono::steady_clock::time_point deadline) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      pollfd waiting{fd_, POLLOUT, 0};
      int ready = poll(&waiting, 1, remaining_ms(deadline));
      if (ready < 0 && errno == EINTR) continue;
      if (ready == 0) {
        throw ControlConnectionError("zipfabd at " + path_.string() +
                                     " does not read its socket (send timed out)");
      }
      continue;
    }
    throw ControlConnectionError("lost the connection to zipfabd at " + path_.string() + ": " +
                                 std::strerror(errno));
  }
}

std::optional<std::string> ControlClient::read_line(std::chrono::steady_clock::time_point deadline,
                                                    bool& eof) {
  eof = false;
  std::size_t scanned = 0;
  for (;;) {
    if (auto newline = input_.find('\n', scanned); newline != std::string::npos) {
      std::string line = input_.substr(0, newline);
      input_.erase(0, newline + 1);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      return line;
    }
    scanned = input_.size();
    std::array<char, 65536> buffer;
    ssize_t n = recv(fd_, buffer.data(), buffer.size(), 0);
    if (n > 0) {
      input_.append(buffer.data(), static_cast<std::size_t>(n));
      continue;
    }
    // The server closing with our unread bytes in its queue shows up as ECONNRESET: also EOF.
    if (n == 0 || (n < 0 && (errno == ECONNRESET || errno == EPIPE))) {
      eof = true;
      return std::nullopt;
    }
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      throw ControlConnectionError("lost the connection to zipfabd at " + path_.string() + ": " +
                                   std::strerror(errno));
    }
    pollfd waiting{fd_, POLLIN, 0};
    int ready = poll(&waiting, 1, remaining_ms(deadline));
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) return std::nullopt;
  }
}

}  // namespace zipfab::daemon

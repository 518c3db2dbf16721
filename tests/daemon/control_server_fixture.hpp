// The ControlServer tests' fixture: a server on a real Unix socket in a temporary directory,
// its event loop on a thread, and raw-socket helpers for what a client library would not send.
#pragma once

#include <grp.h>
#include <pwd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <atomic>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/post.hpp>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <limits>
#include <stdexcept>
#include <thread>

#include "daemon/control_client.hpp"
#include "daemon/control_server.hpp"
#include "daemon/rpc_error.hpp"

namespace zipfab::daemon::test {

using nlohmann::json;
using namespace std::chrono_literals;

constexpr auto kTimeout = 30s;

inline std::filesystem::path make_temp_dir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "zipfab-ctl-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  return pattern;
}

// A raw POSIX client, for peers ControlClient would not be (tiny receive buffer, half requests).
inline int raw_connect(const std::filesystem::path& path, int receive_buffer_bytes = 0) {
  int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error("socket failed");
  if (receive_buffer_bytes > 0) {
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes, sizeof(receive_buffer_bytes));
  }
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, path.c_str(), sizeof(address.sun_path) - 1);
  if (connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    close(fd);
    throw std::runtime_error(std::string("connect failed: ") + std::strerror(errno));
  }
  return fd;
}

inline void raw_send(int fd, const std::string& bytes) {
  ASSERT_EQ(send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL), static_cast<ssize_t>(bytes.size()));
}

inline std::string raw_read_line(int fd) {
  std::string line;
  char c = 0;
  while (recv(fd, &c, 1, 0) == 1 && c != '\n') line += c;
  return line;
}

inline std::string request(const json& id, const std::string& method,
                           const json& params = json::object()) {
  return json{{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", params}}.dump() + "\n";
}

class ControlServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = make_temp_dir();
    socket_path_ = dir_ / "zipfabd.sock";
  }

  void TearDown() override {
    stop_server();
    std::filesystem::remove_all(dir_);
  }

  ControlServerOptions options() const {
    ControlServerOptions result;
    result.socket_path = socket_path_;
    return result;
  }

  json handle(const RpcCall& call) {
    ++calls_;
    if (call.method == "echo") return call.params;
    if (call.method == "fail") throw RpcError(rpc_code::wrong_state, "wrong state");
    if (call.method == "boom") throw std::runtime_error("boom");
    if (call.method == "throw.int") throw 42;                      // not a std::exception
    if (call.method == "throw.json") return json::parse("1e400");  // out_of_range escapes
    if (call.method == "whoami") {
      json peer = call.peer.to_json();
      peer["client_id"] = call.client_id;
      return peer;
    }
    throw RpcError(rpc_code::method_not_found, "unknown method " + call.method);
  }

  void start_server(ControlServerOptions server_options) {
    server_ = std::make_unique<ControlServer>(io_, std::move(server_options),
                                              [this](const RpcCall& call) { return handle(call); });
    server_->start();
    thread_ = std::thread([this] { io_.run(); });
  }
  void start_server() { start_server(options()); }

  // Runs `f` on the server's thread and waits for it.
  template <typename F>
  auto on_io(F f) {
    std::packaged_task<decltype(f())()> task(std::move(f));
    auto result = task.get_future();
    boost::asio::post(io_, [&task] { task(); });
    return result.get();
  }

  void stop_server() {
    if (!server_) return;
    on_io([this] { server_->stop(); });
    work_.reset();
    io_.stop();
    thread_.join();
    server_.reset();
  }

  // Waits (generously) until `condition` holds on the server's thread.
  template <typename F>
  bool eventually(F condition) {
    auto deadline = std::chrono::steady_clock::now() + kTimeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (on_io(condition)) return true;
      std::this_thread::sleep_for(10ms);
    }
    return false;
  }

  json raw_reply(ControlClient& client) {
    auto line = client.read_raw_line(kTimeout);
    if (!line) throw std::runtime_error("connection closed");
    return json::parse(*line);
  }

  std::filesystem::path dir_;
  std::filesystem::path socket_path_;
  boost::asio::io_context io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work_ =
      boost::asio::make_work_guard(io_);
  std::unique_ptr<ControlServer> server_;
  std::thread thread_;
  std::atomic<int> calls_{0};
};

}  // namespace zipfab::daemon::test

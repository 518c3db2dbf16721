// bench/daemon's web figures: the WebSocket round trip, the page's button press (job.resume over
// /ws) to the return move, and how much of one core zipfabd's event loop takes with N WebSocket
// clients subscribed while a plate prints (one notify.status a second, and the layer events).
#pragma once

#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "bench/bench_process.hpp"
#include "bench/daemon_report.hpp"

namespace zipfab::bench {

// A key for the daemon of `config`, made as the operator makes one (zipfab api-key create).
inline std::string make_web_key(const fs::path& zipfab, const fs::path& config,
                                const fs::path& dir) {
  const auto out = dir / "key.out", err = dir / "key.err";
  const auto made =
      ProcessRun::run({zipfab.string(), "api-key", "create", "bench", "--config", config.string()},
                      out.string(), err.string(), 30);
  if (!made.ok()) throw std::runtime_error("zipfab api-key create: " + read_text(err));
  const std::string text = read_text(out);
  return text.substr(0, text.find('\n'));
}

// utime + stime of one thread, in seconds (/proc/PID/task/TID/stat, fields 14 and 15).
inline double thread_cpu_s(pid_t pid, pid_t tid) {
  std::ifstream in(fmt::format("/proc/{}/task/{}/stat", pid, tid));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const auto close = text.rfind(')');  // the name may hold spaces
  if (close == std::string::npos) throw std::runtime_error("cannot read the daemon's CPU time");
  std::istringstream fields(text.substr(close + 2));
  std::string field;
  long long utime = 0, stime = 0;
  for (int index = 3; fields >> field; ++index) {
    if (index == 14) utime = std::stoll(field);
    if (index == 15) {
      stime = std::stoll(field);
      break;
    }
  }
  return static_cast<double>(utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

// Lets this process open as many sockets as its hard limit allows.
inline void raise_file_limit() {
  rlimit limit{};
  if (::getrlimit(RLIMIT_NOFILE, &limit) == 0 && limit.rlim_cur < limit.rlim_max) {
    limit.rlim_cur = limit.rlim_max;
    ::setrlimit(RLIMIT_NOFILE, &limit);
  }
}

// `count` WebSocket clients, each subscribed to the notifications and reading all of them on
// one thread of this process.
class WebSocketCrowd {
 public:
  using Stream = boost::beast::websocket::stream<boost::beast::tcp_stream>;

  WebSocketCrowd(const std::string& address, const std::string& key, int count) {
    const auto colon = address.rfind(':');
    const auto endpoints = boost::asio::ip::tcp::resolver(io_).resolve(address.substr(0, colon),
                                                                       address.substr(colon + 1));
    for (int i = 0; i < count; ++i) {
      auto client = std::make_unique<Client>(io_);
      boost::beast::get_lowest_layer(client->ws).connect(endpoints);
      client->ws.set_option(boost::beast::websocket::stream_base::decorator(
          [key](boost::beast::websocket::request_type& request) {
            request.set("X-Api-Key", key);
          }));
      client->ws.handshake(address, "/ws");
      client->ws.write(boost::asio::buffer(
          std::string(R"({"jsonrpc":"2.0","id":1,"method":"events.subscribe"})")));
      clients_.push_back(std::move(client));
    }
    for (auto& client : clients_) read(*client);
    thread_ = std::thread([this] { io_.run(); });
  }
  ~WebSocketCrowd() {
    io_.stop();
    if (thread_.joinable()) thread_.join();
  }
  WebSocketCrowd(const WebSocketCrowd&) = delete;
  WebSocketCrowd& operator=(const WebSocketCrowd&) = delete;

  std::uint64_t messages() const { return messages_; }
  int closed() const { return closed_; }

 private:
  struct Client {
    explicit Client(boost::asio::io_context& io) : ws(io) {}
    Stream ws;
    boost::beast::flat_buffer buffer;
  };

  void read(Client& client) {
    client.ws.async_read(client.buffer,
                         [this, &client](boost::beast::error_code error, std::size_t) {
                           if (error) {
                             ++closed_;
                             return;
                           }
                           ++messages_;
                           client.buffer.consume(client.buffer.size());
                           read(client);
                         });
  }

  boost::asio::io_context io_;
  std::vector<std::unique_ptr<Client>> clients_;
  std::thread thread_;
  std::atomic<std::uint64_t> messages_{0};
  std::atomic<int> closed_{0};
};

// One WebSocket client for calls: the page's connection.
class WebSocketCaller {
 public:
  WebSocketCaller(const std::string& address, const std::string& key) : ws_(io_) {
    const auto colon = address.rfind(':');
    boost::beast::get_lowest_layer(ws_).connect(boost::asio::ip::tcp::resolver(io_).resolve(
        address.substr(0, colon), address.substr(colon + 1)));
    ws_.set_option(boost::beast::websocket::stream_base::decorator(
        [key](boost::beast::websocket::request_type& request) { request.set("X-Api-Key", key); }));
    ws_.handshake(address, "/ws");
  }
  // The reply to one call (an error reply throws).
  nlohmann::json call(const std::string& method, const nlohmann::json& params) {
    const int id = next_id_++;
    ws_.write(boost::asio::buffer(
        nlohmann::json{{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", params}}
            .dump()));
    while (true) {
      boost::beast::flat_buffer buffer;
      ws_.read(buffer);
      auto reply = nlohmann::json::parse(boost::beast::buffers_to_string(buffer.data()));
      if (!reply.contains("id") || reply["id"] != id) continue;
      if (reply.contains("error")) throw std::runtime_error(method + ": " + reply["error"].dump());
      return reply["result"];
    }
  }

 private:
  boost::asio::io_context io_;
  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  int next_id_ = 1;
};

// The event loop's share of one core with `clients` WebSocket clients over `window_s`.
struct CrowdLoad {
  int clients = 0;
  double loop_cpu_percent = 0;  // of one core: zipfabd's main thread, which runs the loop
  double messages_per_client_s = 0;
  int dropped = 0;        // clients the daemon closed (too far behind) or that failed
  bool printing = false;  // the printer printed through the whole window
};

}  // namespace zipfab::bench

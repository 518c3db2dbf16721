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
#include "daemon/control_client.hpp"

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

// The page's calls on its open WebSocket, while the job waits for the mesh.
inline void measure_web_round_trips(WebSocketCaller& page, int runs, std::vector<double>& info_ms,
                                    std::vector<double>& status_ms) {
  for (int i = 0; i < runs; ++i) {
    auto start = Clock::now();
    page.call("daemon.info", nlohmann::json::object());
    auto middle = Clock::now();
    page.call("printer.status", nlohmann::json::object());
    info_ms.push_back(ms_between(start, middle));
    status_ms.push_back(ms_between(middle, Clock::now()));
  }
}

// A plate that streams for a minute or more at 115200 baud: 300 layers of 100 short moves.
inline void write_load_gcode(const fs::path& path) {
  std::ofstream out(path);
  out << "; bench/daemon: the crowd's print\nG90\nM83\nG28\nG92 E0\n";
  for (int layer = 0; layer < 300; ++layer) {
    out << fmt::format(";LAYER:{}\nG1 Z{:.1f} F720\n", layer, 0.2 * (layer + 1));
    for (int move = 0; move < 100; ++move)
      out << fmt::format("G1 X{} Y{} E0.05 F3000\n", 100 + (move % 10), 100 + move / 10);
  }
  out << "M84\n";
}

// Submits the crowd's print when the printer has no job, confirms the bed clear (the plate
// before it is still on it), and waits until it prints.
inline void ensure_printing(daemon::ControlClient& calls, const fs::path& gcode) {
  auto status = calls.call("printer.status");
  if (status.value("state", "") == "printing") return;
  if (status["job"].is_null()) calls.call("job.submit", {{"path", gcode.string()}});
  for (auto deadline = Clock::now() + std::chrono::seconds(60); Clock::now() < deadline;) {
    status = calls.call("printer.status");
    const std::string state = status.value("state", "");
    if (state == "printing") return;
    if (state == "awaiting-bed-clear") calls.call("job.resume", {{"confirm", "bed-cleared"}});
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  throw std::runtime_error("the crowd's print did not start within 60 s: " + status.dump());
}

// For each crowd size: the event loop's share of one core over a window while a plate prints.
inline std::vector<CrowdLoad> measure_crowds(const std::vector<int>& counts, double window_s,
                                             daemon::ControlClient& calls, const std::string& web,
                                             const std::string& key, pid_t pid,
                                             const fs::path& dir) {
  const fs::path gcode = dir / "crowd.gcode";
  write_load_gcode(gcode);
  std::vector<CrowdLoad> out;
  for (int count : counts) {
    CrowdLoad load;
    load.clients = count;
    for (int attempt = 0; attempt < 3 && !load.printing; ++attempt) {
      ensure_printing(calls, gcode);
      WebSocketCrowd crowd(web, key, count);
      std::this_thread::sleep_for(std::chrono::seconds(1));  // subscribed, first statuses read
      const auto messages = crowd.messages();
      const double cpu = thread_cpu_s(pid, pid);
      const auto start = Clock::now();
      std::this_thread::sleep_for(std::chrono::duration<double>(window_s));
      const double wall_s = std::chrono::duration<double>(Clock::now() - start).count();
      load.loop_cpu_percent = 100 * (thread_cpu_s(pid, pid) - cpu) / wall_s;
      load.messages_per_client_s =
          count == 0 ? 0 : static_cast<double>(crowd.messages() - messages) / count / wall_s;
      load.dropped = crowd.closed();
      load.printing = calls.call("printer.status").value("state", "") == "printing";
    }
    out.push_back(load);
  }
  calls.call("job.cancel");
  return out;
}

inline void print_crowds(const std::vector<CrowdLoad>& crowds, double window_s, long baud) {
  std::cout << fmt::format(
      "\nWebSocket clients subscribed while a plate prints (sim baud {}, {:.0f} s windows); goal: "
      "the event loop under 5 % of one core:\n{:>8} {:>14} {:>18} {:>8} {:>9}\n",
      baud, window_s, "clients", "loop % core", "msgs/client/s", "dropped", "printing");
  int held = 0;
  for (const auto& load : crowds) {
    std::cout << fmt::format("{:>8} {:>14.2f} {:>18.2f} {:>8} {:>9}\n", load.clients,
                             load.loop_cpu_percent, load.messages_per_client_s, load.dropped,
                             load.printing ? "yes" : "NO");
    if (load.loop_cpu_percent < 5 && load.dropped == 0 && load.printing)
      held = std::max(held, load.clients);
  }
  std::cout << fmt::format("clients held under 5 % of a core: {}\n", held);
}

}  // namespace zipfab::bench

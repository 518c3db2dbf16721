// The web server under abuse while a plate prints: 1,000 malformed requests, half-open
// connections and a slow client. Each request gets a 4xx or is closed, the server keeps
// answering, and every command of the plate reaches the printer once, in order.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <thread>

#include "tests/daemon_e2e/daemon_fixture.hpp"
#include "tests/daemon_e2e/e2e_support.hpp"
#include "tests/daemon_e2e/web_client.hpp"
#include "tests/daemon_e2e/web_support.hpp"

namespace zipfab::test {
namespace {

using nlohmann::json;
using ::testing::StartsWith;

// A plain TCP connection to the web server, with a receive timeout.
class RawConnection {
 public:
  explicit RawConnection(const std::string& address) {
    const auto [host, port] = split_address(address);
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(std::stoi(port)));
    ::inet_pton(AF_INET, host.c_str(), &to.sin_addr);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&to), sizeof to) != 0)
      throw std::runtime_error("cannot connect to " + address);
    timeval timeout{2, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  }
  ~RawConnection() { ::close(fd_); }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  void send(const std::string& bytes) const {
    ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
  }
  // One response (its header and Content-Length bytes), or what arrives until the server
  // closes or 2 s pass without a byte.
  std::string receive() const {
    std::string out;
    char chunk[4096];
    for (ssize_t n; !complete(out) && (n = ::recv(fd_, chunk, sizeof chunk, 0)) > 0;)
      out.append(chunk, static_cast<std::size_t>(n));
    return out;
  }

 private:
  static bool complete(const std::string& reply) {
    const auto end = reply.find("\r\n\r\n");
    if (end == std::string::npos) return false;
    const auto length = reply.find("Content-Length: ");
    if (length == std::string::npos || length > end) return true;
    return reply.size() >= end + 4 + std::stoul(reply.substr(length + 16));
  }

 public:
 private:
  int fd_ = -1;
};

// Requests that are broken in one way each; `key` makes some of them reach past the key check.
std::vector<std::string> malformed_requests(const std::string& key) {
  const std::string auth = "X-Api-Key: " + key + "\r\n";
  const std::string form = "Content-Type: multipart/form-data; boundary=b\r\n";
  return {
      "HELLO\r\n\r\n",
      std::string("\0\0\0\0\r\n\r\n", 8),
      "GET\r\n\r\n",
      "GET / HTTP/9.9\r\n\r\n",
      "GET /api/version HTTP/1.1\r\nHost x\r\n\r\n",
      "GET /api/version HTTP/1.1\r\nX: " + std::string(17000, 'a') + "\r\n\r\n",
      "GET /" + std::string(17000, 'p') + " HTTP/1.1\r\n\r\n",
      "POST /api/login HTTP/1.1\r\nContent-Length: abc\r\n\r\n",
      "POST /api/login HTTP/1.1\r\nContent-Length: 5\r\nContent-Length: 6\r\n\r\nhello",
      "POST /api/login HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n",
      "POST /api/login HTTP/1.1\r\nContent-Length: 9\r\n\r\n{\"key\":1}",
      "POST /api/login HTTP/1.1\r\nContent-Length: 4\r\n\r\n[[[[",
      "POST /api/login HTTP/1.1\r\nContent-Length: 99999999999\r\n\r\n",
      "GET /api/job HTTP/1.1\r\n" + auth + "X-Api-Key: second\r\n\r\n",
      "DELETE /api/job HTTP/1.1\r\n" + auth + "\r\n",
      "GET /api/jobs/1/files/../../../../etc/passwd HTTP/1.1\r\n" + auth + "\r\n",
      "GET /api/jobs/99999999999999999999/files/x HTTP/1.1\r\n" + auth + "\r\n",
      "GET /printers/" + std::string(300, 'x') + "/api/job HTTP/1.1\r\n" + auth + "\r\n",
      "POST /api/files/local HTTP/1.1\r\n" + auth + form + "Content-Length: 10\r\n\r\n--b\r\nzzzzz",
      "POST /api/files/local HTTP/1.1\r\n" + auth +
          "Content-Type: multipart/form-data\r\nContent-Length: 3\r\n\r\nabc",
      "POST /api/files/local HTTP/1.1\r\n" + auth + form +
          "Content-Length: 80\r\n\r\n--b\r\nContent-Disposition: form-data; name=\"file\"; "
          "filename=\"../../x.gcode\"\r\n\r\nG1\r\n--b--\r\n",
      "POST /api/files/local HTTP/1.1\r\n" + form + "Content-Length: 5\r\n\r\n--b--",
      "GET /ws HTTP/1.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n" + auth +
          "Sec-WebSocket-Version: 99\r\n\r\n",
      "GET /ws HTTP/1.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\r\n",
      "GET /ws HTTP/1.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n" + auth +
          "Origin: http://evil.example\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
          "Sec-WebSocket-Version: 13\r\n\r\n",
  };
}

TEST(WebRobustness, MalformedRequestsHalfOpenAndSlowClientsDoNotDisturbAPrint) {
  DaemonFixture daemon("web-abuse", DaemonFixture::default_printer(0.05));
  daemon.append_config("http:\n  listen: 127.0.0.1:0\n");
  const std::string key = make_web_key(daemon, "tester");
  daemon.start();
  const pid_t pid = daemon.pid();
  const std::string at = web_address(daemon);
  const long long id = submit(daemon, kArc + " --printer sim1");
  daemon.wait_job(id, [](const json& j) {
    return j["status"] == "printing" && j["progress"]["last_acked_layer"].get<int>() >= 1;
  });

  // Half-open: a header that never ends, and a connection that says nothing.
  std::vector<std::unique_ptr<RawConnection>> half_open;
  for (int i = 0; i < 40; ++i) {
    half_open.push_back(std::make_unique<RawConnection>(at));
    if (i % 2 == 0) half_open.back()->send("GET /api/version HTTP/1.1\r\nHost: x\r\n");
  }
  // A slow client: a whole request, one byte every 20 ms, while the rest goes on.
  std::string slow_reply;
  std::jthread slow([&] {
    RawConnection connection(at);
    const std::string request = "GET /api/version HTTP/1.1\r\nHost: x\r\nX-Api-Key: " + key +
                                "\r\nConnection: close\r\n\r\n";
    for (char c : request) {
      connection.send(std::string(1, c));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    slow_reply = connection.receive();
  });

  const auto requests = malformed_requests(key);
  int answered_4xx = 0, closed_silently = 0;
  for (int i = 0; i < 1000; ++i) {
    const std::string& request = requests[static_cast<std::size_t>(i) % requests.size()];
    SCOPED_TRACE(request.substr(0, 80));
    RawConnection connection(at);
    connection.send(request);
    const std::string reply = connection.receive();
    if (reply.empty()) {
      ++closed_silently;
      continue;
    }
    ASSERT_THAT(reply, StartsWith("HTTP/1.1 4")) << reply.substr(0, 200);
    ++answered_4xx;
  }
  // Garbage over a WebSocket: errors, and the connection stays.
  WebSocketTestClient ws(at, std::nullopt, key);
  for (const std::string& text : {std::string("{"), std::string("[]"), std::string(5000, '['),
                                  std::string(R"({"jsonrpc":"2.0","id":1,"method":"nope"})")}) {
    ws.send_text(text);
    EXPECT_TRUE(ws.read().contains("error"));
  }
  slow.join();
  EXPECT_THAT(slow_reply, StartsWith("HTTP/1.1 200")) << slow_reply;
  EXPECT_GE(answered_4xx, 900) << closed_silently << " closed without a reply";
  EXPECT_EQ(daemon.call("job.get", {{"job", id}})["status"], "printing")
      << "the barrage must land while the plate prints";
  EXPECT_EQ(HttpTestClient(at).get("/api/version", {{"X-Api-Key", key}}).result_int(), 200);

  const auto job = daemon.wait_status(id, "done", std::chrono::seconds(300));
  half_open.clear();
  EXPECT_EQ(daemon.pid(), pid);
  const auto commands = file_commands(plate_gcode(daemon, id, 1));
  EXPECT_EQ(job["progress"]["commands_acked"], commands.size());
  EXPECT_EQ(executed_in_order(settled_trace(daemon.sim_trace()), commands), commands.size())
      << "every command of the file reached the printer once, in order";
}

}  // namespace
}  // namespace zipfab::test

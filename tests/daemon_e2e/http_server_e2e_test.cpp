// zipfabd's web server against a real daemon: /api/version as PrusaSlicer's connection test asks
// it, only with a key made by `zipfab api-key create`; what a broken or hostile request gets; and
// the daemon refusing to listen beyond loopback before a key exists.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include "tests/daemon_e2e/daemon_fixture.hpp"
#include "tests/daemon_e2e/web_client.hpp"
#include "tests/daemon_e2e/web_support.hpp"

namespace zipfab::test {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;
using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::StartsWith;

struct Client {
  asio::io_context io;
  tcp::socket socket{io};

  explicit Client(const DaemonFixture& daemon) {
    const auto [host, port] = split_address(web_address(daemon));
    asio::connect(socket, tcp::resolver(io).resolve(host, port));
  }
  http::response<http::string_body> get(const std::string& target, const std::string& key = {},
                                        http::verb verb = http::verb::get) {
    http::request<http::string_body> request{verb, target, 11};
    request.set(http::field::host, "localhost");
    if (!key.empty()) request.set("X-Api-Key", key);
    request.prepare_payload();
    http::write(socket, request);
    beast::flat_buffer buffer;
    http::response<http::string_body> response;
    http::read(socket, buffer, response);
    return response;
  }
  // Raw bytes in, the whole reply until the daemon closes the connection.
  std::string raw(const std::string& bytes) {
    asio::write(socket, asio::buffer(bytes));
    std::string reply;
    boost::system::error_code error;
    char chunk[4096];
    for (std::size_t n; (n = socket.read_some(asio::buffer(chunk), error)) > 0 && !error;)
      reply.append(chunk, n);
    return reply;
  }
};

TEST(HttpServer, VersionAnswersTheSlicersConnectionTestOnlyWithAKey) {
  DaemonFixture daemon("http-version");
  daemon.append_config("http:\n  listen: 127.0.0.1:0\n");
  const std::string key = make_web_key(daemon, "prusaslicer");
  daemon.start();
  Client client(daemon);
  const auto ok = client.get("/api/version", key);
  ASSERT_EQ(ok.result(), http::status::ok) << ok.body();
  EXPECT_EQ(ok[http::field::content_type], "application/json");
  const json version = json::parse(ok.body());
  EXPECT_EQ(version["api"], "0.1");
  EXPECT_THAT(version["text"].get<std::string>(), StartsWith("OctoPrint "));
  EXPECT_THAT(version["text"].get<std::string>(), HasSubstr("zipfab"));
  // Keep-alive: the same connection answers again, and refuses what it must.
  EXPECT_EQ(client.get("/api/version").result(), http::status::unauthorized);
  EXPECT_EQ(client.get("/api/version", key + "0").result(), http::status::unauthorized);
  EXPECT_EQ(client.get("/api/version?x=1", key).result(), http::status::ok);
  EXPECT_EQ(client.get("/api/version", key, http::verb::post).result(),
            http::status::method_not_allowed);
  EXPECT_EQ(client.get("/../../etc/passwd").result(), http::status::unauthorized);
  const auto missing = client.get("/../../etc/passwd", key);
  EXPECT_EQ(missing.result(), http::status::not_found);
  EXPECT_THAT(json::parse(missing.body())["error"].get<std::string>(), HasSubstr("no such"));
  // A revoked key is refused at once: the key file is read for every request.
  ASSERT_EQ(run_zipfab("api-key revoke prusaslicer --config " + daemon.config().string()).exit_code,
            0);
  EXPECT_EQ(client.get("/api/version", key).result(), http::status::unauthorized);
}

TEST(HttpServer, BrokenRequestsGetA4xxAndTheDaemonGoesOn) {
  DaemonFixture daemon("http-hostile");
  daemon.append_config("http:\n  listen: [127.0.0.1:0]\n");
  daemon.start();
  EXPECT_THAT(Client(daemon).raw("HELLO THERE\r\n\r\n"), StartsWith("HTTP/1.1 400 Bad Request"));
  EXPECT_THAT(
      Client(daemon).raw("GET / HTTP/1.1\r\nX-Big: " + std::string(20000, 'a') + "\r\n\r\n"),
      StartsWith("HTTP/1.1 431"));
  EXPECT_THAT(Client(daemon).raw("POST /api/version HTTP/1.1\r\nContent-Length: 5000000\r\n\r\n"),
              StartsWith("HTTP/1.1 413"));
  EXPECT_THAT(Client(daemon).raw(std::string("\0\1\2\3\r\n\r\n", 8)), StartsWith("HTTP/1.1 400"));
  // The socket and the web server still answer.
  EXPECT_EQ(daemon.call("daemon.info")["version"], ZIPFAB_VERSION);
  EXPECT_EQ(Client(daemon).get("/api/version").result(), http::status::unauthorized);
}

TEST(HttpServer, TrustedLoopbackNeedsNoKey) {
  DaemonFixture daemon("http-loopback");
  daemon.append_config("http: {listen: 127.0.0.1:0, trust_loopback: true}\n");
  daemon.start();
  EXPECT_EQ(Client(daemon).get("/api/version").result(), http::status::ok);
  EXPECT_THAT(Client(daemon).raw("GET /api/version HTTP/1.1\r\nHost: 127.0.0.1:1\r\n"
                                 "Connection: close\r\n\r\n"),
              StartsWith("HTTP/1.1 200"));
  // A page of another name that resolves to 127.0.0.1 (DNS rebinding) is not this machine.
  EXPECT_THAT(Client(daemon).raw("GET /api/version HTTP/1.1\r\nHost: rebound.example:8090\r\n"
                                 "Connection: close\r\n\r\n"),
              StartsWith("HTTP/1.1 401"));
}

TEST(HttpServer, BeyondLoopbackOnlyOnceAKeyExists) {
  DaemonFixture daemon("http-public");
  daemon.append_config("http:\n  listen: 0.0.0.0:0\n");
  try {
    daemon.start();
    ADD_FAILURE() << "zipfabd started on 0.0.0.0 without an API key";
  } catch (const std::runtime_error& error) {
    EXPECT_THAT(error.what(), HasSubstr("http.listen: a non-loopback address needs an API key "
                                        "first (zipfab api-key create NAME"));
  }
  DaemonFixture keyed("http-public-key");
  keyed.append_config("http:\n  listen: 0.0.0.0:0\n");
  make_web_key(keyed, "phone");
  keyed.start();
  EXPECT_THAT(keyed.call("daemon.info")["http"].at(0).get<std::string>(), StartsWith("0.0.0.0:"));
}

}  // namespace
}  // namespace zipfab::test

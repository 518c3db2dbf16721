// A client of zipfabd's web server for the tests (and bench/daemon): HTTP requests on one
// kept-alive connection, and a WebSocket speaking the control protocol's JSON-RPC.
#pragma once

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

namespace zipfab::test {

namespace web_client {
namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
}  // namespace web_client

// "HOST:PORT" -> {host, port}.
inline std::pair<std::string, std::string> split_address(const std::string& at) {
  const auto colon = at.rfind(':');
  return {at.substr(0, colon), at.substr(colon + 1)};
}

class HttpTestClient {
 public:
  using Response = web_client::http::response<web_client::http::string_body>;

  explicit HttpTestClient(const std::string& address) : address_(address) {
    const auto [host, port] = split_address(address);
    web_client::asio::connect(socket_, web_client::tcp::resolver(io_).resolve(host, port));
  }

  // One request; `headers` added as given (Cookie, Origin, X-Api-Key, X-CSRF-Token...).
  Response request(web_client::http::verb verb, const std::string& target,
                   const std::map<std::string, std::string>& headers = {},
                   const std::string& body = {}) {
    namespace http = web_client::http;
    http::request<http::string_body> out{verb, target, 11};
    out.set(http::field::host, address_);
    for (const auto& [name, value] : headers) out.set(name, value);
    out.body() = body;
    out.prepare_payload();
    // A server that refuses a large body early answers and stops reading: read its answer.
    boost::system::error_code write_error;
    http::write(socket_, out, write_error);
    Response in;
    http::read(socket_, buffer_, in);
    return in;
  }
  Response get(const std::string& target, const std::map<std::string, std::string>& headers = {}) {
    return request(web_client::http::verb::get, target, headers);
  }
  Response post(const std::string& target, const std::string& body,
                const std::map<std::string, std::string>& headers = {}) {
    return request(web_client::http::verb::post, target, headers, body);
  }
  const std::string& address() const { return address_; }

 private:
  std::string address_;
  web_client::asio::io_context io_;
  web_client::tcp::socket socket_{io_};
  web_client::beast::flat_buffer buffer_;
};

// A logged-in page: the session cookie and its CSRF token.
struct WebLogin {
  std::string cookie;  // "zipfab_session=..."
  std::string csrf;
  std::string name;
  std::string set_cookie;  // the header as the daemon sent it
};

inline WebLogin web_login(const std::string& address, const std::string& key) {
  HttpTestClient client(address);
  const auto reply =
      client.post("/api/login", nlohmann::json{{"key", key}}.dump(),
                  {{"Content-Type", "application/json"}, {"Origin", "http://" + address}});
  if (reply.result_int() != 200) throw std::runtime_error("login failed: " + reply.body());
  WebLogin login;
  login.set_cookie = std::string(reply[web_client::http::field::set_cookie]);
  login.cookie = login.set_cookie.substr(0, login.set_cookie.find(';'));
  const auto body = nlohmann::json::parse(reply.body());
  login.csrf = body["csrf"];
  login.name = body["name"];
  return login;
}

class WebSocketTestClient {
 public:
  // Opens /ws (with ?csrf= and the cookie of `login`, or with an API key when `key` is given).
  WebSocketTestClient(const std::string& address, const std::optional<WebLogin>& login,
                      const std::string& key = {}, const std::string& origin = {}) {
    namespace http = web_client::http;
    const auto [host, port] = split_address(address);
    web_client::beast::get_lowest_layer(ws_).connect(
        web_client::tcp::resolver(io_).resolve(host, port));
    ws_.set_option(web_client::websocket::stream_base::decorator(
        [login, key, origin, address](web_client::websocket::request_type& request) {
          if (login) request.set(http::field::cookie, login->cookie);
          if (!key.empty()) request.set("X-Api-Key", key);
          request.set(http::field::origin, origin.empty() ? "http://" + address : origin);
        }));
    ws_.handshake(address, login ? "/ws?csrf=" + login->csrf : std::string("/ws"));
  }

  // Sends a request and reads until its reply; notifications read meanwhile are kept.
  nlohmann::json call(const std::string& method,
                      const nlohmann::json& params = nlohmann::json::object()) {
    const int id = next_id_++;
    send({{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", params}});
    while (true) {
      auto message = read();
      if (message.contains("id") && message["id"] == id) return message;
      notifications_.push_back(std::move(message));
    }
  }
  void send(const nlohmann::json& message) {
    ws_.text(true);
    ws_.write(web_client::asio::buffer(message.dump()));
  }
  void send_text(const std::string& text) {
    ws_.text(true);
    ws_.write(web_client::asio::buffer(text));
  }
  nlohmann::json read() {
    web_client::beast::flat_buffer buffer;
    ws_.read(buffer);
    return nlohmann::json::parse(web_client::beast::buffers_to_string(buffer.data()));
  }
  // The next notification (kept ones first).
  nlohmann::json next_notification() {
    if (!notifications_.empty()) {
      auto first = std::move(notifications_.front());
      notifications_.erase(notifications_.begin());
      return first;
    }
    return read();
  }
  web_client::websocket::stream<web_client::beast::tcp_stream>& stream() { return ws_; }

 private:
  web_client::asio::io_context io_;
  web_client::websocket::stream<web_client::beast::tcp_stream> ws_{io_};
  std::vector<nlohmann::json> notifications_;
  int next_id_ = 1;
};

}  // namespace zipfab::test

// The web server's shared state and its request handling (detail of HttpServer): who is asking
// (http_access.cpp), the routes (http_routes.cpp), uploads (http_upload.cpp); the connections
// (http_server.cpp) and WebSocket clients (websocket_client.cpp) hold it by shared_ptr.
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "daemon/http_server.hpp"
#include "daemon/web_sessions.hpp"

namespace zipfab::daemon {

class WebSocketClient;

namespace web {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;
using Header = http::request_header<>;
using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;
using FileResponse = http::response<http::file_body>;
// A reply: text (JSON, the page) or a file (a job's G-code, its artifacts).
using Reply = std::variant<Response, FileResponse>;

// Who sent a request, once authenticated.
struct WebClient {
  std::string name;                 // the API key's name, or "loopback" (trust_loopback)
  std::optional<std::string> csrf;  // when it came with a session cookie: the token changes need
  std::string session_token;        // the cookie's token ("" without a session)
  std::string address;              // the peer's IP address
};

Response json_response(http::status status, const nlohmann::json& body, unsigned version,
                       bool keep_alive);
Response error_response(http::status status, const std::string& why, unsigned version = 11,
                        bool keep_alive = false);
// Beast 1.74's string_view is Boost's.
inline std::string_view sv(beast::string_view text) {
  return {text.data(), text.size()};
}
// Whether the connection stays open after the answer (HTTP/1.1 unless "close", 1.0 if asked).
bool keeps_alive(const Header& header);
// The value of `name` in a list of name=value items ("a=1&b=2", a Cookie header's "a=1; b=2"),
// or "" when absent.
std::string list_value(std::string_view list, char separator, std::string_view name);
// The path of a target without its query, and one query parameter ("" when absent).
std::string target_path(std::string_view target);
std::string query_parameter(std::string_view target, std::string_view name);

}  // namespace web

struct detail::HttpServerState {
  web::asio::io_context& io;
  HttpServerOptions options;
  WebSessions sessions;
  std::vector<web::tcp::acceptor> acceptors;
  std::vector<std::weak_ptr<web::tcp::socket>> sockets;    // closed by stop()
  std::vector<std::weak_ptr<WebSocketClient>> websockets;  // notified, closed by stop()
  std::uint64_t next_client_id = 1ULL << 32;               // above the Unix socket's ids
  bool stopped = false;

  HttpServerState(web::asio::io_context& context, HttpServerOptions opts)
      : io(context),
        options(std::move(opts)),
        sessions(options.max_sessions, options.session_idle) {}

  // http_access.cpp. The client, or the 401/403 for the request.
  std::variant<web::WebClient, web::Response> authenticate(const web::Header& header,
                                                           const web::tcp::endpoint& peer);
  // A request that changes something (every method but GET and HEAD, and the WebSocket): a
  // browser's must come from the page's own origin, and a session's carry its CSRF token
  // (`csrf_given`: the X-CSRF-Token header or the WebSocket's ?csrf=). The 403, or nothing.
  std::optional<web::Response> refuse_change(const web::Header& header,
                                             const web::WebClient& client,
                                             std::string_view csrf_given) const;
  web::Response login(const web::Request& request, const web::tcp::endpoint& peer);
  web::Response logout(const web::Request& request, const web::WebClient& client);

  // http_routes.cpp: a request with a body of at most max_body_bytes, authenticated.
  web::Reply route(const web::Request& request, const web::WebClient& client);
  // The routes that need no key: the page's files and the login. Nothing for other paths.
  std::optional<web::Reply> route_public(const web::Request& request,
                                         const web::tcp::endpoint& peer);

  // http_upload.cpp: POST /api/files/local, its body already in `body_file` (removed after).
  web::Response upload(const web::Header& header, const web::WebClient& client,
                       const std::filesystem::path& body_file);

  // Calls the daemon's method table as `client`.
  nlohmann::json call(const web::WebClient& client, const std::string& method,
                      nlohmann::json params);
};

}  // namespace zipfab::daemon

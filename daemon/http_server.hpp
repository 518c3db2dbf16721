// HttpServer: zipfabd's web server, on the daemon's event loop (Boost.Beast): the page and its
// WebSocket (the control protocol's JSON-RPC, through the daemon's one method table), logins
// with an API key, job files, and the part of OctoPrint's API the slicers upload with. Every
// request is authenticated first (ApiKeyStore, WebSessions). docs/web.md.
#pragma once

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "daemon/daemon_config.hpp"
#include "daemon/rpc_line.hpp"

namespace zipfab::daemon {

namespace detail {
struct HttpServerState;  // shared with the connections, which may outlive the server object
}

struct HttpServerOptions {
  std::vector<HttpEndpoint> listen;
  bool trust_loopback = false;                    // loopback clients need no key
  std::filesystem::path api_keys;                 // the key file, read again for every request
  std::filesystem::path state_dir;                // jobs/ (their files) and uploads/
  std::size_t max_header_bytes = 16 << 10;        // beyond: 431, and the connection closes
  std::size_t max_body_bytes = 1 << 20;           // beyond: 413 (uploads: max_upload_bytes)
  std::size_t max_upload_bytes = 200ULL << 20;    // POST /api/files/local
  std::size_t max_sessions = 16;                  // logged-in browsers
  std::chrono::seconds session_idle{12 * 3600};   // a session unused this long ends
  std::chrono::milliseconds idle_timeout{30000};  // a connection silent this long is closed
  std::string version;                            // zipfab's, in /api/version's text
  // The page's files from this folder instead of the built-in ones ($ZIPFAB_WEB_DIR: for work on
  // the page without a rebuild); only names of web_assets() are served from it.
  std::filesystem::path web_dir;
  // The daemon's method table (RpcMethods::dispatch); throws RpcError. Called on the event loop.
  RpcHandler dispatch;
};

// Single-threaded: call every member on the io_context's thread (or while it is not running).
class HttpServer {
 public:
  HttpServer(boost::asio::io_context& io, HttpServerOptions options);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Binds and listens on every address. std::runtime_error naming the address when one cannot be
  // bound, and InputError when an address is not loopback and the key file holds no key (anyone
  // on the network could then reach the printers) or cannot be read.
  void start();
  // Closes the listeners and every connection.
  void stop();
  // "ADDRESS:PORT" per listener, with the port chosen when 0 was asked.
  std::vector<std::string> endpoints() const;

  // Sends a notification to the WebSocket clients that subscribed (as ControlServer::notify).
  void notify(const std::string& method, const nlohmann::json& params);
  std::size_t websocket_count() const;

 private:
  std::shared_ptr<detail::HttpServerState> impl_;
};

}  // namespace zipfab::daemon

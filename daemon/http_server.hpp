// HttpServer: zipfabd's web server, on the daemon's event loop (Boost.Beast): so far the part of
// OctoPrint's API a slicer tests its connection with (GET /api/version), behind the API keys of
// ApiKeyStore. The page, its WebSocket and the uploads are to come (issue 14; docs/web.md).
#pragma once

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "daemon/daemon_config.hpp"

namespace zipfab::daemon {

namespace detail {
struct HttpServerState;  // shared with the connections, which may outlive the server object
}

struct HttpServerOptions {
  std::vector<HttpEndpoint> listen;
  bool trust_loopback = false;                    // loopback clients need no key
  std::filesystem::path api_keys;                 // the key file, read again for every request
  std::size_t max_header_bytes = 16 << 10;        // beyond: 431, and the connection closes
  std::size_t max_body_bytes = 1 << 20;           // beyond: 413
  std::chrono::milliseconds idle_timeout{30000};  // a connection silent this long is closed
  std::string version;                            // zipfab's, in /api/version's text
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

 private:
  std::shared_ptr<detail::HttpServerState> impl_;
};

}  // namespace zipfab::daemon

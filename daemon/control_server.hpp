// ControlServer: the daemon's Unix socket, JSON-RPC 2.0 one message per line, with pushed
// notifications for subscribers (docs/control-protocol.md).
#pragma once

#include <sys/types.h>

#include <boost/asio/io_context.hpp>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "daemon/peer_credentials.hpp"
#include "daemon/rpc_line.hpp"

namespace zipfab::daemon {

struct ControlServerOptions {
  std::filesystem::path socket_path;
  std::optional<gid_t> group;              // chown the socket to it; peers outside it are refused
  unsigned mode = 0660;                    // socket file mode
  std::size_t max_line_bytes = 1 << 20;    // longer requests get -32002 and the connection closes
  std::size_t max_queued_bytes = 8 << 20;  // a subscriber this far behind is dropped
};

// Single-threaded: call every member on the io_context's thread (or while it is not running).
class ControlServer {
 public:
  // Runs on the io_context's thread; throws RpcError for an error reply; any other exception
  // becomes -32603 (rpc_line.hpp). `events.subscribe` is answered by the server itself.
  using Handler = RpcHandler;

  ControlServer(boost::asio::io_context& io, ControlServerOptions options, Handler handler);
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  // Binds and listens. A socket file left by a dead daemon is replaced; one that a live daemon
  // answers on is not (std::runtime_error naming the path). Sets mode and group.
  void start();
  // Closes the listener and every client, removes the socket file.
  void stop();

  // Sends {"jsonrpc":"2.0","method":method,"params":params} to every subscriber (whose filter,
  // if any, matches params["job"]). Never blocks: writes are queued per client.
  void notify(const std::string& method, const nlohmann::json& params);

  std::size_t client_count() const;
  std::size_t subscriber_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace zipfab::daemon

// WebSocketClient: one browser (or tool) on /ws: the control protocol's JSON-RPC 2.0, one
// request or reply per text message, through the daemon's one method table, and after
// events.subscribe the same notifications as the Unix socket (docs/control-protocol.md).
#pragma once

#include <boost/beast/websocket.hpp>
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "daemon/event_subscription.hpp"
#include "daemon/http_server_state.hpp"

namespace zipfab::daemon {

class WebSocketClient : public std::enable_shared_from_this<WebSocketClient> {
 public:
  WebSocketClient(web::tcp::socket socket, std::shared_ptr<detail::HttpServerState> server,
                  web::WebClient client);

  // Answers the upgrade request, then reads requests until the client goes.
  void start(const web::Request& upgrade);
  // Queues a notification (a rpc_notification_line) when subscribed and it is for this client.
  void notify(const std::string& method, const std::string& line, std::optional<long long> job);
  void close();
  bool closed() const { return closed_; }

 private:
  void read();
  void on_message();
  void send(std::string text);
  void write();

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  std::shared_ptr<detail::HttpServerState> server_;
  web::WebClient client_;
  PeerCredentials peer_;
  std::uint64_t id_ = 0;
  boost::beast::flat_buffer buffer_;
  std::deque<std::string> queue_;
  std::size_t queued_bytes_ = 0;
  bool writing_ = false;
  bool closed_ = false;
  EventSubscription events_;
};

}  // namespace zipfab::daemon

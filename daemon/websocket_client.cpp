#include "daemon/websocket_client.hpp"

#include <spdlog/spdlog.h>

#include "daemon/rpc_error.hpp"

namespace zipfab::daemon {

namespace {

namespace websocket = boost::beast::websocket;
using namespace web;

constexpr std::size_t kMaxMessageBytes = 1 << 20;    // a request; beyond it the client is closed
constexpr std::size_t kMaxQueuedBytes = 8ULL << 20;  // unread replies; beyond it the client goes

}  // namespace

WebSocketClient::WebSocketClient(tcp::socket socket,
                                 std::shared_ptr<detail::HttpServerState> server, WebClient client)
    : ws_(std::move(socket)), server_(std::move(server)), client_(std::move(client)) {
  peer_ = PeerCredentials::web(client_.name, client_.address);
  id_ = server_->next_client_id++;
}

void WebSocketClient::start(const Request& upgrade) {
  beast::get_lowest_layer(ws_).expires_never();  // the websocket's own timeouts from here on
  auto timeouts = websocket::stream_base::timeout::suggested(beast::role_type::server);
  timeouts.idle_timeout = std::chrono::seconds(60);  // a ping at half of it: dead peers go
  timeouts.keep_alive_pings = true;
  ws_.set_option(timeouts);
  ws_.read_message_max(kMaxMessageBytes);
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& response) { response.set(http::field::server, "zipfabd"); }));
  ws_.async_accept(upgrade, [self = shared_from_this()](beast::error_code error) {
    if (error || self->server_->stopped) return self->close();
    self->read();
  });
}

void WebSocketClient::read() {
  ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code error, std::size_t) {
    if (self->closed_ || self->server_->stopped) return;
    if (error) return self->close();
    self->on_message();
    self->read();
  });
}

void WebSocketClient::on_message() {
  const std::string text = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  auto reply = answer_rpc_line(text, peer_, id_, [&](const RpcCall& call) -> nlohmann::json {
    if (call.method != "events.subscribe") return server_->options.dispatch(call);
    return events_.subscribe(call.params);
  });
  if (reply && !closed_) send(std::move(*reply));
}

void WebSocketClient::notify(const std::string& method, const std::string& line,
                             std::optional<long long> job) {
  if (closed_ || !events_.wants(method, job)) return;
  send(line);
}

void WebSocketClient::send(std::string text) {
  if (closed_) return;
  if (!text.empty() && text.back() == '\n') text.pop_back();
  queued_bytes_ += text.size();
  if (queued_bytes_ > kMaxQueuedBytes) {
    spdlog::warn("http: closing the WebSocket of {} ({}): more than {} bytes unread", client_.name,
                 client_.address, kMaxQueuedBytes);
    return close();
  }
  queue_.push_back(std::move(text));
  if (!writing_) write();
}

void WebSocketClient::write() {
  writing_ = true;
  ws_.text(true);
  ws_.async_write(asio::buffer(queue_.front()),
                  [self = shared_from_this()](beast::error_code error, std::size_t) {
                    if (self->closed_) return;
                    if (error) return self->close();
                    self->queued_bytes_ -= self->queue_.front().size();
                    self->queue_.pop_front();
                    self->writing_ = false;
                    if (!self->queue_.empty()) self->write();
                  });
}

void WebSocketClient::close() {
  if (closed_) return;
  closed_ = true;
  beast::error_code ignored;
  beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
  beast::get_lowest_layer(ws_).socket().close(ignored);
}

}  // namespace zipfab::daemon

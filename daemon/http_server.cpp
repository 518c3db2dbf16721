#include "daemon/http_server.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <boost/beast/websocket.hpp>
#include <stdexcept>

#include "core/input_error.hpp"
#include "daemon/api_key_store.hpp"
#include "daemon/event_subscription.hpp"
#include "daemon/http_server_state.hpp"
#include "daemon/rpc_line.hpp"
#include "daemon/websocket_client.hpp"

namespace zipfab::daemon {

namespace {

using namespace web;

bool is_upload(const Header& header) {
  const std::string path = target_path(sv(header.target()));
  return header.method() == http::verb::post &&
         (path == "/api/files/local" ||
          (path.starts_with("/printers/") && path.ends_with("/api/files/local")));
}

// One client connection: requests read one after another, each answered before the next. The
// header comes first: who asks is known before any body is read, and an upload's body goes to a
// file, not to memory.
class HttpConnection : public std::enable_shared_from_this<HttpConnection> {
 public:
  HttpConnection(tcp::socket socket, std::shared_ptr<detail::HttpServerState> server)
      : stream_(std::move(socket)), server_(std::move(server)) {}

  void start() {
    boost::system::error_code ignored;
    peer_ = stream_.socket().remote_endpoint(ignored);
    read_header();
  }
  tcp::socket& socket() { return stream_.socket(); }

 private:
  void read_header() {
    header_.emplace();
    header_->header_limit(static_cast<std::uint32_t>(server_->options.max_header_bytes));
    header_->body_limit(
        std::max(server_->options.max_body_bytes, server_->options.max_upload_bytes));
    stream_.expires_after(server_->options.idle_timeout);
    http::async_read_header(stream_, buffer_, *header_,
                            [self = shared_from_this()](beast::error_code error, std::size_t) {
                              self->on_header(error);
                            });
  }

  // A read that failed: the answer, or nothing when the client is gone.
  bool answer_error(beast::error_code error) {
    if (error == http::error::end_of_stream || error == beast::error::timeout ||
        error == asio::error::operation_aborted || error == asio::error::connection_reset ||
        error == asio::error::eof) {
      close();
      return true;
    }
    if (error == http::error::header_limit)
      send(error_response(http::status::request_header_fields_too_large,
                          "the request's header is too large"));
    else if (error == http::error::body_limit)
      send(error_response(http::status::payload_too_large, "the request is too large"));
    else
      send(error_response(http::status::bad_request, "not an HTTP request: " + error.message()));
    return true;
  }

  void on_header(beast::error_code error) {
    if (server_->stopped) return;
    if (error) {
      answer_error(error);
      return;
    }
    if (is_upload(header_->get())) return read_upload();
    const auto length = header_->content_length();
    if (length && *length > server_->options.max_body_bytes)
      return send(error_response(http::status::payload_too_large, "the request is too large"));
    request_.emplace(std::move(*header_));
    request_->body_limit(server_->options.max_body_bytes);
    http::async_read(stream_, buffer_, *request_,
                     [self = shared_from_this()](beast::error_code read_error, std::size_t) {
                       if (self->server_->stopped) return;
                       if (read_error) {
                         self->answer_error(read_error);
                         return;
                       }
                       self->on_request(self->request_->get());
                     });
  }

  void on_request(const Request& request) {
    try {
      if (auto reply = server_->route_public(request, peer_)) return send(std::move(*reply));
      auto who = server_->authenticate(request, peer_);
      if (auto* refused = std::get_if<Response>(&who)) return send(std::move(*refused));
      const auto& client = std::get<WebClient>(who);
      const bool websocket = beast::websocket::is_upgrade(request);
      if (websocket ||
          (request.method() != http::verb::get && request.method() != http::verb::head)) {
        const std::string csrf = websocket ? query_parameter(sv(request.target()), "csrf")
                                           : std::string(sv(request["X-CSRF-Token"]));
        if (auto refused = server_->refuse_change(request, client, csrf))
          return send(std::move(*refused));
      }
      if (websocket && target_path(sv(request.target())) == "/ws") return upgrade(request, client);
      send(server_->route(request, client));
    } catch (const std::exception& error) {
      spdlog::error("http: {} {}: {}", std::string(request.method_string()),
                    std::string(request.target().substr(0, 200)), error.what());
      send(
          error_response(http::status::internal_server_error, "internal error; see zipfabd's log"));
    }
  }

  void upgrade(const Request& request, const WebClient& client) {
    auto socket = stream_.release_socket();
    auto ws = std::make_shared<WebSocketClient>(std::move(socket), server_, client);
    std::erase_if(server_->websockets, [](const auto& weak) {
      auto live = weak.lock();
      return !live || live->closed();
    });
    server_->websockets.push_back(ws);
    ws->start(request);
  }

  void read_upload() {
    const auto& header = header_->get();
    auto who = server_->authenticate(header, peer_);
    if (auto* refused = std::get_if<Response>(&who)) {
      refused->keep_alive(false);  // its body is not read
      return send(std::move(*refused));
    }
    client_ = std::get<WebClient>(who);
    if (auto refused = server_->refuse_change(header, client_, sv(header["X-CSRF-Token"]))) {
      refused->keep_alive(false);
      return send(std::move(*refused));
    }
    const auto incoming = server_->options.state_dir / "uploads" / ".incoming";
    std::error_code made;
    std::filesystem::create_directories(incoming, made);
    body_file_ = incoming / ApiKeyStore::random_hex(12);
    upload_.emplace(std::move(*header_));
    beast::error_code error;
    upload_->get().body().open(body_file_.c_str(), beast::file_mode::write, error);
    if (error) {
      spdlog::error("http: cannot write {}: {}", body_file_.string(), error.message());
      return send(error_response(http::status::internal_server_error, "cannot store the upload"));
    }
    // curl (PrusaSlicer) waits for this before it sends a large body.
    if (beast::iequals(upload_->get()[http::field::expect], "100-continue")) {
      auto go_on = std::make_shared<http::response<http::empty_body>>(http::status::continue_, 11);
      http::async_write(
          stream_, *go_on,
          [self = shared_from_this(), go_on](beast::error_code write_error, std::size_t) {
            if (write_error) return self->close();
            self->read_upload_body();
          });
      return;
    }
    read_upload_body();
  }

  void read_upload_body() {
    stream_.expires_after(server_->options.idle_timeout);
    http::async_read(
        stream_, buffer_, *upload_,
        [self = shared_from_this()](beast::error_code error, std::size_t) {
          self->upload_->get().body().close();
          if (self->server_->stopped) return self->discard_upload();
          if (error) {
            self->discard_upload();
            self->answer_error(error);
            return;
          }
          Response reply;
          try {
            reply = self->server_->upload(self->upload_->get(), self->client_, self->body_file_);
          } catch (const std::exception& failure) {  // a full disk, say
            spdlog::error("http: upload: {}", failure.what());
            reply = error_response(http::status::internal_server_error,
                                   "the upload could not be stored; see zipfabd's log");
          }
          self->discard_upload();
          self->send(std::move(reply));
        });
  }

  void discard_upload() {
    std::error_code ignored;
    if (!body_file_.empty()) std::filesystem::remove(body_file_, ignored);
    body_file_.clear();
  }

  template <class Message>
  void send(Message response) {
    auto message = std::make_shared<Message>(std::move(response));
    stream_.expires_after(server_->options.idle_timeout);
    http::async_write(stream_, *message,
                      [self = shared_from_this(), message](beast::error_code error, std::size_t) {
                        if (error) return self->close();
                        if (!message->keep_alive()) return self->linger();
                        self->read_header();
                      });
  }
  void send(Reply reply) {
    std::visit([this](auto&& response) { send(std::move(response)); }, std::move(reply));
  }

  // After a last answer (a refusal before the body was read): stop sending, and read what the
  // client still sends for a moment, so that it reads the answer instead of a reset.
  void linger() {
    boost::system::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
    stream_.expires_after(std::chrono::seconds(2));
    drain();
  }
  void drain() {
    stream_.async_read_some(asio::buffer(scratch_),
                            [self = shared_from_this()](beast::error_code error, std::size_t) {
                              if (error || self->server_->stopped) return self->close();
                              self->drain();
                            });
  }

  void close() {
    discard_upload();
    boost::system::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
    stream_.socket().close(ignored);
  }

  beast::tcp_stream stream_;
  std::shared_ptr<detail::HttpServerState> server_;
  beast::flat_buffer buffer_;
  std::array<char, 16384> scratch_{};  // what linger() reads and drops
  std::optional<http::request_parser<http::empty_body>> header_;
  std::optional<http::request_parser<http::string_body>> request_;
  std::optional<http::request_parser<http::file_body>> upload_;
  std::filesystem::path body_file_;
  WebClient client_;
  tcp::endpoint peer_;
};

void accept(const std::shared_ptr<detail::HttpServerState>& server, tcp::acceptor& acceptor) {
  acceptor.async_accept([server, &acceptor](boost::system::error_code error, tcp::socket socket) {
    if (server->stopped || error == asio::error::operation_aborted) return;
    if (!error) {
      auto connection = std::make_shared<HttpConnection>(std::move(socket), server);
      std::erase_if(server->sockets, [](const auto& weak) { return weak.expired(); });
      server->sockets.push_back(std::shared_ptr<tcp::socket>(connection, &connection->socket()));
      connection->start();
    }
    accept(server, acceptor);
  });
}

}  // namespace

HttpServer::HttpServer(asio::io_context& io, HttpServerOptions options)
    : impl_(std::make_shared<detail::HttpServerState>(io, std::move(options))) {}

HttpServer::~HttpServer() {
  stop();
}

void HttpServer::start() {
  bool public_address = false;
  for (const auto& endpoint : impl_->options.listen) public_address |= !endpoint.loopback;
  if (public_address && ApiKeyStore::load(impl_->options.api_keys).entries().empty())
    throw InputError(fmt::format(
        "http.listen: a non-loopback address needs an API key first (zipfab api-key create NAME; "
        "none in {})",
        impl_->options.api_keys.string()));
  for (const auto& endpoint : impl_->options.listen) {
    const tcp::endpoint at(asio::ip::make_address(endpoint.address), endpoint.port);
    tcp::acceptor& acceptor = impl_->acceptors.emplace_back(impl_->io);
    boost::system::error_code error;
    acceptor.open(at.protocol(), error);
    if (!error) acceptor.set_option(asio::socket_base::reuse_address(true), error);
    if (!error) acceptor.bind(at, error);
    if (!error) acceptor.listen(asio::socket_base::max_listen_connections, error);
    if (error)
      throw std::runtime_error(fmt::format("http: cannot listen on {}:{}: {}", endpoint.address,
                                           endpoint.port, error.message()));
  }
  for (auto& acceptor : impl_->acceptors) accept(impl_, acceptor);
}

void HttpServer::stop() {
  if (!impl_ || impl_->stopped) return;
  impl_->stopped = true;
  boost::system::error_code ignored;
  for (auto& acceptor : impl_->acceptors) acceptor.close(ignored);
  for (auto& weak : impl_->sockets)
    if (auto socket = weak.lock()) socket->close(ignored);
  for (auto& weak : impl_->websockets)
    if (auto ws = weak.lock()) ws->close();
  impl_->sockets.clear();
  impl_->websockets.clear();
}

std::vector<std::string> HttpServer::endpoints() const {
  std::vector<std::string> out;
  for (const auto& acceptor : impl_->acceptors) {
    boost::system::error_code error;
    const auto at = acceptor.local_endpoint(error);
    if (error) continue;
    const auto address = at.address().to_string();
    out.push_back(at.address().is_v6() ? fmt::format("[{}]:{}", address, at.port())
                                       : fmt::format("{}:{}", address, at.port()));
  }
  return out;
}

void HttpServer::notify(const std::string& method, const nlohmann::json& params) {
  if (impl_->websockets.empty()) return;
  const std::string line = rpc_notification_line(method, params);
  const auto job = EventSubscription::job_of(params);
  // notify() may close a client that is too far behind: iterate over the live ones first.
  std::vector<std::shared_ptr<WebSocketClient>> live;
  for (auto& weak : impl_->websockets)
    if (auto ws = weak.lock(); ws && !ws->closed()) live.push_back(ws);
  for (auto& ws : live) ws->notify(method, line, job);
}

std::size_t HttpServer::websocket_count() const {
  std::size_t count = 0;
  for (const auto& weak : impl_->websockets)
    if (auto ws = weak.lock(); ws && !ws->closed()) ++count;
  return count;
}

}  // namespace zipfab::daemon

#include "daemon/http_server.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <variant>

#include "core/input_error.hpp"
#include "daemon/api_key_store.hpp"

namespace zipfab::daemon {

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;
using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

// The OctoPrint version whose API subset this answers: PrusaSlicer's connection test wants the
// version text to start with "OctoPrint".
constexpr const char* kOctoPrintApi = "0.1";
constexpr const char* kOctoPrintServer = "1.10.0";

Response json_response(http::status status, const nlohmann::json& body, unsigned version,
                       bool keep_alive) {
  Response response{status, version};
  response.set(http::field::server, "zipfabd");
  response.set(http::field::content_type, "application/json");
  response.set(http::field::cache_control, "no-store");
  response.keep_alive(keep_alive);
  response.body() = body.dump() + "\n";
  response.prepare_payload();
  return response;
}

Response error_response(http::status status, const std::string& why, unsigned version = 11,
                        bool keep_alive = false) {
  return json_response(status, {{"error", why}}, version, keep_alive);
}

}  // namespace

struct detail::HttpServerState {
  asio::io_context& io;
  HttpServerOptions options;
  std::vector<tcp::acceptor> acceptors;
  std::vector<std::weak_ptr<tcp::socket>> sockets;  // open connections, closed by stop()
  bool stopped = false;

  HttpServerState(asio::io_context& context, HttpServerOptions opts)
      : io(context), options(std::move(opts)) {}

  // Who is asking: the key's name, "loopback" when trusted, or the error response.
  std::variant<std::string, Response> authenticate(const Request& request,
                                                   const tcp::endpoint& peer) const {
    const auto key = request["X-Api-Key"];
    if (key.empty()) {
      if (options.trust_loopback && peer.address().is_loopback()) return std::string("loopback");
      return error_response(http::status::unauthorized, "an API key is needed (X-Api-Key)",
                            request.version(), request.keep_alive());
    }
    try {
      const auto name = ApiKeyStore::load(options.api_keys).name_of(std::string(key));
      if (name) return *name;
    } catch (const std::exception& error) {
      spdlog::error("http: {}", error.what());
      return error_response(http::status::internal_server_error,
                            "the key file cannot be read; see zipfabd's log", request.version(),
                            false);
    }
    return error_response(http::status::forbidden, "invalid API key", request.version(),
                          request.keep_alive());
  }

  Response route(const Request& request, const tcp::endpoint& peer) const {
    const unsigned version = request.version();
    const bool keep = request.keep_alive();
    const std::string target(request.target());
    const std::string path = target.substr(0, target.find('?'));
    // Who asks comes first: without a key nothing, not even which paths exist, is told.
    auto who = authenticate(request, peer);
    if (auto* refused = std::get_if<Response>(&who)) return std::move(*refused);
    if (path != "/api/version")
      return error_response(http::status::not_found, "no such resource: " + path, version, keep);
    if (request.method() != http::verb::get)
      return error_response(http::status::method_not_allowed, "GET only", version, keep);
    return json_response(
        http::status::ok,
        {{"api", kOctoPrintApi},
         {"server", kOctoPrintServer},
         {"text", fmt::format("OctoPrint {} (zipfab {})", kOctoPrintServer, options.version)}},
        version, keep);
  }
};

namespace {

// One client connection: requests read one after another, each answered before the next.
class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket socket, std::shared_ptr<detail::HttpServerState> server)
      : stream_(std::move(socket)), server_(std::move(server)) {}

  void start() {
    boost::system::error_code ignored;
    peer_ = stream_.socket().remote_endpoint(ignored);
    read();
  }
  tcp::socket& socket() { return stream_.socket(); }

 private:
  void read() {
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(server_->options.max_header_bytes));
    parser_->body_limit(server_->options.max_body_bytes);
    stream_.expires_after(server_->options.idle_timeout);
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code error, std::size_t) {
                       self->on_read(error);
                     });
  }

  void on_read(beast::error_code error) {
    if (server_->stopped) return;
    if (error == http::error::end_of_stream || error == beast::error::timeout ||
        error == asio::error::operation_aborted || error == asio::error::connection_reset)
      return close();
    if (error == http::error::header_limit)
      return send(error_response(http::status::request_header_fields_too_large,
                                 "the request's header is too large"));
    if (error == http::error::body_limit)
      return send(error_response(http::status::payload_too_large, "the request is too large"));
    if (error)
      return send(
          error_response(http::status::bad_request, "not an HTTP request: " + error.message()));
    send(server_->route(parser_->get(), peer_));
  }

  void send(Response response) {
    auto message = std::make_shared<Response>(std::move(response));
    stream_.expires_after(server_->options.idle_timeout);
    http::async_write(stream_, *message,
                      [self = shared_from_this(), message](beast::error_code error, std::size_t) {
                        if (error || !message->keep_alive()) return self->close();
                        self->read();
                      });
  }

  void close() {
    boost::system::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
    stream_.socket().close(ignored);
  }

  beast::tcp_stream stream_;
  std::shared_ptr<detail::HttpServerState> server_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  tcp::endpoint peer_;
};

void accept(const std::shared_ptr<detail::HttpServerState>& server, tcp::acceptor& acceptor) {
  acceptor.async_accept([server, &acceptor](boost::system::error_code error, tcp::socket socket) {
    if (server->stopped || error == asio::error::operation_aborted) return;
    if (!error) {
      auto session = std::make_shared<Session>(std::move(socket), server);
      std::erase_if(server->sockets, [](const auto& weak) { return weak.expired(); });
      server->sockets.push_back(std::shared_ptr<tcp::socket>(session, &session->socket()));
      session->start();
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
  impl_->sockets.clear();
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

}  // namespace zipfab::daemon

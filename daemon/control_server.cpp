#include "daemon/control_server.hpp"

#include <grp.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <spdlog/spdlog.h>
#include <array>
#include <boost/asio/local/stream_protocol.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cstring>
#include <deque>
#include <map>
#include <stdexcept>
#include <vector>

#include "daemon/event_subscription.hpp"
#include "daemon/rpc_error.hpp"
#include "daemon/rpc_line.hpp"

namespace zipfab::daemon {

namespace {

using boost::asio::local::stream_protocol;
using Json = nlohmann::json;

std::string group_name(gid_t group) {
  std::vector<char> buffer(16384);
  struct group entry {};
  struct group* found = nullptr;
  if (getgrgid_r(group, &entry, buffer.data(), buffer.size(), &found) == 0 && found != nullptr) {
    return found->gr_name;
  }
  return "gid " + std::to_string(group);
}

// True when a live process accepts connections on the Unix socket at `path`.
bool someone_listens(const std::filesystem::path& path) {
  int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) return false;
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, path.c_str(), sizeof(address.sun_path) - 1);
  int rc = connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address));
  int error = errno;
  close(fd);
  // EAGAIN: the listener's backlog is full, but it is alive.
  return rc == 0 || error == EAGAIN || error == EINPROGRESS;
}

}  // namespace

struct ControlServer::Impl {
  struct Connection {
    explicit Connection(stream_protocol::socket s) : socket(std::move(s)) {}
    stream_protocol::socket socket;
    std::uint64_t id = 0;
    PeerCredentials peer;
    std::array<char, 65536> read_buffer{};
    std::string input;
    std::size_t scanned = 0;  // bytes of `input` known to hold no '\n'
    std::deque<std::string> queue;
    std::string writing;  // the one write in flight
    std::size_t queued_bytes = 0;
    bool closed = false;
    bool close_after_write = false;
    EventSubscription events;
  };
  using ConnectionPtr = std::shared_ptr<Connection>;

  Impl(boost::asio::io_context& io_context, ControlServerOptions server_options, Handler h)
      : io(io_context),
        options(std::move(server_options)),
        handler(std::move(h)),
        acceptor(io_context),
        retry_timer(io_context) {}

  boost::asio::io_context& io;
  ControlServerOptions options;
  Handler handler;
  stream_protocol::acceptor acceptor;
  boost::asio::steady_timer retry_timer;
  std::map<std::uint64_t, ConnectionPtr> connections;
  std::uint64_t next_client_id = 1;
  bool listening = false;
  dev_t socket_dev = 0;
  ino_t socket_ino = 0;
  // Completion handlers that outlive the server check this before touching it.
  std::shared_ptr<char> alive = std::make_shared<char>();

  void start();
  void stop();
  void accept();
  void on_accept(stream_protocol::socket socket);
  void read(const ConnectionPtr& connection);
  void on_read(const ConnectionPtr& connection, std::size_t bytes);
  void handle_line(const ConnectionPtr& connection, const std::string& line);
  Json subscribe(const ConnectionPtr& connection, const Json& params);
  bool send(const ConnectionPtr& connection, std::string line);
  void write(const ConnectionPtr& connection);
  void drop(const ConnectionPtr& connection);
};

void ControlServer::Impl::start() {
  if (listening) return;
  const std::string path = options.socket_path.string();
  if (path.size() >= sizeof(sockaddr_un::sun_path)) {
    throw std::runtime_error("control socket path " + path + " is too long (at most " +
                             std::to_string(sizeof(sockaddr_un::sun_path) - 1) + " bytes)");
  }
  struct stat existing {};
  if (lstat(path.c_str(), &existing) == 0) {
    if (!S_ISSOCK(existing.st_mode)) {
      throw std::runtime_error("cannot listen on " + path + ": it exists and is not a socket");
    }
    if (someone_listens(options.socket_path)) {
      throw std::runtime_error("another zipfabd is listening on " + path);
    }
    if (unlink(path.c_str()) != 0 && errno != ENOENT) {
      throw std::runtime_error("cannot remove the stale socket " + path + ": " +
                               std::strerror(errno));
    }
  }

  boost::system::error_code ec;
  acceptor.open(stream_protocol(), ec);
  if (!ec) acceptor.bind(stream_protocol::endpoint(path), ec);
  if (ec) {
    acceptor.close();
    throw std::runtime_error("cannot listen on " + path + ": " + ec.message());
  }
  auto fail = [&](const std::string& what) {
    int error = errno;
    acceptor.close();
    unlink(path.c_str());
    throw std::runtime_error("cannot " + what + " " + path + ": " + std::strerror(error));
  };
  // Mode and group are set before listen(): until then connect() is refused, so nobody gets in
  // through the umask's mode.
  if (chmod(path.c_str(), options.mode) != 0) fail("chmod");
  if (options.group && chown(path.c_str(), static_cast<uid_t>(-1), *options.group) != 0) {
    fail("chown (group " + std::to_string(*options.group) + ")");
  }
  struct stat ours {};
  if (lstat(path.c_str(), &ours) != 0) fail("stat");
  socket_dev = ours.st_dev;
  socket_ino = ours.st_ino;
  acceptor.listen(stream_protocol::acceptor::max_listen_connections, ec);
  if (ec) {
    acceptor.close();
    unlink(path.c_str());
    throw std::runtime_error("cannot listen on " + path + ": " + ec.message());
  }
  listening = true;
  accept();
}

void ControlServer::Impl::stop() {
  if (listening) {
    listening = false;
    boost::system::error_code ignored;
    acceptor.close(ignored);
    retry_timer.cancel();
    // Remove the file only if it is still ours.
    struct stat now {};
    if (lstat(options.socket_path.c_str(), &now) == 0 && now.st_dev == socket_dev &&
        now.st_ino == socket_ino) {
      unlink(options.socket_path.c_str());
    }
  }
  auto all = std::move(connections);
  connections.clear();
  for (auto& [id, connection] : all) {
    connection->closed = true;
    boost::system::error_code ignored;
    connection->socket.close(ignored);
  }
}

void ControlServer::Impl::accept() {
  std::weak_ptr<char> token = alive;
  acceptor.async_accept([this, token](boost::system::error_code ec, stream_protocol::socket s) {
    if (token.expired() || !listening) return;
    if (ec) {
      if (ec == boost::asio::error::operation_aborted) return;
      // EMFILE and friends: wait a little instead of spinning.
      spdlog::warn("control socket {}: accept failed: {}", options.socket_path.string(),
                   ec.message());
      retry_timer.expires_after(std::chrono::milliseconds(100));
      retry_timer.async_wait([this, token](boost::system::error_code timer_ec) {
        if (token.expired() || timer_ec || !listening) return;
        accept();
      });
      return;
    }
    on_accept(std::move(s));
    accept();
  });
}

void ControlServer::Impl::on_accept(stream_protocol::socket socket) {
  auto connection = std::make_shared<Connection>(std::move(socket));
  try {
    connection->peer = PeerCredentials::of_socket(connection->socket.native_handle());
  } catch (const std::exception& e) {
    spdlog::warn("control socket: {}; closing the connection", e.what());
    return;
  }
  connection->id = next_client_id++;
  connections.emplace(connection->id, connection);
  if (options.group && !connection->peer.allowed(*options.group)) {
    spdlog::warn("control socket: refused pid {} uid {} ({}): not in group {}",
                 connection->peer.pid, connection->peer.uid, connection->peer.user,
                 group_name(*options.group));
    connection->close_after_write = true;
    send(connection,
         rpc_error_line(nullptr, rpc_code::permission_denied,
                        "permission denied: uid " + std::to_string(connection->peer.uid) + " (" +
                            connection->peer.user + ") is not in group " +
                            group_name(*options.group)));
    return;
  }
  read(connection);
}

void ControlServer::Impl::read(const ConnectionPtr& connection) {
  std::weak_ptr<char> token = alive;
  connection->socket.async_read_some(
      boost::asio::buffer(connection->read_buffer),
      [this, token, connection](boost::system::error_code ec, std::size_t bytes) {
        if (token.expired() || connection->closed) return;
        if (ec) {
          // EOF after a complete request (e.g. `printf ... | socat`): finish the replies first.
          if (ec == boost::asio::error::eof &&
              (!connection->writing.empty() || !connection->queue.empty())) {
            connection->close_after_write = true;
            return;
          }
          drop(connection);
          return;
        }
        on_read(connection, bytes);
      });
}

void ControlServer::Impl::on_read(const ConnectionPtr& connection, std::size_t bytes) {
  connection->input.append(connection->read_buffer.data(), bytes);
  std::size_t begin = 0;
  const std::string too_large = "request too large: more than " +
                                std::to_string(options.max_line_bytes) + " bytes without a newline";
  while (!connection->closed && !connection->close_after_write) {
    std::size_t newline = connection->input.find('\n', std::max(begin, connection->scanned));
    if (newline == std::string::npos) break;
    std::size_t length = newline - begin;
    if (length > 0 && connection->input[newline - 1] == '\r') --length;
    if (length > options.max_line_bytes) {
      connection->close_after_write = true;
      send(connection, rpc_error_line(nullptr, rpc_code::request_too_large, too_large));
      return;
    }
    std::string line = connection->input.substr(begin, length);
    begin = newline + 1;
    connection->scanned = begin;
    if (!line.empty()) handle_line(connection, line);
  }
  if (connection->closed || connection->close_after_write) return;
  connection->input.erase(0, begin);
  connection->scanned = connection->input.size();
  if (connection->input.size() > options.max_line_bytes) {
    connection->close_after_write = true;
    send(connection, rpc_error_line(nullptr, rpc_code::request_too_large, too_large));
    return;
  }
  read(connection);
}

void ControlServer::Impl::handle_line(const ConnectionPtr& connection, const std::string& line) {
  auto reply = answer_rpc_line(line, connection->peer, connection->id, [&](const RpcCall& call) {
    return call.method == "events.subscribe" ? subscribe(connection, call.params) : handler(call);
  });
  // The handler may have stopped the server or dropped this client.
  if (reply && !connection->closed) send(connection, std::move(*reply));
}

Json ControlServer::Impl::subscribe(const ConnectionPtr& connection, const Json& params) {
  return connection->events.subscribe(params);
}

// Queues a line; false (and the client dropped) when it is too far behind.
bool ControlServer::Impl::send(const ConnectionPtr& connection, std::string line) {
  if (connection->closed) return false;
  connection->queued_bytes += line.size();
  if (connection->queued_bytes > options.max_queued_bytes) {
    spdlog::warn("control socket: dropping client {} (pid {}): more than {} bytes unread",
                 connection->id, connection->peer.pid, options.max_queued_bytes);
    drop(connection);
    return false;
  }
  connection->queue.push_back(std::move(line));
  if (connection->writing.empty()) write(connection);
  return true;
}

void ControlServer::Impl::write(const ConnectionPtr& connection) {
  // Everything queued goes out in one write: a burst of notifications costs one syscall.
  connection->writing.clear();
  for (auto& line : connection->queue) connection->writing += line;
  connection->queue.clear();
  std::weak_ptr<char> token = alive;
  boost::asio::async_write(connection->socket, boost::asio::buffer(connection->writing),
                           [this, token, connection](boost::system::error_code ec, std::size_t) {
                             if (token.expired() || connection->closed) return;
                             if (ec) {
                               drop(connection);
                               return;
                             }
                             connection->queued_bytes -= connection->writing.size();
                             connection->writing.clear();
                             if (!connection->queue.empty()) {
                               write(connection);
                             } else if (connection->close_after_write) {
                               boost::system::error_code ignored;
                               connection->socket.shutdown(stream_protocol::socket::shutdown_send,
                                                           ignored);
                               drop(connection);
                             }
                           });
}

void ControlServer::Impl::drop(const ConnectionPtr& connection) {
  if (connection->closed) return;
  connection->closed = true;
  boost::system::error_code ignored;
  connection->socket.close(ignored);
  connections.erase(connection->id);
}

ControlServer::ControlServer(boost::asio::io_context& io, ControlServerOptions options,
                             Handler handler)
    : impl_(std::make_unique<Impl>(io, std::move(options), std::move(handler))) {}

ControlServer::~ControlServer() {
  stop();
}

void ControlServer::start() {
  impl_->start();
}

void ControlServer::stop() {
  impl_->stop();
}

void ControlServer::notify(const std::string& method, const nlohmann::json& params) {
  const std::string line = rpc_notification_line(method, params);
  const auto job = EventSubscription::job_of(params);
  std::vector<Impl::ConnectionPtr> targets;
  for (auto& [id, connection] : impl_->connections)
    if (connection->events.wants(method, job)) targets.push_back(connection);
  // send() may drop a client (erasing it from the map), so iterate over a copy.
  for (auto& connection : targets) impl_->send(connection, line);
}

std::size_t ControlServer::client_count() const {
  return impl_->connections.size();
}

std::size_t ControlServer::subscriber_count() const {
  std::size_t count = 0;
  for (auto& [id, connection] : impl_->connections) count += connection->events.active() ? 1 : 0;
  return count;
}

}  // namespace zipfab::daemon

#include "printer/link.hpp"

#include <fmt/format.h>
#include <poll.h>
#include <unistd.h>
#include <boost/asio/post.hpp>
#include <boost/asio/write.hpp>

#include <filesystem>
#include <system_error>

#include "printer/pty_link.hpp"
#include "printer/serial_link.hpp"

namespace zipfab::printer {

namespace {

bool is_pseudo_terminal(const std::string& path) {
  std::error_code error;
  auto real = std::filesystem::weakly_canonical(path, error).string();
  if (error) real = path;
  return real.starts_with("/dev/pts/") || real == "/dev/ptmx" || real.starts_with("/dev/pty");
}

}  // namespace

std::unique_ptr<Link> Link::open(const std::string& path, int baud, LinkKind kind) {
  if (kind == LinkKind::automatic) {
    kind = !is_pseudo_terminal(path) && SerialLink::knows(path) ? LinkKind::serial : LinkKind::tty;
  }
  if (kind == LinkKind::serial) {
    return std::make_unique<Link>(SerialLink::open_fd(path, baud),
                                  fmt::format("{} (serial, {} baud)", path, baud));
  }
  return std::make_unique<Link>(PtyLink::open_fd(path, baud),
                                fmt::format("{} (tty, {} baud)", path, baud));
}

Link::Link(int fd, std::string description)
    : stream_(io_, fd), description_(std::move(description)) {}

Link::~Link() {
  boost::system::error_code ignored;
  stream_.cancel(ignored);
  stream_.close(ignored);
}

bool Link::hung_up() {
  if (closed_) return true;
  pollfd fd{stream_.native_handle(), POLLIN, 0};
  return ::poll(&fd, 1, 0) > 0 && (fd.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0;
}

void Link::start_read() {
  if (read_pending_ || closed_) return;
  read_pending_ = true;
  stream_.async_read_some(boost::asio::buffer(chunk_),
                          [this](const boost::system::error_code& error, std::size_t count) {
                            read_pending_ = false;
                            if (error) {
                              if (error == boost::asio::error::operation_aborted) return;
                              closed_ = true;
                              // A pty whose other side closed reads EIO; a socket reads EOF.
                              close_reason_ = error == boost::asio::error::eof ? "end of file"
                                                                               : error.message();
                              return;
                            }
                            bytes_read_ += count;
                            input_.append(chunk_, count);
                          });
}

std::optional<std::string> Link::take_line() {
  auto end = input_.find('\n');
  if (end == std::string::npos) return std::nullopt;
  std::string line = input_.substr(0, end);
  input_.erase(0, end + 1);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}

std::optional<std::string> Link::read_line(Clock::duration timeout) {
  if (auto line = take_line()) return line;
  auto deadline = Clock::now() + timeout;
  while (true) {
    if (woken_.exchange(false)) return std::nullopt;
    if (closed_) throw LinkClosed(fmt::format("{}: link closed ({})", description_, close_reason_));
    start_read();
    io_.restart();
    auto ran = io_.run_one_until(deadline);
    if (auto line = take_line()) return line;
    if (ran == 0 && Clock::now() >= deadline) return std::nullopt;
  }
}

void Link::write(std::string_view bytes) {
  if (closed_) throw LinkClosed(fmt::format("{}: link closed ({})", description_, close_reason_));
  bool done = false;
  boost::system::error_code result;
  boost::asio::async_write(stream_, boost::asio::buffer(bytes.data(), bytes.size()),
                           [&](const boost::system::error_code& error, std::size_t) {
                             result = error;
                             done = true;
                           });
  // Keep reading while writing so that a printer talking back never blocks us.
  while (!done) {
    start_read();
    io_.restart();
    io_.run_one();
  }
  if (result) {
    closed_ = true;
    close_reason_ = result.message();
    throw LinkClosed(fmt::format("{}: write failed ({})", description_, result.message()));
  }
  bytes_written_ += bytes.size();
}

void Link::wake() {
  woken_ = true;
  boost::asio::post(io_, [] {});
}

void Link::discard_input() {
  io_.restart();
  io_.poll();
  input_.clear();
}

}  // namespace zipfab::printer

// Link: a byte pipe to a printer (USB serial port or tty/pty) read line by line on Boost.Asio.
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace zipfab::printer {

// The other end went away (USB unplugged, simulator exited, pty closed).
class LinkClosed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// How a path is opened. `automatic`: libserialport when it knows the port (USB and
// platform serial ports), plain termios otherwise (pseudo terminals, other ttys).
enum class LinkKind { automatic, serial, tty };

class Link {
 public:
  using Clock = std::chrono::steady_clock;

  // Opens and configures `path` (8N1, `baud`, no flow control, HUPCL off, DTR left as it is).
  // Throws std::runtime_error naming the path when it cannot be opened.
  static std::unique_ptr<Link> open(const std::string& path, int baud,
                                    LinkKind kind = LinkKind::automatic);

  // Takes ownership of an open descriptor (already configured).
  Link(int fd, std::string description);
  ~Link();
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;

  // Writes all of `bytes`; throws LinkClosed when the other end is gone.
  void write(std::string_view bytes);

  // The next complete line without its line end ("\n" or "\r\n"), or nullopt when `timeout`
  // passes first or wake() is called. Throws LinkClosed on end of file or a read error.
  std::optional<std::string> read_line(Clock::duration timeout);

  // Thread-safe: a read_line waiting now (or the next one) returns nullopt at once.
  void wake();

  // Drops buffered input that is not yet read (after a reset, before a handshake).
  void discard_input();

  // The other end is gone (a USB printer unplugged or switched off, a pty's master closed),
  // seen without reading: for a link kept open between prints.
  bool hung_up();

  const std::string& description() const { return description_; }
  std::uint64_t bytes_written() const { return bytes_written_; }
  std::uint64_t bytes_read() const { return bytes_read_; }

 private:
  void start_read();
  std::optional<std::string> take_line();

  boost::asio::io_context io_;
  boost::asio::posix::stream_descriptor stream_;
  std::string description_;
  std::string input_;  // bytes read, not yet returned as lines
  char chunk_[4096];
  bool read_pending_ = false;
  bool closed_ = false;
  std::string close_reason_;
  std::atomic<bool> woken_{false};
  std::uint64_t bytes_written_ = 0;
  std::uint64_t bytes_read_ = 0;
};

}  // namespace zipfab::printer

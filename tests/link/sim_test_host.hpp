// SimTestHost: a minimal host for tests - raw termios on a pty, write bytes, read lines.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace zipfab::printer::sim::simtest {

class SimTestHost {
 public:
  using Clock = std::chrono::steady_clock;

  explicit SimTestHost(const std::string& path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (fd_ < 0) throw std::runtime_error("cannot open " + path);
    termios tio{};
    tcgetattr(fd_, &tio);
    cfmakeraw(&tio);
    tcsetattr(fd_, TCSANOW, &tio);
  }
  ~SimTestHost() {
    if (fd_ >= 0) ::close(fd_);
  }
  SimTestHost(const SimTestHost&) = delete;
  SimTestHost& operator=(const SimTestHost&) = delete;

  void write(const std::string& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
      if (n < 0) throw std::runtime_error("write to pty failed");
      done += static_cast<std::size_t>(n);
    }
  }

  // The next complete line (without "\n"), or nullopt after `timeout_s` or at end of file.
  std::optional<std::string> read_line(double timeout_s) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      if (const auto nl = buf_.find('\n'); nl != std::string::npos) {
        std::string line = buf_.substr(0, nl);
        buf_.erase(0, nl + 1);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        return line;
      }
      if (eof_) return std::nullopt;
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      if (left.count() <= 0) return std::nullopt;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char chunk[4096];
      const ssize_t n = ::read(fd_, chunk, sizeof chunk);
      if (n <= 0) {
        eof_ = true;  // EIO: the simulator closed its end
        continue;
      }
      buf_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  // Lines up to and including the first that satisfies `done`; throws after `timeout_s`
  // (a generous failure bound, not a timing expectation).
  std::vector<std::string> read_until(const std::function<bool(const std::string&)>& done,
                                      double timeout_s = 20) {
    std::vector<std::string> lines;
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < deadline) {
      const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
      auto line = read_line(left);
      if (!line) break;
      lines.push_back(*line);
      if (done(*line)) return lines;
    }
    std::string seen;
    for (const auto& l : lines) seen += "\n  " + l;
    throw std::runtime_error("expected line not received; got:" + seen);
  }

  std::vector<std::string> read_until_line(const std::string& wanted, double timeout_s = 20) {
    return read_until([&](const std::string& l) { return l == wanted; }, timeout_s);
  }

  // Everything that arrives until the line has been quiet for `quiet_s`.
  std::vector<std::string> drain(double quiet_s) {
    std::vector<std::string> lines;
    while (auto line = read_line(quiet_s)) lines.push_back(*line);
    return lines;
  }

  bool at_eof() {
    read_line(0.5);
    return eof_;
  }

 private:
  int fd_ = -1;
  std::string buf_;
  bool eof_ = false;
};

}  // namespace zipfab::printer::sim::simtest

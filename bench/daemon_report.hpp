// bench/daemon's shared pieces: the figures' summary and table rows, reading the logs, and
// zipfabd as a child process.
#pragma once

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace zipfab::bench {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

inline double ms_between(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

// Median, p99 (nearest rank), min and max of a sample in milliseconds.
struct Summary {
  std::size_t count = 0;
  double median_ms = 0, p99_ms = 0, min_ms = 0, max_ms = 0;

  static Summary of(std::vector<double> sample_ms) {
    Summary summary;
    summary.count = sample_ms.size();
    if (sample_ms.empty()) return summary;
    std::sort(sample_ms.begin(), sample_ms.end());
    const std::size_t n = sample_ms.size();
    summary.median_ms =
        n % 2 == 1 ? sample_ms[n / 2] : (sample_ms[n / 2 - 1] + sample_ms[n / 2]) / 2;
    const auto rank = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(n)));
    summary.p99_ms = sample_ms[std::max<std::size_t>(rank, 1) - 1];
    summary.min_ms = sample_ms.front();
    summary.max_ms = sample_ms.back();
    return summary;
  }
};

inline void print_header() {
  std::cout << fmt::format("{:<52} {:>5} {:>10} {:>10} {:>10} {:>10}\n", "measure", "runs",
                           "median ms", "p99 ms", "min ms", "max ms");
}

inline void print_row(const std::string& name, const std::vector<double>& sample_ms,
                      const std::string& note = {}) {
  if (sample_ms.empty()) {
    std::cout << fmt::format("{:<52} {:>5} {:>10}  {}\n", name, 0, "-", note);
    return;
  }
  const auto s = Summary::of(sample_ms);
  std::cout << fmt::format("{:<52} {:>5} {:>10.3f} {:>10.3f} {:>10.3f} {:>10.3f}{}\n", name,
                           s.count, s.median_ms, s.p99_ms, s.min_ms, s.max_ms,
                           note.empty() ? "" : "  " + note);
  std::cout.flush();
}

inline std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

inline std::string last_lines(const fs::path& path, std::size_t count) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::string out;
  for (std::size_t i = lines.size() > count ? lines.size() - count : 0; i < lines.size(); ++i)
    out += "  " + lines[i] + "\n";
  return out;
}

// zipfabd as a child process, killed (SIGTERM, then SIGKILL) when this goes away.
class DaemonProcess {
 public:
  DaemonProcess(const fs::path& binary, const fs::path& config, const std::string& log_level,
                const fs::path& log)
      : log_(log) {
    std::cout.flush();
    std::fflush(nullptr);
    std::vector<std::string> argv = {binary.string(), "--config", config.string(), "--log-level",
                                     log_level};
    std::vector<char*> raw;
    for (auto& arg : argv) raw.push_back(arg.data());
    raw.push_back(nullptr);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw std::runtime_error(log.string() + ": cannot write");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::execv(raw[0], raw.data());
      ::_exit(127);
    }
    ::close(fd);
    if (pid_ < 0) throw std::runtime_error("fork failed");
  }
  ~DaemonProcess() { stop(); }
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;

  bool exited() {
    int status = 0;
    if (pid_ > 0 && ::waitpid(pid_, &status, WNOHANG) == pid_) pid_ = -1;
    return pid_ <= 0;
  }

  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    for (int i = 0; i < 500; ++i) {
      if (exited()) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

  const fs::path& log() const { return log_; }
  pid_t pid() const { return pid_; }

 private:
  fs::path log_;
  pid_t pid_ = -1;
};

}  // namespace zipfab::bench

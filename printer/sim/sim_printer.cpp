#include "printer/sim/sim_printer.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <fstream>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "printer/sim/sim_cable.hpp"
#include "printer/sim/sim_firmware.hpp"

namespace zipfab::printer::sim {

namespace {

void set_cloexec_nonblock(int fd, bool nonblock) {
  fcntl(fd, F_SETFD, fcntl(fd, F_GETFD) | FD_CLOEXEC);
  if (nonblock) fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
}

}  // namespace

struct SimPrinter::Impl {
  SimOptions opt;
  int master = -1;
  int slave = -1;  // kept open so the pty survives hosts opening and closing it
  int wake[2] = {-1, -1};
  std::string slave_path;
  std::atomic<bool> stop_requested{false};
  std::atomic<bool> running{false};
  std::thread thread;

  mutable std::mutex mu;
  SimStats stats;
  std::vector<TraceEntry> entries;
  std::vector<TraceEvent> events;
  std::chrono::steady_clock::time_point started_at;  // the event loop's t = 0

  std::ofstream trace;
  std::chrono::steady_clock::time_point last_flush;

  void close_pty() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
    master = slave = -1;
    if (!opt.link_path.empty()) {
      struct stat st {};
      if (lstat(opt.link_path.c_str(), &st) == 0 && S_ISLNK(st.st_mode))
        ::unlink(opt.link_path.c_str());
    }
  }

  void on_entry(const TraceEntry& e) {
    if (opt.record_in_memory) {
      std::lock_guard lock(mu);
      entries.push_back(e);
    }
    if (trace.is_open()) trace << trace_line(e) << '\n';
  }

  void on_event(const TraceEvent& e) {
    {
      std::lock_guard lock(mu);
      events.push_back(e);
    }
    if (trace.is_open()) {
      trace << trace_line(e) << '\n';
      trace.flush();
    }
  }

  void run();
  // Sleeps up to `wait_s` for the pty, the cable or a wake-up; false when the pty is gone.
  bool wait_until(const SimCable& cable, double wait_s);
};

SimPrinter::SimPrinter(SimOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->opt = std::move(options);
  Impl& im = *impl_;
  char name[256] = {};
  if (openpty(&im.master, &im.slave, name, nullptr, nullptr) != 0)
    throw std::runtime_error(std::string("openpty failed: ") + std::strerror(errno));
  im.slave_path = name;
  // Raw on the slave, so the line discipline neither echoes our output back to us nor
  // translates CR/LF; hosts set their own mode on top.
  termios tio{};
  if (tcgetattr(im.slave, &tio) == 0) {
    cfmakeraw(&tio);
    tio.c_cflag &= ~HUPCL;
    tcsetattr(im.slave, TCSANOW, &tio);
  }
  set_cloexec_nonblock(im.master, true);
  set_cloexec_nonblock(im.slave, false);
  if (pipe2(im.wake, O_NONBLOCK | O_CLOEXEC) != 0) {
    im.close_pty();
    throw std::runtime_error(std::string("pipe2 failed: ") + std::strerror(errno));
  }
  if (!im.opt.link_path.empty()) {
    struct stat st {};
    if (lstat(im.opt.link_path.c_str(), &st) == 0) {
      if (!S_ISLNK(st.st_mode)) {
        im.close_pty();
        throw std::runtime_error("--link " + im.opt.link_path +
                                 " exists and is not a symlink; not replacing it");
      }
      ::unlink(im.opt.link_path.c_str());
    }
    if (symlink(im.slave_path.c_str(), im.opt.link_path.c_str()) != 0) {
      const std::string err = std::strerror(errno);
      im.close_pty();
      throw std::runtime_error("cannot create symlink " + im.opt.link_path + ": " + err);
    }
  }
  if (!im.opt.trace_path.empty()) {
    im.trace.open(im.opt.trace_path, std::ios::out | std::ios::trunc);
    if (!im.trace) {
      im.close_pty();
      throw std::runtime_error("cannot write trace file " + im.opt.trace_path);
    }
  }
}

SimPrinter::~SimPrinter() {
  stop();
  if (impl_->thread.joinable()) impl_->thread.join();
  impl_->close_pty();
  for (int& fd : impl_->wake)
    if (fd >= 0) ::close(fd), fd = -1;
}

const std::string& SimPrinter::slave_path() const {
  return impl_->slave_path;
}

bool SimPrinter::running() const {
  return impl_->running.load();
}

void SimPrinter::run() {
  impl_->run();
}

void SimPrinter::start() {
  impl_->running = true;  // before the thread runs, so running() is true at once
  impl_->thread = std::thread([this] { impl_->run(); });
}

void SimPrinter::stop() {
  impl_->stop_requested = true;
  if (impl_->wake[1] >= 0) {
    const char x = 'x';
    [[maybe_unused]] const auto n = ::write(impl_->wake[1], &x, 1);
  }
  if (impl_->thread.joinable() && impl_->thread.get_id() != std::this_thread::get_id())
    impl_->thread.join();
}

SimStats SimPrinter::stats() const {
  std::lock_guard lock(impl_->mu);
  return impl_->stats;
}

std::vector<TraceEntry> SimPrinter::executed() const {
  std::lock_guard lock(impl_->mu);
  return impl_->entries;
}

std::vector<TraceEvent> SimPrinter::events() const {
  std::lock_guard lock(impl_->mu);
  return impl_->events;
}

std::chrono::steady_clock::time_point SimPrinter::started_at() const {
  std::lock_guard lock(impl_->mu);
  return impl_->started_at;
}

// The event loop: the wire (bytes with arrival times at the baud rate), the firmware, and the
// paced output, on one thread with ppoll().
void SimPrinter::Impl::run() {
  running = true;
  if (master < 0) {
    running = false;
    return;
  }
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  {
    std::lock_guard lock(mu);
    started_at = t0;
  }
  const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };

  SimFirmware fw(
      opt, [this](const TraceEntry& e) { on_entry(e); },
      [this](const TraceEvent& e) { on_event(e); });
  fw.boot(0);
  SimCable cable(master, opt.baud, opt.reply_latency_s);
  last_flush = Clock::now();

  while (!stop_requested) {
    const double now = elapsed();
    cable.read_host(now);                      // 1. what the host wrote, while the cable has room
    cable.feed(fw, now);                       // 2. the firmware, up to now
    cable.send_output(fw.take_output(), now);  // 3. its output, after the latency, at the baud
    {
      std::lock_guard lock(mu);
      stats = fw.stats();
    }
    if (trace.is_open() && Clock::now() - last_flush > std::chrono::milliseconds(200)) {
      trace.flush();
      last_flush = Clock::now();
    }
    if (fw.disconnect_requested()) break;
    // 4. sleep until the next thing happens
    if (!wait_until(cable, std::clamp(cable.next_event_s(fw) - elapsed(), 0.0, 0.1))) break;
  }

  if (!fw.disconnect_requested()) cable.flush(fw);  // best effort: the last replies
  {
    std::lock_guard lock(mu);
    stats = fw.stats();
  }
  if (trace.is_open()) {
    trace << trace_line(fw.stats()) << '\n';
    trace.flush();
    trace.close();
  }
  close_pty();
  running = false;
}

bool SimPrinter::Impl::wait_until(const SimCable& cable, double wait_s) {
  pollfd fds[2] = {{wake[0], POLLIN, 0}, {master, cable.poll_events(), 0}};
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(wait_s);
  ts.tv_nsec = static_cast<long>((wait_s - static_cast<double>(ts.tv_sec)) * 1e9);
  const int r = ppoll(fds, 2, &ts, nullptr);
  if (r < 0 && errno != EINTR) return false;
  if (r > 0 && (fds[0].revents & POLLIN)) {
    char drain[64];
    while (::read(wake[0], drain, sizeof drain) > 0) {
    }
  }
  return !(r > 0 && (fds[1].revents & (POLLERR | POLLNVAL)));
}

}  // namespace zipfab::printer::sim

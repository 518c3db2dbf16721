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

#include "printer/sim/sim_firmware.hpp"

namespace zipfab::printer::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kWireBytes = 4096;      // what the "cable" holds before the host blocks
constexpr std::size_t kMaxTxBytes = 1 << 20;  // output kept while nobody reads the pty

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
  const double byte_s = opt.baud > 0 ? 10.0 / static_cast<double>(opt.baud) : 0.0;

  SimFirmware fw(
      opt, [this](const TraceEntry& e) { on_entry(e); },
      [this](const TraceEvent& e) { on_event(e); });
  fw.boot(0);

  std::deque<std::pair<double, char>> wire;  // bytes on their way to the UART
  double last_arrival = 0;
  double cursor = 0;                                   // firmware time
  std::deque<std::pair<double, std::string>> delayed;  // output not yet due (reply latency)
  std::string tx;
  double tx_next = 0;
  bool tx_blocked = false;
  last_flush = Clock::now();

  // Feeds the firmware every byte and every wakeup up to `now`, in time order.
  const auto process = [&](double now) {
    int idle_spins = 0;
    for (int guard = 0; guard < 1000000; ++guard) {
      const double t_fw = fw.next_wakeup_s(cursor);
      const double t_byte = wire.empty() ? kInf : wire.front().first;
      if (std::min(t_fw, t_byte) > now) break;
      if (t_fw < t_byte) {
        cursor = std::max(cursor, t_fw);
        fw.run(cursor);
        if (fw.disconnect_requested()) return;
        if (++idle_spins > 1000) break;  // no progress: try again on the next turn
        continue;
      }
      idle_spins = 0;
      cursor = std::max(cursor, t_byte);
      fw.run(cursor);  // drain the ring as of the byte's arrival
      const std::size_t room = std::max<std::size_t>(fw.rx_free(), 1);
      const double limit = std::min(now, t_fw);
      std::string chunk;
      double t_last = t_byte;
      while (!wire.empty() && chunk.size() < room &&
             (chunk.empty() || wire.front().first <= limit)) {
        t_last = wire.front().first;
        chunk += wire.front().second;
        wire.pop_front();
      }
      cursor = std::max(cursor, t_last);
      fw.receive(chunk, cursor);
      fw.run(cursor);
      if (fw.disconnect_requested()) return;
    }
    fw.run(std::max(cursor, now));
    cursor = std::max(cursor, now);
  };

  const auto write_tx = [&](double now) {
    if (tx.empty()) return;
    std::size_t allowed = tx.size();
    if (byte_s > 0) {
      if (now < tx_next) return;
      allowed = std::min(tx.size(), static_cast<std::size_t>((now - tx_next) / byte_s) + 1);
    }
    const ssize_t n = ::write(master, tx.data(), allowed);
    if (n > 0) {
      tx.erase(0, static_cast<std::size_t>(n));
      tx_next += static_cast<double>(n) * byte_s;
      tx_blocked = false;
    } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      tx_blocked = true;
    }
  };

  char buf[4096];
  while (!stop_requested) {
    const double now = elapsed();

    // 1. read what the host wrote, as long as the "cable" has room
    if (wire.size() < kWireBytes) {
      const ssize_t n = ::read(master, buf, std::min(sizeof buf, kWireBytes - wire.size()));
      for (ssize_t i = 0; i < n; ++i) {
        last_arrival = std::max(last_arrival, now) + byte_s;
        wire.emplace_back(byte_s > 0 ? last_arrival : now, buf[i]);
      }
    }

    // 2. the firmware, up to now
    process(now);

    // 3. its output, after the reply latency, paced at the baud rate
    std::string out = fw.take_output();
    if (!out.empty()) delayed.emplace_back(now + opt.reply_latency_s, std::move(out));
    while (!delayed.empty() && delayed.front().first <= now) {
      if (tx.empty()) tx_next = std::max(tx_next, delayed.front().first);
      tx += delayed.front().second;
      delayed.pop_front();
      if (tx.size() > kMaxTxBytes) tx.erase(0, tx.size() - kMaxTxBytes);
    }
    write_tx(now);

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
    // Bytes matter to the firmware only at a line end, or when they would fill the ring; the
    // ones before are delivered then, in order and with their own arrival times.
    double next = fw.next_wakeup_s(cursor);
    if (!wire.empty()) {
      const std::size_t fill = fw.rx_free();
      for (std::size_t i = 0; i < wire.size(); ++i) {
        if (wire[i].second == '\n' || wire[i].second == '\r' || i >= fill) {
          next = std::min(next, wire[i].first);
          break;
        }
      }
    }
    if (!tx.empty() && !tx_blocked) next = std::min(next, tx_next);
    if (!delayed.empty()) next = std::min(next, delayed.front().first);
    double wait_s = std::clamp(next - elapsed(), 0.0, 0.1);
    pollfd fds[2] = {{wake[0], POLLIN, 0}, {master, 0, 0}};
    if (wire.size() < kWireBytes) fds[1].events |= POLLIN;
    if (!tx.empty() && tx_blocked) fds[1].events |= POLLOUT;
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(wait_s);
    ts.tv_nsec = static_cast<long>((wait_s - static_cast<double>(ts.tv_sec)) * 1e9);
    const int r = ppoll(fds, 2, &ts, nullptr);
    if (r < 0 && errno != EINTR) break;
    if (r > 0 && (fds[0].revents & POLLIN)) {
      char drain[64];
      while (::read(wake[0], drain, sizeof drain) > 0) {
      }
    }
    if (r > 0 && (fds[1].revents & (POLLERR | POLLNVAL))) break;
  }

  // Best effort: the last replies, then the stats line.
  if (!fw.disconnect_requested()) {
    for (auto& [due, text] : delayed) tx += text;
    tx += fw.take_output();
    if (!tx.empty()) {
      [[maybe_unused]] const auto n = ::write(master, tx.data(), tx.size());
    }
  }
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

}  // namespace zipfab::printer::sim

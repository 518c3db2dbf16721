// Fuzz target: a Streamer printing a small file with a mesh pause to a "printer" whose replies
// are the input: noise, oks and resends out of order, busy, errors, temperature and position
// reports, host actions, a reset in the middle. Once the input is used up the printer answers
// like a plain Marlin, so every run ends. A crash, a hang or an exception out of run() is a
// finding; failed, interrupted and cancelled are all fine outcomes.
//
// Input: byte 0 picks the window (automatic, ping-pong, credit); the rest is split at 0x1e
// into replies, one written for each line the streamer sends.
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "printer/link.hpp"
#include "printer/streamer.hpp"
#include "profiles/input_error.hpp"
#include "profiles/profile_loader.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace zipfab;

const fs::path& gcode_file() {
  static const fs::path path = [] {
    const fs::path file =
        fs::path("/dev/shm") / ("zipfab-fuzz-streamer-" + std::to_string(::getpid()) + ".gcode");
    std::ofstream out(file);
    out << "M140 S60\nM104 S210\nG28\nM190 S60\nM109 S210\nG90\nM82\nG92 E0\n";
    for (int layer = 0; layer < 3; ++layer) {
      out << ";LAYER:" << layer << "\nG1 Z" << 0.3 * (layer + 1) << " F600\n";
      for (int i = 0; i < 6; ++i)
        out << "G1 X" << 10 + i << " Y" << 10 + layer << " E" << i << "\n";
      if (layer == 0) out << "@pause mesh layer=0 z=0.300\n";
    }
    out << "M104 S0\nM140 S0\n";
    std::atexit([] { ::unlink(gcode_file().c_str()); });
    return file;
  }();
  return path;
}

const profiles::Settings& settings() {
  static const auto loaded = profiles::ProfileLoader().load({"prusa-mk4", "pla", "", {}});
  return loaded;
}

// The printer end of the link: one reply of the input per line received, then plain Marlin.
void printer_side(int fd, std::vector<std::string> replies, std::atomic<bool>& stop) {
  std::string pending;
  std::size_t next = 0;
  char buffer[4096];
  const auto write_all = [&](const std::string& text) {
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::send(fd, text.data() + done, text.size() - done, MSG_NOSIGNAL);
      if (n <= 0) return;
      done += static_cast<std::size_t>(n);
    }
  };
  write_all("start\n");
  while (!stop) {
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) {
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) continue;
      return;
    }
    pending.append(buffer, static_cast<std::size_t>(n));
    for (std::size_t end; (end = pending.find('\n')) != std::string::npos;) {
      const std::string line = pending.substr(0, end);
      pending.erase(0, end + 1);
      if (next < replies.size()) {
        write_all(replies[next++]);
      } else if (line.find("M115") != std::string::npos) {
        write_all("FIRMWARE_NAME:Marlin fuzz\nCap:AUTOREPORT_TEMP:0\nok\n");
      } else if (line.find("M114") != std::string::npos) {
        write_all("X:0.00 Y:200.00 Z:20.90 E:0.00 Count X:0 Y:0 Z:0\nok\n");
      } else {
        write_all("ok\n");
      }
    }
  }
}

// Resumes the mesh pause when it comes.
class Resumer : public printer::StreamerObserver {
 public:
  printer::Streamer* streamer = nullptr;
  void on_paused(const printer::PauseEvent&) override {
    if (streamer) streamer->resume();
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::quiet_logs();
  if (size < 1) return 0;
  static constexpr printer::WindowMode kWindows[] = {
      printer::WindowMode::automatic, printer::WindowMode::ping_pong, printer::WindowMode::credit,
      printer::WindowMode::automatic};
  std::vector<std::string> replies;
  std::string current;
  for (std::size_t i = 1; i < size; ++i) {
    if (data[i] == 0x1e) {
      replies.push_back(std::move(current));
      current.clear();
    } else {
      current += static_cast<char>(data[i]);
    }
  }
  replies.push_back(std::move(current));
  // Bounded: each reply can cost a reply timeout, and the run must end within the watchdog.
  if (replies.size() > 64) replies.resize(64);

  int ends[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, ends) != 0) __builtin_trap();
  timeval tick{0, 20000};
  ::setsockopt(ends[1], SOL_SOCKET, SO_RCVTIMEO, &tick, sizeof tick);
  std::atomic<bool> stop{false};
  std::thread printer(printer_side, ends[1], std::move(replies), std::ref(stop));

  auto options = printer::StreamerOptions::from_settings(settings());
  options.window = kWindows[data[0] & 3];
  options.reply_timeout_s = 0.05;
  options.long_command_timeout_s = 0.2;
  options.probe_timeout_s = 0.05;
  options.probe_attempts = 1;
  options.connect_timeout_s = 0.5;
  options.boot_quiet_s = 0.01;
  options.resend_quiet_s = 0.002;
  options.paused_poll_s = 0.05;
  options.resume_when_responding = true;
  {
    printer::Link link(ends[0], "fuzz printer");
    Resumer resumer;
    printer::Streamer streamer(link, settings(), options, &resumer);
    resumer.streamer = &streamer;
    std::atomic<bool> finished{false};
    // A run still going after 30 s is stuck: 64 replies cost at most a few seconds.
    std::thread watchdog([&] {
      for (int i = 0; i < 3000 && !finished; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      if (!finished) __builtin_trap();
    });
    try {
      streamer.prepare(gcode_file());
      streamer.connect();
      (void)streamer.run();
    } catch (const printer::StreamError&) {
      // The handshake failed: nothing was printed.
    } catch (const printer::LinkClosed&) {
    }
    finished = true;
    watchdog.join();
  }
  stop = true;
  ::shutdown(ends[1], SHUT_RDWR);
  printer.join();
  ::close(ends[1]);
  return 0;
}

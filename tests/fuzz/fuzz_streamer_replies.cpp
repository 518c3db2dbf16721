// Fuzz target: a Streamer printing a small file with a mesh pause to a "printer" whose replies
// are the input: noise, oks and resends out of order, busy, errors, temperature and position
// reports, host actions, a reset in the middle. Once the input is used up the printer answers
// like a plain Marlin, so every run ends. A crash, a hang or an exception out of run() is a
// finding; failed, interrupted and cancelled are all fine outcomes.
//
// Input: byte 0 picks the window (bits 0-1: automatic, ping-pong, credit), whether the
// handshake is fuzzed too (bit 2; else M110 and M115 get sane replies) and whether the plain
// Marlin behind the replies offers ADVANCED_OK (bit 3); the rest is split at 0x1e into
// replies, one written for each line the streamer sends.
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "core/input_error.hpp"
#include "printer/link.hpp"
#include "printer/streamer.hpp"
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

// The printer end of the link. Once the fuzzed part begins (at once, or after a sane handshake),
// each line received gets the next reply of the input; when they are used up it answers as a
// plain Marlin would (with ADVANCED_OK if `advanced_ok`), so every run can end.
struct FakePrinter {
  int fd = -1;
  std::vector<std::string> replies;
  bool fuzz_handshake = false;
  bool advanced_ok = false;
  std::atomic<bool>& stop;

  void write_all(const std::string& text) const {
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::send(fd, text.data() + done, text.size() - done, MSG_NOSIGNAL);
      if (n <= 0) return;
      done += static_cast<std::size_t>(n);
    }
  }

  // The head as a plain Marlin would report it: the resume checks with M114 that it is still
  // at the park position, and refuses a blind resume when it is not.
  double x = 0, y = 0, z = 0;
  bool relative = false;

  static std::optional<double> word(const std::string& command, char letter) {
    for (std::size_t i = command.find(' '); i != std::string::npos; i = command.find(' ', i + 1)) {
      if (i + 1 < command.size() && command[i + 1] == letter) {
        char* end = nullptr;
        const double value = std::strtod(command.c_str() + i + 2, &end);
        if (end != command.c_str() + i + 2) return value;
      }
    }
    return std::nullopt;
  }

  void track(const std::string& line) {
    // "N12 G1 X5 Y3*71" → "G1 X5 Y3"
    std::string command = line.substr(0, line.find('*'));
    if (!command.empty() && command[0] == 'N') command.erase(0, command.find(' ') + 1);
    const std::string code = command.substr(0, command.find(' '));
    if (code == "G90") relative = false;
    if (code == "G91") relative = true;
    if (code == "G28") x = y = z = 0;
    if (code != "G0" && code != "G1" && code != "G92") return;
    const bool add = relative && code != "G92";
    for (auto [letter, axis] : {std::pair{'X', &x}, std::pair{'Y', &y}, std::pair{'Z', &z}})
      if (auto v = word(" " + command.substr(command.find(' ') + 1), letter))
        *axis = add ? *axis + *v : *v;
  }

  std::string sane_reply(const std::string& line) const {
    std::string ok = "ok";
    // "N12 G1 X5*71": the line number an ADVANCED_OK firmware names in its ok.
    if (advanced_ok && line.size() > 1 && line[0] == 'N')
      ok += " N" + line.substr(1, line.find(' ') - 1) + " P15 B3";
    ok += "\n";
    if (line.find("M115") != std::string::npos)
      return std::string("FIRMWARE_NAME:Marlin fuzz\nCap:AUTOREPORT_TEMP:0\n") +
             (advanced_ok ? "Cap:ADVANCED_OK:1\n" : "") + ok;
    if (line.find("M105") != std::string::npos) return "ok T:210.00 /210.00 B:60.00 /60.00\n";
    if (line.find("M114") != std::string::npos)
      return fmt::format("X:{:.2f} Y:{:.2f} Z:{:.2f} E:0.00 Count X:0 Y:0 Z:0\n", x, y, z) + ok;
    return ok;
  }

  void run() {
    // With ZIPFAB_FUZZ_LOG set, the conversation goes to stderr, to follow a finding.
    const bool transcript = std::getenv("ZIPFAB_FUZZ_LOG") != nullptr;
    bool fuzzing = fuzz_handshake;
    std::size_t next = 0;
    std::string pending;
    char buffer[4096];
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
        if (transcript) std::fprintf(stderr, "host> %s\n", line.c_str());
        track(line);
        const bool handshake =
            line.find("M110") != std::string::npos || line.find("M115") != std::string::npos;
        if (!handshake) fuzzing = true;
        if (fuzzing && next < replies.size()) {
          if (transcript) std::fprintf(stderr, "printer< %s\n", replies[next].c_str());
          write_all(replies[next++]);
        } else {
          write_all(sane_reply(line));
        }
      }
    }
  }
};

// Resumes the mesh pause when it comes.
class Resumer : public printer::StreamerObserver {
 public:
  printer::Streamer* streamer = nullptr;
  void on_paused(const printer::PauseEvent& event) override {
    if (!streamer) return;
    // A pause that needs attention refuses a plain resume (the printer said its heaters or
    // motors went off, or the head moved): the operator would cancel or recover.
    if (event.attention) {
      streamer->cancel();
    } else {
      streamer->resume();
    }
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
  FakePrinter fake{ends[1], std::move(replies), (data[0] & 4) != 0, (data[0] & 8) != 0, stop};
  std::thread printer([&fake] { fake.run(); });

  auto options = printer::StreamerOptions::from_settings(settings());
  options.window = kWindows[data[0] & 3];
  options.reply_timeout_s = 0.05;
  options.long_command_timeout_s = 0.2;
  options.probe_timeout_s = 0.05;
  options.probe_attempts = 1;
  options.connect_timeout_s = 3;  // M110 is retried after 2 s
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

#include "daemon/sim_process.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/atomic_output.hpp"

namespace zipfab::daemon {

namespace {

// The executable of a process, "" when it cannot be read.
std::string exe_of(pid_t pid) {
  std::error_code error;
  auto target = std::filesystem::read_symlink(fmt::format("/proc/{}/exe", pid), error);
  return error ? std::string() : target.filename().string();
}

}  // namespace

SimProcess::SimProcess(const std::filesystem::path& state_dir, const std::string& printer,
                       SimConfig config)
    : dir_(state_dir / "sim"), printer_(printer), config_(std::move(config)) {
  link_path_ = dir_ / (printer + ".pty");
  pid_path_ = dir_ / (printer + ".pid");
  log_path_ = dir_ / (printer + ".log");
  trace_path_ = dir_ / (printer + ".trace.jsonl");
}

std::filesystem::path SimProcess::default_program() {
  std::error_code error;
  auto self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) {
    // build/daemon/zipfabd → build/tools/zipfab-sim; installed: bin/zipfabd → bin/zipfab-sim.
    for (auto candidate : {self.parent_path() / "zipfab-sim",
                           self.parent_path().parent_path() / "tools" / "zipfab-sim"}) {
      if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    }
  }
  return "zipfab-sim";
}

bool SimProcess::alive(pid_t pid) const {
  if (pid <= 0 || ::kill(pid, 0) != 0) return false;
  // A zombie of our own child is not alive; a recycled pid is not our simulator.
  if (child_) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return false;
  }
  return exe_of(pid) == "zipfab-sim";
}

std::filesystem::path SimProcess::ensure_running() {
  if (pid_ > 0 && alive(pid_) && std::filesystem::exists(link_path_)) return link_path_;
  std::filesystem::create_directories(dir_);
  // An earlier daemon's simulator, still holding the printer's state.
  if (std::ifstream in(pid_path_); in) {
    pid_t pid = 0;
    in >> pid;
    if (alive(pid) && std::filesystem::exists(link_path_)) {
      pid_ = pid;
      adopted_ = true;
      return link_path_;
    }
  }
  std::error_code ignored;
  std::filesystem::remove(link_path_, ignored);

  const std::string program =
      config_.program.empty() ? default_program().string() : config_.program;
  std::vector<std::string> args = arguments(program);
  const pid_t pid = spawn(args);
  pid_ = pid;
  child_ = true;
  adopted_ = false;
  wait_for_link(pid, program);
  AtomicOutput files(pid_path_.parent_path());
  files.open(pid_path_.filename().string()) << pid << "\n";
  files.commit();
  return link_path_;
}

// zipfab-sim's command line for this printer's `sim:` settings.
std::vector<std::string> SimProcess::arguments(const std::string& program) const {
  std::vector<std::string> args = {
      program,
      "--link",
      link_path_.string(),
      "--trace",
      trace_path_.string(),
      "--time-scale",
      fmt::format("{}", config_.time_scale),
      "--heat-time-scale",
      fmt::format("{}", config_.heat_time_scale),
      "--baud",
      fmt::format("{}", config_.baud),
      "--seed",
      fmt::format("{}", config_.seed),
  };
  if (config_.advanced_ok) args.push_back("--advanced-ok");
  if (!config_.autoreport_temp) args.push_back("--no-autoreport");
  if (!config_.arcs) args.push_back("--no-arcs");
  if (config_.stall_at_line >= 0) {
    args.push_back("--stall-at-line");
    args.push_back(fmt::format("{}", config_.stall_at_line));
    args.push_back("--stall-s");
    args.push_back(fmt::format("{}", config_.stall_s));
  }
  if (config_.corrupt_rate > 0) {
    args.push_back("--corrupt-rate");
    args.push_back(fmt::format("{}", config_.corrupt_rate));
  }
  for (auto [flag, value] : {std::pair{"--drop-ok-rate", config_.drop_ok_rate},
                             std::pair{"--reply-latency-ms", config_.reply_latency_ms},
                             std::pair{"--serial-poll-ms", config_.serial_poll_ms}}) {
    if (value <= 0) continue;
    args.push_back(flag);
    args.push_back(fmt::format("{}", value));
  }
  if (config_.stray_tail_at_line >= 0) {
    args.push_back("--stray-tail-at-line");
    args.push_back(fmt::format("{}", config_.stray_tail_at_line));
  }
  args.push_back("--line-rules");
  args.push_back(config_.line_rules);
  for (auto [flag, seconds] :
       {std::pair{"--stepper-timeout-s", config_.stepper_timeout_s},
        std::pair{"--idle-timeout-s", config_.idle_timeout_s},
        std::pair{"--inactivity-shutdown-s", config_.inactivity_shutdown_s}}) {
    if (seconds <= 0) continue;
    args.push_back(flag);
    args.push_back(fmt::format("{}", seconds));
  }
  args.push_back("--idle-timeout-style");
  args.push_back(config_.idle_timeout_style);
  return args;
}

// Starts the simulator in its own session, its output to the log; the pid.
pid_t SimProcess::spawn(std::vector<std::string>& args) const {
  std::vector<char*> argv;
  for (auto& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);

  const int log_fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0640);
  if (log_fd < 0)
    throw std::runtime_error(fmt::format("{}: {}", log_path_.string(), std::strerror(errno)));
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(log_fd);
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // Its own session: a signal to the daemon's process group does not reach the printer.
    ::setsid();
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
    // Nothing of the daemon's: a listening control socket held open by the simulator would
    // answer for a dead daemon, an open port would keep the printer busy.
    ::close_range(3, ~0U, 0);
    ::execvp(argv[0], argv.data());
    std::fprintf(stderr, "zipfabd: cannot run %s: %s\n", argv[0], std::strerror(errno));
    ::_exit(127);
  }
  ::close(log_fd);
  return pid;
}

// The simulator makes the symlink once the pty is open.
void SimProcess::wait_for_link(pid_t pid, const std::string& program) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!std::filesystem::exists(link_path_)) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      pid_ = 0;
      throw std::runtime_error(fmt::format("simulated printer {}: {} exited at start (see {})",
                                           printer_, program, log_path_.string()));
    }
    if (std::chrono::steady_clock::now() > deadline)
      throw std::runtime_error(
          fmt::format("simulated printer {}: {} made no pty within 10 s", printer_, program));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void SimProcess::stop() {
  if (pid_ <= 0) return;
  if (alive(pid_)) {
    ::kill(pid_, SIGTERM);
    for (int i = 0; i < 200 && alive(pid_); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (alive(pid_)) ::kill(pid_, SIGKILL);
  }
  if (child_) ::waitpid(pid_, nullptr, WNOHANG);
  std::error_code ignored;
  std::filesystem::remove(pid_path_, ignored);
  pid_ = 0;
}

}  // namespace zipfab::daemon

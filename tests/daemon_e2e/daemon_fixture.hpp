// DaemonFixture: a real zipfabd in a temporary state directory, with a simulated printer
// (zipfab-sim on a pty, started by the daemon), reached through its control socket and the CLI.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "daemon/control_client.hpp"
#include "tests/integration/cli_runner.hpp"

namespace zipfab::test {

inline std::filesystem::path zipfabd_binary() {
  return std::filesystem::path(ZIPFAB_BINARY_DIR) / "daemon" / "zipfabd";
}

inline std::filesystem::path source_path(const std::string& relative) {
  return std::filesystem::path(ZIPFAB_SOURCE_DIR) / relative;
}

class DaemonFixture {
 public:
  // `printer_yaml`: the printers: list entries (indented by 2); by default one simulated
  // prusa-mk4 named "sim1" with instant motion and heating.
  explicit DaemonFixture(const std::string& name, std::string printers_yaml = {}) {
    dir_ = fresh_dir("daemon-" + name);
    state_ = dir_ / "state";
    socket_ = dir_ / "zipfabd.sock";
    config_ = dir_ / "zipfabd.yaml";
    if (printers_yaml.empty()) printers_yaml = default_printer();
    std::ofstream out(config_);
    out << "state_dir: " << state_.string() << "\n"
        << "socket: " << socket_.string() << "\n"
        << "group: \"\"\n"
        << "log_level: debug\n"
        << "printers:\n"
        << printers_yaml;
  }
  // Adds top-level keys to the configuration (before start()).
  void append_config(const std::string& yaml) const {
    std::ofstream out(config_, std::ios::app);
    out << yaml;
  }

  ~DaemonFixture() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    kill_simulators();
  }

  static std::string default_printer(double time_scale = 0, const std::string& extra = {}) {
    return "  - name: sim1\n"
           "    port: sim\n"
           "    profile: prusa-mk4\n"
           "    material: pla\n"
           "    window: ping-pong\n"
           "    sim: {time_scale: " +
           std::to_string(time_scale) + ", heat_time_scale: 0" + extra + "}\n";
  }

  // Runs these instead of build/daemon/zipfabd and build/tools/zipfab (the tests' kinds).
  void use_binaries(std::filesystem::path zipfabd, std::filesystem::path zipfab) {
    zipfabd_ = std::move(zipfabd);
    zipfab_ = std::move(zipfab);
  }

  // Starts zipfabd and waits until its socket answers.
  void start() {
    const auto log = dir_ / "zipfabd.log";
    pid_ = ::fork();
    if (pid_ == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::setpgid(0, 0);
      const std::string binary = zipfabd_.string();
      const std::string config = config_.string();
      ::execl(binary.c_str(), binary.c_str(), "--config", config.c_str(),
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        throw std::runtime_error("zipfabd exited at start:\n" + read_text(log));
      }
      try {
        daemon::ControlClient probe(socket_);
        probe.call("daemon.info");
        return;
      } catch (const std::exception&) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
    throw std::runtime_error("zipfabd did not answer within 20 s:\n" + read_text(log));
  }

  void kill9() {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  // SIGTERM and wait; returns the exit status.
  int stop() {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

  std::unique_ptr<daemon::ControlClient> client() const {
    return std::make_unique<daemon::ControlClient>(socket_);
  }
  nlohmann::json call(const std::string& method,
                      const nlohmann::json& params = nlohmann::json::object()) const {
    return client()->call(method, params);
  }

  // `zipfab ARGS` against this daemon.
  CliResult cli(const std::string& arguments) const {
    return run_shell("ZIPFAB_SOCKET=" + socket_.string() + " " + zipfab_.string() + " " +
                     arguments);
  }

  // Polls job.get until `done(job)` or the timeout; returns the last job.get result.
  nlohmann::json wait_job(long long id, const std::function<bool(const nlohmann::json&)>& done,
                          std::chrono::seconds timeout = std::chrono::seconds(120)) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    nlohmann::json job;
    while (std::chrono::steady_clock::now() < deadline) {
      job = call("job.get", {{"job", id}});
      if (done(job)) return job;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    throw std::runtime_error("timed out waiting for job " + std::to_string(id) + ": " + job.dump());
  }
  nlohmann::json wait_status(long long id, const std::string& status,
                             std::chrono::seconds timeout = std::chrono::seconds(120)) const {
    return wait_job(
        id, [&](const nlohmann::json& job) { return job["status"] == status; }, timeout);
  }

  std::vector<nlohmann::json> events(long long id) const {
    auto job = call("job.get", {{"job", id}, {"events", true}});
    return job["events"].get<std::vector<nlohmann::json>>();
  }
  // The journal file itself, read directly.
  std::vector<nlohmann::json> journal(long long id) const {
    char name[16];
    std::snprintf(name, sizeof name, "%06lld", id);
    std::ifstream in(state_ / "jobs" / name / "events.jsonl");
    std::vector<nlohmann::json> out;
    for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
    return out;
  }
  std::filesystem::path sim_trace(const std::string& printer = "sim1") const {
    return state_ / "sim" / (printer + ".trace.jsonl");
  }
  pid_t sim_pid(const std::string& printer = "sim1") const {
    std::ifstream in(state_ / "sim" / (printer + ".pid"));
    pid_t pid = 0;
    in >> pid;
    return pid;
  }
  void kill_simulators() {
    std::error_code error;
    if (!std::filesystem::exists(state_ / "sim", error)) return;
    for (const auto& entry : std::filesystem::directory_iterator(state_ / "sim", error)) {
      if (entry.path().extension() != ".pid") continue;
      std::ifstream in(entry.path());
      pid_t pid = 0;
      in >> pid;
      if (pid > 0) ::kill(pid, SIGKILL);
    }
  }

  const std::filesystem::path& dir() const { return dir_; }
  const std::filesystem::path& state() const { return state_; }
  const std::filesystem::path& socket() const { return socket_; }
  const std::filesystem::path& config() const { return config_; }
  const std::filesystem::path& state_dir() const { return state_; }
  pid_t pid() const { return pid_; }
  std::string log() const { return read_text(dir_ / "zipfabd.log"); }

 private:
  std::filesystem::path dir_, state_, socket_, config_;
  std::filesystem::path zipfabd_ = zipfabd_binary(), zipfab_ = zipfab_binary();
  pid_t pid_ = -1;
};

}  // namespace zipfab::test

// What the commands that talk to zipfabd share: --socket, connecting, exit codes for the
// daemon's errors, picking the job a command means, asking the operator.
#pragma once

#include <CLI/CLI.hpp>

#include <chrono>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "daemon/control_client.hpp"

namespace zipfab::cli {

// An outcome that ends the command with this exit code and one line on stderr.
class CommandFailure : public std::runtime_error {
 public:
  CommandFailure(int exit_code, const std::string& message)
      : std::runtime_error(message), exit_code_(exit_code) {}
  int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

// --socket PATH (default: ControlClient::default_socket_path()).
void add_socket_option(CLI::App* command, std::string& socket_path);

std::unique_ptr<daemon::ControlClient> connect_daemon(const std::string& socket_path);

// Runs a command body: a connection error is one line and exit 1; an RPC error one line and exit
// 2 for bad params or an unknown job/printer, else 1; CommandFailure its own code.
int run_daemon_command(const std::function<int()>& body);

// SIGINT, SIGTERM and SIGHUP set a flag instead of killing the process (watch loops end cleanly).
void catch_interrupts();
bool interrupted();

// Prints the question; true for "y" or "yes" (any case) on stdin. With assume_yes prints the
// question followed by "yes (--yes)" and returns true.
bool ask_yes(const std::string& question, bool assume_yes);

// The job a command means: `job` when given; else the one job on `printer` (or on any printer)
// that `wanted` accepts among the active ones (job.list active:true). None: CommandFailure(1,
// none_message); several: CommandFailure(2, "...: name one").
long long select_job(daemon::ControlClient& client, std::optional<long long> job,
                     const std::string& printer,
                     const std::function<bool(const nlohmann::json& job)>& wanted,
                     const std::string& none_message);

// job.get {job} (without events).
nlohmann::json get_job(daemon::ControlClient& client, long long job);

// Polls job.get (every 100 ms, up to `timeout`) until `done` accepts it; the last result.
nlohmann::json wait_job(daemon::ControlClient& client, long long job,
                        const std::function<bool(const nlohmann::json& job)>& done,
                        std::chrono::milliseconds timeout);

}  // namespace zipfab::cli

// SimProcess: the simulated printer of a `port: sim` printer — a zipfab-sim process on a pseudo
// terminal, kept apart from the daemon so that it outlives a daemon crash the way a real printer
// does (a restarted daemon finds it through its pid file and reopens the same pty).
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

#include "daemon/daemon_config.hpp"

namespace zipfab::daemon {

class SimProcess {
 public:
  // <state_dir>/sim/<printer>.pty (symlink to the pty), .pid, .log, .trace.jsonl.
  SimProcess(const std::filesystem::path& state_dir, const std::string& printer, SimConfig config);

  // Adopts a running simulator from an earlier daemon, or starts one; returns the pty path.
  // Throws std::runtime_error naming the program when it cannot be started.
  std::filesystem::path ensure_running();
  // SIGTERM to the simulator (a clean daemon stop), waits for it.
  void stop();

  bool adopted() const { return adopted_; }  // found running from an earlier daemon
  pid_t pid() const { return pid_; }
  const std::filesystem::path& link_path() const { return link_path_; }
  const std::filesystem::path& trace_path() const { return trace_path_; }

  // zipfab-sim beside this executable, else the name for PATH.
  static std::filesystem::path default_program();

 private:
  bool alive(pid_t pid) const;
  std::vector<std::string> arguments(const std::string& program) const;
  pid_t spawn(std::vector<std::string>& args) const;
  void wait_for_link(pid_t pid, const std::string& program);
  std::filesystem::path dir_;
  std::string printer_;
  SimConfig config_;
  std::filesystem::path link_path_, pid_path_, log_path_, trace_path_;
  pid_t pid_ = 0;
  bool adopted_ = false;
  bool child_ = false;  // started by this daemon (reaped with waitpid)
};

}  // namespace zipfab::daemon

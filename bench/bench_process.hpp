// ProcessRun: runs a program as a child (fork/exec) and measures its wall time, CPU time and
// peak RSS from wait4(); header-only because every bench/*.cpp becomes its own program.
#pragma once

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstring>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace zipfab::bench {

struct ProcessResult {
  bool started = false;     // false: the program could not be executed (missing, not executable)
  std::string start_error;  // why it could not be executed
  int exit_code = -1;       // valid when the child exited normally
  int signal = 0;           // non-zero when the child was killed by a signal
  bool timed_out = false;   // killed by us after the timeout
  double wall_s = 0;        // steady clock, fork ... child exit
  double user_s = 0;        // CPU time of the child and the children it waited for
  double sys_s = 0;
  double peak_rss_mib = 0;  // ru_maxrss (KiB on Linux) / 1024

  bool ok() const { return started && signal == 0 && !timed_out && exit_code == 0; }

  // "ok", "missing (…)", "exit 2", "killed by signal 11", "timed out after 600 s"
  std::string describe(double timeout_s = 0) const {
    if (!started) return "missing (" + start_error + ")";
    if (timed_out) {
      std::ostringstream text;
      text << "timed out after " << timeout_s << " s";
      return text.str();
    }
    if (signal != 0)
      return "killed by signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
    if (exit_code != 0) return "exit " + std::to_string(exit_code);
    return "ok";
  }
};

class ProcessRun {
 public:
  // Runs argv[0] (looked up on PATH when it has no slash) with stdin from /dev/null and
  // stdout/stderr written to the given files (truncated). timeout_s <= 0 waits forever.
  static ProcessResult run(const std::vector<std::string>& argv, const std::string& stdout_path,
                           const std::string& stderr_path, double timeout_s = 0) {
    ProcessResult result;
    if (argv.empty()) {
      result.start_error = "empty command";
      return result;
    }
    // Everything the child needs is prepared before fork: after it only async-signal-safe calls.
    std::vector<char*> args;
    for (const auto& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
    args.push_back(nullptr);
    const int out_fd = ::open(stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const int err_fd = ::open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const int null_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    int exec_pipe[2] = {-1, -1};  // the child reports a failed exec's errno through it
    if (out_fd < 0 || err_fd < 0 || null_fd < 0 || ::pipe2(exec_pipe, O_CLOEXEC) != 0) {
      result.start_error = std::string("cannot set up the child's files: ") + std::strerror(errno);
      for (int fd : {out_fd, err_fd, null_fd, exec_pipe[0], exec_pipe[1]})
        if (fd >= 0) ::close(fd);
      return result;
    }

    const auto start = std::chrono::steady_clock::now();
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::dup2(null_fd, STDIN_FILENO);
      ::dup2(out_fd, STDOUT_FILENO);
      ::dup2(err_fd, STDERR_FILENO);
      ::execvp(args[0], args.data());
      const int error = errno;
      [[maybe_unused]] auto written = ::write(exec_pipe[1], &error, sizeof error);
      ::_exit(127);
    }
    for (int fd : {out_fd, err_fd, null_fd, exec_pipe[1]}) ::close(fd);
    if (pid < 0) {
      result.start_error = std::string("fork failed: ") + std::strerror(errno);
      ::close(exec_pipe[0]);
      return result;
    }

    // The watchdog may only kill while the child is unreaped (a zombie at worst), so the pid
    // cannot have been reused: we wait with WNOWAIT first and reap after the watchdog stopped.
    std::mutex mutex;
    std::condition_variable exited_cv;
    bool exited = false;
    bool killed = false;
    std::thread watchdog;
    if (timeout_s > 0) {
      watchdog = std::thread([&] {
        std::unique_lock lock(mutex);
        if (!exited_cv.wait_for(lock, std::chrono::duration<double>(timeout_s),
                                [&] { return exited; })) {
          ::kill(pid, SIGKILL);
          killed = true;
        }
      });
    }
    siginfo_t info{};
    while (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOWAIT) != 0 &&
           errno == EINTR) {
    }
    const auto end = std::chrono::steady_clock::now();
    {
      std::lock_guard lock(mutex);
      exited = true;
    }
    exited_cv.notify_all();
    if (watchdog.joinable()) watchdog.join();

    int status = 0;
    rusage usage{};
    while (::wait4(pid, &status, 0, &usage) < 0 && errno == EINTR) {
    }
    result.wall_s = std::chrono::duration<double>(end - start).count();
    result.user_s = static_cast<double>(usage.ru_utime.tv_sec) + usage.ru_utime.tv_usec * 1e-6;
    result.sys_s = static_cast<double>(usage.ru_stime.tv_sec) + usage.ru_stime.tv_usec * 1e-6;
    result.peak_rss_mib = static_cast<double>(usage.ru_maxrss) / 1024.0;
    result.timed_out = killed;
    if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);

    int exec_error = 0;
    const auto got = ::read(exec_pipe[0], &exec_error, sizeof exec_error);
    ::close(exec_pipe[0]);
    if (got == static_cast<ssize_t>(sizeof exec_error)) {
      result.start_error = argv[0] + ": " + std::strerror(exec_error);
      return result;  // started stays false
    }
    result.started = true;
    return result;
  }
};

}  // namespace zipfab::bench

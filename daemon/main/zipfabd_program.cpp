// zipfabd: the zipfab print host daemon (docs/operator.md). Runs in the foreground under systemd.
#include "daemon/main/zipfabd_program.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>

#include "core/input_error.hpp"
#include "daemon/daemon.hpp"
#include "daemon/daemon_config.hpp"

namespace {

// The last word before an uncaught exception ends the process: what it was, in the log that
// systemd keeps. The unit's Restart= then starts zipfabd again, and recovery finds the jobs.
[[noreturn]] void on_terminate() {
  std::string what = "std::terminate called without an active exception";
  if (auto current = std::current_exception()) {
    try {
      std::rethrow_exception(current);
    } catch (const std::exception& error) {
      what = std::string("uncaught exception: ") + error.what();
    } catch (...) {
      what = "uncaught exception that is not a std::exception";
    }
  }
  std::fprintf(stderr, "zipfabd: terminating: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace

namespace zipfab::daemon {

int zipfabd_program(int argc, char** argv) {
  std::set_terminate(on_terminate);
  CLI::App app{"zipfabd: the zipfab print host — printers, job queue, journal, control socket"};
  std::string config_path = "/etc/zipfab/zipfabd.yaml";
  std::string state_dir, socket_path, log_level;
  bool check = false;
  app.add_option("-c,--config", config_path, "Configuration file")->capture_default_str();
  app.add_option("--state-dir", state_dir, "Override the state directory (jobs, journals)");
  app.add_option("--socket", socket_path, "Override the control socket path");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error");
  app.add_flag("--check-config", check, "Validate the configuration and exit");
  CLI11_PARSE(app, argc, argv);

  // systemd's journal adds its own time stamps; a terminal gets them from spdlog.
  auto logger = spdlog::stderr_color_mt("zipfabd");
  spdlog::set_default_logger(logger);
  if (std::getenv("JOURNAL_STREAM")) spdlog::set_pattern("%l: %v");
  std::signal(SIGPIPE, SIG_IGN);

  int code = 0;
  try {
    auto config = DaemonConfig::load(config_path);
    if (!state_dir.empty()) config.state_dir = state_dir;
    if (!socket_path.empty()) config.socket_path = socket_path;
    if (!log_level.empty()) config.log_level = log_level;
    spdlog::set_level(spdlog::level::from_str(config.log_level));
    if (check) {
      Daemon::validate(config);
      std::cout << config_path << ": " << config.printers.size() << " printer(s), state in "
                << config.state_dir.string() << ", socket " << config.socket_path.string() << "\n";
    } else {
      Daemon daemon(std::move(config));
      code = daemon.run();
      spdlog::info("zipfabd: stopped");
      spdlog::shutdown();
      // Streamer threads of paused plates are still waiting on their printers: the journal holds
      // their state, so the process ends here without unwinding them.
      std::fflush(nullptr);
      std::_Exit(code);
    }
  } catch (const zipfab::InputError& error) {
    std::cerr << "zipfabd: " << error.what() << "\n";
    return 2;
  } catch (const std::exception& error) {
    std::cerr << "zipfabd: " << error.what() << "\n";
    return 1;
  }
  return code;
}

}  // namespace zipfab::daemon

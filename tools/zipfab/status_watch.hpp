// StatusWatch: `zipfab status --watch` and `zipfab submit --watch`: follows the printers through
// zipfabd's notifications until interrupted or no job is active. It only reads: it never
// confirms, pauses or cancels anything.
#pragma once

#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "daemon/control_client.hpp"

namespace zipfab::cli {

struct StatusWatchOptions {
  std::string printer;           // "" = every printer
  std::optional<long long> job;  // follow this job until it ends
  bool json = false;             // print the notifications as JSON lines
  bool subscribed = false;       // the client already subscribed (submit: before job.submit)
};

class StatusWatch {
 public:
  StatusWatch(daemon::ControlClient& client, StatusWatchOptions options);

  // Returns the exit code: 0, or 1 when the followed job ended other than done.
  int run();

  // `zipfab status` without --watch: every printer's block once.
  static std::vector<std::string> snapshot(daemon::ControlClient& client,
                                           const std::string& printer);

 private:
  void refresh();  // printer.status of every printer, job.list active
  void on_notification(const nlohmann::json& notification);
  void draw();  // a tty: the blocks redrawn in place
  // Not a tty: a line per 5 % or state change (print false: only note where things stand).
  void print_progress_lines(bool print = true);
  void print_above(const std::string& line);
  std::string mesh_of(long long job);
  std::vector<std::string> blocks();

  daemon::ControlClient& client_;
  StatusWatchOptions options_;
  bool tty_ = false;
  std::vector<std::string> printer_names_;
  std::map<std::string, nlohmann::json> statuses_;
  std::map<long long, std::string> meshes_;
  std::map<std::string, std::string> last_progress_key_;  // printer → "status/5 % bucket"
  bool any_active_ = true;
  std::optional<std::string> job_final_status_;
  int lines_drawn_ = 0;
};

}  // namespace zipfab::cli

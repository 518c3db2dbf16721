// JobFollow: `zipfab submit FILE --follow`: shows one job's progress, asks the operator at each
// mesh pause and bed clear (or confirms with --yes), and prints the journal's summary at the
// end. Leaving it (Ctrl-C, end of input) leaves the job to zipfabd, which keeps waiting.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "daemon/control_client.hpp"

namespace zipfab::cli {

class JobFollow {
 public:
  // The client must already be subscribed (before job.submit, so no event is missed).
  JobFollow(daemon::ControlClient& client, long long job, bool assume_yes);

  // Until the job ends: 0 when done, 1 otherwise (or when the operator left).
  int run();

  // "job 1 done: 2 plate(s) in 1 min 40 s; ..." and one line per pause, from the journal.
  static std::string summary(const nlohmann::json& job, const std::string& journal_path);

 private:
  void show_progress(const nlohmann::json& status);
  void clear_progress();
  void print_line(const std::string& line);

  daemon::ControlClient& client_;
  long long job_;
  bool assume_yes_;
  bool tty_ = false;
  bool progress_shown_ = false;
  int last_decile_ = -1;
  std::string asked_for_;  // the wait already answered (status, plate, pause)
};

}  // namespace zipfab::cli

// JobQueue: every job zipfabd holds, in submission order, and the rules of the queue: a printer
// runs one job at a time (printing, paused or waiting for its bed to be cleared) and takes its
// oldest ready job next. The daemon does the work (journalling, starting plates); this type
// only answers which job.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "daemon/job.hpp"
#include "daemon/job_journal.hpp"
#include "printer/pause_watch.hpp"
#include "printer/print_job_state.hpp"

namespace zipfab::daemon {

// A job as zipfabd holds it: the model rebuilt from its journal, the journal, and what only the
// running daemon knows about it.
struct JobEntry {
  Job job;
  std::unique_ptr<JobJournal> journal;
  bool streaming = false;      // a streamer runs a plate of this job
  nlohmann::json cancel_user;  // who asked for the cancel the streamer is running
  // A pause recovered after a restart is being cancelled: the port is reopened to run the
  // cancel G-code (heaters off) on the parked printer.
  bool cancelling_restored = false;
  std::string waiting_for_printer;  // why the port would not open, as last journalled
  std::shared_ptr<std::atomic<bool>> cancelled = std::make_shared<std::atomic<bool>>(false);
  printer::PrintJobState last_link;  // resend counters of the last "resends" event
  std::chrono::steady_clock::time_point printing_since{};
  double printing_s = 0;            // time spent printing on the current plate (for the ETA)
  std::optional<std::string> mesh;  // the mesh profile the plates were sliced with ("" none)
  // The parked printer needs attention (the streamer found its heaters or motors off, or the
  // head moved): job.resume refuses what does not deal with it.
  std::optional<printer::PauseAttention> attention;
};

class JobQueue {
 public:
  using Jobs = std::map<long long, JobEntry>;

  // The number for a new job: after every job submitted or recovered.
  long long take_id() { return next_id_++; }
  // A job directory found at start-up (its journal may still turn out unreadable): new jobs
  // are numbered after it, so no directory is ever reused.
  void note_id(long long id);
  JobEntry& add(long long id, JobEntry entry);

  JobEntry* find(long long id);
  JobEntry* unfinished(long long id);  // nullptr for a job that is done, failed or cancelled
  // The printer's job that holds it: printing, paused or awaiting a bed clear.
  JobEntry* active(const std::string& printer);
  // The job the printer takes next: its oldest ready one.
  JobEntry* oldest_ready(const std::string& printer);

  bool any_waiting_for_printer() const;  // ready, but its printer's port would not open
  bool any_streaming() const;            // a plate is printing

  std::size_t size() const { return jobs_.size(); }
  Jobs::iterator begin() { return jobs_.begin(); }
  Jobs::iterator end() { return jobs_.end(); }

 private:
  Jobs jobs_;
  long long next_id_ = 1;
};

}  // namespace zipfab::daemon

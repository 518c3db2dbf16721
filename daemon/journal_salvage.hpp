// JournalSalvage: opens a job's journal at start-up whatever a bad disk or a hand edit did to
// it, keeping the damaged file beside the repaired one, so that one job cannot stop zipfabd.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

#include "daemon/job.hpp"
#include "daemon/job_journal.hpp"

namespace zipfab::daemon {

// Where a job's journal stopped making sense, and where the damaged file now is.
struct JournalDamage {
  std::string file;      // "events.jsonl" or "progress"
  std::size_t line = 0;  // 1-based line of events.jsonl (0 for the progress record)
  std::string why;
  std::string kept_as;  // the damaged file's name beside it ("events.jsonl.damaged")
  // "journal damaged at line 7 (seq 9 where 7 was expected); the damaged file is kept as
  // events.jsonl.damaged"
  std::string message() const;
};

struct SalvagedJournal {
  JobJournal journal;
  Job job;  // rebuilt from the good events
  // Damage of events.jsonl: the events from its line on are set aside. Damage of the progress
  // record: the events are whole.
  std::optional<JournalDamage> events_damage;
  std::optional<JournalDamage> progress_damage;
  std::string warning;  // a torn last line that was cut off
};

class JournalSalvage {
 public:
  // Opens <job_dir>. A torn last line is cut, as JobJournal::open does. A line before the last
  // that is not the next event (not JSON, no seq, a seq that jumps) or that Job::apply refuses:
  // events.jsonl is hard-linked as events.jsonl.damaged, and replaced (atomically, fsynced) by
  // its lines before the damage; with no good line left, by one "submitted" event rebuilt from
  // the input file. A progress record that is not a record is renamed progress.damaged. The
  // caller decides what the job becomes. Throws std::runtime_error when the directory cannot be
  // read or repaired at all.
  static SalvagedJournal open(const std::filesystem::path& job_dir);
};

}  // namespace zipfab::daemon

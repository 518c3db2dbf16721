// JobStateMachine: which job state may follow which (no state is skipped without an event).
#pragma once

#include <stdexcept>

#include "daemon/job.hpp"

namespace zipfab::daemon {

class JobStateMachine {
 public:
  //   queued → preparing | cancelled
  //   preparing → ready | failed | cancelled | queued (daemon restarted: prepared again)
  //   ready → printing | awaiting-bed-clear | cancelled | failed
  //   printing → paused | awaiting-bed-clear (next plate) | done | cancelled | failed | interrupted
  //   paused → printing | cancelled | failed | interrupted
  //   awaiting-bed-clear → printing | cancelled | failed
  // Final states have no successors. A state may "follow" itself (printing → printing at a new
  // plate) only where listed: printing → printing is allowed.
  static bool allowed(JobStatus from, JobStatus to);
  // Throws std::logic_error "job 7: printing → queued is not a job transition".
  static void check(long long job_id, JobStatus from, JobStatus to);
};

}  // namespace zipfab::daemon

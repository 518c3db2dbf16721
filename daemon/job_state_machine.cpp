#include "daemon/job_state_machine.hpp"

#include <fmt/format.h>

namespace zipfab::daemon {

bool JobStateMachine::allowed(JobStatus from, JobStatus to) {
  using S = JobStatus;
  switch (from) {
    case S::queued:
      // failed: a journal found damaged at start-up before the job was prepared.
      return to == S::preparing || to == S::cancelled || to == S::failed;
    case S::preparing:
      return to == S::ready || to == S::failed || to == S::cancelled || to == S::queued;
    case S::ready:
      // done: a design with nothing to print (its artifacts are all there is).
      return to == S::printing || to == S::awaiting_bed_clear || to == S::done ||
             to == S::cancelled || to == S::failed;
    case S::printing:
      return to == S::printing || to == S::paused || to == S::awaiting_bed_clear || to == S::done ||
             to == S::cancelled || to == S::failed || to == S::interrupted;
    case S::paused:
      return to == S::printing || to == S::cancelled || to == S::failed || to == S::interrupted;
    case S::awaiting_bed_clear:
      return to == S::printing || to == S::cancelled || to == S::failed;
    case S::done:
    case S::cancelled:
    case S::failed:
    case S::interrupted:
      return false;
  }
  return false;
}

void JobStateMachine::check(long long job_id, JobStatus from, JobStatus to) {
  if (!allowed(from, to))
    throw std::logic_error(fmt::format("job {}: {} → {} is not a job transition", job_id,
                                       to_string(from), to_string(to)));
}

}  // namespace zipfab::daemon

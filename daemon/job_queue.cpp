#include "daemon/job_queue.hpp"

#include <algorithm>

namespace zipfab::daemon {

void JobQueue::note_id(long long id) {
  next_id_ = std::max(next_id_, id + 1);
}

JobEntry& JobQueue::add(long long id, JobEntry entry) {
  note_id(id);
  auto [it, inserted] = jobs_.insert_or_assign(id, std::move(entry));
  return it->second;
}

JobEntry* JobQueue::find(long long id) {
  auto it = jobs_.find(id);
  return it == jobs_.end() ? nullptr : &it->second;
}

JobEntry* JobQueue::unfinished(long long id) {
  JobEntry* entry = find(id);
  return entry && !is_final(entry->job.status) ? entry : nullptr;
}

JobEntry* JobQueue::active(const std::string& printer) {
  for (auto& [id, entry] : jobs_) {
    if (entry.job.printer != printer) continue;
    const auto status = entry.job.status;
    if (status == JobStatus::printing || status == JobStatus::paused ||
        status == JobStatus::awaiting_bed_clear)
      return &entry;
  }
  return nullptr;
}

JobEntry* JobQueue::oldest_ready(const std::string& printer) {
  for (auto& [id, entry] : jobs_)
    if (entry.job.printer == printer && entry.job.status == JobStatus::ready) return &entry;
  return nullptr;
}

bool JobQueue::any_waiting_for_printer() const {
  return std::any_of(jobs_.begin(), jobs_.end(), [](const auto& item) {
    return item.second.job.status == JobStatus::ready && !item.second.waiting_for_printer.empty();
  });
}

bool JobQueue::any_streaming() const {
  return std::any_of(jobs_.begin(), jobs_.end(), [](const auto& item) {
    return item.second.streaming && item.second.job.status == JobStatus::printing;
  });
}

}  // namespace zipfab::daemon

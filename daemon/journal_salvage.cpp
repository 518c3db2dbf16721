#include "daemon/journal_salvage.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace zipfab::daemon {

namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

constexpr const char* kEventsFile = "events.jsonl";
constexpr const char* kProgressFile = "progress";

[[noreturn]] void fail(const fs::path& path, const std::string& what) {
  throw std::runtime_error(fmt::format("{}: cannot repair the journal: {}: {}", path.string(), what,
                                       std::strerror(errno)));
}

// A name beside `path` that nothing has yet: <name>.damaged, then <name>.damaged.2, ...
fs::path free_name(const fs::path& path) {
  fs::path candidate = path.string() + ".damaged";
  for (int n = 2; fs::exists(fs::symlink_status(candidate)); ++n)
    candidate = path.string() + ".damaged." + std::to_string(n);
  return candidate;
}

void sync_path(const fs::path& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) fail(path, "open");
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) fail(path, "fsync");
}

// Cuts events.jsonl to its first `good_bytes`, atomically. With `keep_as`, the damaged file is
// first hard-linked under that name: its bytes stay without a copy, and a crash in between
// leaves one whole file or the other.
void cut_events(const fs::path& events, std::size_t good_bytes, const fs::path* keep_as) {
  std::string text;
  {
    std::ifstream in(events, std::ios::binary);
    if (!in) fail(events, "read");
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  if (keep_as != nullptr && ::link(events.c_str(), keep_as->c_str()) != 0) fail(*keep_as, "link");
  const fs::path temporary = events.string() + ".repair";
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(temporary, "create");
  const std::size_t keep = std::min(good_bytes, text.size());
  std::size_t done = 0;
  while (done < keep) {
    const ssize_t n = ::write(fd, text.data() + done, keep - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      ::close(fd);
      fail(temporary, "write");
    }
    done += static_cast<std::size_t>(n);
  }
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) fail(temporary, "fsync");
  if (::rename(temporary.c_str(), events.c_str()) != 0) fail(events, "rename");
  sync_path(events.parent_path(), O_RDONLY | O_DIRECTORY);
}

// Byte length of the first `lines` lines of events.jsonl.
std::size_t length_of_lines(const fs::path& events, std::size_t lines) {
  std::ifstream in(events, std::ios::binary);
  std::size_t bytes = 0;
  std::string line;
  for (std::size_t i = 0; i < lines && std::getline(in, line); ++i) bytes += line.size() + 1;
  return bytes;
}

// The "submitted" event of a job whose every event was lost: what the input directory tells.
Json rebuilt_submission(const fs::path& job_dir) {
  std::string input;
  std::error_code error;
  for (const auto& item : fs::directory_iterator(job_dir / "input", error)) {
    input = item.path().filename().string();
    break;
  }
  const auto kind = job_kind_for_file(input).value_or(JobKind::gcode);
  return {{"event", "submitted"},
          {"state", "queued"},
          {"printer", ""},
          {"kind", std::string(to_string(kind))},
          {"input", input},
          {"name", input.empty() ? "damaged job" : fs::path(input).stem().string()},
          {"message", "rebuilt: every event of this job was in the damaged part of its journal"}};
}

}  // namespace

std::string JournalDamage::message() const {
  const std::string where = line > 0 ? fmt::format("journal damaged at line {} of {}", line, file)
                                     : fmt::format("journal damaged: the {} record", file);
  return fmt::format("{} ({}); the damaged file is kept as {}", where, why,
                     kept_as.empty() ? "nothing (it was missing)" : kept_as);
}

namespace {

// The damage found so far; every cut keeps fewer lines, so the loop below ends.
struct Cutter {
  fs::path events_path;
  std::optional<JournalDamage> damage;

  void cut(std::size_t line, std::size_t good_bytes, const std::string& why) {
    const bool first = !damage || damage->kept_as.empty();
    const fs::path kept = first ? free_name(events_path) : fs::path();
    const std::string kept_as = first ? kept.filename().string() : damage->kept_as;
    cut_events(events_path, good_bytes, first ? &kept : nullptr);
    // The earliest damage is the one to report; the kept file has the original bytes.
    if (!damage || line < damage->line) damage = JournalDamage{kEventsFile, line, why, kept_as};
    damage->kept_as = kept_as;
  }
};

}  // namespace

SalvagedJournal JournalSalvage::open(const fs::path& job_dir) {
  Cutter cutter{job_dir / kEventsFile, std::nullopt};
  if (!fs::exists(fs::symlink_status(cutter.events_path))) {
    cutter.damage = JournalDamage{kEventsFile, 1, "the file is missing", ""};
    const int fd =
        ::open(cutter.events_path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) fail(cutter.events_path, "create");
    ::close(fd);
  }
  for (;;) {
    std::string warning;
    std::optional<JobJournal> journal;
    try {
      journal.emplace(JobJournal::open(job_dir, &warning));
    } catch (const JournalDamaged& error) {
      cutter.cut(error.line(), error.good_bytes(), error.why());
      continue;
    }
    const auto events = journal->read_events();
    Job job;
    std::size_t applied = 0;
    std::string refusal;
    for (; applied < events.size() && refusal.empty(); ++applied) {
      try {
        job.apply(events[applied]);
      } catch (const std::exception& error) {
        refusal = error.what();
      }
    }
    if (!refusal.empty()) {
      // Event number `applied` (1-based) is the one refused: keep the lines before it.
      journal.reset();
      cutter.cut(applied, length_of_lines(cutter.events_path, applied - 1), refusal);
      continue;
    }
    if (cutter.damage && events.empty()) job.apply(journal->append(rebuilt_submission(job_dir)));
    SalvagedJournal out{std::move(*journal), std::move(job), cutter.damage, std::nullopt, warning};
    std::string progress_why;
    out.journal.read_progress(&progress_why);
    if (!progress_why.empty()) {
      const fs::path progress = job_dir / kProgressFile;
      const fs::path kept = free_name(progress);
      if (::rename(progress.c_str(), kept.c_str()) != 0) fail(progress, "rename");
      sync_path(job_dir, O_RDONLY | O_DIRECTORY);
      out.progress_damage = JournalDamage{kProgressFile, 0, progress_why, kept.filename().string()};
    }
    return out;
  }
}

}  // namespace zipfab::daemon

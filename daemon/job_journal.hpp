// JobJournal: a job's directory under the state directory, its append-only events.jsonl (fsync at
// every state change) and its progress record (rewritten at every acknowledged line).
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace zipfab::daemon {

// The progress record: where the current plate's print stands, by acknowledged line.
struct ProgressRecord {
  int plate = 0;
  std::uint64_t line = 0;   // last acknowledged file line
  int layer = -1;           // its layer
  std::uint64_t acked = 0;  // commands acknowledged
};

// A line of events.jsonl, before its last, that is not the next event: not JSON, not an event
// object with a seq, or a seq out of order. The lines before it are good.
class JournalDamaged : public std::runtime_error {
 public:
  JournalDamaged(const std::filesystem::path& file, std::size_t line, std::size_t good_bytes,
                 const std::string& why);
  std::size_t line() const { return line_; }              // 1-based
  std::size_t good_bytes() const { return good_bytes_; }  // length of the lines before it
  const std::string& why() const { return why_; }

 private:
  std::size_t line_;
  std::size_t good_bytes_;
  std::string why_;
};

class JobJournal {
 public:
  // The largest input a job takes (a six-hour print's G-code is about 100 MB).
  static constexpr std::uint64_t kMaxInputBytes = std::uint64_t{2} << 30;

  // Opens `input` for reading without blocking and returns the descriptor and its size. Only a
  // regular file up to kMaxInputBytes: a FIFO, a device (/dev/zero, /dev/stdin) or a socket
  // would block the daemon or fill its disk. Throws std::runtime_error naming the path.
  static std::pair<int, std::uint64_t> open_input(const std::filesystem::path& input);

  // Creates <jobs_dir>/<id as %06d>/ and input/, copies `input` (or writes `content`) to
  // input/<file_name> (as open_input checks it, the bytes it had when opened), fsyncs the files and
  // directories. Throws std::runtime_error naming the path.
  // <jobs_dir>/<id, 6 digits>: where job `id` lives.
  static std::filesystem::path dir_of(const std::filesystem::path& jobs_dir, long long id);

  static JobJournal create(const std::filesystem::path& jobs_dir, long long id,
                           const std::string& file_name, const std::filesystem::path& input);
  static JobJournal create_from_content(const std::filesystem::path& jobs_dir, long long id,
                                        const std::string& file_name, const std::string& content);
  // An existing job directory. A torn last line of events.jsonl (see read_events) is cut off
  // here, so that the next append starts a line of its own; `warning` says so. Damage before
  // the last line throws JournalDamaged (JournalSalvage repairs it).
  static JobJournal open(const std::filesystem::path& job_dir, std::string* warning = nullptr);

  // Every job directory under jobs_dir with its id, in id order (names that are not ids skipped).
  static std::vector<std::pair<long long, std::filesystem::path>> list(
      const std::filesystem::path& jobs_dir);

  // Adds seq (last + 1), time (UTC ISO 8601 with ms) and job to `event` (which has "event" and
  // "state"), appends it as one line, and fsyncs when `durable` (every state change) — a layer
  // event may pass false. Returns the event as written.
  nlohmann::json append(nlohmann::json event, bool durable = true);

  // The progress record: one pwrite of a fixed 128-byte line at offset 0, no fsync (survives a
  // killed daemon; a power cut keeps the last synced one). sync_progress() fsyncs it.
  void write_progress(const ProgressRecord& record);
  void sync_progress();
  // nullopt when there is none yet; when the file holds something that is not a record,
  // nullopt and `damage` says what is wrong with it.
  std::optional<ProgressRecord> read_progress(std::string* damage = nullptr) const;

  // Every event in order. A last line without its "\n" (torn by a crash) or that does not parse
  // is skipped and reported in `warning` ("events.jsonl: line 12 is incomplete, ignored"); an
  // unparseable line in the middle throws JournalDamaged naming the file and line.
  std::vector<nlohmann::json> read_events(std::string* warning = nullptr) const;

  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path input_dir() const { return dir_ / "input"; }
  long long id() const { return id_; }
  std::uint64_t last_seq() const { return last_seq_; }

  JobJournal(JobJournal&&) noexcept;
  JobJournal& operator=(JobJournal&&) noexcept;
  ~JobJournal();

 private:
  JobJournal(std::filesystem::path dir, long long id);
  std::filesystem::path dir_;
  long long id_ = 0;
  std::uint64_t last_seq_ = 0;
  int events_fd_ = -1;    // O_APPEND
  int progress_fd_ = -1;  // opened on first write
};

}  // namespace zipfab::daemon

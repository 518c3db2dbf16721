#include "daemon/job_journal.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <type_traits>

#include "core/excerpt.hpp"
#include "daemon/utc_time.hpp"

namespace zipfab::daemon {

namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

constexpr std::size_t kProgressSize = 128;
constexpr const char* kEventsFile = "events.jsonl";
constexpr const char* kProgressFile = "progress";

[[noreturn]] void fail_errno(const fs::path& path, std::string_view what) {
  throw std::runtime_error(fmt::format("{}: {}: {}", path.string(), what, std::strerror(errno)));
}

int open_or_throw(const fs::path& path, int flags, std::string_view what, mode_t mode = 0644) {
  int fd;
  do fd = ::open(path.c_str(), flags | O_CLOEXEC, mode);
  while (fd < 0 && errno == EINTR);
  if (fd < 0) fail_errno(path, what);
  return fd;
}

// Closes on scope exit.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
  int release() { return std::exchange(fd, -1); }
};

void sync_fd(int fd, const fs::path& path) {
  if (::fsync(fd) != 0) fail_errno(path, "cannot fsync");
}

// A directory entry is durable only once its directory is synced.
void sync_dir(const fs::path& dir) {
  Fd fd{open_or_throw(dir, O_RDONLY | O_DIRECTORY, "cannot open the directory")};
  sync_fd(fd.fd, dir);
}

void write_all(int fd, std::string_view data, const fs::path& path) {
  while (!data.empty()) {
    ssize_t written = ::write(fd, data.data(), data.size());
    if (written < 0 && errno == EINTR) continue;
    if (written < 0) fail_errno(path, "cannot write");
    data.remove_prefix(static_cast<std::size_t>(written));
  }
}

// Hands `fd`'s bytes to `sink` chunk by chunk, to the end of the file or until a sink that
// returns bool returns false.
template <typename Sink>
void read_chunks(int fd, const fs::path& path, Sink&& sink) {
  char buffer[65536];
  for (;;) {
    ssize_t count = ::read(fd, buffer, sizeof buffer);
    if (count < 0 && errno == EINTR) continue;
    if (count < 0) fail_errno(path, "cannot read");
    if (count == 0) break;
    const std::string_view chunk(buffer, static_cast<std::size_t>(count));
    if constexpr (std::is_same_v<decltype(sink(chunk)), bool>) {
      if (!sink(chunk)) break;
    } else {
      sink(chunk);
    }
  }
}

std::string read_whole(const fs::path& path) {
  Fd fd{open_or_throw(path, O_RDONLY, "cannot open")};
  std::string text;
  read_chunks(fd.fd, path, [&](std::string_view chunk) { text.append(chunk); });
  return text;
}

void make_dir(const fs::path& dir) {
  if (::mkdir(dir.c_str(), 0755) != 0) fail_errno(dir, "cannot create the directory");
}

void check_file_name(const std::string& file_name) {
  if (file_name.empty() || file_name == "." || file_name == ".." ||
      file_name.find('/') != std::string::npos || file_name.find('\0') != std::string::npos)
    throw std::runtime_error(
        fmt::format("'{}' is not a file name (no directories, not empty)", file_name));
}

// Parses events.jsonl's text; `valid_size` is the length of its good lines.
std::vector<Json> parse_events(const std::string& text, const fs::path& path, std::string* warning,
                               std::size_t* valid_size) {
  std::vector<Json> events;
  std::size_t at = 0;
  std::size_t line_number = 0;
  if (warning != nullptr) warning->clear();
  while (at < text.size()) {
    ++line_number;
    const std::size_t end = text.find('\n', at);
    if (end == std::string::npos) {
      if (warning != nullptr)
        *warning = fmt::format("{}: line {} is incomplete, ignored", path.string(), line_number);
      break;
    }
    const std::string_view line(text.data() + at, end - at);
    Json event = Json::parse(line, nullptr, false);
    const bool good = !event.is_discarded() && event.is_object() && event.contains("seq") &&
                      event["seq"].is_number_unsigned();
    if (!good) {
      if (end + 1 == text.size()) {
        if (warning != nullptr)
          *warning = fmt::format("{}: line {} does not parse, ignored", path.string(), line_number);
        break;
      }
      std::string why = "not a journal event (a JSON object with a seq)";
      try {
        const Json unused = Json::parse(line);
      } catch (const Json::exception& error) {
        why = excerpt(error.what(), 160);
      }
      throw JournalDamaged(path, line_number, at, why);
    }
    const auto seq = event["seq"].get<std::uint64_t>();
    if (seq != events.size() + 1)
      throw JournalDamaged(path, line_number, at,
                           fmt::format("seq {} where {} was expected", seq, events.size() + 1));
    events.push_back(std::move(event));
    at = end + 1;
  }
  if (valid_size != nullptr) *valid_size = at;
  return events;
}

std::string progress_line(const ProgressRecord& record) {
  std::string line = fmt::format(R"({{"plate":{},"line":{},"layer":{},"acked":{}}})", record.plate,
                                 record.line, record.layer, record.acked);
  line.resize(kProgressSize - 1, ' ');  // the longest possible record is ~100 bytes
  line += '\n';
  return line;
}

}  // namespace

JournalDamaged::JournalDamaged(const fs::path& file, std::size_t line, std::size_t good_bytes,
                               const std::string& why)
    : std::runtime_error(fmt::format("{}:{}: {}", file.string(), line, why)),
      line_(line),
      good_bytes_(good_bytes),
      why_(why) {}

JobJournal::JobJournal(fs::path dir, long long id) : dir_(std::move(dir)), id_(id) {}

JobJournal::JobJournal(JobJournal&& other) noexcept
    : dir_(std::move(other.dir_)),
      id_(other.id_),
      last_seq_(other.last_seq_),
      events_fd_(std::exchange(other.events_fd_, -1)),
      progress_fd_(std::exchange(other.progress_fd_, -1)) {}

JobJournal& JobJournal::operator=(JobJournal&& other) noexcept {
  if (this != &other) {
    if (events_fd_ >= 0) ::close(events_fd_);
    if (progress_fd_ >= 0) ::close(progress_fd_);
    dir_ = std::move(other.dir_);
    id_ = other.id_;
    last_seq_ = other.last_seq_;
    events_fd_ = std::exchange(other.events_fd_, -1);
    progress_fd_ = std::exchange(other.progress_fd_, -1);
  }
  return *this;
}

JobJournal::~JobJournal() {
  if (events_fd_ >= 0) ::close(events_fd_);
  if (progress_fd_ >= 0) ::close(progress_fd_);
}

namespace {

// Creates the job directory with its input (written by `write_input`) and an empty events.jsonl,
// every file and directory synced; on failure removes what it made. Returns the directory and
// events.jsonl's descriptor.
std::pair<fs::path, int> make_job_dir(
    const fs::path& jobs_dir, long long id, const std::string& file_name,
    const std::function<void(int, const fs::path&)>& write_input) {
  if (id <= 0) throw std::runtime_error(fmt::format("job id {} is not positive", id));
  check_file_name(file_name);
  if (!fs::is_directory(jobs_dir)) {
    // Make each missing level and sync its parent, so that the jobs directory itself survives.
    std::vector<fs::path> missing;
    for (fs::path level = fs::absolute(jobs_dir); !level.empty() && !fs::exists(level);
         level = level.parent_path())
      missing.push_back(level);
    std::error_code error;
    fs::create_directories(jobs_dir, error);
    if (error)
      throw std::runtime_error(
          fmt::format("{}: cannot create the directory: {}", jobs_dir.string(), error.message()));
    for (auto level = missing.rbegin(); level != missing.rend(); ++level)
      sync_dir(level->parent_path());
  }
  const fs::path dir = JobJournal::dir_of(jobs_dir, id);
  make_dir(dir);
  try {
    make_dir(dir / "input");
    const fs::path input_path = dir / "input" / file_name;
    {
      Fd fd{open_or_throw(input_path, O_WRONLY | O_CREAT | O_EXCL, "cannot create")};
      write_input(fd.fd, input_path);
      sync_fd(fd.fd, input_path);
    }
    const fs::path events_path = dir / kEventsFile;
    Fd events{open_or_throw(events_path, O_WRONLY | O_CREAT | O_EXCL | O_APPEND, "cannot create")};
    sync_fd(events.fd, events_path);
    sync_dir(dir / "input");
    sync_dir(dir);
    sync_dir(jobs_dir);
    return {dir, events.release()};
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(dir, ignored);
    throw;
  }
}

}  // namespace

std::pair<int, std::uint64_t> JobJournal::open_input(const fs::path& input) {
  // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer.
  Fd source{open_or_throw(input, O_RDONLY | O_NONBLOCK | O_NOCTTY, "cannot open")};
  struct stat status {};
  if (::fstat(source.fd, &status) != 0) fail_errno(input, "cannot stat");
  if (S_ISDIR(status.st_mode))
    throw std::runtime_error(fmt::format("{}: is a directory", input.string()));
  if (!S_ISREG(status.st_mode))
    throw std::runtime_error(fmt::format(
        "{}: not a regular file (a device, FIFO or socket is not a job's input)", input.string()));
  const auto size = static_cast<std::uint64_t>(status.st_size);
  if (size > kMaxInputBytes)
    throw std::runtime_error(fmt::format("{}: {} bytes is more than a job takes ({} bytes)",
                                         input.string(), size, kMaxInputBytes));
  return {source.release(), size};
}

JobJournal JobJournal::create(const fs::path& jobs_dir, long long id, const std::string& file_name,
                              const fs::path& input) {
  // Open the source first: a missing input must not leave a job directory behind.
  auto [source_fd, size] = open_input(input);
  Fd source{source_fd};
  auto [dir, fd] =
      make_job_dir(jobs_dir, id, file_name, [&, size = size](int to, const fs::path& path) {
        // The size it had when opened: a file that grows (a log, /proc) does not copy for ever.
        std::uint64_t left = size;
        read_chunks(source.fd, input, [&](std::string_view chunk) {
          if (chunk.size() > left) chunk = chunk.substr(0, static_cast<std::size_t>(left));
          write_all(to, chunk, path);
          left -= chunk.size();
          return left > 0;
        });
      });
  JobJournal journal(dir, id);
  journal.events_fd_ = fd;
  return journal;
}

JobJournal JobJournal::create_from_content(const fs::path& jobs_dir, long long id,
                                           const std::string& file_name,
                                           const std::string& content) {
  auto [dir, fd] = make_job_dir(
      jobs_dir, id, file_name, [&](int to, const fs::path& path) { write_all(to, content, path); });
  JobJournal journal(dir, id);
  journal.events_fd_ = fd;
  return journal;
}

fs::path JobJournal::dir_of(const fs::path& jobs_dir, long long id) {
  return jobs_dir / fmt::format("{:06}", id);
}

JobJournal JobJournal::open(const fs::path& job_dir, std::string* warning) {
  const std::string name = job_dir.filename().string();
  long long id = 0;
  if (name.empty() || name.size() > 18 ||
      !std::all_of(name.begin(), name.end(), [](char c) { return c >= '0' && c <= '9'; }) ||
      (id = std::stoll(name)) <= 0)
    throw std::runtime_error(
        fmt::format("{}: not a job directory (its name is not a job id)", job_dir.string()));
  const fs::path events_path = job_dir / kEventsFile;
  JobJournal journal(job_dir, id);
  journal.events_fd_ = open_or_throw(events_path, O_RDWR | O_APPEND, "cannot open");
  std::size_t valid_size = 0;
  const auto events = parse_events(read_whole(events_path), events_path, warning, &valid_size);
  struct stat info {};
  if (::fstat(journal.events_fd_, &info) != 0) fail_errno(events_path, "cannot stat");
  if (static_cast<std::size_t>(info.st_size) > valid_size) {
    // Cut the torn line off, or the next event would be glued to it.
    if (::ftruncate(journal.events_fd_, static_cast<off_t>(valid_size)) != 0)
      fail_errno(events_path, "cannot truncate the torn last line");
    sync_fd(journal.events_fd_, events_path);
  }
  if (!events.empty()) journal.last_seq_ = events.back()["seq"].get<std::uint64_t>();
  return journal;
}

std::vector<std::pair<long long, fs::path>> JobJournal::list(const fs::path& jobs_dir) {
  std::vector<std::pair<long long, fs::path>> jobs;
  std::error_code error;
  for (const auto& item : fs::directory_iterator(jobs_dir, error)) {
    const std::string name = item.path().filename().string();
    if (name.empty() || name.size() > 18 ||
        !std::all_of(name.begin(), name.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    std::error_code type_error;
    if (!item.is_directory(type_error)) continue;
    const long long id = std::stoll(name);
    if (id > 0) jobs.emplace_back(id, item.path());
  }
  std::sort(jobs.begin(), jobs.end());
  return jobs;
}

Json JobJournal::append(Json event, bool durable) {
  if (events_fd_ < 0) throw std::logic_error("JobJournal::append on a closed journal");
  if (!event.is_object() || !event.contains("event") || !event["event"].is_string() ||
      !event.contains("state") || !event["state"].is_string())
    throw std::logic_error("a journal event needs \"event\" and \"state\" strings");
  const std::uint64_t seq = last_seq_ + 1;
  const std::string time = format_utc_time(unix_now_s());
  const auto dump = [](const Json& value) {
    return value.dump(-1, ' ', false, Json::error_handler_t::replace);
  };
  // seq, time, job, event, state first, so that the file reads well.
  std::string line = fmt::format(R"({{"seq":{},"time":"{}","job":{},"event":{},"state":{})", seq,
                                 time, id_, dump(event["event"]), dump(event["state"]));
  for (const auto& [key, value] : event.items()) {
    if (key == "seq" || key == "time" || key == "job" || key == "event" || key == "state") continue;
    line += ',';
    line += dump(Json(key));
    line += ':';
    line += dump(value);
  }
  line += "}\n";
  const fs::path path = dir_ / kEventsFile;
  struct stat info {};
  if (::fstat(events_fd_, &info) != 0) fail_errno(path, "cannot stat");
  try {
    write_all(events_fd_, line, path);  // one write() of the whole line, unless the disk is full
    if (durable && ::fdatasync(events_fd_) != 0) fail_errno(path, "cannot fsync");
  } catch (...) {
    // A part of a line must not stay: the next one would be glued to it.
    if (::ftruncate(events_fd_, info.st_size) != 0) {
      // Nothing more to do; open() cuts a torn last line.
    }
    throw;
  }
  last_seq_ = seq;
  event["seq"] = seq;
  event["time"] = time;
  event["job"] = id_;
  return event;
}

void JobJournal::write_progress(const ProgressRecord& record) {
  const fs::path path = dir_ / kProgressFile;
  if (progress_fd_ < 0) {
    int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd >= 0) {
      progress_fd_ = fd;
      sync_dir(dir_);  // once: the new file's name
    } else if (errno == EEXIST) {
      progress_fd_ = open_or_throw(path, O_WRONLY, "cannot open");
    } else {
      fail_errno(path, "cannot create");
    }
  }
  const std::string line = progress_line(record);
  ssize_t written;
  do written = ::pwrite(progress_fd_, line.data(), line.size(), 0);
  while (written < 0 && errno == EINTR);
  if (written != static_cast<ssize_t>(line.size())) fail_errno(path, "cannot write");
}

void JobJournal::sync_progress() {
  if (progress_fd_ >= 0 && ::fdatasync(progress_fd_) != 0)
    fail_errno(dir_ / kProgressFile, "cannot fsync");
}

std::optional<ProgressRecord> JobJournal::read_progress(std::string* damage) const {
  if (damage != nullptr) damage->clear();
  const auto damaged = [&](std::string why) -> std::optional<ProgressRecord> {
    if (damage != nullptr) *damage = std::move(why);
    return std::nullopt;
  };
  const fs::path path = dir_ / kProgressFile;
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  Fd closer{fd};
  char buffer[kProgressSize + 1];
  ssize_t count;
  do count = ::pread(fd, buffer, sizeof buffer, 0);
  while (count < 0 && errno == EINTR);
  // Empty: created, and the daemon died before its first write. Not damage.
  if (count == 0) return std::nullopt;
  if (count != static_cast<ssize_t>(kProgressSize))
    return damaged(count < 0 ? fmt::format("cannot read it: {}", std::strerror(errno))
                             : fmt::format("it is {}{} bytes, not {}", count,
                                           count > static_cast<ssize_t>(kProgressSize) ? "+" : "",
                                           kProgressSize));
  if (buffer[kProgressSize - 1] != '\n') return damaged("its last byte is not a line end");
  const Json json = Json::parse(std::string_view(buffer, kProgressSize), nullptr, false);
  if (json.is_discarded() || !json.is_object()) return damaged("it is not a JSON object");
  const auto integer = [&](const char* key) {
    return json.contains(key) && json[key].is_number_integer();
  };
  const auto count_field = [&](const char* key) {
    return json.contains(key) && json[key].is_number_unsigned();
  };
  if (!integer("plate") || !count_field("line") || !integer("layer") || !count_field("acked"))
    return damaged("it lacks plate, line, layer or acked");
  ProgressRecord record;
  record.plate = json["plate"].get<int>();
  record.line = json["line"].get<std::uint64_t>();
  record.layer = json["layer"].get<int>();
  record.acked = json["acked"].get<std::uint64_t>();
  return record;
}

std::vector<Json> JobJournal::read_events(std::string* warning) const {
  const fs::path path = dir_ / kEventsFile;
  return parse_events(read_whole(path), path, warning, nullptr);
}

}  // namespace zipfab::daemon

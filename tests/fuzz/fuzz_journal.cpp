// Fuzz target: a job's journal as zipfabd reads it at start-up (events.jsonl and the progress
// record), damaged in any way: JournalSalvage must open it or refuse it with an error, never
// crash, and the job it rebuilds must serialise.
//
// Input: one byte N, N bytes of progress record, then events.jsonl.
#include <fcntl.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "daemon/journal_salvage.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

namespace fs = std::filesystem;

// A job directory on tmpfs, made afresh for every input.
const fs::path& job_dir() {
  static const fs::path dir = [] {
    static const fs::path base =
        fs::path("/dev/shm") / ("zipfab-fuzz-journal-" + std::to_string(::getpid()));
    std::atexit([] {
      std::error_code ignored;
      fs::remove_all(base, ignored);
    });
    return base / "000001";
  }();
  return dir;
}

void write_file(const fs::path& path, std::string_view bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<long>(bytes.size()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace zipfab::daemon;
  zipfab::fuzz::quiet_logs();
  if (size < 1) return 0;
  const std::size_t progress_size = std::min<std::size_t>(data[0], size - 1);
  const auto progress = zipfab::fuzz::as_text(data + 1, progress_size);
  const auto events = zipfab::fuzz::as_text(data + 1 + progress_size, size - 1 - progress_size);
  const fs::path& dir = job_dir();
  fs::remove_all(dir);
  fs::create_directories(dir / "input");
  write_file(dir / "input" / "part.gcode", "G28\n");
  write_file(dir / "events.jsonl", events);
  if (progress_size > 0) write_file(dir / "progress", progress);
  try {
    auto salvaged = JournalSalvage::open(dir);
    (void)salvaged.job.to_json().dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    if (salvaged.events_damage) (void)salvaged.events_damage->message();
    // What the daemon does next with a damaged job: journal its failure.
    if (!is_final(salvaged.job.status))
      salvaged.job.apply(salvaged.journal.append({{"event", "failed"}, {"state", "failed"}}));
    // The repaired journal opens again as it is, and rebuilds the same job.
    auto again = JournalSalvage::open(dir);
    if (again.events_damage || again.progress_damage ||
        again.job.to_json() != salvaged.job.to_json())
      __builtin_trap();
  } catch (const std::runtime_error&) {
    // A journal that can neither be read nor repaired: the daemon logs it and starts.
  }
  return 0;
}

// JournalSalvage on real files: every kind of damage a bad disk or a hand edit leaves in the
// middle of a journal, what is kept, what is rewritten, and what the job is rebuilt as.
#include "daemon/journal_salvage.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "tests/daemon/file_bytes.hpp"
#include "tests/daemon/temp_dir.hpp"

using namespace zipfab::daemon;
using zipfab::daemon::test::read_file;
using zipfab::daemon::test::TempDir;
using zipfab::daemon::test::write_file;
using Json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string join(const std::vector<std::string>& lines, std::size_t count) {
  std::string text;
  for (std::size_t i = 0; i < count; ++i) text += lines[i] + "\n";
  return text;
}

// A job as zipfabd journals it: submitted, preparing, prepared, ready, started, two layers.
fs::path printing_job(const fs::path& jobs_dir, long long id = 7) {
  auto journal = JobJournal::create_from_content(jobs_dir, id, "part.gcode", "G28\n");
  journal.append({{"event", "submitted"},
                  {"state", "queued"},
                  {"printer", "mk4"},
                  {"kind", "gcode"},
                  {"input", "part.gcode"},
                  {"options", Json::object()}});
  journal.append({{"event", "preparing"}, {"state", "preparing"}});
  journal.append({{"event", "prepared"},
                  {"state", "ready"},
                  {"plates",
                   {{{"number", 1},
                     {"gcode", "plate-1.gcode"},
                     {"manifest", "plate-1.manifest.json"},
                     {"commands", 100},
                     {"layers", 5}}}}});
  journal.append({{"event", "started"}, {"state", "printing"}, {"plate", 1}});
  journal.append(
      {{"event", "layer"}, {"state", "printing"}, {"plate", 1}, {"layer", 0}, {"line", 20}});
  journal.append(
      {{"event", "layer"}, {"state", "printing"}, {"plate", 1}, {"layer", 1}, {"line", 40}});
  journal.write_progress({1, 47, 1, 30});
  return journal.dir();
}

}  // namespace

TEST(JournalSalvage, AnUndamagedJournalOpensAsItIs) {
  TempDir temp;
  const auto dir = printing_job(temp.path());
  const auto before = read_file(dir / "events.jsonl");
  auto salvaged = JournalSalvage::open(dir);
  EXPECT_FALSE(salvaged.events_damage);
  EXPECT_FALSE(salvaged.progress_damage);
  EXPECT_EQ(salvaged.job.status, JobStatus::printing);
  EXPECT_EQ(salvaged.job.last_acked_line, 40u);
  EXPECT_EQ(salvaged.journal.last_seq(), 6u);
  EXPECT_EQ(read_file(dir / "events.jsonl"), before);
  EXPECT_FALSE(fs::exists(dir / "events.jsonl.damaged"));
}

TEST(JournalSalvage, ALineInTheMiddleThatIsNotJsonKeepsTheFileAndTheLinesBeforeIt) {
  TempDir temp;
  const auto dir = printing_job(temp.path());
  auto lines = lines_of(read_file(dir / "events.jsonl"));
  lines[3] = "{\"seq\":4,\"time\":\"2026-12-17T\x01\xff garbage";  // a bad sector's worth
  const std::string damaged = join(lines, lines.size());
  write_file(dir / "events.jsonl", damaged);

  auto salvaged = JournalSalvage::open(dir);
  ASSERT_TRUE(salvaged.events_damage);
  EXPECT_EQ(salvaged.events_damage->file, "events.jsonl");
  EXPECT_EQ(salvaged.events_damage->line, 4u);
  EXPECT_EQ(salvaged.events_damage->kept_as, "events.jsonl.damaged");
  EXPECT_TRUE(salvaged.events_damage->message().starts_with(
      "journal damaged at line 4 of events.jsonl ([json.exception.parse_error"))
      << salvaged.events_damage->message();
  EXPECT_TRUE(salvaged.events_damage->message().ends_with(
      "; the damaged file is kept as events.jsonl.damaged"));
  EXPECT_EQ(read_file(dir / "events.jsonl.damaged"), damaged) << "kept byte for byte";
  EXPECT_EQ(read_file(dir / "events.jsonl"), join(lines, 3));
  EXPECT_EQ(salvaged.job.status, JobStatus::ready);
  EXPECT_EQ(salvaged.journal.last_seq(), 3u);
  // The next event continues the good part.
  auto written = salvaged.journal.append({{"event", "failed"}, {"state", "failed"}});
  EXPECT_EQ(written["seq"], 4u);
  EXPECT_EQ(JobJournal::open(dir).read_events().size(), 4u);
}

TEST(JournalSalvage, ASeqThatJumpsIsDamageAtItsLine) {
  TempDir temp;
  const auto dir = printing_job(temp.path());
  auto lines = lines_of(read_file(dir / "events.jsonl"));
  lines[4].replace(lines[4].find("\"seq\":5"), 7, "\"seq\":9");
  write_file(dir / "events.jsonl", join(lines, lines.size()));
  auto salvaged = JournalSalvage::open(dir);
  ASSERT_TRUE(salvaged.events_damage);
  EXPECT_EQ(salvaged.events_damage->line, 5u);
  EXPECT_EQ(salvaged.events_damage->why, "seq 9 where 5 was expected");
  EXPECT_EQ(salvaged.job.status, JobStatus::printing);
  EXPECT_EQ(salvaged.job.last_acked_line, 0u) << "the layers after the damage are set aside";
  EXPECT_EQ(lines_of(read_file(dir / "events.jsonl")).size(), 4u);
}

TEST(JournalSalvage, AnEventTheJobRefusesIsDamageAtItsLine) {
  TempDir temp;
  const auto dir = printing_job(temp.path());
  auto lines = lines_of(read_file(dir / "events.jsonl"));
  // Valid JSON with the right seq, but "done" straight after "preparing" is no transition.
  lines[2] = R"({"seq":3,"time":"2026-12-17T00:00:00.000Z","job":7,"event":"done","state":"done"})";
  write_file(dir / "events.jsonl", join(lines, lines.size()));
  auto salvaged = JournalSalvage::open(dir);
  ASSERT_TRUE(salvaged.events_damage);
  EXPECT_EQ(salvaged.events_damage->line, 3u);
  EXPECT_NE(salvaged.events_damage->why.find("preparing → done is not a job transition"),
            std::string::npos)
      << salvaged.events_damage->why;
  EXPECT_EQ(salvaged.job.status, JobStatus::preparing);
  EXPECT_EQ(lines_of(read_file(dir / "events.jsonl")).size(), 2u);
}

TEST(JournalSalvage, DamageInTheFirstLineRebuildsTheSubmissionFromTheInput) {
  TempDir temp;
  const auto dir = printing_job(temp.path(), 12);
  auto lines = lines_of(read_file(dir / "events.jsonl"));
  lines[0] = "\xde\xad\xbe\xef";
  write_file(dir / "events.jsonl", join(lines, lines.size()));
  auto salvaged = JournalSalvage::open(dir);
  ASSERT_TRUE(salvaged.events_damage);
  EXPECT_EQ(salvaged.events_damage->line, 1u);
  EXPECT_EQ(salvaged.job.id, 12);
  EXPECT_EQ(salvaged.job.status, JobStatus::queued);
  EXPECT_EQ(salvaged.job.input, "part.gcode");
  EXPECT_EQ(salvaged.job.kind, JobKind::gcode);
  EXPECT_EQ(salvaged.job.printer, "");
  const auto events = JobJournal::open(dir).read_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0]["event"], "submitted");
}

TEST(JournalSalvage, AMissingEventsFileIsDamageAtLineOne) {
  TempDir temp;
  const auto dir = printing_job(temp.path());
  fs::remove(dir / "events.jsonl");
  auto salvaged = JournalSalvage::open(dir);
  ASSERT_TRUE(salvaged.events_damage);
  EXPECT_EQ(salvaged.events_damage->why, "the file is missing");
  EXPECT_EQ(salvaged.events_damage->message(),
            "journal damaged at line 1 of events.jsonl (the file is missing); the damaged file is "
            "kept as nothing (it was missing)");
  EXPECT_EQ(salvaged.job.status, JobStatus::queued);
}

TEST(JournalSalvage, ProgressRecordOfTheWrongSizeIsRenamedAndTheEventsStayWhole) {
  TempDir temp;
  const auto dir = printing_job(temp.path());
  const std::string short_record = R"({"plate":1,"line":47,"layer":1,"acked":30})";
  write_file(dir / "progress", short_record);
  auto salvaged = JournalSalvage::open(dir);
  EXPECT_FALSE(salvaged.events_damage);
  ASSERT_TRUE(salvaged.progress_damage);
  EXPECT_EQ(salvaged.progress_damage->file, "progress");
  EXPECT_EQ(salvaged.progress_damage->why,
            "it is " + std::to_string(short_record.size()) + " bytes, not 128");
  EXPECT_EQ(salvaged.progress_damage->message(),
            "journal damaged: the progress record (it is 42 bytes, not 128); the damaged file is "
            "kept as progress.damaged");
  EXPECT_EQ(read_file(dir / "progress.damaged"), short_record);
  EXPECT_FALSE(fs::exists(dir / "progress"));
  EXPECT_EQ(salvaged.job.status, JobStatus::printing);
  EXPECT_EQ(salvaged.journal.last_seq(), 6u);
}

TEST(JournalSalvage, AnEmptyProgressRecordIsNotDamage) {
  TempDir temp;
  const auto dir = printing_job(temp.path());
  write_file(dir / "progress", "");  // created, then the daemon died before its first write
  auto salvaged = JournalSalvage::open(dir);
  EXPECT_FALSE(salvaged.progress_damage);
}

TEST(JournalSalvage, ASecondDamageKeepsTheFirstCopyUnderANewName) {
  TempDir temp;
  const auto dir = printing_job(temp.path());
  write_file(dir / "events.jsonl.damaged", "an older copy\n");
  auto lines = lines_of(read_file(dir / "events.jsonl"));
  lines[4] = "not json";
  write_file(dir / "events.jsonl", join(lines, lines.size()));
  auto salvaged = JournalSalvage::open(dir);
  ASSERT_TRUE(salvaged.events_damage);
  EXPECT_EQ(salvaged.events_damage->kept_as, "events.jsonl.damaged.2");
  EXPECT_EQ(read_file(dir / "events.jsonl.damaged"), "an older copy\n");
  EXPECT_EQ(read_file(dir / "events.jsonl.damaged.2"), join(lines, lines.size()));
}

TEST(JournalSalvage, NotJsonAndThenARefusedEventReportTheEarlierLine) {
  TempDir temp;
  const auto dir = printing_job(temp.path());
  auto lines = lines_of(read_file(dir / "events.jsonl"));
  lines[1] = R"({"seq":2,"time":"2026-12-17T00:00:00.000Z","job":7,"event":"done","state":"done"})";
  lines[4] = "}{";
  const std::string original = join(lines, lines.size());
  write_file(dir / "events.jsonl", original);
  auto salvaged = JournalSalvage::open(dir);
  ASSERT_TRUE(salvaged.events_damage);
  EXPECT_EQ(salvaged.events_damage->line, 2u);
  EXPECT_EQ(salvaged.events_damage->kept_as, "events.jsonl.damaged");
  EXPECT_EQ(read_file(dir / "events.jsonl.damaged"), original);
  EXPECT_FALSE(fs::exists(dir / "events.jsonl.damaged.2"));
  EXPECT_EQ(salvaged.job.status, JobStatus::queued);
}

#include "daemon/job_journal.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "daemon/job.hpp"
#include "tests/daemon/file_bytes.hpp"
#include "tests/daemon/temp_dir.hpp"

using namespace zipfab::daemon;
using zipfab::daemon::test::read_file;
using zipfab::daemon::test::TempDir;
using Json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

void append_raw(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::app);
  out << bytes;
}

std::size_t count_lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

Json submitted_event() {
  return Json{{"event", "submitted"},
              {"state", "queued"},
              {"printer", "mk4"},
              {"kind", "gcode"},
              {"input", "part.gcode"},
              {"user", {{"uid", 1000}, {"gid", 1000}, {"pid", 4}, {"name", "ada"}}},
              {"options", Json::object()}};
}

}  // namespace

TEST(JobJournal, CreateFromContentMakesTheJobDirectory) {
  TempDir temp;
  const fs::path jobs = temp.path() / "state" / "jobs";  // created on the way
  auto journal = JobJournal::create_from_content(jobs, 7, "part.gcode", "G28\nG1 X1\n");
  EXPECT_EQ(journal.dir(), jobs / "000007");
  EXPECT_EQ(journal.id(), 7);
  EXPECT_EQ(journal.last_seq(), 0u);
  EXPECT_EQ(journal.input_dir(), jobs / "000007" / "input");
  EXPECT_EQ(read_file(jobs / "000007" / "input" / "part.gcode"), "G28\nG1 X1\n");
  EXPECT_TRUE(fs::is_regular_file(jobs / "000007" / "events.jsonl"));
  EXPECT_EQ(fs::file_size(jobs / "000007" / "events.jsonl"), 0u);
  EXPECT_TRUE(journal.read_events().empty());
}

TEST(JobJournal, CreateCopiesTheInput) {
  TempDir temp;
  const fs::path source = temp.path() / "cube.stl";
  std::string content(200'000, '\0');
  for (std::size_t i = 0; i < content.size(); ++i) content[i] = static_cast<char>(i * 7);
  std::ofstream(source, std::ios::binary) << content;
  auto journal = JobJournal::create(temp.path() / "jobs", 1234567, "cube.stl", source);
  EXPECT_EQ(journal.dir(), temp.path() / "jobs" / "1234567");
  EXPECT_EQ(read_file(journal.input_dir() / "cube.stl"), content);
}

TEST(JobJournal, FailedCreateLeavesNothing) {
  TempDir temp;
  const fs::path jobs = temp.path() / "jobs";
  fs::create_directories(jobs);
  try {
    JobJournal::create(jobs, 3, "part.gcode", temp.path() / "missing.gcode");
    FAIL() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()), (temp.path() / "missing.gcode").string() +
                                             ": cannot open: No such file or directory");
  }
  EXPECT_FALSE(fs::exists(jobs / "000003"));
  try {
    JobJournal::create_from_content(jobs, 3, "../evil.gcode", "G28\n");
    FAIL() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_STREQ(error.what(), "'../evil.gcode' is not a file name (no directories, not empty)");
  }
  EXPECT_THROW(JobJournal::create_from_content(jobs, 3, "", "G28\n"), std::runtime_error);
  EXPECT_THROW(JobJournal::create_from_content(jobs, 0, "a.gcode", "G28\n"), std::runtime_error);
  EXPECT_TRUE(fs::is_empty(jobs));
}

// A FIFO would block the open until a writer comes, a device would copy for ever: neither is a
// job's input, and neither leaves a job directory behind.
TEST(JobJournal, OnlyARegularFileIsAnInput) {
  TempDir temp;
  const fs::path jobs = temp.path() / "jobs";
  fs::create_directories(jobs);
  const fs::path fifo = temp.path() / "part.gcode";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const fs::path& input : {fifo, fs::path("/dev/zero"), fs::path("/dev/null")}) {
    try {
      JobJournal::create(jobs, 4, "part.gcode", input);
      FAIL() << input << ": no exception";
    } catch (const std::runtime_error& error) {
      EXPECT_EQ(
          std::string(error.what()),
          input.string() + ": not a regular file (a device, FIFO or socket is not a job's input)");
    }
  }
  try {
    JobJournal::create(jobs, 4, "part.gcode", temp.path());
    FAIL() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()), temp.path().string() + ": is a directory");
  }
  EXPECT_TRUE(fs::is_empty(jobs));
}

TEST(JobJournal, ExistingJobDirectoryIsNotReused) {
  TempDir temp;
  const fs::path jobs = temp.path() / "jobs";
  auto first = JobJournal::create_from_content(jobs, 5, "a.gcode", "first\n");
  try {
    JobJournal::create_from_content(jobs, 5, "b.gcode", "second\n");
    FAIL() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()),
              (jobs / "000005").string() + ": cannot create the directory: File exists");
  }
  EXPECT_EQ(read_file(jobs / "000005" / "input" / "a.gcode"), "first\n") << "left alone";
  EXPECT_FALSE(fs::exists(jobs / "000005" / "input" / "b.gcode"));
}

TEST(JobJournal, AppendWritesOneCompleteLinePerEvent) {
  TempDir temp;
  auto journal = JobJournal::create_from_content(temp.path(), 7, "part.gcode", "G28\n");
  const fs::path events = journal.dir() / "events.jsonl";
  const Json written = journal.append(submitted_event());
  EXPECT_EQ(written["seq"], 1);
  EXPECT_EQ(written["job"], 7);
  EXPECT_EQ(written["event"], "submitted");
  EXPECT_EQ(written["user"]["name"], "ada");
  const std::string time = written["time"].get<std::string>();
  ASSERT_EQ(time.size(), 24u) << time;
  EXPECT_EQ(time[10], 'T');
  EXPECT_EQ(time.back(), 'Z');
  const std::string text = read_file(events);
  EXPECT_TRUE(text.starts_with(R"({"seq":1,"time":")" + time +
                               R"(","job":7,"event":"submitted","state":"queued",)"))
      << text;
  EXPECT_EQ(Json::parse(text), written);
  EXPECT_EQ(journal.last_seq(), 1u);

  // Caller's seq/time/job are replaced, never duplicated.
  const Json second = journal.append(
      Json{{"event", "preparing"}, {"state", "preparing"}, {"seq", 9876}, {"job", 5432}}, false);
  EXPECT_EQ(second["seq"], 2);
  EXPECT_EQ(second["job"], 7);
  const std::string both = read_file(events);
  EXPECT_EQ(count_lines(both), 2u);
  EXPECT_EQ(both.find("9876"), std::string::npos);
  EXPECT_EQ(both.find("5432"), std::string::npos);
  EXPECT_THROW(journal.append(Json{{"event", "ready"}}), std::logic_error);
  EXPECT_THROW(journal.append(Json{{"state", "ready"}}), std::logic_error);
  EXPECT_EQ(journal.last_seq(), 2u);
}

TEST(JobJournal, ThousandAppendsReadBackEqual) {
  TempDir temp;
  auto journal = JobJournal::create_from_content(temp.path(), 1, "part.gcode", "G28\n");
  const fs::path events = journal.dir() / "events.jsonl";
  std::vector<Json> written;
  for (int i = 0; i < 1000; ++i) {
    Json event{{"event", "layer"}, {"state", "printing"},
               {"plate", 1},       {"layer", i},
               {"line", i * 17},   {"note", "ünïcode \"quoted\"\n" + std::to_string(i)}};
    written.push_back(journal.append(event, i % 10 == 0));
    if (i < 50) {  // after each append the file is whole lines, all of them
      const std::string text = read_file(events);
      ASSERT_TRUE(text.ends_with("\n"));
      ASSERT_EQ(count_lines(text), static_cast<std::size_t>(i + 1));
    }
  }
  std::string warning = "not cleared";
  const auto read = journal.read_events(&warning);
  EXPECT_EQ(warning, "");
  ASSERT_EQ(read.size(), 1000u);
  for (std::size_t i = 0; i < read.size(); ++i) {
    ASSERT_EQ(read[i], written[i]) << i;
    ASSERT_EQ(read[i]["seq"], i + 1);
  }
  auto reopened = JobJournal::open(journal.dir());
  EXPECT_EQ(reopened.last_seq(), 1000u);
  EXPECT_EQ(reopened.append({{"event", "done"}, {"state", "done"}})["seq"], 1001);
}

TEST(JobJournal, TornLastLineIsSkippedAndCutAtOpen) {
  TempDir temp;
  fs::path dir;
  {
    auto journal = JobJournal::create_from_content(temp.path(), 7, "part.gcode", "G28\n");
    journal.append(submitted_event());
    journal.append({{"event", "preparing"}, {"state", "preparing"}});
    dir = journal.dir();
  }
  // A crash in the middle of the third event's write.
  const fs::path events = dir / "events.jsonl";
  append_raw(events, R"({"seq":3,"time":"2026-12-15T05:01:02.345Z","job":7,"ev)");
  std::string warning;
  {
    const auto size_before = fs::file_size(events);
    auto journal = JobJournal::open(dir, &warning);
    EXPECT_EQ(warning, events.string() + ": line 3 is incomplete, ignored");
    EXPECT_LT(fs::file_size(events), size_before);
    EXPECT_EQ(journal.last_seq(), 2u);
    EXPECT_EQ(journal.append({{"event", "prepared"}, {"state", "preparing"}})["seq"], 3);
    const auto read = journal.read_events(&warning);
    EXPECT_EQ(warning, "");
    ASSERT_EQ(read.size(), 3u);
    EXPECT_EQ(read[2]["event"], "prepared");
  }
}

TEST(JobJournal, ReadEventsSkipsTornLineWithoutOpening) {
  TempDir temp;
  auto journal = JobJournal::create_from_content(temp.path(), 7, "part.gcode", "G28\n");
  journal.append(submitted_event());
  const fs::path events = journal.dir() / "events.jsonl";
  append_raw(events, R"({"seq":2,"ti)");
  std::string warning;
  auto read = journal.read_events(&warning);
  EXPECT_EQ(read.size(), 1u);
  EXPECT_EQ(warning, events.string() + ": line 2 is incomplete, ignored");
  // A complete last line that does not parse (zeros after a power cut) is skipped too.
  const std::string first_line = read_file(events).substr(0, read_file(events).find('\n') + 1);
  std::ofstream(events, std::ios::binary | std::ios::trunc)
      << first_line << std::string(5, '\0') << "\n";
  read = journal.read_events(&warning);
  EXPECT_EQ(read.size(), 1u);
  EXPECT_EQ(warning, events.string() + ": line 2 does not parse, ignored");
}

TEST(JobJournal, BadLineInTheMiddleThrowsNamingFileAndLine) {
  TempDir temp;
  auto journal = JobJournal::create_from_content(temp.path(), 7, "part.gcode", "G28\n");
  journal.append(submitted_event());
  const fs::path events = journal.dir() / "events.jsonl";
  append_raw(events, "{not json}\n");
  journal.append({{"event", "preparing"}, {"state", "preparing"}});
  try {
    journal.read_events();
    FAIL() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_TRUE(
        std::string(error.what()).starts_with(events.string() + ":2: [json.exception.parse_error"))
        << error.what();
  }
  EXPECT_THROW(JobJournal::open(journal.dir()), std::runtime_error);
}

TEST(JobJournal, SeqGapThrows) {
  TempDir temp;
  auto journal = JobJournal::create_from_content(temp.path(), 7, "part.gcode", "G28\n");
  journal.append(submitted_event());
  const fs::path events = journal.dir() / "events.jsonl";
  append_raw(events, R"({"seq":3,"event":"preparing","state":"preparing"})"
                     "\n");
  try {
    journal.read_events();
    FAIL() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()), events.string() + ":2: seq 3 where 2 was expected");
  }
}

TEST(JobJournal, ProgressRecordIsAlways128BytesAndReadsTheLastValue) {
  TempDir temp;
  auto journal = JobJournal::create_from_content(temp.path(), 7, "part.gcode", "G28\n");
  const fs::path progress = journal.dir() / "progress";
  EXPECT_EQ(journal.read_progress(), std::nullopt) << "absent";
  journal.sync_progress();  // nothing to sync yet: no error
  for (std::uint64_t i = 0; i < 10000; ++i) {
    journal.write_progress(
        {static_cast<int>(i % 3) + 1, i * 1000, static_cast<int>(i / 10), i * 999});
    if (i % 1000 == 0) {
      ASSERT_EQ(fs::file_size(progress), 128u);
    }
  }
  journal.sync_progress();
  EXPECT_EQ(fs::file_size(progress), 128u);
  const std::string text = read_file(progress);
  const std::string json = R"({"plate":1,"line":9999000,"layer":999,"acked":9989001})";
  EXPECT_EQ(text, json + std::string(127 - json.size(), ' ') + "\n");
  auto record = journal.read_progress();
  ASSERT_TRUE(record.has_value());
  EXPECT_EQ(record->plate, 1);
  EXPECT_EQ(record->line, 9'999'000u);
  EXPECT_EQ(record->layer, 999);
  EXPECT_EQ(record->acked, 9'989'001u);

  // The extremes still fit.
  journal.write_progress({std::numeric_limits<int>::min(),
                          std::numeric_limits<std::uint64_t>::max(), -1,
                          std::numeric_limits<std::uint64_t>::max()});
  EXPECT_EQ(fs::file_size(progress), 128u);
  record = journal.read_progress();
  ASSERT_TRUE(record.has_value());
  EXPECT_EQ(record->plate, std::numeric_limits<int>::min());
  EXPECT_EQ(record->line, std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(record->layer, -1);

  // A fresh journal object on the same directory reads it too.
  EXPECT_EQ(JobJournal::open(journal.dir()).read_progress()->layer, -1);
}

TEST(JobJournal, GarbageProgressIsNullopt) {
  TempDir temp;
  auto journal = JobJournal::create_from_content(temp.path(), 7, "part.gcode", "G28\n");
  const fs::path progress = journal.dir() / "progress";
  const auto write = [&](const std::string& bytes) {
    std::ofstream(progress, std::ios::binary | std::ios::trunc) << bytes;
    return journal.read_progress();
  };
  const std::string good = R"({"plate":1,"line":5,"layer":0,"acked":4})";
  const auto padded = [](std::string text) {
    text.resize(127, ' ');
    return text + "\n";
  };
  ASSERT_TRUE(write(padded(good)).has_value());
  EXPECT_EQ(write(""), std::nullopt);
  EXPECT_EQ(write(good + "\n"), std::nullopt) << "not 128 bytes";
  EXPECT_EQ(write(padded(good) + "x"), std::nullopt) << "129 bytes";
  EXPECT_EQ(write(padded("{\"plate\":1,\"line\":5,")), std::nullopt);
  EXPECT_EQ(write(padded(R"({"plate":1,"line":-5,"layer":0,"acked":4})")), std::nullopt);
  EXPECT_EQ(write(padded(R"({"plate":1,"line":5,"layer":0})")), std::nullopt);
  EXPECT_EQ(write(padded(R"([1,5,0,4])")), std::nullopt);
  EXPECT_EQ(write(std::string(128, '\0')), std::nullopt);
}

TEST(JobJournal, ListSortsByIdAndSkipsOtherNames) {
  TempDir temp;
  const fs::path jobs = temp.path() / "jobs";
  EXPECT_TRUE(JobJournal::list(jobs).empty()) << "no jobs directory yet";
  for (long long id : {12, 3, 100, 7}) JobJournal::create_from_content(jobs, id, "a.g", "G28\n");
  fs::create_directory(jobs / "tmp");
  fs::create_directory(jobs / "000000");
  fs::create_directory(jobs / "12a");
  std::ofstream(jobs / "000042") << "a file, not a job";
  const auto listed = JobJournal::list(jobs);
  ASSERT_EQ(listed.size(), 4u);
  EXPECT_EQ(listed[0], std::make_pair(3LL, jobs / "000003"));
  EXPECT_EQ(listed[1], std::make_pair(7LL, jobs / "000007"));
  EXPECT_EQ(listed[2], std::make_pair(12LL, jobs / "000012"));
  EXPECT_EQ(listed[3], std::make_pair(100LL, jobs / "000100"));
}

TEST(JobJournal, OpenNeedsAJobDirectory) {
  TempDir temp;
  fs::create_directory(temp.path() / "tmp");
  try {
    JobJournal::open(temp.path() / "tmp");
    FAIL() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()),
              (temp.path() / "tmp").string() + ": not a job directory (its name is not a job id)");
  }
  fs::create_directory(temp.path() / "000009");
  try {
    JobJournal::open(temp.path() / "000009");
    FAIL() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()), (temp.path() / "000009" / "events.jsonl").string() +
                                             ": cannot open: No such file or directory");
  }
}

TEST(JobJournal, MovedJournalKeepsWriting) {
  TempDir temp;
  auto journal = JobJournal::create_from_content(temp.path(), 2, "a.gcode", "G28\n");
  journal.append(submitted_event());
  JobJournal moved = std::move(journal);
  EXPECT_EQ(moved.append({{"event", "preparing"}, {"state", "preparing"}})["seq"], 2);
  auto other = JobJournal::create_from_content(temp.path(), 3, "a.gcode", "G28\n");
  other = std::move(moved);
  EXPECT_EQ(other.id(), 2);
  EXPECT_EQ(other.append({{"event", "cancelled"}, {"state", "cancelled"}})["seq"], 3);
  EXPECT_EQ(other.read_events().size(), 3u);
}

// What the daemon does at start: rebuild each job from its journal.
TEST(JobJournal, JobRebuiltFromItsJournal) {
  TempDir temp;
  auto journal = JobJournal::create_from_content(temp.path(), 7, "part.gcode", "G28\n");
  Job live;
  const auto record = [&](Json event, bool durable = true) {
    live.apply(journal.append(std::move(event), durable));
  };
  record(submitted_event());
  record({{"event", "preparing"}, {"state", "preparing"}});
  record({{"event", "prepared"},
          {"state", "preparing"},
          {"plates",
           {{{"number", 1}, {"gcode", "plate-01.gcode"}, {"commands", 100}, {"layers", 5}}}}});
  record({{"event", "ready"}, {"state", "ready"}});
  record({{"event", "started"}, {"state", "printing"}, {"plate", 1}});
  record({{"event", "layer"}, {"state", "printing"}, {"plate", 1}, {"layer", 2}, {"line", 40}},
         false);
  Job rebuilt;
  for (const auto& event : JobJournal::open(journal.dir()).read_events()) rebuilt.apply(event);
  EXPECT_EQ(rebuilt.to_json(), live.to_json());
  EXPECT_EQ(rebuilt.status, JobStatus::printing);
  EXPECT_EQ(rebuilt.last_acked_line, 40u);
  EXPECT_EQ(rebuilt.last_seq, 6u);
}

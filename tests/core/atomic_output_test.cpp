// AtomicOutput: nothing visible under its own name before the commit, nothing left without it,
// files of an earlier run replaced or removed as asked, devices and pipes never replaced.
#include "core/atomic_output.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <iterator>

using zipfab::AtomicOutput;
namespace fs = std::filesystem;

namespace {

fs::path fresh(const std::string& name) {
  auto dir = fs::temp_directory_path() / "zipfab-atomic" / name;
  fs::remove_all(dir);
  return dir;
}

std::string text_of(const fs::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::size_t entries_in(const fs::path& dir) {
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& item : fs::directory_iterator(dir)) ++entries;
  return entries;
}

}  // namespace

TEST(AtomicOutput, FilesAppearOnlyOnCommit) {
  auto dir = fresh("commit");
  {
    AtomicOutput files(dir);
    files.open("a.gcode") << "G28\n";
    files.write_text("a.manifest.json", "{}\n");
    std::ofstream(files.path("a.stl")) << "solid\n";  // a writer that takes a path
    EXPECT_FALSE(fs::exists(dir / "a.gcode"));
    EXPECT_FALSE(fs::exists(dir / "a.stl"));
    EXPECT_EQ(files.path("a.stl"), files.path("a.stl")) << "the same temporary, to read back";
    files.path("unused.stl");  // asked for, never written: no file
    files.commit();
  }
  EXPECT_EQ(text_of(dir / "a.gcode"), "G28\n");
  EXPECT_EQ(text_of(dir / "a.manifest.json"), "{}\n");
  EXPECT_EQ(text_of(dir / "a.stl"), "solid\n");
  EXPECT_FALSE(fs::exists(dir / "unused.stl"));
  EXPECT_EQ(entries_in(dir), 3U) << "no temporaries are left";
}

TEST(AtomicOutput, AbandonedOutputLeavesNothing) {
  auto dir = fresh("abandon");
  {
    AtomicOutput files(dir);
    files.open("a.gcode") << "G28\n";
    std::ofstream(files.path("b.stl")) << "solid\n";
  }
  EXPECT_FALSE(fs::exists(dir)) << "the directory it created is removed again";

  fs::create_directories(dir);
  std::ofstream(dir / "b.gcode") << "old\n";
  {
    AtomicOutput files(dir);
    files.open("b.gcode") << "new\n";
  }
  EXPECT_EQ(text_of(dir / "b.gcode"), "old\n") << "a file that was there stays as it was";
  EXPECT_EQ(entries_in(dir), 1U);
}

TEST(AtomicOutput, ReplacesAnEarlierRunAndRemovesWhatItSupersedes) {
  auto dir = fresh("rerun");
  fs::create_directories(dir);
  for (const char* name : {"plate-1.stl", "plate-9.stl", "plate-9.gcode", "sheet-2.svg"})
    std::ofstream(dir / name) << "stale";
  std::ofstream(dir / "notes.txt") << "mine";
  {
    AtomicOutput out(dir);
    out.supersedes({"sheet-2.svg", "../notes.txt", "/etc/passwd", ""});
    out.supersedes_matching(std::regex(R"(plate-\d+\.(stl|gcode))"));
    out.write_text("plate-1.stl", "two");
    EXPECT_TRUE(fs::exists(dir / "plate-9.stl")) << "nothing is removed before the commit";
    out.commit();
  }
  EXPECT_EQ(text_of(dir / "plate-1.stl"), "two");
  EXPECT_FALSE(fs::exists(dir / "plate-9.stl"));
  EXPECT_FALSE(fs::exists(dir / "plate-9.gcode"));
  EXPECT_FALSE(fs::exists(dir / "sheet-2.svg"));
  EXPECT_EQ(text_of(dir / "notes.txt"), "mine");
  EXPECT_EQ(entries_in(dir), 2U);
}

TEST(AtomicOutput, TwoWritersIntoOneDirectoryKeepTheirOwnFiles) {
  auto dir = fresh("two");
  AtomicOutput first(dir);
  AtomicOutput second(dir);
  first.write_text("a.json", "first");
  second.write_text("b.json", "second");
  EXPECT_NE(first.path("a.json").parent_path(), second.path("b.json").parent_path());
  second.commit();
  first.commit();
  EXPECT_EQ(text_of(dir / "a.json"), "first");
  EXPECT_EQ(text_of(dir / "b.json"), "second");
  EXPECT_EQ(entries_in(dir), 2U);
}

TEST(AtomicOutput, RefusesNamesOutsideTheDirectory) {
  auto dir = fresh("names");
  AtomicOutput out(dir);
  EXPECT_THROW(out.open("../escape.gcode"), std::runtime_error);
  EXPECT_THROW(out.path(""), std::runtime_error);
  EXPECT_THROW(out.write_text("..", "x"), std::runtime_error);
}

TEST(AtomicOutput, DoesNotReplaceADeviceOrPipe) {
  auto dir = fresh("fifo");
  fs::create_directories(dir);
  ASSERT_EQ(::mkfifo((dir / "out.gcode").c_str(), 0600), 0);
  AtomicOutput files(dir);
  EXPECT_THROW(files.open("out.gcode"), std::runtime_error);
  EXPECT_TRUE(fs::is_fifo(dir / "out.gcode"));
}

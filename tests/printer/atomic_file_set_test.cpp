#include "printer/atomic_file_set.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>

using zipfab::printer::AtomicFileSet;
namespace fs = std::filesystem;

namespace {
fs::path fresh(const std::string& name) {
  auto dir = fs::temp_directory_path() / "zipfab-atomic" / name;
  fs::remove_all(dir);
  return dir;
}
}  // namespace

TEST(AtomicFileSet, FilesAppearOnlyOnCommit) {
  auto dir = fresh("commit");
  {
    AtomicFileSet files(dir);
    files.open("a.gcode") << "G28\n";
    files.open("a.manifest.json") << "{}\n";
    EXPECT_FALSE(fs::exists(dir / "a.gcode"));
    files.commit();
  }
  EXPECT_TRUE(fs::exists(dir / "a.gcode"));
  EXPECT_TRUE(fs::exists(dir / "a.manifest.json"));
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& item : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 2u) << "no temporaries are left";
}

TEST(AtomicFileSet, AbandonedSetLeavesNothing) {
  auto dir = fresh("abandon");
  {
    AtomicFileSet files(dir);
    files.open("a.gcode") << "G28\n";
  }
  EXPECT_FALSE(fs::exists(dir)) << "the directory it created is removed again";

  fs::create_directories(dir);
  {
    AtomicFileSet files(dir);
    files.open("b.gcode") << "G28\n";
  }
  EXPECT_TRUE(fs::exists(dir)) << "a directory that was there stays";
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(AtomicFileSet, DoesNotReplaceADeviceOrPipe) {
  auto dir = fresh("fifo");
  fs::create_directories(dir);
  ASSERT_EQ(::mkfifo((dir / "out.gcode").c_str(), 0600), 0);
  AtomicFileSet files(dir);
  EXPECT_THROW(files.open("out.gcode"), std::runtime_error);
  EXPECT_TRUE(fs::is_fifo(dir / "out.gcode"));
}

// DesignOutput: nothing visible before the commit, stale plate files removed, others kept.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "output/design_output.hpp"

namespace zipfab::output {
namespace {

namespace fs = std::filesystem;

TEST(DesignOutput, CommitsWholeReplacesPlatesAndLeavesNothingWithoutCommit) {
  const fs::path root = fs::temp_directory_path() / "zipfab-output-tests" / "design-output";
  fs::remove_all(root);
  const fs::path dir = root / "out";
  {
    DesignOutput out(dir);
    out.write_text("plate-1.stl", "one");
    out.write_text("layout.svg", "svg");
    EXPECT_FALSE(fs::exists(dir));
    out.commit();
  }
  EXPECT_TRUE(fs::exists(dir / "plate-1.stl"));
  // A second run into the same directory replaces the files and drops stale plates.
  std::ofstream(dir / "plate-9.stl") << "stale";
  std::ofstream(dir / "notes.txt") << "mine";
  {
    DesignOutput out(dir);
    out.write_text("plate-1.stl", "two");
    out.commit();
  }
  EXPECT_FALSE(fs::exists(dir / "plate-9.stl"));
  EXPECT_TRUE(fs::exists(dir / "notes.txt"));
  std::ifstream in(dir / "plate-1.stl");
  std::string text;
  in >> text;
  EXPECT_EQ(text, "two");
  // Without commit nothing is left behind.
  const fs::path other = root / "never";
  {
    DesignOutput out(other);
    out.write_text("layout.svg", "x");
  }
  EXPECT_FALSE(fs::exists(other));
  for (const auto& item : fs::directory_iterator(root))
    EXPECT_EQ(item.path().filename().string().find(".never.tmp"), std::string::npos);
}

}  // namespace
}  // namespace zipfab::output

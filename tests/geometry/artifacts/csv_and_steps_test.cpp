// CSV cut lists read back by Python's csv module; Markdown steps as written.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "geometry/artifacts/assembly_steps.hpp"
#include "geometry/artifacts/csv_table.hpp"
#include "tests/geometry/test_meshes.hpp"
#include "tests/integration/cli_runner.hpp"

namespace zipfab::geometry {
namespace {

TEST(CsvTable, QuotesWhatNeedsItAndReadsBackCellForCell) {
  CsvTable table({"label", "length_mm", "note"});
  table.add_row({"rod 1", CsvTable::number(123.456, 1), "plain"});
  table.add_row({"rod, 2", CsvTable::number(7, 2), "a \"quoted\" word"});
  table.add_row({"rod 3", CsvTable::number(0.05, 1), "two\nlines"});
  EXPECT_THROW(table.add_row({"short"}), std::invalid_argument);
  EXPECT_EQ(table.render(),
            "label,length_mm,note\r\n"
            "rod 1,123.5,plain\r\n"
            "\"rod, 2\",7.00,\"a \"\"quoted\"\" word\"\r\n"
            "rod 3,0.1,\"two\nlines\"\r\n");
  const auto file = test::temp_dir("csv") / "cutlist.csv";
  std::ofstream(file, std::ios::binary) << table.render();
  const auto result =
      zipfab::test::run_shell("/usr/bin/python3 " + std::string(ZIPFAB_SOURCE_DIR) +
                              "/tests/geometry/artifacts/read_artifact.py csv " + file.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto rows = nlohmann::json::parse(result.out)["rows"];
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[2][0], "rod, 2");
  EXPECT_EQ(rows[2][2], "a \"quoted\" word");
  EXPECT_EQ(rows[3][2], "two\nlines");
  EXPECT_EQ(rows[1][1], "123.5");
}

TEST(AssemblySteps, NumberedStepsWithTheirPartsAndFigures) {
  AssemblySteps steps("boxes", "Cut the sheet first.");
  steps.add({"Lay piece 1 flat.", {"piece 1"}, "sheet-1.svg", "sheet 1"});
  steps.add({"Stack piece 2 on it.", {"piece 2", "plate 1"}, "", ""});
  EXPECT_EQ(steps.render(),
            "# Assembly: boxes\n\n"
            "Cut the sheet first.\n\n"
            "## Step 1\n\nLay piece 1 flat.\n\nParts: piece 1\n\n![sheet 1](sheet-1.svg)\n\n"
            "## Step 2\n\nStack piece 2 on it.\n\nParts: piece 2, plate 1\n\n");
}

}  // namespace
}  // namespace zipfab::geometry

// The tests' own design kind (`kind: boxes`, tests/kinds/boxes/) end to end: through
// `zipfab design` and through a real zipfabd printing on the simulator, built as
// zipfab-test-kinds and zipfabd-test-kinds. Nothing outside its folder and its registration line
// names it, which is the point: adding a kind touches nothing else.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "geometry/cgal/mesh_solid.hpp"
#include "geometry/stl_reader.hpp"
#include "printer/gcode_stats.hpp"
#include "tests/daemon_e2e/daemon_fixture.hpp"

namespace zipfab::test {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

const fs::path binaries = ZIPFAB_BINARY_DIR "/tests";

CliResult run_test_kinds(const std::string& arguments) {
  return run_shell((binaries / "zipfab-test-kinds").string() + " " + arguments);
}

// Three boxes, 3 mm high, on a plate that pauses for the mesh; or their footprints to cut.
fs::path write_boxes(const fs::path& dir, const std::string& output) {
  const fs::path file = dir / ("boxes-" + output + ".yaml");
  std::ofstream(file) << "zipfab: 1\n"
                         "kind: boxes\n"
                         "name: three-boxes\n"
                         "printer: prusa-mk4\n"
                         "material: pla\n"
                         "mesh: fiberglass-screen-0.3\n"
                         "boxes:\n"
                         "  - [20, 10, 3]\n"
                         "  - [15, 15, 3]\n"
                         "  - [30, 8, 3]\n"
                         "output: " +
                             output + "\n";
  return file;
}

json read_back(const std::string& kind, const fs::path& file) {
  const auto result =
      run_shell("/usr/bin/python3 " + std::string(ZIPFAB_SOURCE_DIR) +
                "/tests/geometry/artifacts/read_artifact.py " + kind + " " + file.string());
  EXPECT_EQ(result.exit_code, 0) << result.err;
  return json::parse(result.out);
}

TEST(BoxesKind, OnlyItsFolderAndOneRegistrationLineNameIt) {
  const fs::path root = ZIPFAB_SOURCE_DIR;
  std::vector<std::string> naming;
  int registrations = 0;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it) {
    const std::string relative = fs::relative(it->path(), root).string();
    if (it->is_directory() && (relative == ".git" || relative.starts_with("build") ||
                               relative == "out" || relative == "tests/kinds_e2e")) {
      it.disable_recursion_pending();
      continue;
    }
    const std::string extension = it->path().extension().string();
    if (!it->is_regular_file() ||
        (extension != ".cpp" && extension != ".hpp" && it->path().filename() != "CMakeLists.txt"))
      continue;
    const std::string text = read_text(it->path());
    if (text.find("BoxesKind") == std::string::npos && text.find("boxes_kind") == std::string::npos)
      continue;
    if (relative.starts_with("tests/kinds/boxes/")) continue;
    naming.push_back(relative);
    for (std::size_t at = text.find("<BoxesKind>"); at != std::string::npos;
         at = text.find("<BoxesKind>", at + 1))
      ++registrations;
  }
  EXPECT_THAT(naming, ::testing::ElementsAre("tests/kinds/test_kinds.cpp")) << "files naming it";
  EXPECT_EQ(registrations, 1);
  // And the product, without the tests' kinds, does not know it.
  const auto dir = fresh_dir("boxes-unknown");
  const auto result =
      run_zipfab("design " + write_boxes(dir, "print").string() + " -o " + (dir / "out").string());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.err,
              HasSubstr(":2: kind: unknown kind 'boxes' (known: structcurve, wire_scaffold)"));
}

TEST(BoxesKind, ZipfabDesignPrintsThemOnOnePlateAndListsTheCutList) {
  const auto dir = fresh_dir("boxes-cli");
  const auto out = dir / "out";
  const auto result =
      run_test_kinds("design " + write_boxes(dir, "print").string() + " -o " + out.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("wrote 1 plate(s), 1 artifact(s)"));

  const json manifest = json::parse(read_text(out / "design.manifest.json"));
  EXPECT_EQ(manifest["kind"], "boxes");
  EXPECT_EQ(manifest["design"], "three-boxes");
  ASSERT_EQ(manifest["plates"].size(), 1u);
  EXPECT_EQ(manifest["plates"][0]["boxes"], json({1, 2, 3}));
  EXPECT_EQ(manifest["plates"][0]["gcode"], "plate-1.gcode");
  ASSERT_EQ(manifest["artifacts"].size(), 1u);
  EXPECT_EQ(manifest["artifacts"][0]["file"], "boxes.csv");
  EXPECT_EQ(manifest["artifacts"][0]["role"], "cut-list");
  // The plate: the three boxes' volume as CGAL measures it, and G-code with one mesh pause.
  const auto stl = geometry::StlReader::read((out / "plate-1.stl").string());
  const auto solid = geometry::MeshSolid::inspect(stl);
  EXPECT_TRUE(solid.bounds_volume);
  EXPECT_EQ(solid.components, 3u);
  EXPECT_NEAR(solid.volume_mm3, 20 * 10 * 3 + 15 * 15 * 3 + 30 * 8 * 3, 1e-6);
  std::ifstream gcode(out / "plate-1.gcode");
  const auto stats = printer::compute_gcode_stats(gcode);
  ASSERT_EQ(stats.host_lines.size(), 1u);
  EXPECT_EQ(stats.host_lines[0].text.rfind("pause mesh layer=", 0), 0u);
  EXPECT_GT(stats.filament_mm, 0);
  const json plate = json::parse(read_text(out / "plate-1.manifest.json"));
  EXPECT_EQ(manifest["plates"][0]["layers"], plate["layer_count"]);
  // The cut list, read back by Python's csv module.
  const auto rows = read_back("csv", out / "boxes.csv")["rows"];
  EXPECT_EQ(rows, json({{"box", "width_mm", "depth_mm", "height_mm", "plate"},
                        {"1", "20.00", "10.00", "3.00", "1"},
                        {"2", "15.00", "15.00", "3.00", "1"},
                        {"3", "30.00", "8.00", "3.00", "1"}}));
}

TEST(BoxesKind, ItsErrorsNameTheFileLineAndKey) {
  const auto dir = fresh_dir("boxes-bad");
  std::string text = read_text(write_boxes(dir, "print"));
  text.replace(text.find("[15, 15, 3]"), 11, "[15, 15]");
  const fs::path bad = dir / "bad.yaml";
  std::ofstream(bad) << text;
  auto result = run_test_kinds("design " + bad.string() + " -o " + (dir / "out").string());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.err, HasSubstr("bad.yaml:9: boxes[1]: expected [width, depth, height] in mm"));
  EXPECT_FALSE(fs::exists(dir / "out"));
  result = run_test_kinds("design " + write_boxes(dir, "print").string() +
                          " --set output=paper -o " + (dir / "out").string());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.err, HasSubstr("--set output=paper: "));
  EXPECT_THAT(result.err, HasSubstr("output: 'paper' is neither print nor laser"));
}

TEST(BoxesKind, ZipfabDesignCutsThemFromASheetWithNothingToPrint) {
  const auto dir = fresh_dir("boxes-laser-cli");
  const auto out = dir / "out";
  const auto result = run_test_kinds("design " + write_boxes(dir, "laser").string() +
                                     " --set cut_kerf=0.2 -o " + out.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_FALSE(fs::exists(out / "plate-1.gcode"));
  const json manifest = json::parse(read_text(out / "design.manifest.json"));
  EXPECT_EQ(manifest["plates"], json::array());
  std::vector<std::string> files;
  for (const auto& artifact : manifest["artifacts"]) files.push_back(artifact["file"]);
  EXPECT_THAT(files,
              ::testing::ElementsAre("sheet-1.dxf", "sheet-1.svg", "assembly.md", "boxes.csv"));
  // The sheet read back by ezdxf: a kerf-compensated cut path and a number per box.
  const json dxf = read_back("dxf", out / "sheet-1.dxf");
  EXPECT_EQ(dxf["version"], "AC1009");
  std::vector<double> areas;
  for (const auto& line : dxf["polylines"]) {
    ASSERT_EQ(line["layer"], "CUT");
    double twice = 0;
    const auto& p = line["points"];
    for (std::size_t k = 0; k < p.size(); ++k) {
      const auto& a = p[k];
      const auto& b = p[(k + 1) % p.size()];
      twice += a[0].get<double>() * b[1].get<double>() - b[0].get<double>() * a[1].get<double>();
    }
    areas.push_back(twice / 2);
  }
  EXPECT_THAT(areas, ::testing::ElementsAre(::testing::DoubleNear(20.2 * 10.2, 1e-3),
                                            ::testing::DoubleNear(15.2 * 15.2, 1e-3),
                                            ::testing::DoubleNear(30.2 * 8.2, 1e-3)));
  ASSERT_EQ(dxf["texts"].size(), 3u);
  EXPECT_EQ(dxf["texts"][2]["text"], "3");
  EXPECT_THAT(read_text(out / "assembly.md"), HasSubstr("![sheet 1](sheet-1.svg)"));
}

class BoxesDaemon : public ::testing::Test {
 protected:
  BoxesDaemon() : daemon_("boxes-" + std::string(testing_name())) {
    daemon_.use_binaries(binaries / "zipfabd-test-kinds", binaries / "zipfab-test-kinds");
    daemon_.start();
  }
  static const char* testing_name() {
    return ::testing::UnitTest::GetInstance()->current_test_info()->name();
  }
  long long submit(const fs::path& design) {
    const auto result = daemon_.cli("submit " + design.string() + " --printer sim1");
    EXPECT_EQ(result.exit_code, 0) << result.out << result.err;
    return daemon_.call("job.list")["jobs"].back()["id"].get<long long>();
  }
  std::vector<std::string> milestones(long long id) {
    std::vector<std::string> out;
    for (const auto& event : daemon_.events(id))
      if (event["event"] != "layer" && event["event"] != "resends" && event["event"] != "message")
        out.push_back(event["event"]);
    return out;
  }
  DaemonFixture daemon_;
};

TEST_F(BoxesDaemon, OnePlateIsPrintedOnTheSimulatorAndTheCutListIsListed) {
  const long long id = submit(write_boxes(daemon_.dir(), "print"));
  auto job = daemon_.wait_status(id, "paused");
  EXPECT_EQ(job["kind"], "design");
  EXPECT_EQ(job["pause_reason"], "mesh");
  ASSERT_EQ(job["plates"].size(), 1u);
  ASSERT_EQ(job["artifacts"].size(), 1u);
  EXPECT_EQ(job["artifacts"][0]["file"], "plates/boxes.csv");
  EXPECT_EQ(job["artifacts"][0]["role"], "cut-list");
  const fs::path dir = job["artifacts_dir"].get<std::string>();
  EXPECT_TRUE(fs::exists(dir / "boxes.csv"));
  const auto status = daemon_.cli("status");
  EXPECT_THAT(status.out, ::testing::ContainsRegex("boxes\\.csv +cut-list +the 3 boxes"));

  ASSERT_EQ(daemon_.cli("resume --yes").exit_code, 0);
  job = daemon_.wait_status(id, "done");
  EXPECT_THAT(milestones(id),
              ::testing::ElementsAre("submitted", "preparing", "prepared", "started", "paused",
                                     "confirmed", "resumed", "plate-done", "done"));
  // Every command of the plate was acknowledged by the simulated printer, which executed them.
  const std::uint64_t commands = job["plates"][0]["commands"];
  std::uint64_t acked = 0;
  for (const auto& event : daemon_.events(id))
    if (event["event"] == "plate-done") acked = event["commands_acked"];
  EXPECT_EQ(acked, commands);
  // The simulator writes its trace every 200 ms: give it a second.
  std::uint64_t executed = 0;
  for (int attempt = 0; attempt < 20 && executed < commands; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::ifstream trace(daemon_.sim_trace());
    executed = 0;
    for (std::string line; std::getline(trace, line);)
      if (line.find("\"type\":\"cmd\"") != std::string::npos) ++executed;
  }
  EXPECT_GE(executed, commands);
  const auto log = daemon_.cli("log " + std::to_string(id));
  EXPECT_THAT(log.out, HasSubstr("1 artifact: plates/boxes.csv (cut-list)"));
}

TEST_F(BoxesDaemon, ALaserOnlyDesignIsDoneAfterPreparingWithItsArtifactsListed) {
  const auto result = daemon_.cli("submit " + write_boxes(daemon_.dir(), "laser").string() +
                                  " --printer sim1 --follow --yes");
  ASSERT_EQ(result.exit_code, 0) << result.out << result.err;
  const long long id = daemon_.call("job.list", {{"all", true}})["jobs"].back()["id"];
  const auto job = daemon_.call("job.get", {{"job", id}});
  EXPECT_EQ(job["status"], "done");
  EXPECT_EQ(job["plates"], json::array());
  ASSERT_EQ(job["artifacts"].size(), 4u);
  const std::string dir = job["artifacts_dir"];
  EXPECT_EQ(job["message"], "nothing to print; 4 artifacts in " + dir);
  for (const auto& artifact : job["artifacts"])
    EXPECT_TRUE(
        fs::exists(fs::path(dir) / fs::path(artifact["file"].get<std::string>()).filename()))
        << artifact;
  EXPECT_THAT(milestones(id), ::testing::ElementsAre("submitted", "preparing", "prepared", "done"));
  // What the operator is told: by --follow, and by the log.
  EXPECT_THAT(result.out, HasSubstr("nothing to print; 4 artifacts in " + dir));
  EXPECT_THAT(result.out, ::testing::ContainsRegex("sheet-1\\.dxf +cut-sheet +cut sheet 1 of 1"));
  const auto log = daemon_.cli("log " + std::to_string(id));
  EXPECT_THAT(log.out, HasSubstr("nothing to print; 4 artifacts: plates/sheet-1.dxf (cut-sheet)"));
  // The printer was never touched: it is idle with the bed as it was.
  const auto printer = daemon_.call("printer.status", {{"printer", "sim1"}});
  EXPECT_EQ(printer["state"], "idle");
}

}  // namespace
}  // namespace zipfab::test

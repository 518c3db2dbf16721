// Designs through a real zipfabd, as through the CLI: the same design.manifest.json and files,
// and the design's artifacts named in the prepared event, job.get, `zipfab log` and `status`.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/daemon_e2e/daemon_fixture.hpp"
#include "tests/daemon_e2e/e2e_support.hpp"

namespace zipfab::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

long long submit_design(const DaemonFixture& daemon, const std::string& arguments) {
  const auto result = daemon.cli("submit " + arguments);
  EXPECT_EQ(result.exit_code, 0) << result.out << result.err;
  return daemon.call("job.list")["jobs"].back()["id"].get<long long>();
}

fs::path job_dir(const DaemonFixture& daemon, long long id) {
  char name[16];
  std::snprintf(name, sizeof name, "%06lld", id);
  return daemon.state() / "jobs" / name;
}

// design.manifest.json without what says where and when it was made.
json comparable_manifest(const fs::path& file) {
  json manifest = json::parse(read_text(file));
  EXPECT_TRUE(manifest.contains("timings")) << file;
  EXPECT_EQ(fs::path(manifest["source"].get<std::string>()).filename(), "table-leg.yaml");
  manifest.erase("timings");
  manifest.erase("source");
  return manifest;
}

TEST(DesignKindsEndToEnd, TheDaemonWritesWhatTheCliWritesAndListsTheArtifacts) {
  const fs::path design = source_path("examples/table-leg.yaml");
  DaemonFixture daemon("design-manifest");
  daemon.start();
  const long long id = submit_design(daemon, design.string() + " --printer sim1");
  auto job = daemon.wait_status(id, "paused");

  // The artifacts, where job.get says they are.
  ASSERT_EQ(job["artifacts"].size(), 2u) << job.dump();
  EXPECT_EQ(job["artifacts"][0]["file"], "plates/assembled.stl");
  EXPECT_EQ(job["artifacts"][0]["role"], "model");
  EXPECT_EQ(job["artifacts"][1]["file"], "plates/layout.svg");
  EXPECT_EQ(job["artifacts"][1]["role"], "layout");
  const fs::path dir = job["artifacts_dir"].get<std::string>();
  EXPECT_EQ(dir, fs::absolute(job_dir(daemon, id) / "plates"));
  for (const auto& artifact : job["artifacts"])
    EXPECT_TRUE(fs::exists(job_dir(daemon, id) / artifact["file"].get<std::string>()));
  // ... named in the prepared event ...
  json prepared;
  for (const auto& event : daemon.events(id))
    if (event["event"] == "prepared") prepared = event;
  EXPECT_EQ(prepared["artifacts"], job["artifacts"]);
  // ... and told to the operator.
  const auto log = daemon.cli("log " + std::to_string(id));
  EXPECT_NE(log.out.find("2 artifacts: plates/assembled.stl (model), plates/layout.svg (layout)"),
            std::string::npos)
      << log.out;
  const auto status = daemon.cli("status");
  EXPECT_NE(status.out.find("artifacts in " + dir.string()), std::string::npos) << status.out;
  EXPECT_THAT(status.out,
              ::testing::ContainsRegex("\n    layout\\.svg +layout +where the segments"));

  // The CLI on the same design: the same manifest and the same files, byte for byte.
  const fs::path cli_dir = daemon.dir() / "cli";
  const auto result = run_zipfab("design -q " + design.string() + " -o " + cli_dir.string());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(comparable_manifest(cli_dir / "design.manifest.json"),
            comparable_manifest(dir / "design.manifest.json"));
  for (const char* name :
       {"plate-1.stl", "plate-1.gcode", "plate-1.manifest.json", "assembled.stl", "layout.svg"})
    EXPECT_EQ(read_text(cli_dir / name), read_text(dir / name)) << name;
  daemon.call("job.cancel", {{"job", id}});
}

// A wire scaffold's job prints its connector plates one after another with the bed cleared
// between them and no mesh pause, and lists its cut list among its artifacts.
TEST(DesignKindsEndToEnd, AWireScaffoldPrintsItsConnectorPlatesOneAfterAnother) {
  DaemonFixture daemon("scaffold-plates", small_bed_printer());
  daemon.start();
  const fs::path design = source_path("tests/daemon_e2e/data/scaffold-tetra.yaml");
  const long long id = submit_design(daemon, design.string() + " --printer sim1");
  auto job = daemon.wait_status(id, "awaiting-bed-clear");
  EXPECT_EQ(job["plate"], 2);
  ASSERT_EQ(job["plates"].size(), 2u);
  std::map<std::string, std::string> roles;
  for (const auto& artifact : job["artifacts"]) roles[artifact["file"]] = artifact["role"];
  EXPECT_EQ(roles["plates/cutlist.csv"], "cut-list");
  EXPECT_EQ(roles["plates/fea-report.json"], "report");
  EXPECT_EQ(roles["plates/assembly.md"], "assembly-steps");
  EXPECT_EQ(roles["plates/connector-3.stl"], "model");
  EXPECT_TRUE(fs::exists(job_dir(daemon, id) / "plates/cutlist.csv"));
  ASSERT_EQ(daemon.cli("resume --printer sim1 --yes").exit_code, 0);
  daemon.wait_status(id, "done");

  const auto events = daemon.events(id);
  const std::vector<std::string> expected = {
      "submitted",          "preparing", "prepared", "started",    "plate-done",
      "awaiting-bed-clear", "confirmed", "started",  "plate-done", "done"};
  EXPECT_EQ(milestones(events), expected);
  // No plate pauses: neither a mesh pause (a host line "@pause", which file_commands leaves
  // out) nor the firmware's M601.
  for (int plate : {1, 2}) {
    EXPECT_TRUE(job["plates"][plate - 1]["mesh_pause_after_layer"].is_null()) << job.dump();
    EXPECT_EQ(read_text(plate_gcode(daemon, id, plate)).find("\n@pause"), std::string::npos);
    for (const auto& command : file_commands(plate_gcode(daemon, id, plate)))
      EXPECT_EQ(command.text.find("M601"), std::string::npos);
  }
  const auto log = daemon.cli("log " + std::to_string(id));
  EXPECT_NE(log.out.find("plates/cutlist.csv (cut-list)"), std::string::npos) << log.out;
}

// The daemon keeps a copy of the design under the job's input/, but finds the mesh it names
// (examples/parts/cube-150.stl, relative) beside the file it was submitted from.
TEST(DesignKindsEndToEnd, AScaffoldsMeshIsFoundBesideTheSubmittedDesign) {
  DaemonFixture daemon("scaffold-mesh");
  daemon.start();
  const long long id = submit_design(
      daemon, source_path("examples/scaffold-cube.yaml").string() + " --printer sim1");
  const auto job = daemon.wait_job(
      id, [](const json& j) { return j["status"] != "queued" && j["status"] != "preparing"; });
  ASSERT_NE(job["status"], "failed") << job.dump();
  EXPECT_EQ(job["plates"].size(), 1u);
  EXPECT_TRUE(fs::exists(job_dir(daemon, id) / "input" / "scaffold-cube.yaml"));
  EXPECT_FALSE(fs::exists(job_dir(daemon, id) / "input" / "parts"));
  daemon.call("job.cancel", {{"job", id}});
}

}  // namespace
}  // namespace zipfab::test

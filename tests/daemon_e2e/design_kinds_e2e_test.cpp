// Designs through a real zipfabd, as through the CLI: the same design.manifest.json and files,
// and the design's artifacts named in the prepared event, job.get, `zipfab log` and `status`.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/daemon_e2e/daemon_fixture.hpp"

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

}  // namespace
}  // namespace zipfab::test

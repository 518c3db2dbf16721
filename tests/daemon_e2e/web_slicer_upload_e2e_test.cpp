// PrusaSlicer's "send to printer" against a real daemon: curl sends what PrusaSlicer's OctoPrint
// host sends (OctoPrint.cpp: X-Api-Key, a multipart form with print, path and file), with the
// G-code PrusaSlicer wrote for a part with "Add pause print" (M601) at a layer. zipfab takes that
// pause as the mesh pause, with the bonding layer after it, and OctoPrint's /api/job and
// /api/printer tell the slicer where the print is.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "tests/daemon_e2e/daemon_fixture.hpp"
#include "tests/daemon_e2e/e2e_support.hpp"
#include "tests/daemon_e2e/web_client.hpp"
#include "tests/daemon_e2e/web_support.hpp"

namespace zipfab::test {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

// tests/daemon_e2e/data/box-pause.3mf: the 20 × 10 × 3 mm test box with a pause at Z 1.2
// (Metadata/Prusa_Slicer_custom_gcode_per_print_z.xml, as PrusaSlicer's preview writes it),
// sliced with the matched anchor settings (0.3 mm layers; pause_print_gcode = M601).
fs::path slice_box_with_pause(const fs::path& dir) {
  const fs::path gcode = dir / "box-pause.gcode";
  const auto sliced = run_shell(
      "prusa-slicer --datadir " + (dir / "ps").string() +
      " --load " ZIPFAB_SOURCE_DIR "/../shared/anchors/prusa_anchor.ini --export-gcode -o " +
      gcode.string() + " " ZIPFAB_SOURCE_DIR "/tests/daemon_e2e/data/box-pause.3mf > " +
      (dir / "slice.log").string() + " 2>&1");
  EXPECT_EQ(sliced.exit_code, 0) << read_text(dir / "slice.log");
  return gcode;
}

TEST(WebSlicerUpload, PrusaSlicersUploadWithM601PausesThereForTheMeshWithTheBondingLayer) {
  if (run_shell("command -v prusa-slicer").exit_code != 0) {
    if (std::getenv("ZIPFAB_SKIP_REFERENCE_SLICERS") != nullptr) GTEST_SKIP() << "no prusa-slicer";
    FAIL() << "prusa-slicer is needed (tools/setup --reference)";
  }
  DaemonFixture daemon("web-slicer",
                       DaemonFixture::default_printer(0, "") + "    mesh: fiberglass-screen-0.3\n");
  daemon.append_config("http:\n  listen: 127.0.0.1:0\n");
  const std::string key = make_web_key(daemon, "prusaslicer-mk4");
  const fs::path dir = fresh_dir("web-slicer-gcode");
  const fs::path gcode = slice_box_with_pause(dir);
  const std::string source = read_text(gcode);
  ASSERT_THAT(source, HasSubstr("\nM601\n"));
  daemon.start();
  const std::string at = web_address(daemon);

  // What PrusaSlicer sends: Http::post + form_add("print") + form_add("path") + form_add_file.
  // curl's -F is the same libcurl MIME form; Expect: 100-continue as libcurl sends it for
  // large bodies.
  const auto upload = run_shell(
      "curl -sS -o " + (dir / "reply.json").string() + " -w '%{http_code}' -H 'X-Api-Key: " + key +
      "' -H 'Expect: 100-continue' -F print=true -F path= -F 'file=@" + gcode.string() +
      ";filename=box-pause.gcode' http://" + at + "/api/files/local");
  ASSERT_EQ(upload.out, "201") << upload.err << read_text(dir / "reply.json");
  const auto reply = json::parse(read_text(dir / "reply.json"));
  EXPECT_EQ(reply["done"], true);
  EXPECT_EQ(reply["files"]["local"]["name"], "box-pause.gcode");
  const long long id = reply["zipfab"]["job"]["id"];

  const auto paused = daemon.wait_status(id, "paused", std::chrono::seconds(120));
  EXPECT_EQ(paused["pause_reason"], "mesh");
  // The journal says what was found and made of it.
  json found;
  for (const auto& event : daemon.journal(id))
    if (event["event"] == "prepared") found = event["slicer_pause"];
  ASSERT_TRUE(found.is_object()) << "no slicer_pause in the prepared event";
  EXPECT_EQ(found["what"], "M601");
  EXPECT_DOUBLE_EQ(found["z"].get<double>(), 0.9);
  EXPECT_DOUBLE_EQ(found["embed"]["pause"]["z"].get<double>(), 0.9);
  // PrusaSlicer's box leaves no room for the mesh: what follows is lifted by its 0.3 mm.
  EXPECT_EQ(found["embed"]["gap"]["inserted"], true) << found.dump();
  EXPECT_DOUBLE_EQ(found["embed"]["bonding"]["z"].get<double>(), 1.5);
  EXPECT_NEAR(found["embed"]["bonding"]["flow"].get<double>(), 2.2, 1e-9);
  // The plate: PrusaSlicer's M601 is a comment, zipfab's host pause stands before the bonding
  // layer.
  const std::string plate = read_text(plate_gcode(daemon, id, 1));
  EXPECT_THAT(plate, HasSubstr("; M601 ; zipfab's mesh pause replaces it"));
  EXPECT_EQ(plate.find("\nM601\n"), std::string::npos);
  const auto marker = plate.find("@pause mesh");
  ASSERT_NE(marker, std::string::npos);
  EXPECT_GT(marker, plate.find(";Z:0.9"));
  EXPECT_LT(marker, plate.find(";LAYER_CHANGE", plate.find(";Z:0.9")));
  EXPECT_GT(plate.find("G1 Z1.5", marker), marker) << "the bonding layer over the mesh";

  // OctoPrint's view, as a slicer or OctoPrint tool polls it.
  HttpTestClient client(at);
  const auto job = json::parse(client.get("/api/job", {{"X-Api-Key", key}}).body());
  EXPECT_EQ(job["state"], "Paused");
  EXPECT_EQ(job["job"]["file"]["name"], "box-pause");
  EXPECT_GT(job["progress"]["completion"].get<double>(), 0);
  const auto printer = json::parse(client.get("/api/printer", {{"X-Api-Key", key}}).body());
  EXPECT_EQ(printer["state"]["flags"]["paused"], true);
  EXPECT_TRUE(printer["temperature"]["tool0"]["actual"].is_number()) << printer.dump();
  EXPECT_EQ(client.get("/printers/sim1/api/job", {{"X-Api-Key", key}}).result_int(), 200);
  EXPECT_EQ(client.get("/printers/nope/api/job", {{"X-Api-Key", key}}).result_int(), 404);

  daemon.call("job.resume", {{"job", id}, {"confirm", "mesh-placed"}});
  daemon.wait_status(id, "done", std::chrono::seconds(120));
  const auto commands = file_commands(plate_gcode(daemon, id, 1));
  EXPECT_EQ(executed_in_order(settled_trace(daemon.sim_trace()), commands), commands.size());
  EXPECT_EQ(json::parse(client.get("/api/job", {{"X-Api-Key", key}}).body())["state"],
            "Operational");
}

}  // namespace
}  // namespace zipfab::test

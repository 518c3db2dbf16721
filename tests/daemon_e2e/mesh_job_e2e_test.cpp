// zipfabd's mesh jobs (issue 11): an OBJ as a user saves it, with a quad wound the wrong way,
// is repaired as `zipfab slice` repairs it, and the repair is in the journal, `zipfab log` and
// the plate's manifest; the job prints to the end.
#include <gtest/gtest.h>

#include <fstream>

#include "tests/daemon_e2e/daemon_fixture.hpp"
#include "tests/daemon_e2e/e2e_support.hpp"

namespace zipfab::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

TEST(MeshJobEndToEnd, AnObjWithAReversedQuadIsRepairedJournaledAndPrinted) {
  DaemonFixture daemon("mesh-job");
  const fs::path obj = daemon.dir() / "box.obj";
  {
    std::ofstream out(obj);
    out << "v 0 0 0\nv 20 0 0\nv 20 10 0\nv 0 10 0\nv 0 0 3\nv 20 0 3\nv 20 10 3\nv 0 10 3\n"
        << "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 3 4 8 7\nf 2 3 7 6\n"
        << "f 4 8 5 1\n";  // the side at x = 0 faces in (1 5 8 4 faces out)
  }
  daemon.start();
  const long long id = submit(daemon, obj.string());
  auto job = daemon.wait_status(id, "done");
  EXPECT_EQ(job["kind"], "stl");

  json prepared;
  for (const auto& event : daemon.events(id))
    if (event["event"] == "prepared") prepared = event;
  ASSERT_TRUE(prepared.contains("mesh_repair")) << prepared.dump();
  EXPECT_EQ(prepared["mesh_repair"]["reoriented_facets"], 2) << prepared.dump();
  EXPECT_EQ(prepared["mesh_repair"]["summary"], "repaired: re-oriented 2 facets");

  const auto log = daemon.cli("log " + std::to_string(id));
  EXPECT_NE(log.out.find("repaired: re-oriented 2 facets"), std::string::npos) << log.out;
  const auto manifest = json::parse(
      read_text(plate_gcode(daemon, id, 1).replace_extension("").concat(".manifest.json")));
  EXPECT_EQ(manifest["mesh_repair"], prepared["mesh_repair"]);
}

}  // namespace
}  // namespace zipfab::test

// A simulated print of an embedded file: `zipfab embed` on real slicer output, then
// `zipfab stream` to `zipfab-sim`. The simulator's trace shows the pause where the file has it
// and the bonding layer extruded at the bonding flow, every other layer as the slicer wrote it.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>

#include "printer/gcode_reader.hpp"
#include "tests/integration/embed_test_support.hpp"
#include "tests/integration/stream_test_support.hpp"

using namespace zipfab::test;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A command line of the file with the layer and feature type GcodeReader gives it.
struct FileCommand {
  std::string text;
  int layer = -1;
  std::string type;
  bool extrusion = false;
};

std::vector<FileCommand> file_commands(const fs::path& gcode) {
  std::vector<FileCommand> out;
  std::ifstream in(gcode);
  zipfab::printer::GcodeReader reader;
  std::string raw;
  while (std::getline(in, raw)) {
    const auto* move = reader.read_line(raw);
    if (reader.command().name.empty()) continue;  // comments, blank and '@' lines are not sent
    auto text = raw.substr(0, raw.find(';'));
    while (!text.empty() && (text.back() == ' ' || text.back() == '\r')) text.pop_back();
    FileCommand command;
    command.text = text.substr(text.find_first_not_of(" \t"));
    // The streamer's own M105 polls cannot be told from the file's (Cura writes some).
    if (is_streamer_command(command.text)) continue;
    command.layer = reader.layer();
    command.type = reader.feature();
    command.extrusion = move != nullptr && move->kind == zipfab::printer::MoveKind::extrusion;
    out.push_back(std::move(command));
  }
  return out;
}

class EmbedSimulatedPrint : public ::testing::TestWithParam<SliceCase> {};

TEST_P(EmbedSimulatedPrint, TraceShowsThePauseAndTheBondingLayer) {
  ZIPFAB_REQUIRE_REFERENCE_SLICERS();
  const SliceCase c = GetParam();
  const auto dir = fresh_dir("embed-sim-" + case_name(c));
  const auto source = slice_with(c, embed_data_dir() / "box-20x10x3.stl", dir, "box");
  const auto embedded = dir / "box-mesh.gcode";
  const auto run =
      run_embed(source, embedded, "--mesh fiberglass-screen-0.3 --after-layer 2 --insert-gap");
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  const double flow = run.report["bonding"]["flow"].get<double>();
  EXPECT_NEAR(flow, 2.2, 1e-4);

  SimProcess sim(dir, {"--baud", "0"});
  const auto streamed =
      run_zipfab("stream " + embedded.string() + " --port " + sim.link().string() +
                 " --printer generic-marlin --material pla --yes");
  const auto trace = sim.stop();
  ASSERT_EQ(streamed.exit_code, 0) << streamed.err;
  ASSERT_FALSE(trace.stats.is_null());

  // Line up the file's commands with what the simulator executed; whatever is left over is what
  // the streamer ran for the pause.
  const auto file = file_commands(embedded);
  std::vector<json> executed;
  for (const auto& entry : trace.commands)
    if (!entry["n"].is_null() && !is_streamer_command(entry["cmd"])) executed.push_back(entry);
  std::vector<std::size_t> at;  // executed index of each file command
  std::vector<std::string> inserted;
  std::size_t inserted_after = 0;  // file command the inserted ones follow
  for (std::size_t i = 0, j = 0; i < executed.size(); ++i) {
    if (j < file.size() && executed[i]["cmd"] == file[j].text) {
      at.push_back(i);
      ++j;
    } else {
      if (inserted.empty()) inserted_after = j;
      inserted.push_back(executed[i]["cmd"]);
    }
  }
  ASSERT_EQ(at.size(), file.size()) << "not every command of the file was executed";
  ASSERT_FALSE(inserted.empty());
  EXPECT_EQ(inserted.front(), "M400");
  EXPECT_EQ(at[inserted_after] - at[inserted_after - 1] - 1, inserted.size())
      << "the pause commands are not all in one place";

  // The pause: right after layer 2's last extrusion, before the move up to the next layer.
  const auto& before = file[inserted_after - 1];
  EXPECT_TRUE(before.extrusion) << before.text;
  EXPECT_EQ(before.layer, 2);
  for (std::size_t j = inserted_after; j < file.size(); ++j) {
    if (file[j].extrusion) {
      EXPECT_NE(file[j].layer, 2) << file[j].text;
    }
  }
  EXPECT_NEAR(executed[at[inserted_after - 1]]["z"].get<double>(), 0.9, 1e-6);
  const auto& resumed = executed[at[inserted_after] - 1];  // the last command of the resume
  EXPECT_NEAR(resumed["z"].get<double>(), 0.9, 1e-6) << "resumed at the paused layer's Z";
  EXPECT_NEAR(resumed["e"].get<double>(), executed[at[inserted_after - 1]]["e"].get<double>(),
              1e-4);

  // E per layer and feature as the firmware executed it, against the slicer's file.
  std::map<std::pair<int, std::string>, double> executed_e;
  std::map<int, double> extrusion_z;
  for (std::size_t j = 0; j < file.size(); ++j) {
    if (!file[j].extrusion) continue;
    const auto& now = executed[at[j]];
    const auto& previous = executed[at[j] - 1];
    executed_e[{file[j].layer, file[j].type}] +=
        now["e"].get<double>() - previous["e"].get<double>();
    extrusion_z.try_emplace(file[j].layer, now["z"].get<double>());
  }
  const auto in = stats_of(source);
  const std::string outer = kept_types(c.slicer).front();
  int compared = 0;
  for (const auto& layer : in.layers) {
    if (layer.index < 0) continue;
    for (const auto& [type, feature] : layer.features) {
      const double got = executed_e[{layer.index, type}];
      const double want =
          layer.index == 3 && type != outer ? feature.filament_mm * flow : feature.filament_mm;
      EXPECT_NEAR(got, want, (layer.index == 3 ? 0.01 : 0.001) * want)
          << "layer " << layer.index << " " << type;
      ++compared;
    }
    const double lift = layer.index > 2 ? 0.3 : 0;
    EXPECT_NEAR(extrusion_z[layer.index], *layer.z + lift, 1e-4) << "layer " << layer.index;
  }
  EXPECT_GE(compared, 20);
}

INSTANTIATE_TEST_SUITE_P(Slicers, EmbedSimulatedPrint,
                         ::testing::Values(SliceCase{RefSlicer::cura, false, false},
                                           SliceCase{RefSlicer::prusaslicer, true, false}),
                         [](const auto& test_info) { return case_name(test_info.param); });

}  // namespace

// `zipfab stream` as a user runs it, against the zipfab-sim executable on a pseudo terminal:
// the sliced part with its mesh pause, checked in the simulator's trace; exit codes.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>

#include "tests/integration/cli_runner.hpp"
#include "tests/integration/stream_test_support.hpp"

namespace zipfab::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path source_dir = ZIPFAB_SOURCE_DIR;

fs::path slice_box_with_mesh(const fs::path& dir) {
  auto result = run_zipfab("slice " + (source_dir / "examples/parts/box-20x10x3.stl").string() +
                           " --printer generic-marlin --material pla --mesh "
                           "fiberglass-screen-0.3 -q -o " +
                           dir.string());
  EXPECT_EQ(result.exit_code, 0) << result.err;
  return dir / "box-20x10x3.gcode";
}

CliResult stream(const fs::path& gcode, const SimProcess& sim, const std::string& extra) {
  return run_zipfab("stream " + gcode.string() + " --port " + sim.link().string() +
                    " --printer generic-marlin --material pla " + extra);
}

std::size_t find(const std::vector<json>& trace, const std::string& command, std::size_t from) {
  for (std::size_t i = from; i < trace.size(); ++i) {
    if (trace[i]["cmd"] == command) return i;
  }
  return trace.size();
}

struct MeshCase {
  const char* name;
  std::vector<std::string> sim_arguments;
};

class StreamCliMesh : public ::testing::TestWithParam<MeshCase> {};

// Ping-pong over a paced 250000 baud link, and an ADVANCED_OK firmware over an unpaced one
// (the auto window starts in credit and falls back at the first error). The paced fault tests
// of the credit window, with the tails a flush leaves (docs/protocol.md, section 3, "Noise"),
// are tests/link/streamer_noise_test.cpp and streamer_window_test.cpp.
INSTANTIATE_TEST_SUITE_P(Modes, StreamCliMesh,
                         ::testing::Values(MeshCase{"ping_pong", {"--baud", "250000"}},
                                           MeshCase{"credit", {"--advanced-ok", "--baud", "0"}}),
                         [](const ::testing::TestParamInfo<MeshCase>& p) {
                           return std::string(p.param.name);
                         });

TEST_P(StreamCliMesh, SlicedPartWithMeshPauseStreamsExactlyAndPausesAsDocumented) {
  auto dir = fresh_dir(std::string("stream-mesh-") + GetParam().name);
  auto gcode = slice_box_with_mesh(dir);
  auto file = read_file_commands(gcode);
  ASSERT_GT(file.size(), 500u);
  std::vector<std::string> arguments = {"--corrupt-rate", "0.02",   "--drop-ok-rate",
                                        "0.01",           "--seed", "11"};
  arguments.insert(arguments.end(), GetParam().sim_arguments.begin(),
                   GetParam().sim_arguments.end());
  SimProcess sim(dir, arguments);
  auto result = stream(gcode, sim, "--yes --reply-timeout 0.3");
  auto trace = sim.stop();
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.err.find("Mesh placed and taut? yes (--yes)"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("done"), std::string::npos);
  ASSERT_FALSE(trace.stats.is_null());
  EXPECT_EQ(trace.stats["rx_overflows"], 0);
  EXPECT_GT(trace.stats["checksum_errors"].get<int>(), 5);
  // No half line left by a flush was executed as a command.
  for (const auto& entry : trace.commands) {
    if (entry["n"].is_null()) {
      auto command = entry["cmd"].get<std::string>();
      EXPECT_FALSE(command.size() > 1 && (command[0] == 'G' || command[0] == 'M') &&
                   std::isdigit(static_cast<unsigned char>(command[1])))
          << command;
    }
  }

  // The numbered commands that are not the streamer's own.
  std::vector<json> executed;
  for (const auto& entry : trace.commands) {
    if (!entry["n"].is_null() && !is_streamer_command(entry["cmd"])) executed.push_back(entry);
  }
  std::size_t m400 = find(executed, "M400", 0);
  ASSERT_LT(m400, executed.size());
  ASSERT_GT(m400, 0u);
  const json before = executed[m400 - 1];
  // Park: M400, M114, relative retract, lift, park at the profile's XY, standby, steppers on.
  EXPECT_EQ(executed[m400 + 1]["cmd"], "M114");
  EXPECT_EQ(executed[m400 + 2]["cmd"], "M83");
  EXPECT_EQ(executed[m400 + 3]["cmd"], "G1 E-2 F2100");
  EXPECT_NEAR(executed[m400 + 3]["e"].get<double>(), before["e"].get<double>() - 2, 1e-6);
  EXPECT_NEAR(executed[m400 + 4]["z"].get<double>(), before["z"].get<double>() + 20, 1e-6);
  EXPECT_DOUBLE_EQ(executed[m400 + 5]["x"].get<double>(), 0.0);    // park_x of generic-marlin
  EXPECT_DOUBLE_EQ(executed[m400 + 5]["y"].get<double>(), 200.0);  // park_y
  EXPECT_EQ(executed[m400 + 6]["cmd"], "M104 S170");               // standby of pla
  EXPECT_DOUBLE_EQ(executed[m400 + 6]["t_target_c"].get<double>(), 170.0);
  EXPECT_EQ(executed[m400 + 7]["cmd"], "M84 S0");
  EXPECT_EQ(executed[m400 + 8]["cmd"], "M86 S0");  // generic-marlin's idle timers, disarmed
  EXPECT_EQ(executed[m400 + 9]["cmd"], "M85 S0");
  std::size_t reheat = find(executed, "M109 S210", m400);
  ASSERT_LT(reheat + 6, executed.size());
  for (std::size_t i = m400; i <= reheat; ++i) {
    EXPECT_DOUBLE_EQ(executed[i]["b_target_c"].get<double>(), before["b_target_c"].get<double>());
  }
  EXPECT_GE(executed[reheat]["t_c"].get<double>(), 209.0);
  EXPECT_NEAR(executed[reheat + 1]["x"].get<double>(), before["x"].get<double>(), 0.006);
  EXPECT_NEAR(executed[reheat + 1]["y"].get<double>(), before["y"].get<double>(), 0.006);
  EXPECT_NEAR(executed[reheat + 1]["z"].get<double>(), before["z"].get<double>() + 20, 1e-6);
  EXPECT_NEAR(executed[reheat + 2]["z"].get<double>(), before["z"].get<double>(), 0.006);
  EXPECT_EQ(executed[reheat + 3]["cmd"], "G1 E2 F2100");
  EXPECT_NEAR(executed[reheat + 4]["e"].get<double>(), before["e"].get<double>(), 1e-4);  // G92 E
  EXPECT_EQ(executed[reheat + 5]["cmd"], "M82");
  EXPECT_EQ(executed[reheat + 6]["cmd"].get<std::string>().rfind("G1 F", 0), 0u);
  EXPECT_EQ(executed[reheat + 7]["cmd"], "M86 S300");  // and restored, last
  std::size_t resume_end = reheat + 7;

  // Without the pause sequence: exactly the file's commands, in order.
  std::vector<json> file_trace;
  for (std::size_t i = 0; i < executed.size(); ++i) {
    if (i < m400 || i > resume_end) file_trace.push_back(executed[i]);
  }
  ASSERT_EQ(file_trace.size(), file.size());
  for (std::size_t i = 0; i < file.size(); ++i) {
    ASSERT_EQ(file_trace[i]["cmd"], file[i].text) << "file line " << file[i].file_line;
  }

  // The bonding layer (first upper layer) as executed: E per mm of path per feature.
  std::map<std::pair<int, std::string>, std::pair<double, double>> sums;  // {e, path}
  for (std::size_t i = 1; i < file.size(); ++i) {
    const auto& command = file[i].text;
    if (command.rfind("G1 ", 0) != 0 || command.find(" E") == std::string::npos) continue;
    const auto& a = file_trace[i - 1];
    const auto& b = file_trace[i];
    double de = b["e"].get<double>() - a["e"].get<double>();
    double path = std::hypot(b["x"].get<double>() - a["x"].get<double>(),
                             b["y"].get<double>() - a["y"].get<double>());
    if (de <= 0 || path <= 0) continue;
    auto& sum = sums[{file[i].layer, file[i].type}];
    sum.first += de;
    sum.second += path;
  }
  auto e_per_mm = [&](int layer, const std::string& type) {
    auto it = sums.find({layer, type});
    return it == sums.end() || it->second.second == 0 ? 0.0 : it->second.first / it->second.second;
  };
  const int bonding_layer = 4;  // after the pause (layer 2) and the placeholder (layer 3)
  for (const char* type : {"inner_wall", "skin"}) {
    double bonding = e_per_mm(bonding_layer, type);
    double normal = e_per_mm(5, type) > 0 ? e_per_mm(5, type) : e_per_mm(1, type);
    ASSERT_GT(normal, 0) << type;
    EXPECT_NEAR(bonding / normal, 2.2, 0.022) << type;
  }
  double outer = e_per_mm(bonding_layer, "outer_wall") / e_per_mm(5, "outer_wall");
  EXPECT_NEAR(outer, 1.0, 0.01);
}

TEST(StreamCli, OverlongLineExitsTwoBeforeTouchingThePort) {
  auto dir = fresh_dir("stream-overlong");
  auto gcode = dir / "long.gcode";
  std::ofstream(gcode) << "G28\nM117 " << std::string(120, 'x') << "\n";
  auto result = run_zipfab("stream " + gcode.string() +
                           " --port /dev/zipfab-no-such-port --printer generic-marlin");
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_NE(result.err.find("long.gcode:2"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("too long"), std::string::npos) << result.err;
}

TEST(StreamCli, UnknownPrinterProfileExitsTwo) {
  auto dir = fresh_dir("stream-badprofile");
  auto gcode = dir / "a.gcode";
  std::ofstream(gcode) << "G28\n";
  auto result = run_zipfab("stream " + gcode.string() +
                           " --port /dev/zipfab-no-such-port --printer no-such-printer");
  EXPECT_EQ(result.exit_code, 2) << result.err;
}

TEST(StreamCli, ResetExitsOneWithTheLastAcknowledgedLine) {
  auto dir = fresh_dir("stream-reset");
  auto gcode = slice_box_with_mesh(dir);
  SimProcess sim(dir, {"--baud", "0", "--reset-at-line", "300"});
  auto result = stream(gcode, sim, "--yes");
  sim.stop();
  EXPECT_EQ(result.exit_code, 1) << result.err;
  EXPECT_NE(result.err.find("interrupted"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("last acknowledged line"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("(layer "), std::string::npos) << result.err;
}

TEST(StreamCli, ThermalRunawayExitsOneAsFailed) {
  auto dir = fresh_dir("stream-runaway");
  auto gcode = slice_box_with_mesh(dir);
  SimProcess sim(dir, {"--baud", "115200", "--thermal-runaway-at-s", "1.5"});
  auto result = stream(gcode, sim, "--yes");
  auto trace = sim.stop();
  EXPECT_EQ(result.exit_code, 1) << result.err;
  EXPECT_NE(result.err.find("failed"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("Thermal Runaway"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("last acknowledged line"), std::string::npos) << result.err;
}

TEST(StreamCli, NoConfirmationOnClosedInputCancels) {
  auto dir = fresh_dir("stream-noconfirm");
  auto gcode = slice_box_with_mesh(dir);
  SimProcess sim(dir, {"--baud", "0"});
  auto result = stream(gcode, sim, "");  // stdin is /dev/null: nobody answers
  auto trace = sim.stop();
  EXPECT_EQ(result.exit_code, 1) << result.err;
  EXPECT_NE(result.err.find("Mesh placed and taut? [y/N]"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("cancelled"), std::string::npos) << result.err;
  ASSERT_FALSE(trace.commands.empty());
  EXPECT_EQ(trace.commands.back()["cmd"], "M84");  // the cancel sequence ran to its end
  EXPECT_DOUBLE_EQ(trace.commands.back()["t_target_c"].get<double>(), 0.0);
}

TEST(StreamCli, PortsListsWithoutError) {
  auto result = run_zipfab("ports");
  EXPECT_EQ(result.exit_code, 0) << result.err;
  EXPECT_FALSE(result.out.empty());
}

}  // namespace
}  // namespace zipfab::test

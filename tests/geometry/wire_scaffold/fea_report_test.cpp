// fea-report.json: what it holds, the scaffold read back from it, and an independent solver
// (resolve_frame.py, numpy) that re-solves the report's scaffold and agrees with its solution.
#include "geometry/wire_scaffold/fea_report.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/input_error.hpp"
#include "tests/geometry/wire_scaffold/scaffold_test_models.hpp"

namespace zipfab::geometry::wire_scaffold {
namespace {

using ::testing::HasSubstr;
using namespace test;

constexpr double kYield_MPa = 250;

struct ProcessOutput {
  int exit_code = -1;
  std::string out;
};

// Runs the independent solver on `report` (written to a temporary file).
ProcessOutput resolve_independently(const nlohmann::json& report, const std::string& name) {
  const auto path = std::filesystem::temp_directory_path() / ("zipfab-fea-" + name + ".json");
  std::ofstream(path) << report.dump(1);
  const std::string script =
      std::string(ZIPFAB_SOURCE_DIR) + "/tests/geometry/wire_scaffold/resolve_frame.py";
  const std::string command = "/usr/bin/python3 " + script + " " + path.string() + " 2>&1";
  ProcessOutput result;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return result;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe)) result.out += buffer;
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::filesystem::remove(path);
  return result;
}

TEST(FeaReport, HoldsTheScaffoldItsSolutionAndEveryRefinementStep) {
  const RefinementReport refined =
      refine(square_portal(300, 12), kYield_MPa, ScaffoldRules{}, 20, "portal.yaml");
  ASSERT_EQ(refined.steps.size(), 1u);
  const nlohmann::json report = FeaReport::of(refined, kYield_MPa);
  EXPECT_EQ(report["format"], "zipfab fea-report");
  const auto& scaffold = report["scaffold"];
  EXPECT_EQ(scaffold["nodes_mm"].size(), refined.model.nodes_mm.size());
  EXPECT_EQ(scaffold["rods"].size(), refined.model.rods.size());
  EXPECT_EQ(scaffold["rod"]["diameter_mm"], 3.175);
  EXPECT_EQ(scaffold["rod"]["yield_MPa"], kYield_MPa);
  EXPECT_EQ(scaffold["supports"][0]["condition"], "fixed");
  EXPECT_EQ(scaffold["loads"][0]["force_N"], nlohmann::json({12.0, 0.0, 0.0}));
  const auto& solution = report["solution"];
  EXPECT_EQ(solution["displacements"].size(), refined.model.nodes_mm.size());
  EXPECT_EQ(solution["reactions"].size(), 2u);
  EXPECT_DOUBLE_EQ(solution["max_stress_MPa"].get<double>(), refined.max_stress_after_MPa);
  EXPECT_DOUBLE_EQ(solution["compliance_Nmm"].get<double>(), refined.solution.compliance_Nmm);
  const auto& refinement = report["refinement"];
  EXPECT_EQ(refinement["stop"], "below yield");
  EXPECT_EQ(refinement["below_yield"], true);
  const auto& step = refinement["steps"][0];
  EXPECT_EQ(step["node"], refined.steps[0].node);
  EXPECT_EQ(step["candidates"].size(), refined.steps[0].candidates.size());
  EXPECT_EQ(step["chosen"], refined.steps[0].chosen);
  // Ranked: ascending average stress.
  for (std::size_t c = 1; c < step["candidates"].size(); ++c)
    EXPECT_LE(step["candidates"][c - 1]["average_stress_MPa"].get<double>(),
              step["candidates"][c]["average_stress_MPa"].get<double>() + 1e-6);
}

TEST(FeaReport, TheScaffoldReadsBackAsItWas) {
  const RefinementReport refined =
      refine(cube(150, {0, 0, -58.84 / 4}), kYield_MPa, ScaffoldRules{}, 20, "cube.yaml");
  const nlohmann::json report = FeaReport::of(refined, kYield_MPa);
  const FrameModel back = FeaReport::scaffold_of(nlohmann::json::parse(report.dump()), "r.json");
  ASSERT_EQ(back.nodes_mm.size(), refined.model.nodes_mm.size());
  for (std::size_t n = 0; n < back.nodes_mm.size(); ++n) {
    EXPECT_EQ(back.nodes_mm[n].x, refined.model.nodes_mm[n].x);
    EXPECT_EQ(back.nodes_mm[n].z, refined.model.nodes_mm[n].z);
  }
  EXPECT_EQ(back.rods, refined.model.rods);
  EXPECT_EQ(back.supports, refined.model.supports);
  ASSERT_EQ(back.loads.size(), refined.model.loads.size());
  EXPECT_EQ(back.loads[3].force_N.z, refined.model.loads[3].force_N.z);
  const FrameSolution again = FrameSolver::solve(back, "r.json");
  EXPECT_EQ(again.compliance_Nmm, refined.solution.compliance_Nmm);  // bit for bit
}

TEST(FeaReport, ABrokenReportIsAnInputErrorNamingTheKey) {
  nlohmann::json report =
      FeaReport::of(refine(square_portal(300, 1), kYield_MPa, ScaffoldRules{}, 20, "p"), 250);
  nlohmann::json no_rod = report;
  no_rod["scaffold"].erase("rod");
  auto message = [](const nlohmann::json& bad) {
    try {
      FeaReport::scaffold_of(bad, "r.json");
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string("<no error>");
  };
  EXPECT_EQ(message(no_rod), "r.json: the report has no 'rod'");
  nlohmann::json bad_condition = report;
  bad_condition["scaffold"]["supports"][0]["condition"] = 7;
  EXPECT_EQ(message(bad_condition), "r.json: support condition '7' is not pinned or fixed");
  nlohmann::json bad_node = report;
  bad_node["scaffold"]["loads"][0]["node"] = 40;
  EXPECT_THAT(message(bad_node), HasSubstr("node 40"));
  EXPECT_EQ(message(nlohmann::json::array()), "r.json: the report has no 'scaffold'");
}

// The report is enough to re-solve: numpy's dense solve of the same scaffold, with its own
// local axes, agrees with the report to 1e-6 in displacements, reactions and stresses.
TEST(FeaReport, AnIndependentSolverAgreesWithTheReport) {
  const struct {
    const char* name;
    FrameModel model;
  } cases[] = {
      {"portal", square_portal(300, 12)},
      {"cube", cube(150, {0, 0, -58.84 / 4})},
      {"heavy-cube", cube(150, {3, -7, -2500})},
  };
  for (const auto& c : cases) {
    const RefinementReport refined = refine(c.model, kYield_MPa, ScaffoldRules{}, 4, c.name);
    const ProcessOutput run = resolve_independently(FeaReport::of(refined, kYield_MPa), c.name);
    EXPECT_EQ(run.exit_code, 0) << c.name << ":\n" << run.out;
    EXPECT_THAT(run.out, HasSubstr("displacements: largest relative difference")) << c.name;
    RecordProperty(std::string(c.name) + "_resolve", run.out);
  }
}

}  // namespace
}  // namespace zipfab::geometry::wire_scaffold

// Every example's outputs against the hashes recorded in data/example-outputs.sha256: G-code,
// STL and the layout SVG byte for byte; manifests as canonical JSON without the fields named
// below (the fields added since the hashes were taken, and the source path, which depends on
// the checkout). ZIPFAB_RECORD_HASHES=1 rewrites the file, for a change meant to alter outputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "printer/print_hash.hpp"
#include "tests/integration/cli_runner.hpp"

using namespace zipfab::test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const fs::path source_dir = ZIPFAB_SOURCE_DIR;
const fs::path hash_file = source_dir / "tests/integration/data/example-outputs.sha256";

// Fields the manifests gained after the hashes were recorded: the common part of every kind.
const std::vector<std::string> new_design_keys = {"artifacts", "timings"};
const std::vector<std::string> new_plate_keys = {};
const std::vector<std::string> new_settings = {"sheet_width",
                                               "sheet_depth",
                                               "sheet_margin",
                                               "sheet_gap",
                                               "cut_kerf",
                                               "idle_timeout_s",
                                               "idle_timeout_stops_motors",
                                               "pause_disarm_gcode",
                                               "pause_restore_gcode",
                                               "pause_keepalive_gcode",
                                               "pause_rehome_gcode",
                                               "repair_part",
                                               "repair_weld_tolerance",
                                               "repair_max_hole_perimeter",
                                               "credit_clean_lines",
                                               "stray_command",
                                               "temperature_poll_s",
                                               "arc_fitting"};

std::string canonical_manifest_hash(const fs::path& file) {
  json manifest = json::parse(read_text(file));
  const bool design = file.filename() == "design.manifest.json";
  if (design) {
    manifest["source"] = fs::path(manifest["source"].get<std::string>()).filename().string();
    for (const auto& key : new_design_keys) manifest.erase(key);
    for (auto& plate : manifest["plates"])
      for (const auto& key : new_plate_keys) plate.erase(key);
  } else {
    for (const auto& key : new_settings) manifest["settings"].erase(key);
  }
  return zipfab::printer::Sha256::hex(manifest.dump());
}

std::map<std::string, std::string> hashes_of(const std::string& example, const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& item : fs::directory_iterator(dir)) {
    const std::string name = item.path().filename().string();
    const std::string key = example + "/" + name;
    if (name.ends_with(".manifest.json"))
      out[key] = canonical_manifest_hash(item.path());
    else
      out[key] = zipfab::printer::Sha256::file_hex(item.path());
  }
  return out;
}

std::map<std::string, std::string> recorded() {
  std::map<std::string, std::string> out;
  std::ifstream in(hash_file);
  for (std::string hash, name; in >> hash >> name;) out[name] = hash;
  return out;
}

}  // namespace

TEST(ExampleOutputs, MatchTheRecordedHashes) {
  std::map<std::string, std::string> actual;
  for (const char* example : {"boat-arch", "scaffold-cube", "spine", "table-leg", "twist"}) {
    const auto dir = fresh_dir(std::string("example-outputs-") + example) / "out";
    const auto result = run_zipfab(
        "design -q " + (source_dir / "examples" / (std::string(example) + ".yaml")).string() +
        " -o " + dir.string());
    ASSERT_EQ(result.exit_code, 0) << example << ": " << result.err;
    actual.merge(hashes_of(example, dir));
  }
  if (const char* record = std::getenv("ZIPFAB_RECORD_HASHES"); record && *record == '1') {
    std::ofstream out(hash_file);
    for (const auto& [name, hash] : actual) out << hash << "  " << name << "\n";
    GTEST_SKIP() << "recorded " << actual.size() << " hashes in " << hash_file;
  }
  const auto expected = recorded();
  ASSERT_FALSE(expected.empty()) << hash_file << " is missing or empty";
  for (const auto& [name, hash] : expected) {
    auto found = actual.find(name);
    if (found == actual.end()) {
      ADD_FAILURE() << name << ": no longer written";
      continue;
    }
    EXPECT_EQ(found->second, hash) << name << " changed";
  }
  for (const auto& [name, hash] : actual)
    if (!expected.contains(name)) ADD_FAILURE() << name << ": new output without a recorded hash";
}

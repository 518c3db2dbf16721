// Rod profiles (profiles/rods/): every shipped one loads with plausible moduli, and each kind of
// bad file gets one error naming the file, line and key.
#include "profiles/rod_material.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/input_error.hpp"
#include "profiles/profile_loader.hpp"

namespace zipfab::profiles {
namespace {

namespace fs = std::filesystem;

const fs::path kShipped = fs::path(ZIPFAB_SOURCE_DIR) / "profiles";

std::string error_of(const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "zipfab-rod-test";
  fs::create_directories(dir);
  const fs::path file = dir / "rod.yaml";
  std::ofstream(file) << text;
  try {
    RodMaterial::read(file);
  } catch (const InputError& error) {
    std::string message = error.what();
    const std::string prefix = file.string();
    if (message.starts_with(prefix)) message = "rod.yaml" + message.substr(prefix.size());
    return message;
  }
  return "<no error>";
}

TEST(RodMaterial, EveryShippedRodLoadsWithAMetalsModuli) {
  std::size_t count = 0;
  for (const auto& entry : fs::directory_iterator(kShipped / "rods")) {
    if (entry.path().extension() != ".yaml") continue;
    ++count;
    const RodMaterial rod = RodMaterial::read(entry.path());
    EXPECT_EQ(rod.name, entry.path().stem().string());
    EXPECT_GT(rod.poisson_ratio(), 0.25) << rod.name;
    EXPECT_LT(rod.poisson_ratio(), 0.36) << rod.name;
    EXPECT_GT(rod.yield_MPa, 100) << rod.name;
  }
  EXPECT_EQ(count, 3u);  // steel, aluminium, brass
}

TEST(RodMaterial, FoundByNameInMegapascal) {
  const ProfileLoader loader(kShipped);
  const RodMaterial steel = RodMaterial::find(loader, "steel");
  EXPECT_EQ(steel.E_MPa, 200000);
  EXPECT_EQ(steel.G_MPa, 79300);
  EXPECT_EQ(steel.yield_MPa, 250);
  try {
    RodMaterial::find(loader, "titanium");
    ADD_FAILURE() << "no error";
  } catch (const InputError& error) {
    EXPECT_STREQ(error.what(),
                 "unknown rod profile `titanium` (available: aluminium, brass, steel)");
  }
}

TEST(RodMaterial, BadFilesNameTheLineAndKey) {
  EXPECT_EQ(error_of("name: x\nE_Gpa: 200\nG_GPa: 79.3\nyield_MPa: 250\n"),
            "rod.yaml:2: E_Gpa: not a rod profile key (did you mean `E_GPa`?) (keys: name, E_GPa, "
            "G_GPa, yield_MPa)");
  EXPECT_EQ(error_of("name: x\nE_GPa: 200\nyield_MPa: 250\n"),
            "rod.yaml: G_GPa: missing (a rod profile needs name, E_GPa, G_GPa and yield_MPa)");
  EXPECT_EQ(error_of("name: x\nE_GPa: stiff\nG_GPa: 79.3\nyield_MPa: 250\n"),
            "rod.yaml:2: E_GPa: 'stiff' is not a number");
  EXPECT_EQ(error_of("name: x\nE_GPa: 200\nG_GPa: 79.3\nyield_MPa: -5\n"),
            "rod.yaml:4: yield_MPa: -5 is not a positive number");
  EXPECT_EQ(error_of("name: x\nE_GPa: 79.3\nG_GPa: 200\nyield_MPa: 250\n"),
            "rod.yaml:3: G_GPa: E 79.3 GPa and G 200 GPa give a Poisson's ratio of -0.80, but a "
            "metal's is between 0 and 0.5 (steel: E 200, G 79.3); is a modulus in MPa, or are "
            "they swapped?");
  EXPECT_EQ(error_of("name: x\nE_GPa: 200\nG_GPa: 79.3\nyield_MPa: 250000000\n"),
            "rod.yaml:4: yield_MPa: 250000000 MPa is more than E/50 (200 GPa): is it in the wrong "
            "unit?");
  EXPECT_EQ(error_of("- steel\n"),
            "rod.yaml:1: a rod profile is a mapping of name, E_GPa, G_GPa and yield_MPa");
  EXPECT_NE(error_of("name: [x\n").find(": not valid YAML: "), std::string::npos);
}

}  // namespace
}  // namespace zipfab::profiles

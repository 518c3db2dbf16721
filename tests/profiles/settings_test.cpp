#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "profiles/profile_loader.hpp"
#include "profiles/settings_table.hpp"

using namespace zipfab::profiles;
namespace fs = std::filesystem;

namespace {

fs::path write_temp(const std::string& name, const std::string& text) {
  auto dir = fs::temp_directory_path() / "zipfab-profiles-test";
  fs::create_directories(dir);
  auto path = dir / name;
  std::ofstream(path) << text;
  return path;
}

std::string error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const zipfab::InputError& error) {
    return error.what();
  }
  return "(no error)";
}

ProfileLoader source_loader() {
  return ProfileLoader(fs::path(ZIPFAB_SOURCE_DIR) / "profiles");
}

}  // namespace

TEST(SettingsTable, EveryDefaultParsesAndIsInRange) {
  auto settings = Settings::defaults();
  EXPECT_EQ(settings.entries().size(), settings_table().size());
  EXPECT_DOUBLE_EQ(settings.get(key::layer_height), 0.3);
  EXPECT_EQ(settings.get(key::wall_count), 2);
  EXPECT_EQ(settings.get(key::pause_mode), "host");
  EXPECT_FALSE(settings.get(key::mesh_embed));
  EXPECT_EQ(settings.get(key::start_gcode), "G28\nG92 E0");
  EXPECT_EQ(settings.entry("layer_height").origin, "default");
}

// Code reads settings by typed key (profiles/setting_keys.hpp); the list must be the table's.
TEST(SettingsTable, EveryTypedKeyIsASettingOfThatType) {
  EXPECT_EQ(setting_key_mismatches(), std::vector<std::string>{});
  const auto settings = Settings::defaults();
  EXPECT_EQ(settings.get(key::serial_baud), 115200);      // integer
  EXPECT_EQ(settings.get(key::gcode_flavour), "marlin");  // choice, read as text
  EXPECT_FALSE(settings.get(key::region_rules).rules().empty());
}

TEST(SettingsTable, NamesAreUniqueAndDocumented) {
  std::set<std::string_view> names;
  for (const auto& def : settings_table()) {
    EXPECT_TRUE(names.insert(def.name).second) << def.name;
    EXPECT_FALSE(def.help.empty()) << def.name;
    if (def.type == SettingType::integer || def.type == SettingType::real) {
      EXPECT_LT(def.min, def.max) << def.name;
    }
  }
}

TEST(SettingsTable, MarkdownListsEveryKey) {
  auto markdown = settings_table_markdown();
  for (const auto& def : settings_table())
    EXPECT_NE(markdown.find("`" + std::string(def.name) + "`"), std::string::npos) << def.name;
}

TEST(SettingsTable, DocsProfilesMdIsUpToDate) {
  std::ifstream file(fs::path(ZIPFAB_SOURCE_DIR) / "docs" / "profiles.md");
  std::stringstream text;
  text << file.rdbuf();
  EXPECT_EQ(text.str(), settings_table_markdown())
      << "regenerate: zipfab settings --markdown > docs/profiles.md";
}

TEST(DefaultRegionRules, GiveTheMeshRules) {
  auto settings = Settings::defaults();
  RuleContext context{2, 0.3, 0.3, 1.10};
  const auto& rules = settings.region_rules();
  auto lower = rules.resolve(Region::lower, 0, context);
  EXPECT_TRUE(lower.extrude);
  EXPECT_EQ(lower.wall_count, 2);
  for (double flow : lower.flow) EXPECT_DOUBLE_EQ(flow, 1.0);

  auto placeholder = rules.resolve(Region::placeholder, 0, context);
  EXPECT_FALSE(placeholder.extrude);
  EXPECT_EQ(placeholder.wall_count, 0);
  EXPECT_FALSE(placeholder.infill);

  auto bond = rules.resolve(Region::upper, 0, context);
  EXPECT_NEAR(bond.flow_of(Feature::inner_wall), 2.2, 1e-12);
  EXPECT_NEAR(bond.flow_of(Feature::skin), 2.2, 1e-12);
  EXPECT_NEAR(bond.flow_of(Feature::infill), 2.2, 1e-12);
  EXPECT_DOUBLE_EQ(bond.flow_of(Feature::outer_wall), 1.0);

  auto second_upper = rules.resolve(Region::upper, 1, context);
  for (double flow : second_upper.flow) EXPECT_DOUBLE_EQ(flow, 1.0);

  // The bonding flow follows the layer's own height: 0.3 mm mesh on 0.2 mm layers is 275 %.
  auto thin = rules.resolve(Region::upper, 0, RuleContext{2, 0.3, 0.2, 1.10});
  EXPECT_NEAR(thin.flow_of(Feature::skin), 2.75, 1e-12);
}

TEST(RegionRules, YamlRoundTrip) {
  auto settings = Settings::defaults();
  auto text = settings.region_rules().to_yaml();
  Settings copy = Settings::defaults();
  copy.set_from_text("region_rules", text, "test");
  EXPECT_EQ(copy.region_rules().to_yaml(), text);
  EXPECT_EQ(copy.region_rules().rules().size(), 2u);
}

TEST(RegionRules, LaterRulesWinAndLayerIndexSelects) {
  Settings settings = Settings::defaults();
  settings.set_from_text(
      "region_rules",
      "- {region: lower, wall_count: 4}\n- {region: lower, layer: 2, flow: {skin: 1.5}, "
      "wall_count: 1}",
      "test");
  RuleContext context{2, 0.3, 0.3, 1.10};
  EXPECT_EQ(settings.region_rules().resolve(Region::lower, 0, context).wall_count, 4);
  auto third = settings.region_rules().resolve(Region::lower, 2, context);
  EXPECT_EQ(third.wall_count, 1);
  EXPECT_DOUBLE_EQ(third.flow_of(Feature::skin), 1.5);
  EXPECT_DOUBLE_EQ(third.flow_of(Feature::infill), 1.0);
}

TEST(RegionRules, BadRulesNameTheField) {
  Settings settings = Settings::defaults();
  EXPECT_NE(error_of([&] {
              settings.set_from_text("region_rules", "- {region: middle}", "f.yaml");
            }).find("unknown region `middle`"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              settings.set_from_text("region_rules", "- {region: upper, flow: {wall: 2}}",
                                     "f.yaml");
            }).find("unknown feature type `wall`"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              settings.set_from_text("region_rules", "- {layer: 1}", "f.yaml");
            }).find("needs a `region`"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              settings.set_from_text("region_rules", "- {region: upper, colour: red}", "f.yaml");
            }).find("unknown rule field `colour`"),
            std::string::npos);
}

TEST(ProfileLoader, LayersInOrder) {
  auto loader = source_loader();
  auto settings = loader.load(
      {"prusa-mk4", "petg", "fiberglass-screen-0.3", {"layer_height=0.2", "wall_count=3"}});
  EXPECT_DOUBLE_EQ(settings.get(key::bed_width), 250);             // printer
  EXPECT_DOUBLE_EQ(settings.get(key::hotend_temperature_c), 240);  // material
  EXPECT_DOUBLE_EQ(settings.get(key::mesh_thickness), 0.3);        // mesh
  EXPECT_TRUE(settings.get(key::mesh_embed));
  EXPECT_DOUBLE_EQ(settings.get(key::layer_height), 0.2);  // override
  EXPECT_EQ(settings.get(key::wall_count), 3);
  EXPECT_EQ(settings.entry("layer_height").origin, "--set layer_height");
  EXPECT_NE(settings.entry("bed_width").origin.find("prusa-mk4.yaml:3"), std::string::npos);
}

TEST(ProfileLoader, NoMeshMeansPlain) {
  auto settings = source_loader().load({"generic-marlin", "pla", "", {}});
  EXPECT_FALSE(settings.get(key::mesh_embed));
}

TEST(ProfileLoader, EveryShippedProfileLoads) {
  auto loader = source_loader();
  // Whatever profiles/ ships (a new profile needs no edit here), sorted, every one loading.
  const auto printers = loader.available("printer");
  EXPECT_GE(printers.size(), 6U);
  EXPECT_TRUE(std::is_sorted(printers.begin(), printers.end()));
  EXPECT_NE(std::find(printers.begin(), printers.end(), "generic-marlin"), printers.end());
  EXPECT_GE(loader.available("material").size(), 3U);
  EXPECT_GE(loader.available("mesh").size(), 3u);
  for (const auto& printer : loader.available("printer"))
    for (const auto& material : loader.available("material"))
      for (const auto& mesh : loader.available("mesh")) {
        auto settings = loader.load({printer, material, mesh, {}});
        // Templates expand with no unknown placeholder.
        EXPECT_NO_THROW(settings.expand_template(settings.get(key::start_gcode), "start_gcode"))
            << printer;
        EXPECT_NO_THROW(settings.expand_template(settings.get(key::end_gcode), "end_gcode"))
            << printer;
        EXPECT_NO_THROW(settings.expand_template(settings.get(key::cancel_gcode), "cancel_gcode"))
            << printer;
        for (const auto key : {key::pause_disarm_gcode, key::pause_restore_gcode})
          EXPECT_NO_THROW(settings.expand_template(settings.get(key), std::string(key.name)))
              << printer;
        // {park_z} is the one placeholder known only at the pause.
        std::string rehome = settings.get(key::pause_rehome_gcode);
        for (auto at = rehome.find("{park_z}"); at != std::string::npos;
             at = rehome.find("{park_z}"))
          rehome.replace(at, 8, "20.9");
        EXPECT_NO_THROW(settings.expand_template(rehome, "pause_rehome_gcode")) << printer;
      }
  // The Klipper profile disarms and restores its idle timeout with the declared value.
  auto klipper = loader.load({"generic-klipper", "pla", "fiberglass-screen-0.3", {}});
  EXPECT_EQ(klipper.expand_template(klipper.get(key::pause_restore_gcode), "restore"),
            "SET_IDLE_TIMEOUT TIMEOUT=600\n");
  EXPECT_TRUE(klipper.get(key::idle_timeout_stops_motors));
  EXPECT_DOUBLE_EQ(loader.load({"ultimaker-s5", "tough-pla", "fiberglass-screen-0.3", {}})
                       .get(key::filament_diameter),
                   2.85);
}

TEST(ProfileLoader, InheritsAppliesTheParentFirst) {
  // A profile beside the file, by name; a file by path; a shipped profile by name.
  write_temp("base-printer.yaml", "printer_name: Base\nbed_width: 180\nbed_depth: 190\n");
  const auto child = write_temp("child-printer.yaml",
                                "bed_width: 250\ninherits: base-printer\nprinter_name: Child\n");
  auto settings = Settings::defaults();
  ProfileLoader::apply_file(settings, child, SettingGroup::printer);
  EXPECT_EQ(settings.get(key::printer_name), "Child");  // the child's, though listed after
  EXPECT_DOUBLE_EQ(settings.get(key::bed_width), 250);
  EXPECT_DOUBLE_EQ(settings.get(key::bed_depth), 190);  // the parent's
  const auto grandchild =
      write_temp("grandchild-printer.yaml", "inherits: ./child-printer.yaml\nbed_depth: 100\n");
  settings = Settings::defaults();
  ProfileLoader::apply_file(settings, grandchild, SettingGroup::printer);
  EXPECT_EQ(settings.get(key::printer_name), "Child");
  EXPECT_DOUBLE_EQ(settings.get(key::bed_depth), 100);
  const auto mine = write_temp("my-mk4.yaml", "inherits: prusa-mk4\nbed_width: 251\n");
  settings = source_loader().load({mine.string(), "pla", "", {}});
  EXPECT_EQ(settings.get(key::printer_name), "Prusa MK4");
  EXPECT_DOUBLE_EQ(settings.get(key::bed_width), 251);
  // The shipped Ender-3 inherits the generic Marlin printer and overrides what differs.
  const auto ender = source_loader().load({"creality-ender3", "pla", "", {}});
  EXPECT_EQ(ender.get(key::gcode_flavour), "marlin");
  EXPECT_DOUBLE_EQ(ender.get(key::bed_width), 220);
  EXPECT_DOUBLE_EQ(ender.get(key::idle_timeout_s), 0);
  EXPECT_EQ(ender.get(key::pause_disarm_gcode), "");
}

TEST(ProfileLoader, BadInheritanceIsALocatedError) {
  auto settings = Settings::defaults();
  write_temp("loop-a.yaml", "inherits: loop-b\n");
  const auto b = write_temp("loop-b.yaml", "bed_width: 200\ninherits: loop-a\n");
  auto message = error_of([&] { ProfileLoader::apply_file(settings, b, SettingGroup::printer); });
  EXPECT_NE(message.find("inherits: a loop (loop-b.yaml → loop-a.yaml → loop-b.yaml)"),
            std::string::npos)
      << message;
  const auto missing = write_temp("orphan.yaml", "bed_width: 200\ninherits: no-such-printer\n");
  message = error_of([&] { ProfileLoader::apply_file(settings, missing, SettingGroup::printer); });
  EXPECT_NE(message.find("orphan.yaml:2: inherits: no profile `no-such-printer` beside this file "
                         "or among the shipped printers"),
            std::string::npos)
      << message;
  const auto listed = write_temp("listed.yaml", "inherits: [a, b]\n");
  message = error_of([&] { ProfileLoader::apply_file(settings, listed, SettingGroup::printer); });
  EXPECT_NE(message.find("listed.yaml:1: inherits: expected the name or file of one profile"),
            std::string::npos)
      << message;
  // A material cannot inherit a printer: it is looked for among the materials.
  const auto material = write_temp("mat.yaml", "inherits: generic-marlin\n");
  message =
      error_of([&] { ProfileLoader::apply_file(settings, material, SettingGroup::material); });
  EXPECT_NE(message.find("among the shipped materials"), std::string::npos) << message;
}

// Found by fuzz_profile_yaml: a key that is a YAML list or map ("? [a, b]: 1") threw yaml-cpp's
// bad conversion out of the loader instead of a located error.
TEST(ProfileLoader, AKeyThatIsNotANameIsALocatedError) {
  auto settings = Settings::defaults();
  for (const std::string& text : {std::string("bed_width: 200\n? [a, b]\n: 1\n"),
                                  std::string("bed_width: 200\n{x: 1}: 2\n")}) {
    auto file = write_temp("complex-key.yaml", text);
    const auto message =
        error_of([&] { ProfileLoader::apply_file(settings, file, SettingGroup::printer); });
    EXPECT_NE(message.find("complex-key.yaml:2: a key must be a setting's name, not a list or a "
                           "map"),
              std::string::npos)
        << message;
  }
  auto rules = write_temp("complex-rule.yaml", "region_rules:\n  - region: upper\n    [x]: 1\n");
  const auto message =
      error_of([&] { ProfileLoader::apply_file(settings, rules, SettingGroup::mesh); });
  EXPECT_NE(message.find("a rule field must be a name"), std::string::npos) << message;
}

TEST(ProfileLoader, ErrorsNameFileLineAndKey) {
  auto settings = Settings::defaults();
  auto unknown = write_temp("unknown.yaml", "bed_width: 200\nlayer_hieght: 0.2\n");
  auto message =
      error_of([&] { ProfileLoader::apply_file(settings, unknown, SettingGroup::printer); });
  EXPECT_NE(
      message.find("unknown.yaml:2: unknown key `layer_hieght` (did you mean `layer_height`?)"),
      std::string::npos)
      << message;

  auto wrong_type = write_temp("type.yaml", "# c\nwall_count: two\n");
  message =
      error_of([&] { ProfileLoader::apply_file(settings, wrong_type, SettingGroup::printer); });
  EXPECT_NE(message.find("type.yaml:2: wall_count: `two` is not an integer"), std::string::npos)
      << message;

  auto range = write_temp("range.yaml", "bed_width: 5000\n");
  message = error_of([&] { ProfileLoader::apply_file(settings, range, SettingGroup::printer); });
  EXPECT_NE(message.find("range.yaml:1: bed_width: 5000 is out of range 10 … 2000 mm"),
            std::string::npos)
      << message;

  auto group = write_temp("group.yaml", "material_name: x\nbed_width: 100\n");
  message = error_of([&] { ProfileLoader::apply_file(settings, group, SettingGroup::material); });
  EXPECT_NE(message.find("group.yaml:2: `bed_width` is a printer setting; it does not belong in a "
                         "material profile"),
            std::string::npos)
      << message;

  auto choice = write_temp("choice.yaml", "pause_mode: m601\n");
  message = error_of([&] { ProfileLoader::apply_file(settings, choice, SettingGroup::printer); });
  EXPECT_NE(message.find("choice.yaml:1: pause_mode: `m601` is not one of host, m0, m600, m25"),
            std::string::npos)
      << message;

  auto broken = write_temp("broken.yaml", "a: [1, 2\n");
  message = error_of([&] { ProfileLoader::apply_file(settings, broken, SettingGroup::printer); });
  EXPECT_NE(message.find("broken.yaml:"), std::string::npos) << message;
  EXPECT_NE(message.find("not valid YAML"), std::string::npos) << message;

  auto nan = write_temp("nan.yaml", "layer_height: .nan\n");
  message = error_of([&] { ProfileLoader::apply_file(settings, nan, SettingGroup::printer); });
  EXPECT_NE(message.find("nan.yaml:1: layer_height: `.nan` is not a finite number"),
            std::string::npos)
      << message;
}

TEST(ProfileLoader, OverrideAndNameErrors) {
  auto loader = source_loader();
  auto message = error_of([&] { loader.load({"prusa-mk4", "pla", "", {"layer_height"}}); });
  EXPECT_NE(message.find("--set layer_height: expected key=value"), std::string::npos) << message;
  message = error_of([&] { loader.load({"prusa-mk4", "pla", "", {"wall_count=1.5"}}); });
  EXPECT_NE(message.find("--set wall_count: wall_count: `1.5` is not an integer"),
            std::string::npos)
      << message;
  message = error_of([&] { loader.load({"prusa-mk5", "pla", "", {}}); });
  EXPECT_NE(message.find("unknown printer profile `prusa-mk5` (available: creality-ender3"),
            std::string::npos)
      << message;
  message = error_of([&] { loader.load({"prusa-mk4", "/nonexistent/abs.yaml", "", {}}); });
  EXPECT_NE(message.find("material profile file `/nonexistent/abs.yaml` not found"),
            std::string::npos)
      << message;
}

TEST(Settings, TemplateExpansion) {
  auto settings = Settings::defaults();
  settings.set_from_text("bed_temperature_c", "65", "test");
  EXPECT_EQ(settings.expand_template("M190 S{bed_temperature_c}\nG1 Z{layer_height}", "t"),
            "M190 S65\nG1 Z0.3");
  auto message =
      error_of([&] { settings.expand_template("G28\nM104 S{hotend_temp}", "start_gcode"); });
  EXPECT_NE(message.find("start_gcode: line 2: unknown placeholder `{hotend_temp}`"),
            std::string::npos)
      << message;
}

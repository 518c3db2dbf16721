// `zipfab gcode-stats FILE.gcode`: per-layer extrusion, travel and retraction figures as JSON.
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <system_error>

#include "core/input_error.hpp"
#include "printer/gcode_stats.hpp"
#include "tools/zipfab/commands.hpp"

namespace zipfab::cli {

void add_gcode_stats_command(CLI::App& app, CommandBody& body) {
  auto* command = app.add_subcommand(
      "gcode-stats",
      "Read a G-code file (zipfab, Cura, PrusaSlicer) and print per-layer figures as JSON");
  auto file = std::make_shared<std::string>();
  auto acceleration = std::make_shared<double>(1000.0);
  auto compact = std::make_shared<bool>(false);
  command->add_option("FILE", *file, "G-code file")->required();
  command->add_option("--acceleration", *acceleration, "Acceleration for the time estimate, mm/s²")
      ->check(CLI::Range(1.0, 1e6));
  command->add_flag("--compact", *compact, "One line of JSON instead of indented");
  command->callback([&body, file, acceleration, compact] {
    body = [file, acceleration, compact] {
      const std::filesystem::path path(*file);
      std::error_code error;
      if (std::filesystem::is_directory(path, error))
        throw InputError(path.string() + ": is a directory, not a G-code file");
      std::ifstream in(path, std::ios::binary);
      if (!in) throw InputError(path.string() + ": cannot be opened: " + std::strerror(errno));
      printer::GcodeStats stats;
      try {
        stats = printer::compute_gcode_stats(in, *acceleration);
      } catch (const InputError& bad) {
        throw InputError(path.string() + ": " + bad.what());
      }
      if (stats.commands == 0 && stats.host_lines.empty())
        throw InputError(path.string() + ": no G-code commands found");
      nlohmann::json out = stats.to_json();
      out["file"] = path.string();
      std::cout << out.dump(*compact ? -1 : 2) << "\n";
      return exit_ok;
    };
  });
}

}  // namespace zipfab::cli

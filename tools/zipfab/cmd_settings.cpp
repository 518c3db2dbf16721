// `zipfab settings`: prints the settings table (or its Markdown for docs/profiles.md).
#include <iostream>

#include "profiles/profile_loader.hpp"
#include "profiles/settings_table.hpp"
#include "tools/zipfab/commands.hpp"

namespace zipfab::cli {

void add_settings_command(CLI::App& app, CommandBody& body) {
  auto* command =
      app.add_subcommand("settings", "Print every setting: type, unit, default, range, meaning");
  auto markdown = std::make_shared<bool>(false);
  auto profiles = std::make_shared<bool>(false);
  command->add_flag("--markdown", *markdown, "Print docs/profiles.md");
  command->add_flag("--profiles", *profiles,
                    "List the shipped printer, material and mesh profiles");
  command->callback([&body, markdown, profiles] {
    body = [markdown, profiles] {
      if (*profiles) {
        profiles::ProfileLoader loader;
        for (const char* kind : {"printer", "material", "mesh"}) {
          std::cout << kind << ":";
          for (const auto& name : loader.available(kind)) std::cout << " " << name;
          std::cout << "\n";
        }
      } else {
        std::cout << (*markdown ? profiles::settings_table_markdown()
                                : profiles::settings_table_text());
      }
      return exit_ok;
    };
  });
}

}  // namespace zipfab::cli

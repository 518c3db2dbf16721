// `zipfab status`: every printer's state and its job's progress; --watch follows them.
#include <iostream>

#include "tools/zipfab/commands.hpp"
#include "tools/zipfab/daemon_command.hpp"
#include "tools/zipfab/status_watch.hpp"

namespace zipfab::cli {

namespace {

struct StatusOptions {
  std::string socket;
  std::string printer;
  bool watch = false;
  bool json = false;
};

int status(const StatusOptions& options) {
  auto client = connect_daemon(options.socket);
  if (options.watch)
    return StatusWatch(*client, {options.printer, std::nullopt, options.json}).run();
  if (options.json) {
    nlohmann::json printers = nlohmann::json::array();
    if (!options.printer.empty()) {
      printers.push_back(client->call("printer.status", {{"printer", options.printer}}));
    } else {
      // Kept: a range-for over a member of a temporary would dangle.
      const auto list = client->call("printers.list");
      for (const auto& item : list.at("printers")) {
        printers.push_back(client->call("printer.status", {{"printer", item.at("name")}}));
      }
    }
    std::cout << nlohmann::json{{"printers", printers}}.dump(2) << "\n";
    return exit_ok;
  }
  for (const auto& line : StatusWatch::snapshot(*client, options.printer)) {
    std::cout << line << "\n";
  }
  return exit_ok;
}

}  // namespace

void add_status_command(CLI::App& app, CommandBody& body) {
  auto options = std::make_shared<StatusOptions>();
  auto* command = app.add_subcommand(
      "status", "Printers and their jobs: progress, plate, layer, ETA, temperatures, what waits");
  command->add_option("--printer", options->printer, "Only this printer");
  command->add_flag("--watch", options->watch,
                    "Follow the progress until interrupted or no job is active (never confirms)");
  command->add_flag("--json", options->json, "printer.status results as JSON");
  add_socket_option(command, options->socket);
  command->callback([options, &body] {
    body = [options] { return run_daemon_command([&] { return status(*options); }); };
  });
}

}  // namespace zipfab::cli

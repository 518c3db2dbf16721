// `zipfab printers`: the printers zipfabd drives, their state and current job.
#include <iostream>

#include "tools/zipfab/commands.hpp"
#include "tools/zipfab/daemon_command.hpp"
#include "tools/zipfab/operator_text.hpp"

namespace zipfab::cli {

namespace {

struct PrintersOptions {
  std::string socket;
  bool json = false;
};

int printers(const PrintersOptions& options) {
  auto client = connect_daemon(options.socket);
  auto list = client->call("printers.list").at("printers");
  if (options.json) {
    std::cout << list.dump(2) << "\n";
    return exit_ok;
  }
  std::vector<std::vector<std::string>> rows{
      {"NAME", "STATE", "PORT", "PROFILE", "MATERIAL", "JOB"}};
  for (const auto& printer : list) {
    const auto& job = json_member(printer, "job");
    std::string job_text = "-";
    if (job.is_number()) job_text = std::to_string(job.get<long long>());
    if (job.is_object()) job_text = std::to_string(json_integer(job, "id"));
    rows.push_back({json_text(printer, "name"), json_text(printer, "state"),
                    json_text(printer, "port"), json_text(printer, "profile"),
                    json_text(printer, "material"), job_text});
  }
  std::cout << table_text(rows);
  return exit_ok;
}

}  // namespace

void add_printers_command(CLI::App& app, CommandBody& body) {
  auto options = std::make_shared<PrintersOptions>();
  auto* command = app.add_subcommand("printers", "The printers zipfabd drives and their state");
  command->add_flag("--json", options->json, "printers.list as JSON");
  add_socket_option(command, options->socket);
  command->callback([options, &body] {
    body = [options] { return run_daemon_command([&] { return printers(*options); }); };
  });
}

}  // namespace zipfab::cli

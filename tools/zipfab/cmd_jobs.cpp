// `zipfab jobs`: the queue as a table (active jobs; --all: every job in the journal).
#include <fmt/format.h>

#include <iostream>

#include "tools/zipfab/commands.hpp"
#include "tools/zipfab/daemon_command.hpp"
#include "tools/zipfab/operator_text.hpp"

namespace zipfab::cli {

namespace {

struct JobsOptions {
  std::string socket;
  std::string printer;
  bool all = false;
  bool json = false;
};

int jobs(const JobsOptions& options) {
  auto client = connect_daemon(options.socket);
  nlohmann::json params = nlohmann::json::object();
  if (!options.all) params["active"] = true;
  if (!options.printer.empty()) params["printer"] = options.printer;
  auto list = client->call("job.list", params).at("jobs");
  if (options.json) {
    std::cout << list.dump(2) << "\n";
    return exit_ok;
  }
  if (list.empty()) {
    std::cout << (options.all ? "no jobs\n" : "no active jobs (--all lists finished ones)\n");
    return exit_ok;
  }
  std::vector<std::vector<std::string>> rows{
      {"ID", "NAME", "PRINTER", "STATE", "PLATE", "PROGRESS", "SUBMITTED"}};
  for (const auto& job : list) {
    std::string state = json_text(job, "status");
    std::string reason = json_text(job, "pause_reason");
    if (state == "paused" && !reason.empty()) state += " (" + reason + ")";
    long long plate = json_integer(job, "plate");
    long long plates = json_integer(job, "plates_total");
    rows.push_back({std::to_string(json_integer(job, "id")), json_text(job, "name"),
                    json_text(job, "printer"), state,
                    plate > 0 ? fmt::format("{}/{}", plate, plates) : std::string("-"),
                    fmt::format("{:.1f} %", json_number(json_member(job, "progress"), "percent")),
                    local_time_text(json_member(job, "submitted_at"))});
  }
  std::cout << table_text(rows);
  return exit_ok;
}

}  // namespace

void add_jobs_command(CLI::App& app, CommandBody& body) {
  auto options = std::make_shared<JobsOptions>();
  auto* command = app.add_subcommand("jobs", "The job queue: id, name, printer, state, progress");
  command->add_flag("--all", options->all, "Also finished jobs (done, cancelled, failed, ...)");
  command->add_option("--printer", options->printer, "Only this printer's jobs");
  command->add_flag("--json", options->json, "job.list's jobs as JSON");
  add_socket_option(command, options->socket);
  command->callback([options, &body] {
    body = [options] { return run_daemon_command([&] { return jobs(*options); }); };
  });
}

}  // namespace zipfab::cli

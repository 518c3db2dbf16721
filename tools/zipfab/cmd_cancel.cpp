// `zipfab cancel [JOB]`: cancels a job after asking (the printer stops, heaters off).
#include <fmt/format.h>

#include <chrono>
#include <iostream>

#include "tools/zipfab/commands.hpp"
#include "tools/zipfab/daemon_command.hpp"
#include "tools/zipfab/operator_text.hpp"

namespace zipfab::cli {

namespace {

struct CancelOptions {
  std::string socket;
  long long job = 0;
  std::string printer;
  bool yes = false;
};

// "Cancel job 7 (plate 1, layer 12/40)? [y/N] "; a job not yet on the printer: "(queued)".
std::string cancel_question(const nlohmann::json& job) {
  long long id = json_integer(job, "id");
  std::string status = json_text(job, "status");
  if (status == "queued" || status == "preparing" || status == "ready") {
    return fmt::format("Cancel job {} ({})? [y/N] ", id, status);
  }
  return fmt::format("Cancel job {} ({})? [y/N] ", id, plate_layer_text(job));
}

int cancel(const CancelOptions& options) {
  auto client = connect_daemon(options.socket);
  long long id = select_job(
      *client, options.job > 0 ? std::optional(options.job) : std::nullopt, options.printer,
      [](const nlohmann::json& job) {
        std::string status = json_text(job, "status");
        return status == "printing" || status == "paused" || status == "awaiting-bed-clear";
      },
      "no job is on a printer; name the job to cancel (zipfab jobs)");
  auto job = get_job(*client, id);
  if (is_final_status(json_text(job, "status"))) {
    throw CommandFailure(
        exit_failure, fmt::format("job {} is {}: nothing to cancel", id, json_text(job, "status")));
  }
  if (!ask_yes(cancel_question(job), options.yes)) {
    std::cout << "not confirmed; nothing sent\n";
    return exit_failure;
  }
  client->call("job.cancel", {{"job", id}});
  // The streamer stops after the line in flight: wait a moment for the final state.
  auto after = wait_job(
      *client, id, [](const nlohmann::json& j) { return is_final_status(json_text(j, "status")); },
      std::chrono::seconds(10));
  std::string status = json_text(after, "status");
  if (is_final_status(status)) {
    std::cout << fmt::format("job {} {}\n", id, status);
  } else {
    std::cout << fmt::format("job {}: cancel requested (still {})\n", id, status);
  }
  return exit_ok;
}

}  // namespace

void add_cancel_command(CLI::App& app, CommandBody& body) {
  auto options = std::make_shared<CancelOptions>();
  auto* command = app.add_subcommand("cancel", "Cancel a job (asks first)");
  command->add_option("job", options->job, "Job number (default: the one job on a printer)")
      ->check(CLI::PositiveNumber);
  command->add_option("--printer", options->printer, "The job on this printer");
  command->add_flag("-y,--yes", options->yes, "Do not ask (the question is still printed)");
  add_socket_option(command, options->socket);
  command->callback([options, &body] {
    body = [options] { return run_daemon_command([&] { return cancel(*options); }); };
  });
}

}  // namespace zipfab::cli

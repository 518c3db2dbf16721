// `zipfab pause [JOB]`: asks zipfabd to pause a printing job (the head parks; `zipfab resume`).
#include <fmt/format.h>

#include <chrono>
#include <iostream>

#include "tools/zipfab/commands.hpp"
#include "tools/zipfab/daemon_command.hpp"
#include "tools/zipfab/operator_text.hpp"

namespace zipfab::cli {

namespace {

struct PauseOptions {
  std::string socket;
  long long job = 0;
  std::string printer;
};

int pause(const PauseOptions& options) {
  auto client = connect_daemon(options.socket);
  long long id = select_job(
      *client, options.job > 0 ? std::optional(options.job) : std::nullopt, options.printer,
      [](const nlohmann::json& job) { return json_text(job, "status") == "printing"; },
      "no job is printing");
  client->call("job.pause", {{"job", id}});
  // The head parks after the moves in flight (or after heating): wait a moment for it.
  auto job = wait_job(
      *client, id, [](const nlohmann::json& j) { return json_text(j, "status") != "printing"; },
      std::chrono::seconds(10));
  std::string status = json_text(job, "status");
  if (status == "paused") {
    std::cout << fmt::format("job {} paused ({}) — `zipfab resume` goes on\n", id,
                             plate_layer_text(job));
  } else {
    std::cout << fmt::format("job {}: pause requested (still {}, {})\n", id, status,
                             plate_layer_text(job));
  }
  return exit_ok;
}

}  // namespace

void add_pause_command(CLI::App& app, CommandBody& body) {
  auto options = std::make_shared<PauseOptions>();
  auto* command = app.add_subcommand("pause", "Pause a printing job (resume with `zipfab resume`)");
  command->add_option("job", options->job, "Job number (default: the one job printing)")
      ->check(CLI::PositiveNumber);
  command->add_option("--printer", options->printer, "The job printing on this printer");
  add_socket_option(command, options->socket);
  command->callback([options, &body] {
    body = [options] { return run_daemon_command([&] { return pause(*options); }); };
  });
}

}  // namespace zipfab::cli

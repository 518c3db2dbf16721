// `zipfab resume [JOB]`: confirms what a waiting job needs (mesh placed, bed cleared, resume)
// after asking the operator the question that fits.
#include <fmt/format.h>

#include <iostream>

#include "tools/zipfab/commands.hpp"
#include "tools/zipfab/daemon_command.hpp"
#include "tools/zipfab/operator_text.hpp"

namespace zipfab::cli {

namespace {

struct ResumeOptions {
  std::string socket;
  long long job = 0;
  std::string printer;
  bool yes = false;
  bool reheat = false;  // the printer switched its heaters off while paused
  bool rehome = false;  // ... or its motors: home X and Y, keep Z, back to park
};

std::string nothing_to_confirm(const nlohmann::json& job) {
  return fmt::format("job {} is {}: nothing to confirm", json_integer(job, "id"),
                     json_text(job, "status"));
}

int resume(const ResumeOptions& options) {
  auto client = connect_daemon(options.socket);
  long long id = 0;
  if (options.job > 0) {
    id = options.job;
  } else {
    try {
      id = select_job(
          *client, std::nullopt, options.printer,
          [](const nlohmann::json& job) { return confirmation_needed(job).has_value(); },
          "no job is waiting for a confirmation");
    } catch (const CommandFailure& failure) {
      if (failure.exit_code() != exit_failure) throw;
      // Nothing waits: name the one job that runs, if there is exactly one.
      nlohmann::json params = {{"active", true}};
      if (!options.printer.empty()) params["printer"] = options.printer;
      auto jobs = client->call("job.list", params).at("jobs");
      if (jobs.size() == 1) throw CommandFailure(exit_failure, nothing_to_confirm(jobs[0]));
      throw;
    }
  }
  auto job = get_job(*client, id);
  auto confirm = confirmation_needed(job);
  if (!confirm) throw CommandFailure(exit_failure, nothing_to_confirm(job));
  const auto& attention = json_member(job, "attention");
  if (attention.is_string())
    std::cout << "needs attention: " << attention.get<std::string>() << "\n";
  if (!ask_yes(resume_question(job, *confirm), options.yes)) {
    std::cout << "not confirmed; nothing sent\n";
    return exit_failure;
  }
  nlohmann::json params = {{"job", id}, {"confirm", *confirm}};
  if (options.rehome) {
    params["recover"] = "rehome";
  } else if (options.reheat) {
    params["recover"] = "reheat";
  }
  auto result = client->call("job.resume", params);
  const auto& after = json_member(result, "job");
  std::string status =
      after.is_object() ? json_text(after, "status") : json_text(get_job(*client, id), "status");
  std::cout << fmt::format("job {}: {} confirmed, now {}\n", id, *confirm, status);
  return exit_ok;
}

}  // namespace

void add_resume_command(CLI::App& app, CommandBody& body) {
  auto options = std::make_shared<ResumeOptions>();
  auto* command = app.add_subcommand(
      "resume", "Confirm what a waiting job needs (mesh placed, bed cleared, resume) and go on");
  command->add_option("job", options->job, "Job number (default: the one job that waits)")
      ->check(CLI::PositiveNumber);
  command->add_option("--printer", options->printer, "The job waiting on this printer");
  command->add_flag("-y,--yes", options->yes, "Do not ask (the question is still printed)");
  command->add_flag("--reheat", options->reheat,
                    "The printer switched its heaters off while paused: reheat the bed and the "
                    "hotend before going on");
  command->add_flag("--rehome", options->rehome,
                    "Its motors went off or the head moved: home X and Y (pause_rehome_gcode), "
                    "keep Z, check the park position, reheat, go on");
  add_socket_option(command, options->socket);
  command->callback([options, &body] {
    body = [options] { return run_daemon_command([&] { return resume(*options); }); };
  });
}

}  // namespace zipfab::cli

// `zipfab log JOB`: the job's journal in words (--json: the raw events); --follow keeps going.
#include <chrono>
#include <iostream>

#include "tools/zipfab/commands.hpp"
#include "tools/zipfab/daemon_command.hpp"
#include "tools/zipfab/operator_text.hpp"

namespace zipfab::cli {

namespace {

struct LogOptions {
  std::string socket;
  long long job = 0;
  bool json = false;
  bool follow = false;
};

int log(const LogOptions& options) {
  auto client = connect_daemon(options.socket);
  // Subscribe before reading the journal so no event falls between the two.
  if (options.follow) client->subscribe(options.job);
  auto job = client->call("job.get", {{"job", options.job}, {"events", true}});
  long long last_seq = 0;
  std::string state = json_text(job, "status");
  auto print = [&](const nlohmann::json& event) {
    long long seq = json_integer(event, "seq");
    if (seq <= last_seq) return;
    last_seq = seq;
    std::cout << (options.json ? event.dump() : event_line(event)) << "\n" << std::flush;
    if (json_member(event, "state").is_string()) state = json_text(event, "state");
  };
  for (const auto& event : json_member(job, "events")) print(event);
  if (!options.follow) return exit_ok;
  catch_interrupts();
  while (!interrupted() && !is_final_status(state)) {
    auto notification = client->next_notification(std::chrono::milliseconds(500));
    if (!notification || json_text(*notification, "method") != "notify.event") continue;
    const auto& event = json_member(*notification, "params");
    if (json_integer(event, "job") == options.job) print(event);
  }
  return exit_ok;
}

}  // namespace

void add_log_command(CLI::App& app, CommandBody& body) {
  auto options = std::make_shared<LogOptions>();
  auto* command = app.add_subcommand("log", "A job's journal: every event, one line each");
  command->add_option("job", options->job, "Job number")->required()->check(CLI::PositiveNumber);
  command->add_flag("--json", options->json, "The journal's JSON lines as recorded");
  command->add_flag("--follow", options->follow, "Keep printing new events until the job ends");
  add_socket_option(command, options->socket);
  command->callback([options, &body] {
    body = [options] { return run_daemon_command([&] { return log(*options); }); };
  });
}

}  // namespace zipfab::cli

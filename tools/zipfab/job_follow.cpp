#include "tools/zipfab/job_follow.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <iostream>

#include "tools/zipfab/commands.hpp"
#include "tools/zipfab/daemon_command.hpp"
#include "tools/zipfab/operator_text.hpp"

namespace zipfab::cli {

namespace {

// The events worth a line while following (layer progress is the progress line's job).
bool milestone(const std::string& type) {
  return type != "layer" && type != "resends" && type != "submitted";
}

}  // namespace

JobFollow::JobFollow(daemon::ControlClient& client, long long job, bool assume_yes)
    : client_(client), job_(job), assume_yes_(assume_yes), tty_(::isatty(STDOUT_FILENO) == 1) {}

void JobFollow::clear_progress() {
  if (tty_ && progress_shown_) std::cout << "\r\033[K" << std::flush;
  progress_shown_ = false;
}

void JobFollow::print_line(const std::string& line) {
  clear_progress();
  std::cout << line << "\n" << std::flush;
}

void JobFollow::show_progress(const nlohmann::json& status) {
  const auto& job = json_member(status, "job");
  if (!job.is_object() || json_integer(job, "id") != job_) return;
  if (json_text(job, "status") != "printing") return;
  const std::string line = job_progress_line(status);
  if (tty_) {
    std::cout << "\r" << line << "\033[K" << std::flush;
    progress_shown_ = true;
    return;
  }
  // Not a terminal: a line per 10 % of each plate.
  const int decile = static_cast<int>(json_number(job, "percent") / 10) +
                     100 * static_cast<int>(json_integer(job, "plate"));
  if (decile != last_decile_) {
    last_decile_ = decile;
    std::cout << line << "\n" << std::flush;
  }
}

int JobFollow::run() {
  catch_interrupts();
  const auto started = std::chrono::steady_clock::now();
  auto job = get_job(client_, job_);
  const std::string printer = json_text(job, "printer");
  auto last_status_poll = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  while (true) {
    if (interrupted()) {
      print_line(
          fmt::format("left: job {} goes on on zipfabd (zipfab status, zipfab resume)", job_));
      return exit_failure;
    }
    bool changed = false;
    while (auto note = client_.next_notification(std::chrono::milliseconds(changed ? 0 : 200))) {
      const auto& params = json_member(*note, "params");
      if (json_text(*note, "method") == "notify.event" && json_integer(params, "job") == job_) {
        changed = true;
        if (milestone(json_text(params, "event"))) print_line("  " + event_line(params, true));
      } else if (json_text(*note, "method") == "notify.status" &&
                 json_text(params, "name") == printer) {
        show_progress(params);
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (!changed && now - last_status_poll < std::chrono::seconds(1)) continue;
    last_status_poll = now;
    job = get_job(client_, job_);
    const std::string status = json_text(job, "status");
    if (is_final_status(status)) break;
    const auto confirm = confirmation_needed(job);
    if (!confirm) continue;
    const std::string wait_key =
        fmt::format("{}/{}/{}", status, json_integer(job, "plate"), json_text(job, "pause_reason"));
    if (wait_key == asked_for_) continue;
    clear_progress();
    std::cout << waiting_text(job, mesh_name(job)) << "\n";
    while (!ask_yes(resume_question(job, *confirm), assume_yes_)) {
      if (!std::cin || interrupted()) {
        print_line(
            fmt::format("no answer: job {} keeps waiting; confirm later with `zipfab "
                        "resume {}`",
                        job_, job_));
        return exit_failure;
      }
      std::cout << "not confirmed; answer y when it is done\n";
    }
    asked_for_ = wait_key;
    client_.call("job.resume", {{"job", job_}, {"confirm", *confirm}});
  }
  clear_progress();
  const auto info = client_.call("daemon.info");
  const std::string journal =
      fmt::format("{}/jobs/{:06d}/events.jsonl", json_text(info, "state_dir"), job_);
  auto full = client_.call("job.get", {{"job", job_}, {"events", true}});
  std::cout << summary(full, journal);
  std::cout << fmt::format(
      "  followed for {}\n",
      duration_text(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()));
  return json_text(full, "status") == "done" ? exit_ok : exit_failure;
}

std::string JobFollow::summary(const nlohmann::json& job, const std::string& journal_path) {
  const auto& events = json_member(job, "events");
  std::string out = fmt::format("job {} {}: {} ({} plate(s))\n", json_integer(job, "id"),
                                json_text(job, "status"), json_text(job, "name"),
                                json_member(job, "plates").size());
  if (!json_text(job, "message").empty()) out += "  " + json_text(job, "message") + "\n";
  for (const auto& line : artifact_lines(job)) out += "  " + line + "\n";
  std::uint64_t resends = 0, commands = 0;
  for (const auto& event : events) {
    const std::string type = json_text(event, "event");
    if (type == "plate-done") {
      commands += static_cast<std::uint64_t>(json_integer(event, "commands_acked"));
      resends += static_cast<std::uint64_t>(json_integer(event, "resend_requests"));
      out += fmt::format("  plate {} done: {} commands acknowledged\n",
                         json_integer(event, "plate"), json_integer(event, "commands_acked"));
    } else if (type == "paused" || type == "confirmed" || type == "awaiting-bed-clear" ||
               type == "interrupted" || type == "failed" || type == "cancelled") {
      out += "  " + event_line(event, true) + "\n";
    }
  }
  if (events.is_array() && !events.empty()) {
    const auto& first = events.front();
    const auto& last = events.back();
    out += fmt::format("  {} commands, {} resend requests; {} events from {} to {} in {}\n",
                       commands, resends, events.size(), local_clock_text(first.at("time")),
                       local_clock_text(last.at("time")), journal_path);
  }
  return out;
}

}  // namespace zipfab::cli
